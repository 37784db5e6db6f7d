// A Linear layer over concatenated inputs, one column block at a time, with the bits of the
// whole product:
//   C (M, N) += A (M, K) · Wᵀ,  W a PackedMatrix of the block's columns (N, K),
// each element's sum continued from C's current value in the micro-kernel's own order (k
// ascending), in W's precision (float32 FMAs, or bf16 pairs through VDPBF16PS). So for
// W = [W1 | W2] (columns), gemm_packed(A1, W1, bias) then gemm_packed_accumulate(A2, W2) gives
// exactly gemm_packed(concat(A1, A2), W, bias): the kernels start each element from the bias,
// sum the whole depth in one chain and store it in float32, which the next block reloads.
// In bf16 every block but the last must have an even width, so that no k-pair of the whole
// product straddles two blocks. (One exception, irrelevant to any later arithmetic: an element
// that is exactly −0 after a block continues as +0.)
//
// The sampler uses it for input_process2 over concat(Z, X, A) (nn/denoiser.hpp, DenoiserClip):
// Z's rows are all one token, so its block runs on one row per batch element.
#pragma once
#include <cstdint>

#include "tensor/packed_gemm.hpp"

DG_NAMESPACE_BEGIN

// A rows lda apart, C rows ldc apart. Threaded as gemm_packed().
void gemm_packed_accumulate(int64_t M, const real* A, int64_t lda, const PackedMatrix& W, real* C, int64_t ldc);

DG_NAMESPACE_END
