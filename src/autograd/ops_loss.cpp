#include "autograd/ops.hpp"
#include "tensor/losses.hpp"

DG_NAMESPACE_BEGIN

namespace {
Var smooth_l1_scaled(const Var& pred, const Tensor& target, double beta, double scale, const char* op) {
  check_same_shape(pred.value(), target, op);
  DG_CHECK(beta > 0, op, ": beta/delta must be > 0, got ", beta);
  Tensor vp = pred.value(), vt = target;
  const double loss = scale * smooth_l1_forward(vp.data(), vt.data(), vp.numel(), beta);
  return record(Tensor::scalar(static_cast<real>(loss), op), op, {&pred}, [=](const BackwardContext& c) {
    Tensor d = Tensor::empty(vp.shape());
    smooth_l1_backward(vp.data(), vt.data(), vp.numel(), beta, scale * c.grad_output().item(), d.data());
    c.add(0, d);
  });
}
}  // namespace

Var smooth_l1_loss(const Var& pred, const Tensor& target, double beta) {
  return smooth_l1_scaled(pred, target, beta, 1.0, "smooth_l1_loss");
}

Var huber_loss(const Var& pred, const Tensor& target, double delta) {
  return smooth_l1_scaled(pred, target, delta, delta, "huber_loss");
}

Var mse_loss(const Var& pred, const Tensor& target) {
  check_same_shape(pred.value(), target, "mse_loss");
  Tensor vp = pred.value(), vt = target;
  const double loss = mse_forward(vp.data(), vt.data(), vp.numel());
  return record(Tensor::scalar(static_cast<real>(loss), "mse_loss"), "mse_loss", {&pred},
                [=](const BackwardContext& c) {
                  Tensor d = Tensor::empty(vp.shape());
                  mse_backward(vp.data(), vt.data(), vp.numel(), c.grad_output().item(), d.data());
                  c.add(0, d);
                });
}

DG_NAMESPACE_END
