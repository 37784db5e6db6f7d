#include "tensor/shape.hpp"

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

int64_t Shape::numel() const {
  int64_t n = 1;
  for (int64_t d : dims_) n *= d;
  return n;
}

int Shape::normalize_axis(int axis) const {
  const int nd = ndim();
  const int a = axis < 0 ? axis + nd : axis;
  DG_CHECK(a >= 0 && a < nd, "axis ", axis, " out of range for shape ", str());
  return a;
}

std::vector<int64_t> Shape::strides() const {
  std::vector<int64_t> s(dims_.size());
  int64_t acc = 1;
  for (int i = ndim() - 1; i >= 0; --i) {
    s[i] = acc;
    acc *= dims_[i];
  }
  return s;
}

std::string Shape::str() const {
  std::string s = "(";
  for (size_t i = 0; i < dims_.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(dims_[i]);
  }
  if (dims_.size() == 1) s += ",";
  return s + ")";
}

Shape broadcast_shapes(const Shape& a, const Shape& b) {
  const int nd = std::max(a.ndim(), b.ndim());
  std::vector<int64_t> out(nd);
  for (int i = 0; i < nd; ++i) {
    const int ia = a.ndim() - nd + i, ib = b.ndim() - nd + i;
    const int64_t da = ia >= 0 ? a.dims()[ia] : 1;
    const int64_t db = ib >= 0 ? b.dims()[ib] : 1;
    DG_CHECK(da == db || da == 1 || db == 1, "shapes ", a.str(), " and ", b.str(),
             " cannot be broadcast together");
    out[i] = da == 1 ? db : da;
  }
  return Shape(std::move(out));
}

DG_NAMESPACE_END
