#include "autograd/ops.hpp"
#include "autograd/autocast.hpp"
#include "tensor/gemm.hpp"
#include "tensor/linear_products.hpp"

DG_NAMESPACE_BEGIN

namespace {
// The batch (product of leading axes) of a batched operand.
int64_t batch_of(const Shape& s) { return s.numel() / (s[-1] * s[-2] == 0 ? 1 : s[-1] * s[-2]); }
}  // namespace

Var matmul(const Var& a, const Var& b, bool ta, bool tb) {
  const Tensor& A = a.value();
  const Tensor& Bt = b.value();
  DG_CHECK(A.ndim() >= 2 && Bt.ndim() >= 2, "matmul needs operands of at least 2 axes, got ", A.describe(), " and ",
           Bt.describe());
  const int64_t M = ta ? A.dim(-1) : A.dim(-2), K = ta ? A.dim(-2) : A.dim(-1);
  const int64_t Kb = tb ? Bt.dim(-1) : Bt.dim(-2), N = tb ? Bt.dim(-2) : Bt.dim(-1);
  DG_CHECK(K == Kb, "matmul: inner sizes differ: ", A.describe(), (ta ? "ᵀ" : ""), " · ", Bt.describe(),
           (tb ? "ᵀ" : ""));
  const bool shared_b = Bt.ndim() == 2;
  std::vector<int64_t> out_dims(A.shape().dims().begin(), A.shape().dims().end() - 2);
  if (!shared_b) {
    DG_CHECK(A.ndim() == Bt.ndim() &&
                 std::equal(A.shape().dims().begin(), A.shape().dims().end() - 2, Bt.shape().dims().begin()),
             "matmul: batch axes differ: ", A.describe(), " · ", Bt.describe());
  }
  out_dims.push_back(M);
  out_dims.push_back(N);
  Tensor out = Tensor::empty(Shape(out_dims), "matmul");
  const int64_t batch = batch_of(A.shape());
  if (shared_b && !ta) {
    // (batch·M, K) · op(B): one large GEMM instead of `batch` small ones.
    gemm(false, tb, batch * M, N, K, A.data(), Bt.data(), 0, out.data());
  } else {
    gemm_batched(batch, ta, tb, M, N, K, A.data(), M * K, Bt.data(), shared_b ? 0 : K * N, 0, out.data(), M * N);
  }
  Tensor va = A, vb = Bt;
  return record(out, "matmul", {&a, &b}, [=](const BackwardContext& c) {
    const Tensor& g = c.grad_output();  // (..., M, N)
    if (c.wants(0)) {
      // dA = g · op(B)ᵀ  (stored as A is: (M, K), or (K, M) when ta)
      Tensor da = Tensor::empty(va.shape());
      if (!ta && shared_b) {
        gemm(false, !tb, batch * M, K, N, g.data(), vb.data(), 0, da.data());
      } else if (!ta) {
        gemm_batched(batch, false, !tb, M, K, N, g.data(), M * N, vb.data(), K * N, 0, da.data(), M * K);
      } else {
        // dAᵀ = op(B) · gᵀ  -> (K, M)
        gemm_batched(batch, tb, true, K, M, N, vb.data(), shared_b ? 0 : K * N, g.data(), M * N, 0, da.data(), M * K);
      }
      c.add(0, da);
    }
    if (c.wants(1)) {
      // dB = op(A)ᵀ · g  (K, N), or gᵀ · op(A) (N, K) when tb; summed over the batch if shared.
      Tensor db = Tensor::empty(vb.shape());
      if (shared_b && !ta) {
        if (!tb) gemm(true, false, K, N, batch * M, va.data(), g.data(), 0, db.data());
        else gemm(true, false, N, K, batch * M, g.data(), va.data(), 0, db.data());
      } else if (shared_b) {
        for (int64_t i = 0; i < batch; ++i) {
          const real* ai = va.data() + i * M * K;
          const real* gi = g.data() + i * M * N;
          const real beta = i == 0 ? 0 : 1;  // the batch's sum, in this op's own buffer
          if (!tb) gemm(!ta, false, K, N, M, ai, gi, beta, db.data());
          else gemm(true, ta, N, K, M, gi, ai, beta, db.data());
        }
      } else {
        if (!tb) gemm_batched(batch, !ta, false, K, N, M, va.data(), M * K, g.data(), M * N, 0, db.data(), K * N);
        else gemm_batched(batch, true, ta, N, K, M, g.data(), M * N, va.data(), M * K, 0, db.data(), K * N);
      }
      c.add(1, db);
    }
  });
}

Var linear(const Var& x, const Var& weight, const Var& bias) {
  const Tensor& X = x.value();
  const Tensor& W = weight.value();
  DG_CHECK(W.ndim() == 2, "linear: weight must be (out, in), got ", W.describe());
  const int64_t in = W.dim(1), outf = W.dim(0);
  DG_CHECK(X.ndim() >= 1 && X.dim(-1) == in, "linear: input ", X.describe(), " does not fit weight ", W.describe());
  const bool has_bias = bias.defined();
  if (has_bias)
    DG_CHECK(bias.value().ndim() == 1 && bias.dim(0) == outf, "linear: bias ", bias.value().describe(),
             " does not fit weight ", W.describe());
  const int64_t rows = X.numel() / in;
  std::vector<int64_t> od = X.shape().dims();
  od.back() = outf;
  Tensor out = Tensor::empty(Shape(od), W.name().empty() ? "linear" : W.name() + ".out");
  //   out (rows, out) = X (rows, in) · Wᵀ (in, out) + bias
  const Precision precision = autocast_precision();  // of this op's three products
  const real* b = has_bias ? bias.value().data() : nullptr;
  linear_forward(rows, X.data(), W, b, out.data(), precision);
  const Shape x_shape = X.shape();
  Tensor vx = X, vw = W;
  std::vector<Var> inputs{x, weight};
  if (has_bias) inputs.push_back(bias);
  return record(out, "linear", inputs, [=](const BackwardContext& c) {
    const Tensor& g = c.grad_output();  // (rows, out)
    Tensor dx = c.wants(0) ? Tensor::empty(x_shape) : Tensor();      // (rows, in) = g · W
    Tensor dw = c.wants(1) ? Tensor::empty(vw.shape()) : Tensor();  // (out, in) = gᵀ · X
    const bool wants_db = has_bias && c.wants(2);
    Tensor db = wants_db ? Tensor::empty(Shape{outf}) : Tensor();  // (out,) = Σ_rows g
    linear_backward(rows, g.data(), vw, vx.data(), c.wants(0) ? dx.data() : nullptr, c.wants(1) ? dw.data() : nullptr,
                    wants_db ? db.data() : nullptr, precision);
    if (c.wants(0)) c.add(0, dx);
    if (c.wants(1)) c.add(1, dw);
    if (wants_db) c.add(2, db);
  });
}

DG_NAMESPACE_END
