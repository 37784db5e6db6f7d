// Every differentiable primitive against central differences, in double precision.
#include <cfloat>

#include "gradcheck.hpp"

using namespace dg;
using dgtest::random_tensor;
constexpr double kTol = 1e-6;  // relative, for smooth ops

TEST_CASE("gradcheck: add/sub/mul/div with broadcasting") {
  const Tensor a = random_tensor({2, 3, 4}, 1), b = random_tensor({3, 1}, 2);
  const Tensor c = random_tensor({4}, 3, 0.5, 2.0);  // keep divisors away from 0
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return v[0] + v[1]; }, (std::vector<Tensor>{a, b}), kTol);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return v[1] - v[0]; }, (std::vector<Tensor>{a, b}), kTol);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return v[0] * v[1]; }, (std::vector<Tensor>{a, b}), kTol);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return v[0] / v[1]; }, (std::vector<Tensor>{a, c}), kTol);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return v[1] / v[0]; },
                  (std::vector<Tensor>{random_tensor({2, 1, 4}, 4, 0.5, 2), random_tensor({3, 1}, 5)}), kTol);
}

TEST_CASE("gradcheck: scalar arithmetic and negation") {
  const Tensor a = random_tensor({3, 5}, 6);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return (v[0] * 2.5 + 1.0) / 3.0 - v[0]; }, (std::vector<Tensor>{a}), kTol);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return -v[0]; }, (std::vector<Tensor>{a}), kTol);
}

TEST_CASE("gradcheck: a node used twice gets both contributions") {
  const Tensor a = random_tensor({4, 3}, 7);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return v[0] * v[0] + v[0]; }, (std::vector<Tensor>{a}), kTol);
  CHECK_GRADIENTS(
      [](const std::vector<Var>& v) {
        Var h = gelu(v[0]);
        return matmul(h, h, false, true) + sum(h, 1, true);  // h reused by three consumers
      },
      (std::vector<Tensor>{a}), kTol);
}

TEST_CASE("gradcheck: matmul 2-D with every transpose combination") {
  for (int ta = 0; ta < 2; ++ta)
    for (int tb = 0; tb < 2; ++tb) {
      const Tensor a = ta ? random_tensor({4, 3}, 10) : random_tensor({3, 4}, 10);  // op(a): (3, 4)
      const Tensor b = tb ? random_tensor({5, 4}, 11) : random_tensor({4, 5}, 11);  // op(b): (4, 5)
      INFO("ta=" << ta << " tb=" << tb);
      CHECK_GRADIENTS([=](const std::vector<Var>& v) { return matmul(v[0], v[1], ta, tb); },
                      (std::vector<Tensor>{a, b}), kTol);
    }
}

TEST_CASE("gradcheck: batched matmul, per-batch and shared right operand") {
  for (int ta = 0; ta < 2; ++ta)
    for (int tb = 0; tb < 2; ++tb) {
      const Tensor a = ta ? random_tensor({2, 3, 4, 3}, 12) : random_tensor({2, 3, 3, 4}, 12);
      const Tensor b = tb ? random_tensor({2, 3, 5, 4}, 13) : random_tensor({2, 3, 4, 5}, 13);
      const Tensor b2 = tb ? random_tensor({5, 4}, 14) : random_tensor({4, 5}, 14);
      INFO("ta=" << ta << " tb=" << tb);
      CHECK_GRADIENTS([=](const std::vector<Var>& v) { return matmul(v[0], v[1], ta, tb); },
                      (std::vector<Tensor>{a, b}), kTol);
      CHECK_GRADIENTS([=](const std::vector<Var>& v) { return matmul(v[0], v[1], ta, tb); },
                      (std::vector<Tensor>{a, b2}), kTol);
    }
}

TEST_CASE("gradcheck: linear with and without bias") {
  const Tensor x = random_tensor({2, 3, 5}, 20), w = random_tensor({4, 5}, 21), b = random_tensor({4}, 22);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return linear(v[0], v[1], v[2]); }, (std::vector<Tensor>{x, w, b}), kTol);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return linear(v[0], v[1], Var()); }, (std::vector<Tensor>{x, w}), kTol);
}

TEST_CASE("gradcheck: sum and mean, over all and over an axis") {
  const Tensor a = random_tensor({2, 3, 4}, 30);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return sum(v[0]); }, (std::vector<Tensor>{a}), kTol);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return mean(v[0]); }, (std::vector<Tensor>{a}), kTol);
  for (int axis = -3; axis < 3; ++axis) {
    INFO("axis " << axis);
    CHECK_GRADIENTS([=](const std::vector<Var>& v) { return sum(v[0], axis); }, (std::vector<Tensor>{a}), kTol);
    CHECK_GRADIENTS([=](const std::vector<Var>& v) { return mean(v[0], axis, true); }, (std::vector<Tensor>{a}), kTol);
  }
}

TEST_CASE("gradcheck: reshape, permute, transpose (non-contiguous layouts)") {
  const Tensor a = random_tensor({2, 3, 4}, 40);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return reshape(v[0], {4, -1}); }, (std::vector<Tensor>{a}), kTol);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return permute(v[0], {2, 0, 1}); }, (std::vector<Tensor>{a}), kTol);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return transpose(v[0], 0, 2); }, (std::vector<Tensor>{a}), kTol);
  // A product of permuted operands: gradients must flow back through the layout changes.
  CHECK_GRADIENTS(
      [](const std::vector<Var>& v) { return matmul(permute(v[0], {0, 2, 1}), narrow(v[0], 2, 1, 3)); },
      (std::vector<Tensor>{a}), kTol);
}

TEST_CASE("gradcheck: concat and narrow on every axis") {
  const Tensor a = random_tensor({2, 3, 4}, 50), b = random_tensor({2, 3, 4}, 51);
  for (int axis = 0; axis < 3; ++axis) {
    INFO("axis " << axis);
    CHECK_GRADIENTS([=](const std::vector<Var>& v) { return concat({v[0], v[1], v[0]}, axis); },
                    (std::vector<Tensor>{a, b}), kTol);
    CHECK_GRADIENTS([=](const std::vector<Var>& v) { return narrow(v[0], axis, 1, 1); }, (std::vector<Tensor>{a}), kTol);
  }
}

TEST_CASE("gradcheck: gather_rows with repeated indices") {
  const Tensor table = random_tensor({5, 3}, 60);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return gather_rows(v[0], {4, 0, 4, 2, 4}); },
                  (std::vector<Tensor>{table}), kTol);
}

TEST_CASE("gradcheck: softmax, plain and with a -FLT_MAX mask") {
  const Tensor x = random_tensor({2, 2, 4, 4}, 70, -3, 3);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return softmax(v[0]); }, (std::vector<Tensor>{x}), kTol);
  Tensor mask = Tensor::zeros({4, 4}, "causal");
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) mask[i * 4 + j] = -FLT_MAX;
  CHECK_GRADIENTS([mask](const std::vector<Var>& v) { return softmax(v[0], mask); }, (std::vector<Tensor>{x}), kTol);
  // Values are exactly zero where masked, and no NaN even for a fully masked row.
  Tensor all = Tensor::full({4}, -FLT_MAX, "all_masked");
  Var y = softmax(Var(x), all);
  for (int64_t i = 0; i < y.numel(); ++i) REQUIRE(std::isfinite(y.value()[i]));
  Var yc = softmax(Var(x), mask);
  CHECK(yc.value()[1] == 0.0);  // row 0, key 1 masked
}

TEST_CASE("gradcheck: layer_norm input, weight and bias") {
  const Tensor x = random_tensor({3, 2, 6}, 80), w = random_tensor({6}, 81, 0.5, 1.5), b = random_tensor({6}, 82);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return layer_norm(v[0], v[1], v[2], 1e-5); },
                  (std::vector<Tensor>{x, w, b}), kTol);
}

TEST_CASE("gradcheck: gelu and silu") {
  const Tensor x = random_tensor({4, 5}, 90, -3, 3);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return gelu(v[0]); }, (std::vector<Tensor>{x}), kTol);
  CHECK_GRADIENTS([](const std::vector<Var>& v) { return silu(v[0]); }, (std::vector<Tensor>{x}), kTol);
}

TEST_CASE("gradcheck: dropout with a fixed mask") {
  const Tensor x = random_tensor({6, 7}, 100);
  // The same seed every call, so the finite differences see the same mask as backward.
  CHECK_GRADIENTS(
      [](const std::vector<Var>& v) {
        Generator g(5);
        return dropout(v[0], 0.3, true, g);
      },
      (std::vector<Tensor>{x}), kTol);
}

TEST_CASE("gradcheck: smooth-L1 / Huber with delta, and MSE") {
  // Keep |pred − target| away from the kink at delta so the difference quotient is exact.
  Tensor pred = random_tensor({3, 8}, 110, -2, 2);
  const Tensor target = random_tensor({3, 8}, 111, -2, 2);
  for (int64_t i = 0; i < pred.numel(); ++i) {
    const double d = pred[i] - target[i];
    for (double delta : {1.0, 0.5})
      if (std::abs(std::abs(d) - delta) < 1e-3) pred[i] += 0.01;
  }
  for (double delta : {1.0, 0.5}) {
    INFO("delta " << delta);
    CHECK_GRADIENTS([&](const std::vector<Var>& v) { return smooth_l1_loss(v[0], target, delta); },
                    (std::vector<Tensor>{pred}), kTol);
    CHECK_GRADIENTS([&](const std::vector<Var>& v) { return huber_loss(v[0], target, delta); },
                    (std::vector<Tensor>{pred}), kTol);
  }
  CHECK_GRADIENTS([&](const std::vector<Var>& v) { return mse_loss(v[0], target); }, (std::vector<Tensor>{pred}), kTol);
}

TEST_CASE("gradcheck: a small network end to end") {
  const Tensor x = random_tensor({2, 5, 6}, 120), w1 = random_tensor({8, 6}, 121), b1 = random_tensor({8}, 122);
  const Tensor lw = random_tensor({8}, 123, 0.5, 1.5), lb = random_tensor({8}, 124);
  const Tensor target = random_tensor({2, 5, 8}, 125);
  CHECK_GRADIENTS(
      [&](const std::vector<Var>& v) {
        Var h = layer_norm(gelu(linear(v[0], v[1], v[2])), v[3], v[4]);
        Var scores = softmax(matmul(h, h, false, true) * 0.3);
        return mse_loss(matmul(scores, h) + h, target);
      },
      (std::vector<Tensor>{x, w1, b1, lw, lb}), kTol);
}
