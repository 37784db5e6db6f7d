// Clip planning, seed chaining and the joins of SPEC §4.
#include <catch2/catch.hpp>

#include "diffusion/stitch.hpp"

using namespace dg;

namespace {
// A clip whose every value encodes (clip, frame, dim): 1000·clip + 10·frame + dim.
Tensor coded_clip(int clip, int64_t M, int64_t D) {
  Tensor t = Tensor::empty({M, D}, "clip");
  for (int64_t r = 0; r < M; ++r)
    for (int64_t d = 0; d < D; ++d) t[r * D + d] = static_cast<real>(1000 * clip + 10 * r + d);
  return t;
}
}  // namespace

TEST_CASE("stitch: clip count and conditioning windows") {
  ClipLayout L;
  CHECK(L.clips_for(0) == 1);
  CHECK(L.clips_for(1) == 1);
  CHECK(L.clips_for(80) == 1);
  CHECK(L.clips_for(81) == 2);
  CHECK(L.clips_for(1200) == 15);
  Tensor audio = Tensor::empty({100, 2}, "audio");
  for (int64_t i = 0; i < 200; ++i) audio[i] = static_cast<real>(i / 2 + 1);  // frame f -> f + 1
  Tensor c0 = L.clip_condition(audio, 0);
  CHECK(c0.shape() == Shape{88, 2});
  CHECK(c0[0] == 0);            // frame −8: zero prefix
  CHECK(c0[7 * 2] == 0);        // frame −1
  CHECK(c0[8 * 2] == 1);        // frame 0
  Tensor c1 = L.clip_condition(audio, 1);
  CHECK(c1[0] == 73);           // frame 72
  CHECK(c1[27 * 2] == 100);     // frame 99, the last
  CHECK(c1[28 * 2] == 0);       // frame 100: past the end, padded
}

TEST_CASE("stitch: seeds chain from the previous clip's raw output") {
  ClipLayout L{22, 2};
  ClipStitcher s(L, Crossfade::Linear);
  Tensor z = s.next_seed(3);
  CHECK(z.shape() == Shape{2, 3});
  for (int64_t i = 0; i < z.numel(); ++i) CHECK(z[i] == 0);
  s.push(coded_clip(0, 22, 3));
  Tensor seed = s.next_seed(3);
  CHECK(seed[0] == 200);  // frame 20 of clip 0
  CHECK(seed[3] == 210);  // frame 21
}

TEST_CASE("stitch: root snapping, linear crossfade and trimming") {
  const int64_t M = 22, N = 2, D = 4;
  ClipLayout L{M, N};
  ClipStitcher s(L, Crossfade::Linear, 3);
  s.push(coded_clip(0, M, D));
  s.push(coded_clip(1, M, D));
  Tensor out = s.finish(2 * (M - N) - 1);
  REQUIRE(out.shape() == Shape{39, D});
  // Output row r = joined row r + N. Rows before the overlap are clip 0's.
  CHECK(out[0 * D + 3] == 23);        // clip 0 frame 2, dim 3
  // Overlap j = 0 (joined row 20): root dims shifted so clip 1 frame 0 == clip 0 frame 20,
  // then blended with w_old = 2/3: both equal on the root dims.
  CHECK(out[18 * D + 0] == Approx(200));
  // Non-root dim 3: 2/3 · 203 + 1/3 · 1003.
  CHECK(out[18 * D + 3] == Approx(2.0 / 3 * 203 + 1.0 / 3 * 1003));
  // j = 1: w_old = 1/3 on dim 3: 1/3 · 213 + 2/3 · 1013.
  CHECK(out[19 * D + 3] == Approx(1.0 / 3 * 213 + 2.0 / 3 * 1013));
  // After the overlap: clip 1 frame 2, root dims shifted by 200 − 1000.
  CHECK(out[20 * D + 0] == Approx(1020 + (200 - 1000)));
  CHECK(out[20 * D + 3] == Approx(1023));
  CHECK_THROWS_WITH(s.finish(41), Catch::Contains("cover only 40"));
}

TEST_CASE("stitch: the dsg crossfade blends only the first overlapping frame") {
  const int64_t M = 22, N = 2, D = 4;
  ClipStitcher s(ClipLayout{M, N}, Crossfade::Dsg, 3);
  s.push(coded_clip(0, M, D));
  s.push(coded_clip(1, M, D));
  Tensor out = s.finish(40);
  CHECK(out[18 * D + 3] == Approx(0.5 * 203 + 0.5 * 1003));
  CHECK(out[19 * D + 3] == Approx(1013));
}
