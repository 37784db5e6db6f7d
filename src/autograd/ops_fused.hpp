// Fused ops of the transformer layer (kernels in tensor/fused.hpp). Their dropout masks are
// regenerated in the backward pass, so they keep less alive than the composed ops.
#pragma once
#include "autograd/var.hpp"
#include "tensor/rng.hpp"

DG_NAMESPACE_BEGIN

// dropout(GELU_erf(h)) of any shape. Saves h only.
Var gelu_dropout(const Var& h, double p, bool training, Generator& gen);
// linear(dropout(GELU_erf(h)), weight, bias): the second half of the feed-forward block.
// Saves h only; the backward pass recomputes the activation instead of keeping it alive.
//   h (..., F), weight (C, F), bias (C,) -> (..., C)
Var gelu_dropout_linear(const Var& h, const Var& weight, const Var& bias, double p, bool training, Generator& gen);
// LayerNorm(x + dropout(a)) over the last axis; x, a (..., C), weight, bias (C,).
// Saves the sum and the row statistics only.
Var add_dropout_layer_norm(const Var& x, const Var& a, const Var& weight, const Var& bias, double p, bool training,
                           Generator& gen, double eps = 1e-5);

DG_NAMESPACE_END
