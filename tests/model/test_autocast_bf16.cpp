// Mixed-precision products (autograd/autocast.hpp): inside AutocastGuard(BF16) the Linear
// products — forward, dX and dW — are bf16 with float32 sums; the gradients stay close to
// float32's, and a small model trains as well.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <vector>

#include "autograd/autocast.hpp"
#include "autograd/ops.hpp"
#include "autograd/ops_attention.hpp"
#include "autograd/ops_fused.hpp"
#include "common/random_tensor.hpp"
#include "common/skip_bf16.hpp"
#include "common/tensor_compare.hpp"
#include "common/test_configs.hpp"
#include "diffusion/gaussian.hpp"
#include "nn/adamw.hpp"
#include "nn/denoiser.hpp"
#include "tensor/gemm_bf16.hpp"

using namespace dg;

namespace {
// Integers in [-3, 3]: exact in bf16; every sum of their products is exact in float32.
Tensor small_integers(const Shape& shape, uint64_t seed) {
  Tensor t = dgtest::random_uniform(shape, seed, -3.5, 3.5);
  for (int64_t i = 0; i < t.numel(); ++i) t[i] = std::round(t[i]);
  return t;
}

// ‖a − b‖ / ‖b‖
double relative_error(const Tensor& a, const Tensor& b) {
  REQUIRE(a.numel() == b.numel());
  double d = 0, n = 0;
  for (int64_t i = 0; i < a.numel(); ++i) {
    d += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
    n += double(b[i]) * b[i];
  }
  return std::sqrt(d / n);
}

struct LinearGrads {
  Tensor y, dx, dw, db;
};

// y = linear(x, W, b), loss = Σ y·r: dy = r.
LinearGrads linear_grads(const Tensor& x, const Tensor& w, const Tensor& b, const Tensor& r, Precision p) {
  Var vx(x.clone(), true), vw(w.clone(), true), vb(b.clone(), true);
  Var y;
  {
    AutocastGuard autocast(p);
    y = linear(vx, vw, vb);
  }
  sum(y * Var(r)).backward();  // outside the scope: the op recorded its precision
  return {y.value(), vx.grad(), vw.grad(), vb.grad()};
}
}  // namespace

TEST_CASE("autocast bf16: linear's forward, dX and dW are the bf16 products") {
  SKIP_WITHOUT_BF16();
  CHECK(autocast_precision() == Precision::Float32);
  // On integers every product is exact, so bf16 must equal the reference exactly.
  const int64_t rows = 37, in = 70, out = 45;
  const Tensor x = small_integers({rows, in}, 1), w = small_integers({out, in}, 2), b = small_integers({out}, 3);
  const Tensor r = small_integers({rows, out}, 4);
  const LinearGrads g = linear_grads(x, w, b, r, Precision::BF16);
  CHECK(autocast_precision() == Precision::Float32);  // the guard restored it
  Tensor y = Tensor::empty({rows, out}), dx = Tensor::empty({rows, in}), dw = Tensor::empty({out, in});
  gemm_bf16_ref(false, true, rows, out, in, x.data(), w.data(), 0, y.data());
  for (int64_t i = 0; i < rows; ++i)
    for (int64_t j = 0; j < out; ++j) y[i * out + j] += b[j];
  gemm_bf16_ref(false, false, rows, in, out, r.data(), w.data(), 0, dx.data());
  gemm_bf16_ref(true, false, out, in, rows, r.data(), x.data(), 0, dw.data());
  CHECK(dgtest::max_abs_diff(g.y, y) == 0);
  CHECK(dgtest::max_abs_diff(g.dx, dx) == 0);
  CHECK(dgtest::max_abs_diff(g.dw, dw) == 0);

  // On normal values: bf16 rounding (2^-9 per input) gives relative errors near 3·10^-3;
  // stated tolerance 1e-2, and above 1e-4 (it is not float32 arithmetic).
  const Tensor xn = dgtest::random_normal({rows, in}, 5), wn = dgtest::random_normal({out, in}, 6);
  const Tensor bn = dgtest::random_normal({out}, 7), rn = dgtest::random_normal({rows, out}, 8);
  const LinearGrads f32 = linear_grads(xn, wn, bn, rn, Precision::Float32);
  const LinearGrads b16 = linear_grads(xn, wn, bn, rn, Precision::BF16);
  for (auto [name, a, ref] : {std::tuple{"y", &b16.y, &f32.y}, std::tuple{"dx", &b16.dx, &f32.dx},
                              std::tuple{"dw", &b16.dw, &f32.dw}}) {
    INFO(name);
    CHECK(relative_error(*a, *ref) < 1e-2);
    CHECK(relative_error(*a, *ref) > 1e-4);
  }
  CHECK(dgtest::max_abs_diff(b16.db, f32.db) == 0);  // a reduction of the float32 gradient
}

TEST_CASE("autocast bf16: attention's products are bf16, within bf16 rounding of float32's, dropout and all") {
  SKIP_WITHOUT_BF16();
  // Both kinds at the model's head width: packed self-attention (B, L, 3C) and the cross-local
  // attention (B, M, C) with its window; with probability dropout (the same mask both times).
  const int64_t B = 2, L = 24, heads = 2, hd = 32, C = heads * hd, window = 8;
  struct Result {
    Tensor out, din;
  };
  auto run = [&](bool packed, double p, Precision precision) {
    Var in(dgtest::random_normal({B, L, packed ? 3 * C : C}, packed ? 21 : 22), true);
    const Tensor r = dgtest::random_normal({B, L, C}, 23);
    Generator gen(24);
    Var out;
    {
      AutocastGuard autocast(precision);
      out = packed ? packed_self_attention(in, heads, p, p > 0, gen) : local_self_attention(in, heads, window, p, p > 0, gen);
    }
    sum(out * Var(r)).backward();  // outside the scope: the op recorded its precision
    return Result{out.value(), in.grad()};
  };
  for (bool packed : {true, false})
    for (double p : {0.0, 0.1}) {
      INFO((packed ? "packed self-attention" : "local attention") << ", dropout " << p);
      const Result f32 = run(packed, p, Precision::Float32), b16 = run(packed, p, Precision::BF16);
      // Measured 2-4e-3 (q, k, v, the probabilities and the gradients rounded to bf16).
      CHECK(relative_error(b16.out, f32.out) < 2e-2);
      CHECK(relative_error(b16.out, f32.out) > 1e-4);
      CHECK(relative_error(b16.din, f32.din) < 2e-2);
      CHECK(relative_error(b16.din, f32.din) > 1e-4);
    }
}

TEST_CASE("autocast bf16: the operands rounded once give the bits of the products that round again") {
  SKIP_WITHOUT_BF16();
  // linear() rounds W once per step (its cached packs), X once in the forward (kept as panels for
  // dW) and g once for dX and dW; gemm_bf16() rounds its float32 operands on every call. Odd
  // widths (padded pairs), a depth past one block (1024) for dW, partial panels and tiles.
  const int64_t rows = 1101, in = 37, out = 45;
  const Tensor x = dgtest::random_normal({rows, in}, 21), w = dgtest::random_normal({out, in}, 22);
  const Tensor b = dgtest::random_normal({out}, 23), r = dgtest::random_normal({rows, out}, 24);
  const LinearGrads g = linear_grads(x, w, b, r, Precision::BF16);
  Tensor y = Tensor::empty({rows, out}), dx = Tensor::empty({rows, in}), dw = Tensor::empty({out, in});
  gemm_bf16(false, true, rows, out, in, x.data(), w.data(), 0, y.data());
  for (int64_t i = 0; i < rows; ++i)
    for (int64_t j = 0; j < out; ++j) y[i * out + j] += b[j];
  gemm_bf16(false, false, rows, in, out, r.data(), w.data(), 0, dx.data());
  gemm_bf16(true, false, out, in, rows, r.data(), x.data(), 0, dw.data());
  // The bias enters the forward's sums first, so y may differ from (sum + b) by one rounding.
  CHECK(relative_error(g.y, y) < 1e-6);
  CHECK(dgtest::max_abs_diff(g.dx, dx) == 0);
  CHECK(dgtest::max_abs_diff(g.dw, dw) == 0);  // the cached activation's dW, bit for bit
}

TEST_CASE("autocast bf16: the feed-forward block on bf16 storage, odd width, dropout, stays near float32") {
  SKIP_WITHOUT_BF16();
  // F odd: the bf16 activation's rows carry a pad value; both precisions draw the same masks.
  const int64_t rows = 50, C = 24, F = 37;
  const std::vector<Tensor> init = {dgtest::random_normal({rows, C}, 61),      dgtest::random_normal({F, C}, 62, 0.3),
                                    dgtest::random_normal({F}, 63),            dgtest::random_normal({C, F}, 64, 0.3),
                                    dgtest::random_normal({C}, 65),            dgtest::random_normal({C}, 66),
                                    dgtest::random_normal({C}, 67)};
  const Tensor r = dgtest::random_normal({rows, C}, 68);
  auto pass = [&](Precision p) {
    std::vector<Var> v;
    for (const Tensor& t : init) v.emplace_back(t.clone(), true);
    Generator gen(69);
    Var y;
    {
      AutocastGuard autocast(p);
      y = feed_forward_block(v[0], v[1], v[2], v[3], v[4], v[5], v[6], 0.3, 0.2, true, gen);
    }
    sum(y * Var(r)).backward();
    std::vector<Tensor> out{y.value()};
    for (const Var& x : v) out.push_back(x.grad());
    return out;
  };
  const std::vector<Tensor> f32 = pass(Precision::Float32), b16 = pass(Precision::BF16);
  const char* names[] = {"y", "dx", "dw1", "db1", "dw2", "db2", "dln_weight", "dln_bias"};
  // Measured 0.0016-0.0043 (dln_bias = Σ r exactly in both); stated tolerance about 2.5x.
  for (size_t i = 0; i < f32.size(); ++i) {
    INFO(names[i]);
    CHECK(relative_error(b16[i], f32[i]) < 1e-2);
    if (i + 1 < f32.size()) CHECK(relative_error(b16[i], f32[i]) > 1e-5);  // bf16 did run
  }
}

TEST_CASE("autocast bf16: the products read the weight as it is, before and after the optimizer writes it") {
  SKIP_WITHOUT_BF16();
  const int64_t rows = 9, in = 40, out = 33;
  Var vx(dgtest::random_normal({rows, in}, 31), true), vw(dgtest::random_normal({out, in}, 32), true);
  AdamWOptions o;
  o.lr = 0.1;
  AdamW opt({{"weight", vw}}, o);
  auto forward = [&] {
    AutocastGuard autocast(Precision::BF16);
    return linear(vx, vw, Var());
  };
  const Var& cw = vw;  // reads the weight without a mutable access
  auto expected = [&] {  // the bf16 product of the weight as it is now, rounded afresh
    Tensor y = Tensor::empty({rows, out});
    gemm_bf16(false, true, rows, out, in, vx.value().data(), cw.value().data(), 0, y.data());
    return y;
  };
  Var y0 = forward();
  CHECK(dgtest::max_abs_diff(y0.value(), expected()) == 0);
  sum(y0).backward();
  CHECK(dgtest::max_abs_diff(forward().value(), y0.value()) == 0);  // the same weight, the same bits
  opt.step();  // writes the weight
  const Tensor y1 = forward().value();
  CHECK(dgtest::max_abs_diff(y1, expected()) == 0);  // the new weight's result
  CHECK(dgtest::max_abs_diff(y1, y0.value()) > 1e-3);
}

TEST_CASE("autocast bf16: the denoiser's loss and every parameter gradient stay near float32's") {
  SKIP_WITHOUT_BF16();
  const DenoiserConfig cfg = dgtest::trainable_config();
  Generator init(11);
  Denoiser model(cfg, init);
  model.eval();  // no dropout: both passes see the same function
  const DenoiserInput in = dgtest::random_input(cfg, 3, 12);
  const Tensor target = dgtest::random_normal(Shape{3, cfg.n_poses, cfg.motion_dim}, 13);
  auto pass = [&](Precision p) {
    model.zero_grad();
    Generator gen(14);
    AutocastGuard autocast(p);
    Var loss = x0_loss(model.forward(in, gen), target);
    loss.backward();
    std::vector<Tensor> grads;
    for (const auto& [name, v] : model.named_parameters()) grads.push_back(v.grad().clone());
    return std::pair{double(loss.value()[0]), grads};
  };
  const auto [loss32, g32] = pass(Precision::Float32);
  const auto [loss16, g16] = pass(Precision::BF16);
  CHECK(std::abs(loss16 - loss32) < 1e-2 * loss32);
  double worst = 0, d2 = 0, n2 = 0;
  std::string worst_name;
  const auto params = model.named_parameters();
  for (size_t i = 0; i < g32.size(); ++i) {
    const double e = relative_error(g16[i], g32[i]);
    if (e > worst) worst = e, worst_name = params[i].first;
    for (int64_t k = 0; k < g32[i].numel(); ++k) {
      d2 += (double(g16[i][k]) - g32[i][k]) * (double(g16[i][k]) - g32[i][k]);
      n2 += double(g32[i][k]) * g32[i][k];
    }
  }
  INFO("worst parameter " << worst_name << ": relative error " << worst << "; all: " << std::sqrt(d2 / n2));
  // Measured: 0.005 together, 0.006 at worst (embed_text.weight); stated tolerances 4-5x that.
  CHECK(std::sqrt(d2 / n2) < 2e-2);  // all gradients together
  CHECK(worst < 0.03);               // any one parameter
  CHECK(std::sqrt(d2 / n2) > 1e-4);  // bf16 products did run
}

TEST_CASE("autocast bf16: a small denoiser trains as well as in float32") {
  SKIP_WITHOUT_BF16();
  // 80 AdamW steps on one batch of a small model, dropout on: the loss curves stay within 2% of
  // each other (after step 10; measured: 0.04%) and both fall below half of their start.
  const DenoiserConfig cfg = dgtest::trainable_config();
  const DenoiserInput in = dgtest::random_input(cfg, 4, 21);
  const Tensor target = dgtest::random_normal(Shape{4, cfg.n_poses, cfg.motion_dim}, 22, 0.5);
  auto curve = [&](Precision p) {
    Generator init(23), gen(24);
    Denoiser model(cfg, init);
    model.train();
    AdamWOptions o;
    o.lr = 2e-3;
    AdamW opt(model.named_parameters(), o);
    std::vector<double> losses;
    AutocastGuard autocast(p);
    for (int step = 0; step < 80; ++step) {
      opt.zero_grad();
      Var loss = x0_loss(model.forward(in, gen), target);
      loss.backward();
      opt.step();
      losses.push_back(loss.value()[0]);
    }
    return losses;
  };
  const std::vector<double> f32 = curve(Precision::Float32), b16 = curve(Precision::BF16);
  double worst = 0;
  for (size_t s = 10; s < f32.size(); ++s) worst = std::max(worst, std::abs(b16[s] - f32[s]) / f32[s]);
  INFO("float32 " << f32.front() << " -> " << f32.back() << ", bf16 " << b16.front() << " -> " << b16.back()
                  << ", worst relative gap " << worst);
  CHECK(worst < 0.02);
  CHECK(f32.back() < 0.5 * f32.front());
  CHECK(b16.back() < 0.5 * b16.front());
}
