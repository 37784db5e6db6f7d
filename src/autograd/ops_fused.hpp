// Fused ops of the transformer layer (kernels in tensor/fused.hpp). Their dropout masks are
// regenerated in the backward pass, so they keep less alive than the composed ops.
#pragma once
#include "autograd/var.hpp"
#include "tensor/rng.hpp"

DG_NAMESPACE_BEGIN

// LayerNorm(x + dropout(linear(in, weight, bias))): the attention branch's out_proj and the
// post-norm residual in one op, so the projection's output is never kept alive.
//   x (..., C), in (..., K), weight (C, K), bias (C,), ln_weight, ln_bias (C,) -> (..., C)
Var linear_dropout_add_layer_norm(const Var& x, const Var& in, const Var& weight, const Var& bias,
                                  const Var& ln_weight, const Var& ln_bias, double p, bool training, Generator& gen,
                                  double eps = 1e-5);

// The feed-forward block of a post-norm encoder layer with its residual:
//   LayerNorm(x + dropout_out(linear(dropout_in(GELU_erf(linear(x, w1, b1))), w2, b2)))
// Keeps h = linear(x, w1, b1), the residual sum and the row statistics (x is the graph's); the
// activation and the projection are temporaries (the activation is recomputed in the backward
// pass). Under autocast bf16 (autograd/autocast.hpp) h is kept in bf16, as torch.autocast keeps
// the output of a bf16 product: GELU reads h rounded to bf16 in both passes, and the largest
// activation of the layer takes half the bytes (rows · F · 2). The activation then exists only
// in bf16 too (what linear2's products would round it to), made from h's bits block by block:
// no float32 copy of h outlives linear1, none of the activation is made (bit for bit the same
// results as rounding float32 copies).
//   x (..., C), w1 (F, C), b1 (F,), w2 (C, F), b2 (C,), ln_weight, ln_bias (C,) -> (..., C)
Var feed_forward_block(const Var& x, const Var& w1, const Var& b1, const Var& w2, const Var& b2, const Var& ln_weight,
                       const Var& ln_bias, double p_in, double p_out, bool training, Generator& gen,
                       double eps = 1e-5);

DG_NAMESPACE_END
