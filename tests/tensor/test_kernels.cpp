// Optimised kernels against their naive references.
#include <catch2/catch.hpp>

#include "common/random_tensor.hpp"
#include "common/tensor_compare.hpp"
#include <cfloat>
#include <cmath>
#include <cstring>

#include "tensor/activations.hpp"
#include "tensor/broadcast.hpp"
#include "tensor/fused.hpp"
#include "tensor/gemm.hpp"
#include "tensor/layernorm.hpp"
#include "tensor/losses.hpp"
#include "tensor/reduce.hpp"
#include "tensor/rng.hpp"
#include "tensor/softmax.hpp"
#include "tensor/threads.hpp"

using namespace dg;
using dgtest::max_abs_diff;
using dgtest::random_normal;

TEST_CASE("kernels: gemm matches the naive product for every transpose, small and large") {
  for (auto [M, N, K] : {std::tuple<int, int, int>{3, 5, 7}, {89, 256, 64}, {176, 1024, 256}, {64, 48, 1030}, {131, 20, 600}, {5, 300, 40}})
    for (int ta = 0; ta < 2; ++ta)
      for (int tb = 0; tb < 2; ++tb)
        for (float beta : {0.0f, 1.0f}) {
          const Tensor A = random_normal({M * K}, 1), B = random_normal({K * N}, 2), C0 = random_normal({M * N}, 3);
          Tensor C = C0.clone(), R = C0.clone();
          gemm(ta, tb, M, N, K, A.data(), B.data(), beta, C.data());
          gemm_ref(ta, tb, M, N, K, A.data(), B.data(), beta, R.data());
          INFO("M=" << M << " N=" << N << " K=" << K << " ta=" << ta << " tb=" << tb << " beta=" << beta);
          CHECK(max_abs_diff(C, R) < 2e-5 * std::sqrt(K));
        }
}

TEST_CASE("kernels: gemm scales by beta, ignores C when beta is 0, and gives the same bits at any thread count") {
  const int M = 100, N = 70, K = 600;  // a partial panel, a partial tile, three depth blocks
  for (int ta = 0; ta < 2; ++ta)
    for (int tb = 0; tb < 2; ++tb) {
      const Tensor A = random_normal({M * K}, 11), B = random_normal({K * N}, 12), C0 = random_normal({M * N}, 13);
      Tensor half = C0.clone(), ref = C0.clone();
      gemm(ta, tb, M, N, K, A.data(), B.data(), 0.5f, half.data());
      gemm_ref(ta, tb, M, N, K, A.data(), B.data(), 0.5f, ref.data());
      INFO("ta=" << ta << " tb=" << tb);
      CHECK(max_abs_diff(half, ref) < 2e-5 * std::sqrt(K));
      Tensor fresh = Tensor::full({M * N}, NAN);  // beta 0: C is never read
      gemm(ta, tb, M, N, K, A.data(), B.data(), 0, fresh.data());
      gemm_ref(ta, tb, M, N, K, A.data(), B.data(), 0, ref.data());
      CHECK(max_abs_diff(fresh, ref) < 2e-5 * std::sqrt(K));
      const int before = num_threads();
      Tensor one = Tensor::empty({M * N}), two = Tensor::empty({M * N});
      set_num_threads(1);
      gemm(ta, tb, M, N, K, A.data(), B.data(), 0, one.data());
      set_num_threads(2);
      gemm(ta, tb, M, N, K, A.data(), B.data(), 0, two.data());
      set_num_threads(before);
      CHECK(one.to_vector() == two.to_vector());
    }
  // K = 0: C = beta · C.
  Tensor c = Tensor::full({6}, 2);
  gemm(false, false, 2, 3, 0, nullptr, nullptr, 0.5f, c.data());
  CHECK(c[5] == 1.0f);
}

TEST_CASE("kernels: batched gemm with a broadcast operand") {
  const int batch = 6, M = 11, N = 22, K = 32;
  const Tensor A = random_normal({batch * M * K}, 4), B = random_normal({K * N}, 5);
  Tensor C = Tensor::zeros({batch * M * N}), R = Tensor::zeros({batch * M * N});
  gemm_batched(batch, false, true, M, N, K, A.data(), M * K, B.data(), 0, 0, C.data(), M * N);
  for (int b = 0; b < batch; ++b)
    gemm_ref(false, true, M, N, K, A.data() + b * M * K, B.data(), 0, R.data() + b * M * N);
  CHECK(max_abs_diff(C, R) < 1e-4);
}

TEST_CASE("kernels: broadcasting arithmetic matches the reference on awkward shapes") {
  const std::vector<std::pair<Shape, Shape>> cases = {
      {{4, 5}, {4, 5}}, {{4, 5}, {5}}, {{4, 5}, {4, 1}}, {{2, 3, 4}, {3, 1}}, {{1, 3, 1}, {2, 1, 4}}, {{7}, {}},
      {{2, 1, 3, 1}, {1, 4, 1, 5}}};
  for (const auto& [sa, sb] : cases)
    for (BinaryOp op : {BinaryOp::Add, BinaryOp::Sub, BinaryOp::Mul, BinaryOp::Div}) {
      const Tensor a = random_normal(sa, 6), b = random_normal(sb, 7);
      INFO(sa.str() << " op " << sb.str());
      const Tensor out = binary(op, a, b), ref = binary_ref(op, a, b);
      REQUIRE(out.shape() == ref.shape());
      CHECK(max_abs_diff(out, ref) == 0);
      const Tensor swapped = binary(op, b, a), ref2 = binary_ref(op, b, a);
      CHECK(max_abs_diff(swapped, ref2) == 0);
    }
}

TEST_CASE("kernels: sum_to_shape inverts broadcasting") {
  const Tensor g = random_normal({2, 3, 4}, 8);
  for (const Shape& target : {Shape{2, 3, 4}, Shape{4}, Shape{3, 1}, Shape{1, 3, 4}, Shape{2, 1, 1}, Shape{}}) {
    const Tensor s = sum_to_shape(g, target);
    REQUIRE(s.shape() == target);
    // Reference: Σ over g's elements that broadcast onto each target element.
    const Tensor ones = Tensor::full(target, 1);
    Tensor expect = Tensor::zeros(target);
    const Shape os = g.shape();
    for (int64_t i = 0; i < g.numel(); ++i) {
      int64_t rem = i, off = 0, mul = 1;
      std::vector<int64_t> idx(3);
      for (int d = 2; d >= 0; --d) idx[d] = rem % os.dims()[d], rem /= os.dims()[d];
      for (int d = target.ndim() - 1, od = 2; d >= 0; --d, --od) {
        off += (target.dims()[d] == 1 ? 0 : idx[od]) * mul;
        mul *= target.dims()[d];
      }
      expect[off] += g[i];
    }
    INFO("target " << target.str());
    CHECK(max_abs_diff(s, expect) < 1e-5);
  }
  CHECK_THROWS_WITH(sum_to_shape(g, {5}), Catch::Contains("(5,)") && Catch::Contains("(2, 3, 4)"));
}

TEST_CASE("kernels: column_sums is each column summed in double in row order, at 1 and 2 threads") {
  const int saved = num_threads();
  const int64_t rows = 301, n = 37;
  const Tensor x = random_normal({rows, n}, 12);
  std::vector<real> want(n);
  for (int64_t j = 0; j < n; ++j) {
    double acc = 0;
    for (int64_t r = 0; r < rows; ++r) acc += x[r * n + j];
    want[j] = static_cast<real>(acc);
  }
  for (int threads : {1, 2}) {
    set_num_threads(threads);
    std::vector<real> got(n, 7);
    column_sums(x.data(), rows, n, got.data());
    INFO("threads " << threads);
    CHECK(std::memcmp(got.data(), want.data(), sizeof(real) * n) == 0);
    // sum_to_shape's bias case is the same sums
    const Tensor s = sum_to_shape(x, Shape{n});
    CHECK(std::memcmp(s.data(), want.data(), sizeof(real) * n) == 0);
  }
  set_num_threads(saved);
}

TEST_CASE("kernels: softmax with an additive -FLT_MAX mask matches the reference") {
  const int rows = 2 * 4 * 22, cols = 22;
  const Tensor x = random_normal({rows * cols}, 9);
  Tensor mask = Tensor::zeros({22 * 22});
  for (int i = 0; i < 22; ++i)
    for (int j = 0; j < 22; ++j)
      if (j > i || j / 11 < i / 11 - 1) mask[i * 22 + j] = -FLT_MAX;
  Tensor y = Tensor::empty({rows * cols}), r = Tensor::empty({rows * cols});
  softmax_forward(x.data(), mask.data(), 22, y.data(), rows, cols);
  softmax_forward_ref(x.data(), mask.data(), 22, r.data(), rows, cols);
  CHECK(max_abs_diff(y, r) < 1e-6);
  for (int c = 1; c < cols; ++c) CHECK(y[c] == 0);  // row 0 may only see key 0
  CHECK(y[0] == Approx(1));
}

TEST_CASE("kernels: gelu_forward equals its reference and the double-precision erf formula") {
  // The vectorised kernel (Eigen's erf) against the naive std::erf reference.
  const int64_t n = 20001;
  Tensor x = Tensor::empty({n}), y = Tensor::empty({n}), fused = Tensor::empty({n});
  for (int64_t i = 0; i < n; ++i) x[i] = static_cast<real>(-10.0 + 20.0 * double(i) / double(n - 1));
  gelu_forward(x.data(), y.data(), n);
  gelu_forward_ref(x.data(), fused.data(), n);
  double worst = 0;
  for (int64_t i = 0; i < n; ++i) {
    REQUIRE(y[i] == Approx(fused[i]).margin(1e-6));
    const double v = x[i], exact = 0.5 * v * (1 + std::erf(v / std::sqrt(2.0)));
    worst = std::max(worst, std::abs(double(y[i]) - exact) / std::max(1.0, std::abs(exact)));
  }
  INFO("max |gelu − exact| / max(1, |exact|) = " << worst);
  CHECK(worst < 1e-6);
  gelu_forward(x.data(), x.data(), n);  // in place
  CHECK(max_abs_diff(x, y) == 0);
}

TEST_CASE("kernels: fused layernorm matches the two-pass reference") {
  const int rows = 89, C = 256;
  const Tensor x = random_normal({rows * C}, 10), w = random_normal({C}, 11), b = random_normal({C}, 12);
  Tensor y = Tensor::empty({rows * C}), r = Tensor::empty({rows * C});
  Tensor mean = Tensor::empty({rows}), rstd = Tensor::empty({rows});
  layernorm_forward(x.data(), w.data(), b.data(), y.data(), mean.data(), rstd.data(), rows, C, 1e-5);
  layernorm_forward_ref(x.data(), w.data(), b.data(), r.data(), rows, C, 1e-5);
  CHECK(max_abs_diff(y, r) < 1e-5);
}

TEST_CASE("kernels: reductions over an axis and over everything") {
  const Tensor x = random_normal({3, 4, 5}, 13);
  const Tensor s = sum_axis(x, 1, false);
  REQUIRE(s.shape() == Shape{3, 5});
  double expect = 0;
  for (int k = 0; k < 4; ++k) expect += x[(2 * 4 + k) * 5 + 3];
  CHECK(s[2 * 5 + 3] == Approx(expect));
  CHECK(sum_axis(x, -1, true).shape() == Shape{3, 4, 1});
  double total = 0;
  for (int64_t i = 0; i < x.numel(); ++i) total += x[i];
  CHECK(sum_all(x) == Approx(total).epsilon(1e-12));
}

TEST_CASE("kernels: smooth L1 and MSE losses equal the textbook sums, the same bits at 1 and 2 threads") {
  // Past one block (4096) with a tail that is not a multiple of the eight running sums; half the
  // differences below β, half above.
  const int64_t n = 4096 * 3 + 13;
  const Tensor p = dgtest::random_uniform(Shape{n}, 41, -2, 2), t = dgtest::random_uniform(Shape{n}, 42, -2, 2);
  const double beta = 1.0;
  double l1 = 0, l2 = 0;
  for (int64_t i = 0; i < n; ++i) {
    const double d = std::abs(double(p[i]) - t[i]);
    l1 += d < beta ? 0.5 * d * d / beta : d - 0.5 * beta;
    l2 += d * d;
  }
  const int saved = num_threads();
  double at[2][2];
  for (int threads : {1, 2}) {
    set_num_threads(threads);
    at[threads - 1][0] = smooth_l1_forward(p.data(), t.data(), n, beta);
    at[threads - 1][1] = mse_forward(p.data(), t.data(), n);
  }
  set_num_threads(saved);
  CHECK(at[0][0] == Approx(l1 / n).epsilon(1e-12));
  CHECK(at[0][1] == Approx(l2 / n).epsilon(1e-12));
  CHECK(at[0][0] == at[1][0]);
  CHECK(at[0][1] == at[1][1]);
}
