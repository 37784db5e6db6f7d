// The raw ZeroEGGS release path end to end on a two-take fake release built from synthetic data.
#include <catch2/catch.hpp>
#include <fstream>

#include "data/audio_io.hpp"
#include "data/bvh.hpp"
#include "data/dataset_builder.hpp"
#include "data/synthetic_dataset.hpp"
#include "speech_test_util.hpp"
#include "tensor/h5.hpp"

using namespace dg;
namespace fs = std::filesystem;

TEST_CASE("dataset: a ZeroEGGS release is trimmed, silenced, stretched, centred and split", "[dataset]") {
  const fs::path root = dg_test::scratch_dir("fake_release"), original = root / "original";
  fs::create_directories(original);
  SyntheticOptions so;
  so.seconds = 10;
  const Motion rest = synthetic_rest_pose(so);
  for (auto [style, name] : {std::pair{0, "001_Happy_0"}, std::pair{1, "002_Sad_0"}}) {
    SyntheticTake t = make_synthetic_take(so, style, 0, rest);
    for (int64_t f = 0; f < t.motion.frames; ++f) t.motion.pos(f, 0) += Vec3(50, 0, -30);  // off-centre
    write_bvh((original / (std::string(name) + ".bvh")).string(), motion_to_bvh(t.motion));
    // The release's wavs are not at 16 kHz: exercise the resampler too.
    write_wav((original / (std::string(name) + ".wav")).string(), resample(t.audio, 16000, 48000), 48000);
    // Speaker regions: silence before 2 s.
    std::ofstream(original / (std::string(name) + ".csv")) << "#,Name,Start,End,Length\nR1,Speaker,0:02.000,0:09.500,0:07.500\n"
                                                               "M1,Clap,0:00.100,,\n";
  }
  // Audio timecode at 30 fps (FF·2), the others at 60 fps: acting from 1 s to 8 s of the audio,
  // the animation starts 0.5 s after the audio.
  std::ofstream(root / "info.csv")
      << "audio_filename,audio_start_time,anim_start_time,acting_start_time,acting_end_time,style,anim_bvh,validation\n"
         "001_Happy_0.wav,10:00:00:00,10:00:00:30,10:00:01:00,10:00:08:00,Happy,001_Happy_0.bvh,FALSE\n"
         "002_Sad_0.wav,10:00:00:00,10:00:00:30,10:00:01:00,10:00:08:00,Sad,002_Sad_0.bvh,TRUE\n";

  std::vector<ClipSource> sources = scan_zeggs_release(root.string());
  REQUIRE(sources.size() == 6);
  CHECK(sources[0].name == "001_Happy_0_x_0_9");
  CHECK(sources[1].name == "001_Happy_0_x_1_0");
  CHECK(sources[2].name == "001_Happy_0_x_1_1");
  CHECK(sources[0].take.audio_start_sample == 16000);
  CHECK(sources[0].take.anim_start_frame == 30);
  CHECK(sources[0].take.anim_end_frame == 450);

  DatasetBuildOptions o;
  o.styles.styles = zeggs_emotions();
  const fs::path out = root / "data.h5";
  const DatasetBuildReport r = build_dataset(sources, o, out.string());
  for (const auto& [clip, msg] : r.failures) FAIL(clip << ": " << msg);
  REQUIRE(r.clips == 6);
  H5File f(out.string(), H5File::Mode::Read);
  // 420 animation frames at 60 fps → ⌊r·420⌋ → every third frame at 20 fps.
  CHECK(f.attr_int("/clips/001_Happy_0_x_0_9", "frames") == 126);
  CHECK(f.attr_int("/clips/001_Happy_0_x_1_0", "frames") == 140);
  CHECK(f.attr_int("/clips/001_Happy_0_x_1_1", "frames") == 154);
  CHECK(f.attr_string("/clips/002_Sad_0_x_1_1", "split") == "valid");
  CHECK(f.attr_string("/clips/001_Happy_0_x_1_1", "split") == "train");
  CHECK(read_dataset_info(f).valid_windows == 3 + 5 + 6);

  Shape shape;
  const std::vector<double> m = f.read_f64("/clips/001_Happy_0_x_1_0/motion", &shape);
  // Centred: frame 0's root (Spine2 on the ground) near the origin, facing +Z.
  CHECK(std::abs(m[0]) < 10);
  CHECK(std::abs(m[2]) < 10);
  CHECK(std::abs(m[3]) > 0.99);  // root_rot w: no yaw left
  // Silenced: the first second of the trimmed take (1–2 s of the recording) is silence, the
  // log-mel floor, while speech follows later.
  const std::vector<double> a = f.read_f64("/clips/001_Happy_0_x_1_0/audio", &shape);
  REQUIRE(shape == Shape({140, 81}));
  const double floor_value = std::log(1.25e-8) / 158.0618 + std::log(10.0) / 20.0;  // = 0
  for (int t = 1; t < 18; ++t) REQUIRE(a[t * 81 + 10] == Approx(floor_value).margin(1e-6));
  double loudest = -1e9;
  for (int t = 40; t < 140; ++t) loudest = std::max(loudest, a[t * 81 + 10]);
  CHECK(loudest > floor_value + 0.03);  // the scale is ln(mel)/158: 0.03 is a factor of ~100 in magnitude
}
