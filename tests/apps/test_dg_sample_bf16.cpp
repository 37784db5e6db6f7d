// dg-sample --precision bf16: the denoiser's Linear products in bf16 (VDPBF16PS, float32 sums)
// give motion within a stated tolerance of float32's; the fallback and bad values.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "common/skip_bf16.hpp"
#include "data/bvh.hpp"
#include "run_program.hpp"
#include "sample_fixture.hpp"
#include "tensor/npy.hpp"

namespace {

struct Setup {
  std::string dir, ck;
  explicit Setup(const std::string& name) : dir(dgtest::scratch_dir(name)), ck(dir + "/ck.h5") {
    dgtest::write_sampling_checkpoint(ck);
    dgtest::write_speech(path("speech.wav"), 5.0);  // two clips: the seed chaining carries any difference
  }
  std::string path(const std::string& f) const { return dir + "/" + f; }
  dgtest::ProgramResult sample(const std::string& name, const std::string& precision) const {
    return dgtest::run_program("dg-sample", "--checkpoint " + ck + " --audio " + path("speech.wav") +
                                                " --emotion Happy --seed 3 --out " + path(name + ".bvh") +
                                                " --features-out " + path(name + ".npy") +
                                                " --sampler ddim --steps 4 --threads 2 --no-progress --precision " +
                                                precision);
  }
};

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("dg-sample --precision bf16: motion within bf16 tolerance of float32's", "[dg-sample]") {
  SKIP_WITHOUT_BF16();
  const Setup s("sample_bf16");
  for (const char* p : {"float32", "bf16"}) {
    const auto r = s.sample(p, p);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
  }
  // The normalised 20 fps features (what the sampler produces): rounding every product's inputs
  // to bf16 (2^-9 relative) moves them by a small fraction of their spread, never by much.
  // Measured here: relative RMS 0.0033, max 0.010; BVH angles 0.028°, positions 0.027 cm.
  const dg::NpyArray f32 = dg::read_npy(s.path("float32.npy")), b16 = dg::read_npy(s.path("bf16.npy"));
  REQUIRE(f32.shape == b16.shape);
  double d2 = 0, v2 = 0, dmax = 0;
  for (size_t i = 0; i < f32.values.size(); ++i) {
    const double d = b16.values[i] - f32.values[i];
    d2 += d * d;
    v2 += f32.values[i] * f32.values[i];
    dmax = std::max(dmax, std::abs(d));
  }
  const double rel_rms = std::sqrt(d2 / v2);
  INFO("relative RMS " << rel_rms << ", max |diff| " << dmax);
  CHECK(rel_rms < 0.01);
  CHECK(dmax < 0.05);
  CHECK(rel_rms > 0);  // bf16 arithmetic did run
  // The BVH: the same frames and channels; joint angles within 0.25 degree, positions within 1 mm.
  const dg::Bvh a = dg::read_bvh(s.path("float32.bvh")), b = dg::read_bvh(s.path("bf16.bvh"));
  REQUIRE(a.frames == b.frames);
  REQUIRE(a.channels == b.channels);
  double angle = 0, position = 0;
  for (const dg::BvhJoint& j : a.joints)
    for (size_t c = 0; c < j.channels.size(); ++c)
      for (int64_t t = 0; t < a.frames; ++t) {
        const int col = j.first_channel + static_cast<int>(c);
        const double d = std::abs(a.row(t)[col] - b.row(t)[col]);
        if (dg::is_rotation(j.channels[c])) angle = std::max(angle, std::min(d, 360 - d));  // angles wrap
        else position = std::max(position, d);
      }
  INFO("max angle difference " << angle << " deg, max root position difference " << position << " cm");
  CHECK(angle < 0.25);
  CHECK(position < 0.1);
}

TEST_CASE("dg-sample --precision: the fallback without BF16 is float32, and bad values are usage errors",
          "[dg-sample]") {
  const Setup s("sample_bf16_fallback");
  REQUIRE(s.sample("float32", "float32").exit_code == 0);
  ::setenv("DG_NO_BF16", "1", 1);  // what a CPU without AVX512-BF16 does
  const auto r = s.sample("fallback", "bf16");
  ::unsetenv("DG_NO_BF16");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("fell back to float32") != std::string::npos);
  CHECK(read_all(s.path("fallback.bvh")) == read_all(s.path("float32.bvh")));
  const auto bad = s.sample("bad", "fp8");
  CHECK(bad.exit_code == 2);
  CHECK(bad.output.find("--precision") != std::string::npos);
  CHECK(bad.output.find("fp8") != std::string::npos);
  CHECK(!std::filesystem::exists(s.path("bad.bvh")));
}
