#include "nn/adamw.hpp"

#include <cmath>

#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

AdamW::AdamW(std::vector<std::pair<std::string, Var>> params, AdamWOptions options) : opt_(options) {
  for (auto& [name, p] : params)
    slots_.push_back({name, p, Tensor::zeros(p.shape(), name + ".exp_avg"), Tensor::zeros(p.shape(), name + ".exp_avg_sq")});
}

void AdamW::step() {
  ++step_;
  const double bc1 = 1.0 - std::pow(opt_.beta1, static_cast<double>(step_));
  const double bc2 = 1.0 - std::pow(opt_.beta2, static_cast<double>(step_));
  const double step_size = opt_.lr / bc1, sqrt_bc2 = std::sqrt(bc2);
  const real decay = static_cast<real>(1.0 - opt_.lr * opt_.weight_decay);
  const real b1 = static_cast<real>(opt_.beta1), b2 = static_cast<real>(opt_.beta2);
  const real a1 = static_cast<real>(1.0 - opt_.beta1), a2 = static_cast<real>(1.0 - opt_.beta2);
  for (Slot& s : slots_) {
    const Tensor& g = s.param.grad();
    if (!g.defined()) continue;
    real* th = s.param.value().data();
    real* m = s.exp_avg.data();
    real* v = s.exp_avg_sq.data();
    const real* gp = g.data();
    parallel_for(g.numel(), 16, [&](int64_t b, int64_t e) {
      for (int64_t i = b; i < e; ++i) {
        th[i] *= decay;
        m[i] = b1 * m[i] + a1 * gp[i];
        v[i] = b2 * v[i] + a2 * gp[i] * gp[i];
        const real denom = static_cast<real>(std::sqrt(static_cast<double>(v[i])) / sqrt_bc2 + opt_.eps);
        th[i] -= static_cast<real>(step_size) * m[i] / denom;
      }
    });
  }
}

void AdamW::zero_grad() {
  for (Slot& s : slots_) s.param.zero_grad();
}

DG_NAMESPACE_END
