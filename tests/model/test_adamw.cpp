// AdamW against values computed by hand from torch.optim.AdamW's update rule.
#include <catch2/catch.hpp>

#include "nn/adamw.hpp"

using namespace dg;

TEST_CASE("AdamW: bias correction and decoupled weight decay, two steps by hand") {
  Var p = Var::parameter(Tensor::from(Shape{2}, {1.0f, -2.0f}));
  AdamWOptions o;
  o.lr = 0.1;
  o.weight_decay = 0.01;
  AdamW opt({{"p", p}}, o);
  // Step 1, g = (0.5, −1): θ·(1 − 0.001); m = 0.1 g; v = 0.001 g²; m̂/√v̂ = sign(g) -> θ − 0.1·sign(g)
  p.grad() = Tensor::from(Shape{2}, {0.5f, -1.0f});
  opt.step();
  CHECK(p.value()[0] == Approx(0.999 - 0.1).epsilon(1e-6));
  CHECK(p.value()[1] == Approx(-1.998 + 0.1).epsilon(1e-6));
  // Step 2, same g: m = (0.095, −0.19), v = (0.00049975, 0.001999), bc1 = 0.19, bc2 = 0.001999,
  // update = (0.1/0.19)·m/√(v/bc2) = ∓0.1 after the decay θ·0.999.
  opt.step();
  CHECK(p.value()[0] == Approx(0.899 * 0.999 - 0.1).epsilon(1e-6));
  CHECK(p.value()[1] == Approx(-1.898 * 0.999 + 0.1).epsilon(1e-6));
  CHECK(opt.step_count() == 2);
  CHECK(opt.slots()[0].exp_avg[0] == Approx(0.095).epsilon(1e-6));
  CHECK(opt.slots()[0].exp_avg_sq[1] == Approx(0.001999).epsilon(1e-6));
}

TEST_CASE("AdamW: eps is added to the bias-corrected √v; parameters without gradients are skipped") {
  Var p = Var::parameter(Tensor::from(Shape{1}, {1.0f}));
  Var q = Var::parameter(Tensor::from(Shape{1}, {3.0f}));
  AdamWOptions o;
  o.lr = 0.1;
  o.eps = 0.5;
  o.weight_decay = 0.5;
  AdamW opt({{"p", p}, {"q", q}}, o);
  p.grad() = Tensor::from(Shape{1}, {0.5f});
  opt.step();
  // θ = 1·(1 − 0.05) − 1 · 0.05 / (√0.00025/√0.001 + 0.5) = 0.95 − 0.05
  CHECK(p.value()[0] == Approx(0.9).epsilon(1e-6));
  CHECK(q.value()[0] == 3.0f);  // no gradient: neither decayed nor moved
}
