#include "autograd/ops.hpp"
#include "tensor/losses.hpp"

DG_NAMESPACE_BEGIN

Var smooth_l1_loss(const Var& pred, const Tensor& target, double beta) {
  check_same_shape(pred.value(), target, "smooth_l1_loss");
  DG_CHECK(beta > 0, "smooth_l1_loss: beta must be > 0, got ", beta);
  Tensor vp = pred.value(), vt = target;
  const double loss = smooth_l1_forward(vp.data(), vt.data(), vp.numel(), beta);
  return record(Tensor::scalar(static_cast<real>(loss), "smooth_l1_loss"), "smooth_l1_loss", {&pred},
                [=](const BackwardContext& c) {
                  Tensor d = Tensor::empty(vp.shape());
                  smooth_l1_backward(vp.data(), vt.data(), vp.numel(), beta, c.grad_output().item(), d.data());
                  c.add(0, d);
                });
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
