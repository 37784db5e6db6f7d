#include "tensor/gemm.hpp"

#include <Eigen/Core>

#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

namespace {
using RowMat = Eigen::Matrix<real, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using CMap = Eigen::Map<const RowMat>;
using MMap = Eigen::Map<RowMat>;

template <class AExpr, class BExpr>
void assign(MMap& c, const AExpr& a, const BExpr& b, real beta) {
  if (beta == real(0)) {
    c.noalias() = a * b;
  } else {
    if (beta != real(1)) c *= beta;
    c.noalias() += a * b;
  }
}

// One product on the calling thread or, outside a parallel region, on Eigen's OpenMP team.
void gemm_one(bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A, const real* B, real beta,
              real* C) {
  MMap c(C, M, N);
  if (K == 0) {
    if (beta == real(0)) c.setZero(); else c *= beta;
    return;
  }
  if (!ta && !tb) assign(c, CMap(A, M, K), CMap(B, K, N), beta);
  else if (!ta && tb) assign(c, CMap(A, M, K), CMap(B, N, K).transpose(), beta);
  else if (ta && !tb) assign(c, CMap(A, K, M).transpose(), CMap(B, K, N), beta);
  else assign(c, CMap(A, K, M).transpose(), CMap(B, N, K).transpose(), beta);
}
}  // namespace

void gemm(bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A, const real* B, real beta, real* C) {
  if (M == 0 || N == 0) return;
  num_threads();  // make sure Eigen's thread count is initialised
  gemm_one(ta, tb, M, N, K, A, B, beta, C);
}

void gemm_ref(bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A, const real* B, real beta,
              real* C) {
  for (int64_t i = 0; i < M; ++i)
    for (int64_t j = 0; j < N; ++j) {
      double acc = 0;
      for (int64_t k = 0; k < K; ++k) {
        const double a = ta ? A[k * M + i] : A[i * K + k];
        const double b = tb ? B[j * K + k] : B[k * N + j];
        acc += a * b;
      }
      C[i * N + j] = static_cast<real>(acc + (beta == real(0) ? 0.0 : beta * C[i * N + j]));
    }
}

void gemm_batched(int64_t batch, bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A,
                  int64_t stride_a, const real* B, int64_t stride_b, real beta, real* C, int64_t stride_c) {
  if (batch == 1) {
    gemm(ta, tb, M, N, K, A, B, beta, C);
    return;
  }
  parallel_for(batch, M * N * (K + 1), [&](int64_t b0, int64_t b1) {
    for (int64_t b = b0; b < b1; ++b)
      gemm_one(ta, tb, M, N, K, A + b * stride_a, B + b * stride_b, beta, C + b * stride_c);
  });
}

DG_NAMESPACE_END
