// Pointwise activations as forward/backward pairs over n contiguous values.
#pragma once
#include <cstdint>

#include "tensor/dropout_mask.hpp"

DG_NAMESPACE_BEGIN

// GELU, exact erf form: y = x · Φ(x) = 0.5 x (1 + erf(x / √2)), times an active dropout
// `mask` over element indices 0…n−1 (the transformer's feed-forward: y = dropout(GELU(x)) in
// one pass). The only GELU of the project: autograd, the fused layer, the inference kernel and
// WavLM call it. Vectorised: Eigen's erf for float, std::erf for double.
void gelu_forward(const real* x, real* y, int64_t n, const DropoutMask& mask = {});
// The same in place over `rows` rows of `cols` values, rows `ld` apart, on the calling thread:
// the epilogue that gemm_packed(…, PackedEpilogue::Gelu) applies to each output tile while it is
// in L1. Each element gets the bits gelu_forward gives it.
void gelu_rows_inplace(real* x, int64_t ld, int64_t rows, int64_t cols);
// dx = dy ⊙ mask ⊙ (Φ(x) + x φ(x)).
void gelu_backward(const real* x, const real* dy, real* dx, int64_t n, const DropoutMask& mask = {});
// GELU over bf16 storage (the feed-forward block in mixed-precision training, whose hidden
// activation h is kept as bf16 bits): every value the one gelu_forward/gelu_backward gives the
// rounded h, computed in blocks that stay in L1, no float32 copy of h or of the output made.
// h (rows, cols) float32 -> h_bits = bf16(h), and act row r (at act + r·ld, ld ≥ cols, the pad
// zeroed) = bf16(mask ⊙ GELU(value(h_bits))): the rounding linear2's bf16 product applies.
void round_gelu_bf16(const real* h, uint16_t* h_bits, uint16_t* act, int64_t rows, int64_t cols, int64_t ld,
                     const DropoutMask& mask);
// The same act from h_bits alone (the backward pass recomputes it).
void gelu_bf16(const uint16_t* h_bits, uint16_t* act, int64_t rows, int64_t cols, int64_t ld,
               const DropoutMask& mask);
// gelu_backward with x = value(h_bits) (n,).
void gelu_backward_bf16(const uint16_t* h_bits, const real* dy, real* dx, int64_t n, const DropoutMask& mask);
// The same forward elementwise in double (the reference the kernel is tested against).
void gelu_forward_ref(const real* x, real* y, int64_t n, const DropoutMask& mask = {});

// SiLU: y = x · σ(x);  dx = dy · σ(x) (1 + x (1 − σ(x))).
void silu_forward(const real* x, real* y, int64_t n);
void silu_backward(const real* x, const real* dy, real* dx, int64_t n);

DG_NAMESPACE_END
