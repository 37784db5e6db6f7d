// The ZeroEGGS release preparation against the reference: trim table, stretches, silencing.
#include "data/zeggs_release.hpp"
#include "data/skeleton.hpp"

#include <catch2/catch.hpp>
#include <fstream>

#include "data/table_csv.hpp"
#include "speech_test_util.hpp"
#include "tensor/error.hpp"

using namespace dg;

TEST_CASE("zeggs release: trim indices and stretched lengths of all 134 info.csv rows", "[dataset]") {
  if (dg_test::fixtures_missing("golden/zeggs_pipeline/trim_table.csv")) return;
  std::vector<ZeggsTake> takes = read_zeggs_info(dg_test::fixture("skeleton/zeggs_info.csv"));
  CsvTable ref = read_csv_table(dg_test::fixture("golden/zeggs_pipeline/trim_table.csv"));
  REQUIRE(takes.size() == 134);
  REQUIRE(ref.rows.size() == 134);
  auto num = [&](size_t r, const char* col) { return std::stoll(ref.cell(r, col)); };
  for (size_t r = 0; r < takes.size(); ++r) {
    const ZeggsTake& t = takes[r];
    INFO("row " << r << " " << t.anim_bvh);
    REQUIRE(t.anim_bvh == ref.cell(r, "anim_bvh"));
    REQUIRE(t.audio_filename == ref.cell(r, "audio_filename"));
    REQUIRE(t.style == ref.cell(r, "style"));
    REQUIRE(t.validation == (ref.cell(r, "split") == "valid"));
    REQUIRE(t.audio_start_sample == num(r, "audio_start_sample"));
    REQUIRE(t.audio_end_sample == num(r, "audio_end_sample"));
    REQUIRE(t.anim_start_frame == num(r, "anim_start_frame"));
    REQUIRE(t.anim_end_frame == num(r, "anim_end_frame"));
    const int64_t A = t.anim_end_frame - t.anim_start_frame, N = t.audio_end_sample - t.audio_start_sample;
    REQUIRE(stretched_length(A, 0.9) == num(r, "A_0_9"));
    REQUIRE(stretched_length(N, 0.9) == num(r, "N_0_9"));
    REQUIRE(stretched_length(A, 1.0) == num(r, "A_1_0"));
    REQUIRE(stretched_length(N, 1.0) == num(r, "N_1_0"));
    REQUIRE(stretched_length(A, 1.1) == num(r, "A_1_1"));
    REQUIRE(stretched_length(N, 1.1) == num(r, "N_1_1"));
  }
}

TEST_CASE("zeggs release: not-a-knot cubic stretches match scipy (1e-12)", "[dataset]") {
  if (dg_test::fixtures_missing("golden/zeggs_pipeline/stretch_input_50x4.csv")) return;
  FeatureMatrix in = read_numeric_csv(dg_test::fixture("golden/zeggs_pipeline/stretch_input_50x4.csv"));
  REQUIRE(in.rows() == 50);
  for (auto [ratio, file] : {std::pair{0.9, "stretch_cubic_0_9.csv"}, std::pair{1.1, "stretch_cubic_1_1.csv"}}) {
    FeatureMatrix ref = read_numeric_csv(dg_test::fixture(std::string("golden/zeggs_pipeline/") + file));
    FeatureMatrix ours = cubic_resample_not_a_knot(in, stretched_length(50, ratio));
    INFO(file);
    CHECK(dg_test::max_abs_diff(ours, ref) < 1e-12);
  }
}

TEST_CASE("zeggs release: the spline reproduces cubics exactly and handles short inputs", "[dataset]") {
  FeatureMatrix y(9, 1), y3(3, 1), y2(2, 1);
  auto cubic = [](double x) { return 0.5 * x * x * x - 2 * x * x + x - 3; };
  for (int i = 0; i < 9; ++i) y(i, 0) = cubic(i);
  FeatureMatrix r = cubic_resample_not_a_knot(y, 13);
  const std::vector<double> x = stretch_positions(9, 13);
  for (int i = 0; i < 13; ++i) REQUIRE(r(i, 0) == Approx(cubic(x[i])).margin(1e-12));
  y3 << 1, 0, 1;  // parabola (x−1)²
  CHECK(cubic_resample_not_a_knot(y3, 5)(1, 0) == Approx(0.25));
  y2 << 0, 2;
  CHECK(cubic_resample_not_a_knot(y2, 3)(1, 0) == Approx(1.0));
  CHECK_THROWS_AS(cubic_resample_not_a_knot(FeatureMatrix(1, 1), 2), Error);
}

TEST_CASE("zeggs release: quaternion stretch unrolls sign flips and renormalises", "[dataset]") {
  FeatureMatrix q(6, 4);
  for (int t = 0; t < 6; ++t) {
    const double a = 0.1 * t;
    q.row(t) << std::cos(a), 0, std::sin(a), 0;
    if (t % 2) q.row(t) *= -1.0;  // the same rotations with alternating signs
  }
  FeatureMatrix s = stretch_quaternions(q, 11);
  REQUIRE(s.rows() == 11);
  for (int t = 0; t < 11; ++t) {
    REQUIRE(s.row(t).norm() == Approx(1.0));
    const double a = 0.1 * stretch_positions(6, 11)[t];
    REQUIRE(s(t, 0) == Approx(std::cos(a)).margin(1e-4));
    REQUIRE(s(t, 2) == Approx(std::sin(a)).margin(1e-4));
  }
}

TEST_CASE("zeggs release: speaker regions, timecodes and bad rows", "[dataset]") {
  const auto dir = dg_test::scratch_dir("zeggs_release");
  std::ofstream(dir / "take.csv") << "#,Name,Start,End,Length\nR1,Speaker,0:00.010,0:00.020,0:00.010\n"
                                     "M1,clap,0:00.000,,\nR2,Speaker,0:01.500,1:00.000,0:58.500\n";
  std::vector<uint8_t> m = speaker_mask((dir / "take.csv").string(), 40000);
  for (int64_t i = 0; i < 40000; ++i) {
    const bool inside = (i >= 160 && i < 320) || i >= 24000;
    REQUIRE(m[i] == (inside ? 1 : 0));
  }
  std::ofstream(dir / "bad.csv") << "#,Name,Start,End\nR1,x,0:00.0x0,0:01.000\n";
  CHECK_THROWS_WITH(speaker_mask((dir / "bad.csv").string(), 100), Catch::Contains("bad.csv:2"));
  CHECK(timecode_to_sixtieths("09:28:00:01", 2, "x") == 9 * 216000 + 28 * 3600 + 2);
  CHECK_THROWS_WITH(timecode_to_sixtieths("09:28:00", 1, "info.csv:7"), Catch::Contains("info.csv:7"));
}

TEST_CASE("zeggs release: trimming, stretching and centring a motion", "[dataset]") {
  Motion m;
  m.skeleton = zeggs_skeleton();
  m.frame_time = 1.0 / 60;
  m.resize(40);
  const Vec3 up(0, 1, 0);
  for (int64_t t = 0; t < 40; ++t) {
    m.pos(t, 0) = Vec3(10 + t, 90, -5 + 0.5 * t);
    m.rot(t, 0) = quat_from_axis_angle(up, 0.7 + 0.01 * t);
    m.rot(t, 5) = quat_from_axis_angle(Vec3(1, 0, 0), 0.02 * t);
  }
  Motion cut = trim_motion(m, 5, 35, "take");
  REQUIRE(cut.frames == 30);
  CHECK(cut.pos(0, 0).x() == 15);
  CHECK_THROWS_WITH(trim_motion(m, 5, 41, "take 007"), Catch::Contains("take 007"));

  Motion s = stretch_motion(cut, stretched_length(30, 1.1));
  REQUIRE(s.frames == 33);
  const std::vector<double> x = stretch_positions(30, 33);
  for (int64_t t = 0; t < 33; ++t) {
    REQUIRE(s.pos(t, 0).x() == Approx(15 + x[t]));  // linear tracks stay linear
    REQUIRE(norm(s.rot(t, 5)) == Approx(1.0));
    REQUIRE(s.rot(t, 5).x == Approx(std::sin(0.01 * (5 + x[t]))).margin(1e-6));
  }

  centre_motion(s);
  CHECK(s.pos(0, 0).x() == Approx(0).margin(1e-12));
  CHECK(s.pos(0, 0).z() == Approx(0).margin(1e-12));
  CHECK(s.pos(0, 0).y() == Approx(90));
  CHECK(s.rot(0, 0).y == Approx(0).margin(1e-12));  // frame 0 faces +Z
  CHECK(s.rot(0, 0).w == Approx(1));
  // Later frames keep their motion relative to frame 0: the yaw advances by 0.01 rad per frame.
  CHECK(2 * std::atan2(s.rot(32, 0).y, s.rot(32, 0).w) == Approx(0.01 * x[32]).margin(1e-6));
  CHECK((s.pos(32, 0) - s.pos(0, 0)).norm() == Approx((cut.pos(29, 0) - cut.pos(0, 0)).norm()).margin(1e-9));
}
