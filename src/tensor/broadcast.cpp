#include "tensor/broadcast.hpp"

#include <vector>

#include "tensor/reduce.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

namespace {

template <BinaryOp op>
inline real apply(real x, real y) {
  if constexpr (op == BinaryOp::Add) return x + y;
  if constexpr (op == BinaryOp::Sub) return x - y;
  if constexpr (op == BinaryOp::Mul) return x * y;
  return x / y;
}

// Strides of `in` aligned to the axes of `out` (0 where `in` is broadcast).
std::vector<int64_t> aligned_strides(const Shape& in, const Shape& out) {
  const int nd = out.ndim(), off = out.ndim() - in.ndim();
  const std::vector<int64_t> s = in.strides();
  std::vector<int64_t> r(nd, 0);
  for (int i = 0; i < in.ndim(); ++i) r[off + i] = in.dims()[i] == 1 ? 0 : s[i];
  return r;
}

// Offsets into a and b of the first element of output row `row` (all axes but the last).
struct RowWalker {
  std::vector<int64_t> dims, sa, sb;
  void offsets(int64_t row, int64_t& oa, int64_t& ob) const {
    oa = ob = 0;
    for (int i = static_cast<int>(dims.size()) - 2; i >= 0; --i) {
      const int64_t k = row % dims[i];
      row /= dims[i];
      oa += k * sa[i];
      ob += k * sb[i];
    }
  }
};

template <BinaryOp op>
void run(const Tensor& a, const Tensor& b, Tensor& out) {
  const real* pa = a.data();
  const real* pb = b.data();
  real* po = out.data();
  const int64_t n = out.numel();
  if (a.shape() == b.shape()) {  // fast path: same shape
    parallel_for(n, 1, [&](int64_t s, int64_t e) {
      for (int64_t i = s; i < e; ++i) po[i] = apply<op>(pa[i], pb[i]);
    });
    return;
  }
  if (out.ndim() == 0) {
    po[0] = apply<op>(pa[0], pb[0]);
    return;
  }
  RowWalker w{out.shape().dims(), aligned_strides(a.shape(), out.shape()), aligned_strides(b.shape(), out.shape())};
  const int64_t cols = out.shape()[-1];
  const int64_t rows = cols ? n / cols : 0;
  const int64_t ia = w.sa.back(), ib = w.sb.back();
  parallel_for(rows, cols, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r) {
      int64_t oa, ob;
      w.offsets(r, oa, ob);
      const real* xa = pa + oa;
      const real* xb = pb + ob;
      real* xo = po + r * cols;
      if (ia == 1 && ib == 1) {
        for (int64_t j = 0; j < cols; ++j) xo[j] = apply<op>(xa[j], xb[j]);
      } else {
        for (int64_t j = 0; j < cols; ++j) xo[j] = apply<op>(xa[j * ia], xb[j * ib]);
      }
    }
  });
}

}  // namespace

Tensor binary(BinaryOp op, const Tensor& a, const Tensor& b) {
  Tensor out = Tensor::empty(broadcast_shapes(a.shape(), b.shape()));
  switch (op) {
    case BinaryOp::Add: run<BinaryOp::Add>(a, b, out); break;
    case BinaryOp::Sub: run<BinaryOp::Sub>(a, b, out); break;
    case BinaryOp::Mul: run<BinaryOp::Mul>(a, b, out); break;
    case BinaryOp::Div: run<BinaryOp::Div>(a, b, out); break;
  }
  return out;
}

Tensor binary_ref(BinaryOp op, const Tensor& a, const Tensor& b) {
  const Shape os = broadcast_shapes(a.shape(), b.shape());
  Tensor out = Tensor::empty(os);
  const auto sa = aligned_strides(a.shape(), os), sb = aligned_strides(b.shape(), os);
  for (int64_t i = 0; i < out.numel(); ++i) {
    int64_t rem = i, oa = 0, ob = 0;
    for (int d = os.ndim() - 1; d >= 0; --d) {
      const int64_t k = rem % os.dims()[d];
      rem /= os.dims()[d];
      oa += k * sa[d];
      ob += k * sb[d];
    }
    const real x = a.data()[oa], y = b.data()[ob];
    out[i] = op == BinaryOp::Add ? x + y : op == BinaryOp::Sub ? x - y : op == BinaryOp::Mul ? x * y : x / y;
  }
  return out;
}

Tensor binary_scalar(BinaryOp op, const Tensor& a, real s) {
  Tensor out = Tensor::empty(a.shape());
  const real* pa = a.data();
  real* po = out.data();
  parallel_for(a.numel(), 1, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      switch (op) {
        case BinaryOp::Add: po[i] = pa[i] + s; break;
        case BinaryOp::Sub: po[i] = pa[i] - s; break;
        case BinaryOp::Mul: po[i] = pa[i] * s; break;
        case BinaryOp::Div: po[i] = pa[i] / s; break;
      }
    }
  });
  return out;
}

Tensor sum_to_shape(const Tensor& g, const Shape& shape) {
  if (g.shape() == shape) return g;
  DG_CHECK(broadcast_shapes(shape, g.shape()) == g.shape(), "sum_to_shape: ", shape.str(),
           " does not broadcast to ", g.shape().str());
  const Shape& gs = g.shape();
  const auto st = aligned_strides(shape, gs);
  const int64_t n = shape.numel();
  const real* pg = g.data();
  const int nd = gs.ndim();
  // Common case: the target is the trailing axes of g (a bias); sum rows in double.
  bool trailing = true;
  {
    const int off = gs.ndim() - shape.ndim();
    for (int i = 0; i < shape.ndim(); ++i) trailing &= shape.dims()[i] == gs.dims()[off + i];
  }
  Tensor out = Tensor::empty(shape, g.name());
  if (trailing) {  // a bias's gradient: one thread per column, the same bits at any thread count
    column_sums(pg, n > 0 ? g.numel() / n : 0, n, out.data());
    return out;
  }
  std::vector<double> acc(n, 0.0);  // (n,) any other broadcast, summed in g's order
  {
    std::vector<int64_t> idx(nd, 0);
    int64_t off = 0;
    for (int64_t i = 0; i < g.numel(); ++i) {
      acc[off] += pg[i];
      for (int d = nd - 1; d >= 0; --d) {
        off += st[d];
        if (++idx[d] < gs.dims()[d]) break;
        off -= st[d] * gs.dims()[d];
        idx[d] = 0;
      }
    }
  }
  for (int64_t j = 0; j < n; ++j) out[j] = static_cast<real>(acc[j]);
  return out;
}

Tensor broadcast_to(const Tensor& t, const Shape& shape) {
  DG_CHECK(broadcast_shapes(t.shape(), shape) == shape, "cannot broadcast ", t.describe(), " to ", shape.str());
  Tensor zeros = Tensor::zeros(shape);
  return binary(BinaryOp::Add, zeros, t);
}

DG_NAMESPACE_END
