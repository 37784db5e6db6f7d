// The metric building blocks on signals with known answers.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "eval/body_track.hpp"
#include "eval/emotion_classifier.hpp"
#include "eval/frechet.hpp"
#include "eval/pca.hpp"
#include "eval/signal.hpp"
#include "tensor/error.hpp"

using Catch::Detail::Approx;

namespace {
struct Normal {
  std::mt19937 engine;
  std::normal_distribution<double> dist;
  explicit Normal(unsigned seed) : engine(seed) {}
  double normal() { return dist(engine); }
};
}  // namespace

TEST_CASE("pearson_r: a known pair, exact lines, constants and bad lengths", "[eval]") {
  // Σdadb = 6, Σda² = 10, Σdb² = 6: r = 6/√60.
  CHECK(dg::pearson_r({1, 2, 3, 4, 5}, {2, 4, 5, 4, 5}) == Approx(6 / std::sqrt(60.0)).epsilon(1e-12));
  CHECK(dg::pearson_r({1, 2, 3}, {3, 5, 7}) == Approx(1).epsilon(1e-12));
  CHECK(dg::pearson_r({1, 2, 3}, {-1, -2, -3}) == Approx(-1).epsilon(1e-12));
  CHECK(std::isnan(dg::pearson_r({1, 2, 3}, {4, 4, 4})));
  CHECK_THROWS_AS(dg::pearson_r({1, 2}, {1, 2, 3}), dg::Error);
  CHECK_THROWS_AS(dg::pearson_r({1}, {1}), dg::Error);
}

TEST_CASE("centred_moving_average: shrinking ends, odd windows only, 0.5 s at 20 fps = 11 frames", "[eval]") {
  const std::vector<double> y = dg::centred_moving_average({0, 3, 6, 9, 12}, 3);
  const std::vector<double> want = {1.5, 3, 6, 9, 10.5};
  for (size_t i = 0; i < want.size(); ++i) CHECK(y[i] == Approx(want[i]));
  CHECK_THROWS_AS(dg::centred_moving_average({1, 2}, 4), dg::Error);
  CHECK(dg::centred_window(0.5, 20) == 11);
  CHECK(dg::centred_window(0.5, 60) == 31);
}

TEST_CASE("rms_envelope: a sine's RMS is its amplitude over sqrt(2), silence and past-the-end frames are 0", "[eval]") {
  const int rate = 16000;
  std::vector<float> s(rate, 0.0f);  // 1 s: 0.5 s of a 0.4-amplitude 200 Hz tone, then silence
  for (int i = 0; i < rate / 2; ++i) s[i] = static_cast<float>(0.4 * std::sin(2 * M_PI * 200 * i / rate));
  const std::vector<double> env = dg::rms_envelope(s, rate, 20, 25);
  REQUIRE(env.size() == 25);
  for (int k = 0; k < 10; ++k) CHECK(env[k] == Approx(0.4 / std::sqrt(2.0)).epsilon(1e-3));
  for (int k = 10; k < 25; ++k) CHECK(env[k] == 0.0);
}

TEST_CASE("frechet_distance: closed forms for diagonal and commuting covariances", "[eval]") {
  dg::Gaussian a, b;
  a.mean = Eigen::Vector3d(1, 2, 3);
  b.mean = Eigen::Vector3d(0, 2, 5);
  a.cov = Eigen::Vector3d(1, 4, 9).asDiagonal();
  b.cov = Eigen::Vector3d(4, 1, 0).asDiagonal();  // rank-deficient
  // ‖Δμ‖² + Σ(σa − σb)² = 5 + (1 + 1 + 9)
  CHECK(dg::frechet_distance(a, b) == Approx(16).epsilon(1e-12));
  CHECK(dg::frechet_distance(a, a) == Approx(0).margin(1e-12));
  // The same in a rotated basis (both covariances share eigenvectors).
  const Eigen::Matrix3d q = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  dg::Gaussian ra{q * a.mean, q * a.cov * q.transpose()}, rb{q * b.mean, q * b.cov * q.transpose()};
  CHECK(dg::frechet_distance(ra, rb) == Approx(16).epsilon(1e-9));
}

TEST_CASE("frechet_distance on sample sets: fits numpy.cov, one sample, NaN or a width mismatch is an error", "[eval]") {
  dg::FeatureMatrix x(4, 2), y(4, 2);
  x << 0, 0, 2, 0, 0, 2, 2, 2;  // mean (1, 1), cov diag(4/3, 4/3)
  y = x.array() * 2 + 1;        // mean (3, 3), cov diag(16/3, 16/3)
  const dg::Gaussian g = dg::fit_gaussian(x, "x");
  CHECK(g.cov(0, 0) == Approx(4.0 / 3));
  CHECK(g.cov(0, 1) == Approx(0).margin(1e-15));
  // 8 + 2·(√(4/3) − √(16/3))²
  CHECK(dg::frechet_distance(x, y) == Approx(8 + 2 * std::pow(std::sqrt(4.0 / 3) - std::sqrt(16.0 / 3), 2)));
  CHECK_THROWS_WITH(dg::fit_gaussian(x.topRows(1), "REAL.npy"), Catch::Contains("REAL.npy") && Catch::Contains("at least 2"));
  dg::FeatureMatrix bad = x;
  bad(1, 1) = std::nan("");
  CHECK_THROWS_AS(dg::fit_gaussian(bad, "bad"), dg::Error);
  CHECK_THROWS_AS(dg::frechet_distance(x, dg::FeatureMatrix(4, 3)), dg::Error);
}

TEST_CASE("fit_pca: recovers the main axis and caps k", "[eval]") {
  Normal gen(3);
  dg::FeatureMatrix x(200, 3);
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 1, 0).normalized();
  for (int i = 0; i < 200; ++i) {
    const double t = 5 * gen.normal(), n = 0.1 * gen.normal();
    x.row(i) = (t * axis + n * Eigen::Vector3d(0, 0, 1)).transpose();
  }
  const dg::Pca p = dg::fit_pca(x, 16);
  CHECK(p.k() == 3);
  CHECK(std::abs(p.components.col(0).dot(axis)) == Approx(1).epsilon(1e-4));
  CHECK(p.variance[0] > 100 * p.variance[1]);
  CHECK(p.project(x).cols() == 3);
}

TEST_CASE("BodyTrack: wrist speed relative to the hips and accelerations of known motion", "[eval]") {
  dg::BodyTrack b;
  b.fps = 20;
  b.frames = 10;
  for (int t = 0; t < 10; ++t) {
    const double s = t / 20.0;
    b.hips.push_back(dg::Vec3(100 * s, 90, 0));                    // walking: does not count as wrist speed
    b.left_wrist.push_back(b.hips.back() + dg::Vec3(0, 30 * s, 0));  // 30 cm/s relative
    b.right_wrist.push_back(b.hips.back() + dg::Vec3(0, 0, 10 * s)); // 10 cm/s relative
  }
  for (double v : b.wrist_speed()) CHECK(v == Approx(20));
  // Height above the hips: the left wrist rises 30·s cm, the right stays level, so the mean is 15·s.
  const std::vector<double> h = b.wrist_height();
  for (int t = 0; t < 10; ++t) CHECK(h[t] == Approx(15 * t / 20.0).margin(1e-12));
  CHECK(b.root_acceleration() == Approx(0).margin(1e-9));
  // p = ½·a·s² has second difference a·Δs², i.e. acceleration a.
  for (int t = 0; t < 10; ++t) b.hips[t] = dg::Vec3(0.5 * 80 * std::pow(t / 20.0, 2), 0, 0);
  CHECK(b.root_acceleration() == Approx(80));
}

TEST_CASE("NearestCentroid: separable classes, z-scoring makes a large-scale noise dimension harmless", "[eval]") {
  Normal gen(9);
  std::vector<std::vector<double>> x;
  std::vector<int> y;
  for (int i = 0; i < 90; ++i) {
    const int c = i % 3;
    // dim 0: class at 0, 1, 2 with noise 0.1; dim 1: noise of scale 1000 for every class.
    x.push_back({c + 0.1 * gen.normal(), 1000 * gen.normal()});
    y.push_back(c);
  }
  dg::NearestCentroid clf;
  clf.fit(x, y, 4);  // class 3 has no samples: never predicted
  int correct = 0;
  for (int i = 0; i < 60; ++i) {
    const int c = i % 3;
    const int p = clf.predict({c + 0.1 * gen.normal(), 1000 * gen.normal()});
    CHECK(p != 3);
    correct += p == c;
  }
  // The noise dimension is z-scored to the same weight as the class dimension, so a few errors
  // are possible, but far above chance (1/3).
  CHECK(correct >= 45);
}

TEST_CASE("NearestCentroid: each feature group alone sees only its own dimensions", "[eval]") {
  // Segment-layout vectors where only the posture group tells the classes apart.
  const dg::GroupRange pos = dg::feature_group_range(dg::FeatureGroup::Posture);
  const dg::GroupRange tempo = dg::feature_group_range(dg::FeatureGroup::Tempo);
  const int dims = tempo.end;
  Normal gen(4);
  auto sample = [&](int c) {
    std::vector<double> v(dims);
    for (int i = 0; i < dims; ++i) v[i] = gen.normal();
    for (int i = pos.begin; i < pos.end; ++i) v[i] += 3 * c;
    return v;
  };
  std::vector<std::vector<double>> x;
  std::vector<int> y;
  for (int i = 0; i < 120; ++i) x.push_back(sample(i % 2)), y.push_back(i % 2);
  dg::NearestCentroid clf;
  clf.fit(x, y, 2);
  int by_posture = 0, by_tempo = 0;
  for (int i = 0; i < 200; ++i) {
    const auto v = sample(i % 2);
    by_posture += clf.predict(v, dg::FeatureGroup::Posture) == i % 2;
    by_tempo += clf.predict(v, dg::FeatureGroup::Tempo) == i % 2;
  }
  CHECK(by_posture == 200);
  CHECK(by_tempo > 60);  // chance, within noise
  CHECK(by_tempo < 140);
}
