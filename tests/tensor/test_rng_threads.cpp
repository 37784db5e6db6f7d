// The generator's statistics, and results that do not depend on the thread count.
#include <catch2/catch.hpp>
#include <cmath>

#include "autograd/ops.hpp"
#include "tensor/rng.hpp"
#include "tensor/threads.hpp"

using namespace dg;

TEST_CASE("rng: uniform, normal and Bernoulli have the right moments") {
  const int64_t n = 400000;
  Generator g(42);
  std::vector<real> u(n), z(n), b(n);
  g.uniform(u.data(), n);
  g.normal(z.data(), n);
  g.bernoulli(b.data(), n, 0.1);
  double mu = 0, mz = 0, vz = 0, mb = 0, mn = 1, mx = 0;
  for (int64_t i = 0; i < n; ++i) {
    mu += u[i];
    mn = std::min<double>(mn, u[i]);
    mx = std::max<double>(mx, u[i]);
    mz += z[i];
    vz += double(z[i]) * z[i];
    mb += b[i];
  }
  mu /= n, mz /= n, vz = vz / n - mz * mz, mb /= n;
  CHECK(mu == Approx(0.5).margin(0.003));
  CHECK(mn >= 0);
  CHECK(mx < 1);
  CHECK(mz == Approx(0).margin(0.006));
  CHECK(vz == Approx(1).margin(0.01));
  CHECK(mb == Approx(0.1).margin(0.002));
}

TEST_CASE("rng: normal is the Box-Muller pair of each counter, in vectorised blocks") {
  // The scalar reference: counter j gives u1 = 1 − U(r0, r1), u2 = U(r2, r3) and the pair
  // z[2j], z[2j+1] = √(−2 ln u1)·(cos, sin)(2π u2).
  auto unit = [](uint32_t hi, uint32_t lo) {
    const uint64_t bits = (static_cast<uint64_t>(hi) << 21) ^ (lo >> 11);
    return static_cast<double>(bits & ((uint64_t{1} << 53) - 1)) * 0x1.0p-53;
  };
  for (int64_t n : {1, 2, 511, 513, 2000}) {
    Generator g(77);
    g.set_state(77, 5);
    std::vector<real> z(n);
    g.normal(z.data(), n);
    CHECK(g.offset() == 5 + static_cast<uint64_t>((n + 1) / 2));
    double worst = 0;
    for (int64_t i = 0; i < n; ++i) {
      const auto r = philox4x32(5 + i / 2, 77);
      const double rad = std::sqrt(-2.0 * std::log(1.0 - unit(r[0], r[1]))), a = 2.0 * M_PI * unit(r[2], r[3]);
      worst = std::max(worst, std::abs(z[i] - rad * (i % 2 ? std::sin(a) : std::cos(a))));
    }
    INFO("n = " << n);
    CHECK(worst < 2e-5);  // the angle is rounded to float before sin/cos
  }
  // The two halves of a pair are uncorrelated, and the tails are Gaussian (kurtosis 3).
  const int64_t n = 400000;
  std::vector<real> z(n);
  Generator(3).normal(z.data(), n);
  double pair = 0, m4 = 0;
  for (int64_t i = 0; i < n; i += 2) pair += double(z[i]) * z[i + 1];
  for (int64_t i = 0; i < n; ++i) m4 += std::pow(double(z[i]), 4);
  CHECK(pair / (n / 2) == Approx(0).margin(0.01));
  CHECK(m4 / n == Approx(3).margin(0.05));
}

TEST_CASE("rng: a stream is reproducible and its state resumes exactly") {
  Generator a(7), b(7);
  std::vector<real> x(100), y(100);
  a.normal(x.data(), 60);
  b.normal(y.data(), 60);
  CHECK(x == y);
  Generator c(0);
  c.set_state(a.seed(), a.offset());
  a.uniform(x.data(), 40);
  c.uniform(y.data(), 40);
  CHECK(std::equal(x.begin(), x.begin() + 40, y.begin()));
  Generator d(8);
  d.uniform(y.data(), 40);
  CHECK_FALSE(std::equal(x.begin(), x.begin() + 40, y.begin()));
  for (int i = 0; i < 1000; ++i) CHECK(a.next_below(6) < 6);
}

namespace {
// A forward + backward with dropout and every kernel kind, at a given thread count.
std::vector<double> run_network(int threads) {
  set_num_threads(threads);
  Generator g(3);
  auto param = [&](Shape s, const char* name) {
    Tensor t = Tensor::empty(s, name);
    g.normal(t.data(), t.numel());
    return Var::parameter(t);
  };
  Var w1 = param({512, 256}, "w1"), b1 = param({512}, "b1"), w2 = param({256, 512}, "w2");
  Var ln_w = param({256}, "ln_w"), ln_b = param({256}, "ln_b");
  Tensor x = Tensor::empty({4, 88, 256}, "x");
  g.normal(x.data(), x.numel());
  Var h = dropout(gelu(linear(Var(x), w1, b1)), 0.1, true, g);
  Var s = layer_norm(linear(h, w2, Var()), ln_w, ln_b);
  Var att = softmax(matmul(s, s, false, true) * 0.0625);
  Var loss = smooth_l1_loss(matmul(att, s), x);
  loss.backward();
  std::vector<double> out{loss.item()};
  for (const Var* p : {&w1, &b1, &w2, &ln_w, &ln_b})
    for (int64_t i = 0; i < p->numel(); i += 97) out.push_back(p->grad()[i]);
  return out;
}
}  // namespace

TEST_CASE("threads: results at 1 and 2 threads agree within 1e-6 relative") {
  const int saved = num_threads();
  const std::vector<double> one = run_network(1), two = run_network(2);
  set_num_threads(saved);
  REQUIRE(one.size() == two.size());
  double scale = 0;
  for (double v : one) scale = std::max(scale, std::abs(v));
  for (size_t i = 0; i < one.size(); ++i) {
    INFO("value " << i);
    CHECK(std::abs(one[i] - two[i]) <= 1e-6 * std::max(std::abs(one[i]), 1e-3 * scale));
  }
}

TEST_CASE("threads: random draws are identical at any thread count") {
  const int saved = num_threads();
  std::vector<real> a(100000), b(100000);
  set_num_threads(1);
  Generator(11).normal(a.data(), a.size());
  set_num_threads(2);
  Generator(11).normal(b.data(), b.size());
  set_num_threads(saved);
  CHECK(a == b);
}
