// FGD against an independent implementation: scipy.linalg.sqrtm of Σ·Σ̂ (tests/reference/
// fgd_ref.py, the form FID/FGD code uses), on random, ill-conditioned and rank-deficient
// covariances. Skips when /usr/bin/python3 lacks numpy/scipy (python3-scipy).
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "../apps/sample_fixture.hpp"
#include "eval/frechet.hpp"
#include "tensor/npy.hpp"

namespace {

bool have_scipy() {
  static const bool ok = std::system("/usr/bin/python3 -c 'import numpy, scipy.linalg' >/dev/null 2>&1") == 0;
  return ok;
}

double scipy_fgd(const std::string& a, const std::string& b) {
  const std::string cmd = "/usr/bin/python3 " + std::string(DG_SOURCE_DIR) + "/tests/reference/fgd_ref.py " + a + " " + b;
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p);
  char buf[128] = {0};
  const bool got = std::fgets(buf, sizeof buf, p) != nullptr;
  REQUIRE(pclose(p) == 0);
  REQUIRE(got);
  return std::stod(buf);
}

void save(const std::string& path, const dg::FeatureMatrix& x) {
  std::vector<double> v(x.data(), x.data() + x.size());
  dg::write_npy(path, dg::Shape{x.rows(), x.cols()}, v, /*as_f64=*/true);
}

// n samples of a d-dim Gaussian whose axis scales are `scales` in a random rotation, with a mean
// offset; a scale of 0 makes the covariance rank-deficient.
dg::FeatureMatrix gaussian_set(int n, const std::vector<double>& scales, double offset, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd;
  const int d = static_cast<int>(scales.size());
  Eigen::MatrixXd rot = Eigen::MatrixXd::NullaryExpr(d, d, [&] { return nd(rng); });
  rot = Eigen::HouseholderQR<Eigen::MatrixXd>(rot).householderQ();
  dg::FeatureMatrix x(n, d);
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd z(d);
    for (int k = 0; k < d; ++k) z[k] = scales[k] * nd(rng);
    x.row(i) = (rot * z).transpose().array() + offset;
  }
  return x;
}

}  // namespace

TEST_CASE("frechet_distance matches scipy's sqrtm route on random, ill-conditioned and rank-deficient sets", "[eval]") {
  if (!have_scipy()) {
    WARN("skipped: /usr/bin/python3 cannot import numpy and scipy (install python3-scipy)");
    return;
  }
  const std::string dir = dgtest::scratch_dir("eval_fgd_reference");
  struct Case {
    const char* name;
    dg::FeatureMatrix real, gen;
    double rel;  // tolerance: sqrtm of a near-singular product is itself only this accurate
  };
  std::vector<double> wide(12), steep(12), flat(12, 1.0);
  for (int k = 0; k < 12; ++k) wide[k] = 0.5 + 0.2 * k, steep[k] = std::pow(10.0, -k / 2.0), flat[k] = k < 5 ? 1.0 : 0.0;
  std::vector<Case> cases;
  cases.push_back({"random", gaussian_set(400, wide, 0, 1), gaussian_set(300, wide, 0.3, 2), 1e-9});
  cases.push_back({"ill-conditioned (1e-11)", gaussian_set(500, steep, 0, 3), gaussian_set(500, steep, 0.1, 4), 1e-6});
  cases.push_back({"rank-deficient (rank 5 of 12)", gaussian_set(200, flat, 0, 5), gaussian_set(200, wide, 0.2, 6), 1e-6});
  cases.push_back({"fewer samples than dims (8 < 12)", gaussian_set(8, wide, 0, 7), gaussian_set(9, wide, 1, 8), 1e-6});
  for (const Case& c : cases) {
    INFO(c.name);
    const std::string a = dir + "/a.npy", b = dir + "/b.npy";
    save(a, c.real);
    save(b, c.gen);
    const double ours = dg::frechet_distance(c.real, c.gen), ref = scipy_fgd(a, b);
    CHECK(ours == Approx(ref).epsilon(c.rel).margin(1e-9));
  }
}
