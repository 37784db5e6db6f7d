#include <cstring>

#include "autograd/ops.hpp"

DG_NAMESPACE_BEGIN

Var reshape(const Var& a, const Shape& shape) {
  const Shape sa = a.shape();
  return record(a.value().reshape(shape), "reshape", {&a},
                [sa](const BackwardContext& c) { c.add(0, c.grad_output().reshape(sa)); });
}

Var permute(const Var& a, const std::vector<int>& axes) {
  std::vector<int> inverse(axes.size());
  for (size_t i = 0; i < axes.size(); ++i) inverse[a.shape().normalize_axis(axes[i])] = static_cast<int>(i);
  return record(a.value().permute(axes), "permute", {&a},
                [inverse](const BackwardContext& c) { c.add(0, c.grad_output().permute(inverse)); });
}

Var transpose(const Var& a, int axis0, int axis1) {
  std::vector<int> axes(a.ndim());
  for (int i = 0; i < a.ndim(); ++i) axes[i] = i;
  std::swap(axes[a.shape().normalize_axis(axis0)], axes[a.shape().normalize_axis(axis1)]);
  return permute(a, axes);
}

Var concat(const std::vector<Var>& parts, int axis) {
  DG_CHECK(!parts.empty(), "concat of no tensors");
  const Shape& s0 = parts[0].shape();
  const int ax = s0.normalize_axis(axis);
  std::vector<int64_t> dims = s0.dims();
  std::vector<int64_t> sizes;
  int64_t total = 0;
  for (const Var& p : parts) {
    DG_CHECK(p.ndim() == s0.ndim(), "concat: ", p.value().describe(), " and ", parts[0].value().describe(),
             " differ in rank");
    for (int i = 0; i < s0.ndim(); ++i)
      DG_CHECK(i == ax || p.shape().dims()[i] == dims[i], "concat on axis ", axis, ": ", p.value().describe(),
               " does not fit ", parts[0].value().describe());
    sizes.push_back(p.shape().dims()[ax]);
    total += sizes.back();
  }
  dims[ax] = total;
  int64_t outer = 1, inner = 1;
  for (int i = 0; i < ax; ++i) outer *= dims[i];
  for (int i = ax + 1; i < s0.ndim(); ++i) inner *= dims[i];
  Tensor out = Tensor::empty(Shape(dims), "concat");
  int64_t at = 0;
  for (size_t k = 0; k < parts.size(); ++k) {
    const real* src = parts[k].value().data();
    const int64_t chunk = sizes[k] * inner;
    for (int64_t o = 0; o < outer; ++o)
      std::memcpy(out.data() + (o * total + at) * inner, src + o * chunk, sizeof(real) * chunk);
    at += sizes[k];
  }
  return record(out, "concat", parts, [sizes, ax](const BackwardContext& c) {
    int64_t start = 0;
    for (size_t k = 0; k < sizes.size(); ++k) {
      if (c.wants(k)) c.add(k, c.grad_output().narrow(ax, start, sizes[k]));
      start += sizes[k];
    }
  });
}

Var narrow(const Var& a, int axis, int64_t start, int64_t length) {
  const Shape sa = a.shape();
  const int ax = sa.normalize_axis(axis);
  return record(a.value().narrow(ax, start, length), "narrow", {&a}, [sa, ax, start, length](const BackwardContext& c) {
    Tensor g = Tensor::zeros(sa);
    int64_t outer = 1, inner = 1;
    for (int i = 0; i < ax; ++i) outer *= sa.dims()[i];
    for (int i = ax + 1; i < sa.ndim(); ++i) inner *= sa.dims()[i];
    const int64_t full = sa.dims()[ax];
    for (int64_t o = 0; o < outer; ++o)
      std::memcpy(g.data() + (o * full + start) * inner, c.grad_output().data() + o * length * inner,
                  sizeof(real) * length * inner);
    c.add(0, g);
  });
}

Var gather_rows(const Var& table, const std::vector<int64_t>& indices) {
  const Tensor& T = table.value();
  DG_CHECK(T.ndim() == 2, "gather_rows: table must be (rows, C), got ", T.describe());
  const int64_t V = T.dim(0), C = T.dim(1), n = static_cast<int64_t>(indices.size());
  Tensor out = Tensor::empty(Shape{n, C}, T.name() + ".rows");
  for (int64_t i = 0; i < n; ++i) {
    DG_CHECK(indices[i] >= 0 && indices[i] < V, "gather_rows: index ", indices[i], " out of range for ", T.describe());
    std::memcpy(out.data() + i * C, T.data() + indices[i] * C, sizeof(real) * C);
  }
  const Shape st = T.shape();
  return record(out, "gather_rows", {&table}, [st, indices, C](const BackwardContext& c) {
    Tensor g = Tensor::zeros(st);
    const real* go = c.grad_output().data();
    for (size_t i = 0; i < indices.size(); ++i) {
      real* row = g.data() + indices[i] * C;
      for (int64_t j = 0; j < C; ++j) row[j] += go[i * C + j];
    }
    c.add(0, g);
  });
}

DG_NAMESPACE_END
