#include "tensor/tensor.hpp"

#include <algorithm>
#include <cstring>

#include "tensor/packed_gemm.hpp"

DG_NAMESPACE_BEGIN

Tensor Tensor::empty(const Shape& shape, std::string name) {
  for (int64_t d : shape.dims()) DG_CHECK(d >= 0, "negative size in shape ", shape.str(), " of ", name);
  Tensor t;
  t.storage_ = std::make_shared<Storage>(shape.numel());
  t.shape_ = shape;
  t.name_ = std::move(name);
  return t;
}

Tensor Tensor::zeros(const Shape& shape, std::string name) {
  Tensor t = empty(shape, std::move(name));
  t.fill(0);
  return t;
}

Tensor Tensor::full(const Shape& shape, real value, std::string name) {
  Tensor t = empty(shape, std::move(name));
  t.fill(value);
  return t;
}

Tensor Tensor::from(const Shape& shape, const std::vector<real>& values, std::string name) {
  DG_CHECK(static_cast<int64_t>(values.size()) == shape.numel(), "tensor ", name, " of shape ", shape.str(),
           " needs ", shape.numel(), " values, got ", values.size());
  Tensor t = empty(shape, std::move(name));
  std::copy(values.begin(), values.end(), t.data());
  return t;
}

Tensor Tensor::scalar(real value, std::string name) { return full(Shape{}, value, std::move(name)); }

real Tensor::item() const {
  DG_CHECK(defined() && numel() == 1, "item() needs a one-element tensor, got ", describe());
  return data()[0];
}

std::string Tensor::describe() const {
  return (name_.empty() ? std::string("tensor") : name_) + (defined() ? shape_.str() : std::string("<undefined>"));
}

Tensor Tensor::reshape(const Shape& shape) const {
  std::vector<int64_t> dims = shape.dims();
  int infer = -1;
  int64_t known = 1;
  for (size_t i = 0; i < dims.size(); ++i) {
    if (dims[i] == -1) {
      DG_CHECK(infer < 0, "reshape of ", describe(), " to ", shape.str(), ": only one axis may be -1");
      infer = static_cast<int>(i);
    } else {
      known *= dims[i];
    }
  }
  if (infer >= 0) {
    DG_CHECK(known > 0 && numel() % known == 0, "cannot reshape ", describe(), " to ", shape.str());
    dims[infer] = numel() / known;
  }
  Shape s(dims);
  DG_CHECK(s.numel() == numel(), "cannot reshape ", describe(), " (", numel(), " elements) to ", s.str());
  Tensor t = *this;
  t.shape_ = s;
  return t;
}

Tensor Tensor::rows(int64_t start, int64_t len) const {
  DG_CHECK(ndim() >= 1 && start >= 0 && len >= 0 && start + len <= dim(0), "rows [", start, ", ", start + len,
           ") out of range for ", describe());
  Tensor t = *this;
  const int64_t row = dim(0) ? numel() / dim(0) : 0;
  t.offset_ = offset_ + start * row;
  t.shape_[0] = len;
  return t;
}

Tensor Tensor::clone(std::string name) const {
  Tensor t = empty(shape_, name.empty() ? name_ : std::move(name));
  std::memcpy(t.data(), data(), sizeof(real) * numel());
  return t;
}

Tensor Tensor::permute(const std::vector<int>& axes) const {
  const int nd = ndim();
  DG_CHECK(static_cast<int>(axes.size()) == nd, "permute of ", describe(), " needs ", nd, " axes");
  std::vector<int> ax(nd);
  std::vector<bool> seen(nd, false);
  for (int i = 0; i < nd; ++i) {
    ax[i] = shape_.normalize_axis(axes[i]);
    DG_CHECK(!seen[ax[i]], "permute of ", describe(), ": axis ", axes[i], " repeated");
    seen[ax[i]] = true;
  }
  std::vector<int64_t> out_dims(nd);
  for (int i = 0; i < nd; ++i) out_dims[i] = shape_.dims()[ax[i]];
  Tensor out = empty(Shape(out_dims), name_ + ".permute");
  const std::vector<int64_t> in_strides = shape_.strides();
  std::vector<int64_t> src_stride(nd);  // stride in the input of each output axis
  for (int i = 0; i < nd; ++i) src_stride[i] = in_strides[ax[i]];
  const int64_t n = numel();
  const real* src = data();
  real* dst = out.data();
  std::vector<int64_t> idx(nd, 0);
  int64_t off = 0;
  for (int64_t k = 0; k < n; ++k) {
    dst[k] = src[off];
    for (int i = nd - 1; i >= 0; --i) {  // odometer increment
      off += src_stride[i];
      if (++idx[i] < out_dims[i]) break;
      off -= src_stride[i] * out_dims[i];
      idx[i] = 0;
    }
  }
  return out;
}

Tensor Tensor::transpose(int a, int b) const {
  std::vector<int> axes(ndim());
  for (int i = 0; i < ndim(); ++i) axes[i] = i;
  std::swap(axes[shape_.normalize_axis(a)], axes[shape_.normalize_axis(b)]);
  return permute(axes);
}

Tensor Tensor::narrow(int axis, int64_t start, int64_t len) const {
  const int ax = shape_.normalize_axis(axis);
  DG_CHECK(start >= 0 && len >= 0 && start + len <= shape_.dims()[ax], "narrow [", start, ", ", start + len,
           ") on axis ", axis, " out of range for ", describe());
  std::vector<int64_t> dims = shape_.dims();
  int64_t outer = 1, inner = 1;
  for (int i = 0; i < ax; ++i) outer *= dims[i];
  for (int i = ax + 1; i < ndim(); ++i) inner *= dims[i];
  const int64_t full = dims[ax];
  dims[ax] = len;
  Tensor out = empty(Shape(dims), name_ + ".narrow");
  for (int64_t o = 0; o < outer; ++o)
    std::memcpy(out.data() + o * len * inner, data() + (o * full + start) * inner, sizeof(real) * len * inner);
  return out;
}

void Tensor::pack_for_gemm(Precision precision) const {
  DG_CHECK(ndim() == 2, "pack_for_gemm: ", describe(), " is not a 2-D weight");
  if (packed() && packed()->precision() == effective_precision(precision)) return;
  storage_->set_pack(std::make_shared<const PackedMatrix>(data(), dim(0), dim(1), precision), offset_);
}

const PackedMatrix* Tensor::packed() const {
  const auto* p = storage_ ? storage_->pack(offset_) : nullptr;
  return p && ndim() == 2 && (*p)->rows() == dim(0) && (*p)->cols() == dim(1) ? p->get() : nullptr;
}

void Tensor::fill(real value) { std::fill(data(), data() + numel(), value); }

void Tensor::copy_from(const Tensor& src) {
  DG_CHECK(src.numel() == numel(), "copy from ", src.describe(), " into ", describe(), ": sizes differ");
  std::memcpy(data(), src.data(), sizeof(real) * numel());
}

std::vector<real> Tensor::to_vector() const { return std::vector<real>(data(), data() + numel()); }

void check_same_shape(const Tensor& a, const Tensor& b, const char* what) {
  DG_CHECK(a.shape() == b.shape(), what, ": shapes differ: ", a.describe(), " vs ", b.describe());
}

DG_NAMESPACE_END
