#include "tensor/gemm.hpp"

#include <omp.h>

#include <Eigen/Core>
#include <vector>

#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

namespace {
using RowMat = Eigen::Matrix<real, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using CMap = Eigen::Map<const RowMat>;
using MMap = Eigen::Map<RowMat>;

template <class CExpr, class AExpr, class BExpr>
void assign(CExpr& c, const AExpr& a, const BExpr& b, real beta) {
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

// Threads split a large product into independent single-threaded ones instead of using
// Eigen's cooperative GEMM, whose threads meet at a spin-waiting barrier for every k-block:
// when the machine is busy a descheduled partner makes the other thread spin, doubling the
// CPU time of the backward pass. Tall products split their rows (each thread packs the
// shared operand itself); short-and-deep ones (weight gradients, K = B·M rows) split K into
// per-thread partial sums that are added afterwards.
void gemm(bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A, const real* B, real beta, real* C) {
  if (M == 0 || N == 0) return;
  const int nt = num_threads();
  const double work = static_cast<double>(M) * N * K;
  if (nt <= 1 || omp_in_parallel() || work < 4e6) {
    gemm_one(ta, tb, M, N, K, A, B, beta, C);
    return;
  }
  if (M < 512 && N >= 64 * nt) {
    // Few rows (inference at small batch): split the columns of C, so each thread packs only
    // its share of op(B) (a weight matrix, usually) instead of all of it.
#pragma omp parallel num_threads(nt)
    {
      const int64_t id = omp_get_thread_num(), k = omp_get_num_threads();
      const int64_t n0 = N * id / k, n1 = N * (id + 1) / k, nn = n1 - n0;
      if (nn > 0) {
        using Strided = Eigen::Map<const RowMat, 0, Eigen::OuterStride<>>;
        Eigen::Map<RowMat, 0, Eigen::OuterStride<>> c(C + n0, M, nn, Eigen::OuterStride<>(N));
        auto apply = [&](const auto& a) {
          if (!tb) assign(c, a, Strided(B + n0, K, nn, Eigen::OuterStride<>(N)), beta);
          else assign(c, a, CMap(B + n0 * K, nn, K).transpose(), beta);
        };
        if (K == 0) {
          if (beta == real(0)) c.setZero(); else c *= beta;
        } else if (!ta) {
          apply(CMap(A, M, K));
        } else {
          apply(CMap(A, K, M).transpose());
        }
      }
    }
    return;
  }
  if (M >= 64 * nt && M >= K / 4) {
    // Rows of C: row i of op(A) is A[i, :] (lda = K) or column i of A (lda = M).
#pragma omp parallel num_threads(nt)
    {
      const int64_t id = omp_get_thread_num(), k = omp_get_num_threads();
      const int64_t r0 = M * id / k, r1 = M * (id + 1) / k;
      if (r1 > r0) {
        MMap c(C + r0 * N, r1 - r0, N);
        const int64_t m = r1 - r0;
        if (K == 0) {
          if (beta == real(0)) c.setZero(); else c *= beta;
        } else if (!ta) {
          CMap a(A + r0 * K, m, K);
          if (!tb) assign(c, a, CMap(B, K, N), beta);
          else assign(c, a, CMap(B, N, K).transpose(), beta);
        } else {
          // op(A) rows r0…r1 are columns of the stored (K, M) A: a strided block.
          Eigen::Map<const RowMat, 0, Eigen::OuterStride<>> a(A + r0, K, m, Eigen::OuterStride<>(M));
          if (!tb) assign(c, a.transpose(), CMap(B, K, N), beta);
          else assign(c, a.transpose(), CMap(B, N, K).transpose(), beta);
        }
      }
    }
    return;
  }
  if (K >= 64 * nt) {
    // Partial products over slices of K, summed into C.
    std::vector<RowMat> partial(nt);
#pragma omp parallel num_threads(nt)
    {
      const int64_t id = omp_get_thread_num(), k = omp_get_num_threads();
      const int64_t k0 = K * id / k, k1 = K * (id + 1) / k, kk = k1 - k0;
      RowMat& p = partial[id];
      p.resize(M, N);
      MMap c(p.data(), M, N);
      using Strided = Eigen::Map<const RowMat, 0, Eigen::OuterStride<>>;
      // op(A) (M, kk) and op(B) (kk, N) slices
      if (!ta && !tb) assign(c, Strided(A + k0, M, kk, Eigen::OuterStride<>(K)), CMap(B + k0 * N, kk, N), 0);
      else if (!ta && tb) assign(c, Strided(A + k0, M, kk, Eigen::OuterStride<>(K)), Strided(B + k0, N, kk, Eigen::OuterStride<>(K)).transpose(), 0);
      else if (ta && !tb) assign(c, CMap(A + k0 * M, kk, M).transpose(), CMap(B + k0 * N, kk, N), 0);
      else assign(c, CMap(A + k0 * M, kk, M).transpose(), Strided(B + k0, N, kk, Eigen::OuterStride<>(K)).transpose(), 0);
    }
    MMap c(C, M, N);
    if (beta == real(0)) c = partial[0];
    else c = beta * c + partial[0];
    for (int t = 1; t < nt; ++t)
      if (partial[t].size()) c += partial[t];
    return;
  }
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
