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

// The second half of the feed-forward block with its residual:
//   LayerNorm(x + dropout_out(linear(dropout_in(GELU_erf(h)), weight, bias)))
// Keeps only h, the residual sum and the row statistics; the activation and the projection
// are temporaries (the activation is recomputed in the backward pass).
//   x (..., C), h (..., F), weight (C, F), bias (C,), ln_weight, ln_bias (C,) -> (..., C)
Var feed_forward_residual(const Var& x, const Var& h, const Var& weight, const Var& bias, const Var& ln_weight,
                          const Var& ln_bias, double p_in, double p_out, bool training, Generator& gen,
                          double eps = 1e-5);

DG_NAMESPACE_END
