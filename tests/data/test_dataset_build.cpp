// dg-prepare's dataset builder end to end on small synthetic data: the HDF5 layout, windows,
// statistics, styles, failures, text and precomputed speech features.
#include "data/dataset_builder.hpp"

#include <catch2/catch.hpp>
#include <cstdlib>
#include <fstream>

#include "data/synthetic_dataset.hpp"
#include "speech_test_util.hpp"
#include "tensor/error.hpp"
#include "tensor/h5.hpp"
#include "tensor/npy.hpp"

using namespace dg;
namespace fs = std::filesystem;

namespace {

// 6 styles × (1 train + 1 valid) takes of 6 s, written once per test run.
const fs::path& synthetic_folder() {
  static const fs::path dir = [] {
    const fs::path d = dg_test::scratch_dir("dataset_synthetic");
    SyntheticOptions o;
    o.train_takes_per_style = 1;
    o.valid_takes_per_style = 1;
    o.seconds = 6;
    write_synthetic_dataset(d.string(), o);
    return d;
  }();
  return dir;
}

fs::path copy_of_synthetic(const std::string& name) {
  const fs::path d = dg_test::scratch_dir(name);
  fs::copy(synthetic_folder(), d, fs::copy_options::recursive);
  return d;
}

}  // namespace

TEST_CASE("dataset: the HDF5 layout, window index, statistics and skeleton", "[dataset]") {
  const fs::path out = dg_test::scratch_dir("dataset_layout") / "data.h5";
  DatasetBuildOptions o;
  o.styles.styles = zeggs_emotions();
  o.config_yaml = "fps: 20\n";
  size_t calls = 0;
  DatasetBuildReport r = build_dataset(scan_trimmed_folder(synthetic_folder().string()), o, out.string(),
                                       [&](size_t done, size_t total, const std::string&) {
                                         ++calls;
                                         CHECK(done <= total);
                                       });
  CHECK(calls == 12);
  REQUIRE(r.failures.empty());
  REQUIRE(r.clips == 12);
  for (const StyleSummary& s : r.styles) {
    CHECK(s.train_clips == 1);
    CHECK(s.valid_clips == 1);
    CHECK(s.train_windows == 3);  // 120 frames: ⌊(120 − 88)/10⌋
    CHECK(s.minutes == Approx(0.2));  // two 6 s clips
  }

  H5File f(out.string(), H5File::Mode::Read);
  const DatasetInfo info = read_dataset_info(f);
  CHECK(info.header.motion_dim == 1141);
  CHECK(info.header.audio_dim == 81);
  CHECK(info.header.text_dim == 0);
  CHECK(info.header.fps == 20);
  CHECK(info.header.windows.window == 88);
  CHECK(info.header.styles == zeggs_emotions());
  CHECK(info.header.config_yaml == "fps: 20\n");
  REQUIRE(info.clip_names.size() == 12);
  CHECK(info.train_windows == 18);
  CHECK(info.valid_windows == 18);

  Shape shape;
  const std::vector<int64_t> w = f.read_i64("/windows/train", &shape);
  REQUIRE(shape == Shape({18, 2}));
  for (size_t i = 0; i < w.size(); i += 2) {
    const std::string g = "/clips/" + info.clip_names.at(w[i]);
    REQUIRE(f.attr_string(g, "split") == "train");
    REQUIRE(w[i + 1] % 10 == 0);
    REQUIRE(w[i + 1] + 88 <= f.attr_int(g, "frames"));
  }
  // Per clip: features, style and split.
  const std::string g = "/clips/021_Sad_0";
  CHECK(f.shape_of(g + "/motion") == Shape({120, 1141}));
  CHECK(f.shape_of(g + "/audio") == Shape({120, 81}));
  CHECK_FALSE(f.exists(g + "/text"));
  CHECK(f.attr_string(g, "style") == "Sad");
  CHECK(f.attr_int(g, "style_index") == 1);
  CHECK(f.attr_string("/clips/022_Sad_1", "split") == "valid");

  // Statistics: the float64 mean over the train clips' (stored) motion.
  const NormStats stats = read_norm_stats(f, "/stats/motion");
  std::vector<double> mean(1141, 0.0);
  int64_t frames = 0;
  for (const std::string& name : info.clip_names) {
    if (f.attr_string("/clips/" + name, "split") != "train") continue;
    const std::vector<double> m = f.read_f64("/clips/" + name + "/motion");
    for (size_t i = 0; i < m.size(); ++i) mean[i % 1141] += m[i];
    frames += m.size() / 1141;
  }
  REQUIRE(frames == 720);
  for (int c = 0; c < 1141; ++c) REQUIRE(stats.mean[c] == Approx(mean[c] / frames).margin(1e-4));
  CHECK(stats.std_floor == 0.01);
  const Skeleton sk = read_skeleton(f, "/skeleton");
  CHECK(sk.joints() == 75);
  CHECK(sk.names[0] == "Hips");
}

TEST_CASE("dataset: a failing clip is reported by name and skipped, --strict stops, the output is atomic", "[dataset]") {
  const fs::path dir = copy_of_synthetic("dataset_failing");
  std::ofstream(dir / "train" / "041_Neutral_0.bvh") << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n";
  const fs::path out = dg_test::scratch_dir("dataset_failing_out") / "data.h5";
  DatasetBuildOptions o;
  o.styles.styles = zeggs_emotions();
  DatasetBuildReport r = build_dataset(scan_trimmed_folder(dir.string()), o, out.string());
  REQUIRE(r.failures.size() == 1);
  CHECK(r.failures[0].first == "041_Neutral_0");
  CHECK_THAT(r.failures[0].second, Catch::Contains("041_Neutral_0.bvh"));
  CHECK(r.clips == 11);
  CHECK(r.styles[2].train_clips == 0);
  {
    H5File f(out.string(), H5File::Mode::Read);
    CHECK(read_dataset_info(f).clip_names.size() == 11);
  }
  const fs::path strict_out = out.parent_path() / "strict.h5";
  o.strict = true;
  CHECK_THROWS_WITH(build_dataset(scan_trimmed_folder(dir.string()), o, strict_out.string()),
                    Catch::Contains("041_Neutral_0"));
  CHECK_FALSE(fs::exists(strict_out));
  for (const auto& e : fs::directory_iterator(out.parent_path()))  // no temporary left behind
    CHECK((e.path().filename() == "data.h5"));
}

TEST_CASE("dataset: styles are filtered, ordered and renamed by the configured mapping", "[dataset]") {
  const fs::path out = dg_test::scratch_dir("dataset_styles") / "data.h5";
  DatasetBuildOptions o;
  o.styles.styles = {"Grumpy", "Happy"};
  o.styles.aliases = {{"Angry", "Grumpy"}};
  DatasetBuildReport r = build_dataset(scan_trimmed_folder(synthetic_folder().string()), o, out.string());
  CHECK(r.clips == 4);
  CHECK(r.filtered_by_style == 8);
  H5File f(out.string(), H5File::Mode::Read);
  CHECK(f.attr_string("/clips/081_Angry_0", "style") == "Grumpy");
  CHECK(f.attr_int("/clips/081_Angry_0", "style_index") == 0);
  CHECK(f.attr_int("/clips/001_Happy_0", "style_index") == 1);
  StyleMapping m;
  CHECK(m.style_of("003_Neutral_2_x_1_0") == "Neutral");
  CHECK(m.style_of("nounderscore") == "");
  o.styles.styles = {"Nothing"};
  CHECK_THROWS_AS(build_dataset(scan_trimmed_folder(synthetic_folder().string()), o, out.string()), Error);
}

TEST_CASE("dataset: text features from a .vec file and precomputed speech features", "[dataset]") {
  const fs::path dir = dg_test::scratch_dir("dataset_text");
  // A tiny fastText model over the synthetic vocabulary.
  {
    std::ofstream corpus(dir / "corpus.txt");
    for (const auto& e : fs::recursive_directory_iterator(synthetic_folder()))
      if (e.path().string().size() > 10 && e.path().string().rfind(".words.tsv") != std::string::npos) {
        std::ifstream in(e.path());
        double a, b;
        std::string w;
        while (in >> a >> b >> w) corpus << w << ' ';
        corpus << '\n';
      }
  }
  const std::string cmd = "fasttext skipgram -input " + (dir / "corpus.txt").string() + " -output " +
                          (dir / "ft").string() + " -dim 6 -epoch 2 -minCount 1 -thread 1 -verbose 0 > /dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    WARN("fasttext CLI not available: skipping");
    return;
  }
  // Precomputed "WavLM" features at 50 fps: 4 columns, the time in seconds in column 0.
  const fs::path feats = dir / "wavlm";
  fs::create_directories(feats);
  for (const ClipSource& s : scan_trimmed_folder(synthetic_folder().string())) {
    std::vector<double> v(300 * 4, 1.0);  // 6 s at 50 fps
    for (int t = 0; t < 300; ++t) v[t * 4] = t / 50.0;
    write_npy((feats / (s.name + ".npy")).string(), {300, 4}, v, false);
  }
  DatasetBuildOptions o;
  o.styles.styles = zeggs_emotions();
  o.word_vectors = (dir / "ft.vec").string();
  o.clip.precomputed_dir = feats.string();
  o.clip.precomputed_fps = 50;
  const fs::path out = dir / "data.h5";
  DatasetBuildReport r = build_dataset(scan_trimmed_folder(synthetic_folder().string()), o, out.string());
  REQUIRE(r.failures.empty());
  H5File f(out.string(), H5File::Mode::Read);
  const DatasetInfo info = read_dataset_info(f);
  CHECK(info.header.text_dim == 6);
  CHECK(info.header.audio_dim == 4);
  CHECK(info.header.audio_feature == "precomputed");
  Shape shape;
  const std::vector<double> text = f.read_f64("/clips/001_Happy_0/text", &shape);
  REQUIRE(shape == Shape({120, 6}));
  const std::vector<TimedWord> words =
      normalize_words(read_word_timings((synthetic_folder() / "train" / "001_Happy_0.words.tsv").string()));
  std::vector<bool> covered(120, false);
  for (const TimedWord& w : words)
    for (int64_t t = int64_t(std::floor(20 * w.start)); t < std::min<int64_t>(120, int64_t(std::floor(20 * w.end))); ++t)
      covered[t] = true;
  for (int t = 0; t < 120; ++t) {
    double n = 0;
    for (int c = 0; c < 6; ++c) n += std::abs(text[t * 6 + c]);
    INFO("frame " << t);
    CHECK((n > 0) == covered[t]);  // silence is zero, every word of the corpus is known
  }
  const std::vector<double> audio = f.read_f64("/clips/001_Happy_0/audio", &shape);
  REQUIRE(shape == Shape({120, 4}));
  CHECK(audio[0] == 0.0);
  CHECK(audio[119 * 4] == Approx(299 / 50.0));  // align_corners: the last frame is the last source frame
}

TEST_CASE("dataset: the real 30 fps ZeroEGGS take goes through at its own length without NaN", "[dataset]") {
  if (dg_test::fixtures_missing("zeggs_take/067_Speech_2_x_1_0.bvh")) return;
  const fs::path dir = dg_test::scratch_dir("dataset_real_take");
  for (const char* ext : {".bvh", ".wav"})
    fs::create_symlink(dg_test::fixture(std::string("zeggs_take/067_Speech_2_x_1_0") + ext),
                       dir / (std::string("067_Speech_2_x_1_0") + ext));
  DatasetBuildOptions o;
  o.styles.styles = {"Speech"};  // not one of the six emotions: kept only when asked for
  DatasetBuildReport r = build_dataset(scan_trimmed_folder(dir.string()), o, (dir / "data.h5").string());
  for (const auto& [clip, msg] : r.failures) FAIL(clip << ": " << msg);
  H5File f((dir / "data.h5").string(), H5File::Mode::Read);
  const int64_t F = f.attr_int("/clips/067_Speech_2_x_1_0", "frames");
  CHECK(std::abs(F - 68.83 * 20) <= 2);  // resampled from 30 fps, not mislabelled
  CHECK(read_dataset_info(f).train_windows == (F - 88) / 10);
  for (const char* what : {"motion", "audio"}) {
    int64_t bad = 0;
    for (double v : f.read_f64(std::string("/clips/067_Speech_2_x_1_0/") + what)) bad += !std::isfinite(v);
    INFO(what);
    CHECK(bad == 0);
  }
}
