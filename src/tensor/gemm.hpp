// Matrix products over plain row-major buffers.
//
//   C (M, N) = op(A) (M, K) · op(B) (K, N) + beta · C
//   op(A) = A     with A stored (M, K), lda = K     when !ta
//         = Aᵀ    with A stored (K, M), lda = M     when  ta
//   op(B) likewise with B stored (K, N) or (N, K).
//
// gemm() runs our register-tile kernel (gemm_tile.hpp; its variant for this CPU), threaded over our team when called
// outside a parallel region; gemm_ref() is the naive triple loop the tests compare it with.
#pragma once
#include <cstdint>

#include "tensor/cpu_isa.hpp"
#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

void gemm(bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A, const real* B, real beta, real* C);
// The same on one variant of the micro-kernel (tensor/cpu_isa.hpp; tests, dg-bench).
void gemm(bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A, const real* B, real beta, real* C,
          Isa isa);
void gemm_ref(bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A, const real* B, real beta,
              real* C);

// `batch` independent products with element strides between consecutive A, B and C
// (stride 0 broadcasts one operand). The batch is split over the thread team; each product
// runs single-threaded through Eigen, so small per-head products do not pay for thread
// hand-offs or for packing.
void gemm_batched(int64_t batch, bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A,
                  int64_t stride_a, const real* B, int64_t stride_b, real beta, real* C, int64_t stride_c);

DG_NAMESPACE_END
