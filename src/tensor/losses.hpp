// Elementwise regression losses, mean-reduced over all n elements, as forward/backward pairs.
#pragma once
#include <cstdint>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

// PyTorch smooth_l1_loss(beta): 0.5 d²/β where |d| < β, |d| − 0.5β elsewhere (β > 0).
// Huber loss with δ is δ · smooth_l1(β = δ); with δ = 1 the two coincide.
double smooth_l1_forward(const real* pred, const real* target, int64_t n, double beta);
// dpred = scale · clamp(d/β, −1, 1) / n   (scale = dloss, times δ for Huber)
void smooth_l1_backward(const real* pred, const real* target, int64_t n, double beta, double scale, real* dpred);

double mse_forward(const real* pred, const real* target, int64_t n);
void mse_backward(const real* pred, const real* target, int64_t n, double scale, real* dpred);

DG_NAMESPACE_END
