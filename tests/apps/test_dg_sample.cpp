// dg-sample end to end on a tiny random checkpoint: output length for any duration, the BVH
// layout, determinism, two-pass modes, the summary, batch jobs and the error cases.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

#include "data/bvh.hpp"
#include "data/csv_matrix.hpp"
#include "run_program.hpp"
#include "sample_fixture.hpp"
#include "tensor/npy.hpp"
#include "train/emotion_seeds.hpp"

namespace fs = std::filesystem;

namespace {

struct Setup {
  std::string dir, ck;
  explicit Setup(const std::string& name) : dir(dgtest::scratch_dir(name)), ck(dir + "/ck.h5") {
    dgtest::write_sampling_checkpoint(ck);
  }
  std::string path(const std::string& f) const { return dir + "/" + f; }
};

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Fast settings: 2 DDIM steps per clip.
const std::string kFast = " --sampler ddim --steps 2 --threads 2 --no-progress";

}  // namespace

TEST_CASE("dg-sample: S seconds of speech give round(60·S) frames, also below one clip", "[dg-sample]") {
  const Setup s("sample_lengths");
  for (double seconds : {0.35, 2.0, 4.4, 4.43, 9.71}) {
    INFO("seconds = " << seconds);
    const std::string wav = s.path("speech.wav"), out = s.path("out.bvh"), feats = s.path("f.npy");
    dgtest::write_speech(wav, seconds);
    const auto r = dgtest::run_program("dg-sample", "--checkpoint " + s.ck + " --audio " + wav +
                                                        " --emotion Happy --out " + out + " --features-out " + feats + kFast);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const dg::Bvh bvh = dg::read_bvh(out);
    const int64_t want = std::llround(60 * seconds);
    CHECK(std::llabs(bvh.frames - want) <= 1);
    CHECK(bvh.frame_time == Approx(1.0 / 60).epsilon(1e-4));
    // The normalised 20 fps features cover the output: ⌈frames/3⌉ rows of 1141.
    const dg::NpyArray f = dg::read_npy(feats);
    REQUIRE(f.shape.ndim() == 2);
    CHECK(f.shape[0] == (want + 2) / 3);
    CHECK(f.shape[1] == dg::kZeggsMotionDim);
    // One clip per 80 frames (4 s), at least one.
    const int64_t clips = std::max<int64_t>(1, (f.shape[0] + 79) / 80);
    CHECK(r.output.find(std::to_string(clips) + (clips == 1 ? " clip x" : " clips x")) != std::string::npos);
  }
}

TEST_CASE("dg-sample: the BVH has the ZeroEGGS hierarchy with ZYX Euler channels", "[dg-sample]") {
  const Setup s("sample_layout");
  dgtest::write_speech(s.path("speech.wav"), 1.5);
  const auto r = dgtest::run_program("dg-sample", "--checkpoint " + s.ck + " --audio " + s.path("speech.wav") +
                                                      " --emotion Sad --out " + s.path("o.bvh") + kFast);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const dg::Bvh bvh = dg::read_bvh(s.path("o.bvh"));
  const dg::Skeleton want = dgtest::make_sampling_fixture().skeleton;
  REQUIRE(bvh.joints.size() == want.names.size());
  for (size_t j = 0; j < bvh.joints.size(); ++j) {
    CHECK(bvh.joints[j].name == want.names[j]);
    CHECK(bvh.joints[j].parent == want.parents[j]);
    CHECK((bvh.joints[j].offset - want.offsets[j]).norm() < 1e-5);
  }
  using C = dg::BvhChannel;
  CHECK(bvh.joints[0].channels == std::vector<C>{C::Xposition, C::Yposition, C::Zposition, C::Zrotation, C::Yrotation,
                                                 C::Xrotation});
  CHECK(bvh.joints[1].channels == std::vector<C>{C::Zrotation, C::Yrotation, C::Xrotation});
  for (double v : bvh.motion) REQUIRE(std::isfinite(v));
  // A summary with the real-time factor.
  CHECK(std::regex_search(r.output, std::regex("s per second of motion \\([0-9.]+x (faster|slower) than real time\\)")));
}

TEST_CASE("dg-sample: same seed and threads give a byte-identical BVH", "[dg-sample]") {
  const Setup s("sample_determinism");
  dgtest::write_speech(s.path("speech.wav"), 5.0);  // two clips: the seed chaining is exercised
  auto run = [&](const std::string& out, int seed, const std::string& extra) {
    const auto r = dgtest::run_program("dg-sample", "--checkpoint " + s.ck + " --audio " + s.path("speech.wav") +
                                                        " --emotion Angry --seed " + std::to_string(seed) + " --out " +
                                                        s.path(out) + " --sampler ddpm --steps 3 --threads 2 --no-progress" + extra);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    return read_all(s.path(out));
  };
  const std::string a = run("a.bvh", 7, ""), b = run("b.bvh", 7, ""), c = run("c.bvh", 8, "");
  CHECK(a == b);
  CHECK(a != c);
  // The two-pass modes (one batch of 2) are deterministic too, and differ from the plain pass.
  const std::string g1 = run("g1.bvh", 7, " --guidance 2.0"), g2 = run("g2.bvh", 7, " --guidance 2.0");
  CHECK(g1 == g2);
  CHECK(g1 != a);
  const std::string s1 = run("s1.bvh", 7, " --guidance 2.0 --guide-against style");
  CHECK(s1 == run("s2.bvh", 7, " --guidance 2.0 --guide-against style"));
  CHECK(s1 != g1);  // the seed stays in the masked condition
  CHECK(run("w.bvh", 7, " --smooth-window 7") != a);
  const std::string m1 = run("m1.bvh", 7, " --emotion2 Relaxed --mix 0.3 --intensity 1.5");
  CHECK(m1 == run("m2.bvh", 7, " --emotion2 Relaxed --mix 0.3 --intensity 1.5"));
  CHECK(m1 != a);
}

TEST_CASE("dg-sample: bad inputs give clear errors and leave no output", "[dg-sample]") {
  const Setup s("sample_errors");
  dgtest::write_speech(s.path("speech.wav"), 2.0);
  { std::ofstream(s.path("broken.wav")) << "this is not a sound file\n"; }
  { std::ofstream(s.path("words.tsv")) << "0.1 0.5 hello\n1.2 3.4 world\n"; }  // 3.4 s > 2 s of speech
  dgtest::write_sampling_checkpoint(s.path("nostats.h5"), false);
  const std::string out = s.path("out.bvh");
  auto run = [&](const std::string& args) {
    return dgtest::run_program("dg-sample", kFast + " " + args + " --out " + out);
  };
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"--checkpoint " + s.ck + " --audio " + s.path("broken.wav") + " --emotion Happy", "broken.wav"},
      {"--checkpoint " + s.ck + " --audio " + s.path("missing.wav") + " --emotion Happy", "missing.wav: no such speech file"},
      {"--checkpoint " + s.ck + " --audio " + s.path("speech.wav") + " --emotion Joyful",
       "unknown emotion 'Joyful'; " + s.ck + " knows: Happy, Sad, Neutral, Old, Angry, Relaxed"},
      {"--checkpoint " + s.path("nostats.h5") + " --audio " + s.path("speech.wav") + " --emotion Happy",
       "no motion normalisation statistics"},
      {"--checkpoint " + s.ck + " --audio " + s.path("speech.wav") + " --words " + s.path("words.tsv") + " --emotion Happy",
       "the word 'world' ends at 3.4 s, beyond the 2 s of speech"},
      {"--checkpoint " + s.ck + " --audio " + s.path("speech.wav"), "--emotion is required"},
      {"--checkpoint " + s.ck + " --audio " + s.path("speech.wav") + " --emotion Happy --sampler plms", "--sampler must be ddim or ddpm"},
      {"--checkpoint " + s.ck + " --audio " + s.path("speech.wav") + " --emotion Happy --emotion2 Sad --guidance 2",
       "two different second passes"},
  };
  for (const Case& c : cases) {
    INFO(c.args);
    const auto r = run(c.args);
    INFO(r.output);
    CHECK(r.exit_code != 0);
    CHECK(r.output.find(c.message) != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
  // A failing run leaves an existing output untouched (outputs are written atomically).
  { std::ofstream(out) << "previous"; }
  CHECK(run(cases[2].args).exit_code != 0);
  CHECK(read_all(out) == "previous");
  for (const auto& e : fs::directory_iterator(s.dir)) CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
}

TEST_CASE("dg-sample: words within the speech are accepted by a model without text", "[dg-sample]") {
  const Setup s("sample_words");
  dgtest::write_speech(s.path("speech.wav"), 2.0);
  { std::ofstream(s.path("words.tsv")) << "0.1 0.5 hello\n0.6 1.9 world\n"; }
  const auto r = dgtest::run_program("dg-sample", "--checkpoint " + s.ck + " --audio " + s.path("speech.wav") +
                                                      " --words " + s.path("words.tsv") + " --emotion Old --out " +
                                                      s.path("o.bvh") + kFast);
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("has no text input") != std::string::npos);
}

TEST_CASE("dg-sample: a text model takes the words through word vectors", "[dg-sample]") {
  const Setup s("sample_text");
  dgtest::write_sampling_checkpoint(s.path("text.h5"), true, 5, 4);
  dgtest::write_speech(s.path("speech.wav"), 3.0);
  { std::ofstream(s.path("words.tsv")) << "0.1 0.5 hello\n0.6 2.9 world\n"; }
  { std::ofstream(s.path("vectors.vec")) << "2 4\nhello 1 0 0.5 0\nworld 0 -1 0 2\n"; }
  const std::string base = "--checkpoint " + s.path("text.h5") + " --audio " + s.path("speech.wav") +
                           " --emotion Happy --seed 3" + kFast;
  auto run = [&](const std::string& extra, const std::string& out) {
    const auto r = dgtest::run_program("dg-sample", base + extra + " --out " + s.path(out));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    return read_all(s.path(out));
  };
  const std::string with = run(" --words " + s.path("words.tsv") + " --word-vectors " + s.path("vectors.vec"), "w.bvh");
  const std::string without = run("", "n.bvh");  // wordless speech: zero vectors
  CHECK(with != without);  // the words reach the model
  const auto r = dgtest::run_program("dg-sample", base + " --words " + s.path("words.tsv") + " --out " + s.path("x.bvh"));
  CHECK(r.exit_code != 0);
  CHECK(r.output.find("give --word-vectors") != std::string::npos);
}

TEST_CASE("dg-sample: precomputed speech features (.npy) in place of a sound file", "[dg-sample]") {
  const Setup s("sample_npy");
  const int64_t rows = 130;  // 6.5 s at 20 fps, the rate `dg-prepare audio` writes
  std::vector<double> v(rows * 81);
  for (size_t i = 0; i < v.size(); ++i) v[i] = 0.1 * std::sin(0.01 * double(i));
  dg::write_npy(s.path("speech.npy"), dg::Shape{rows, 81}, v);
  auto r = dgtest::run_program("dg-sample", "--checkpoint " + s.ck + " --audio " + s.path("speech.npy") +
                                                " --emotion Neutral --out " + s.path("o.bvh") + kFast);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(dg::read_bvh(s.path("o.bvh")).frames == 3 * rows);
  // Given at 50 fps (--audio-fps), the same rows are 2.6 s.
  r = dgtest::run_program("dg-sample", "--checkpoint " + s.ck + " --audio " + s.path("speech.npy") + " --audio-fps 50" +
                                           " --emotion Neutral --out " + s.path("p.bvh") + kFast);
  REQUIRE(r.exit_code == 0);
  CHECK(dg::read_bvh(s.path("p.bvh")).frames == 156);
  // Features of the wrong width are rejected, naming the file.
  dg::write_npy(s.path("wide.npy"), dg::Shape{10, 1024}, std::vector<double>(10 * 1024, 0.0));
  r = dgtest::run_program("dg-sample", "--checkpoint " + s.ck + " --audio " + s.path("wide.npy") +
                                           " --emotion Neutral --out " + s.path("q.bvh") + kFast);
  CHECK(r.exit_code != 0);
  CHECK(r.output.find("wide.npy: speech features are 1024-d, but " + s.ck + " takes 81-d input") != std::string::npos);
}

TEST_CASE("dg-sample batch: a CSV of jobs with one model load", "[dg-sample]") {
  const Setup s("sample_batch");
  dgtest::write_speech(s.path("a.wav"), 1.0);
  dgtest::write_speech(s.path("b.wav"), 4.6);
  {
    std::ofstream csv(s.path("jobs.csv"));
    csv << "# jobs for the test\n"
        << "audio,emotion,out,seed,emotion2,mix\n"
        << "a.wav,Happy,a.bvh,1,,\n"
        << "\"b.wav\",Neutral,b.bvh,,Sad,0.7\n"
        << "missing.wav,Happy,c.bvh,2,,\n";
  }
  // Every row is checked before the first job runs: a bad row stops the batch before any work.
  const auto refused = dgtest::run_program("dg-sample", "batch " + s.path("jobs.csv") + " --checkpoint " + s.ck + kFast);
  INFO(refused.output);
  CHECK(refused.exit_code == 1);
  CHECK_FALSE(fs::exists(s.path("a.bvh")));
  CHECK(refused.output.find("1 of 3 jobs cannot run; nothing was sampled") != std::string::npos);
  CHECK(refused.output.find("jobs.csv:5: " + s.path("missing.wav") + ": no such speech file") != std::string::npos);
  dgtest::write_speech(s.path("missing.wav"), 0.5);
  const auto r = dgtest::run_program("dg-sample", "batch " + s.path("jobs.csv") + " --checkpoint " + s.ck + kFast);
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(dg::read_bvh(s.path("a.bvh")).frames == 60);
  CHECK(dg::read_bvh(s.path("b.bvh")).frames == 276);
  CHECK(dg::read_bvh(s.path("c.bvh")).frames == 30);
  CHECK(r.output.find("3 of 3 jobs done") != std::string::npos);

  // Malformed lists are rejected before any work, naming the line.
  { std::ofstream(s.path("bad.csv")) << "audio,emotion,out,colour\n"; }
  auto bad = dgtest::run_program("dg-sample", "batch " + s.path("bad.csv") + " --checkpoint " + s.ck);
  CHECK(bad.exit_code != 0);
  CHECK(bad.output.find("bad.csv:1: unknown column 'colour'") != std::string::npos);
  { std::ofstream(s.path("bad2.csv")) << "audio,emotion,out,emotion2,mix\na.wav,Happy,x.bvh,Sad,lots\n"; }
  bad = dgtest::run_program("dg-sample", "batch " + s.path("bad2.csv") + " --checkpoint " + s.ck);
  CHECK(bad.output.find("bad2.csv:2: column 'mix' must be a number, got 'lots'") != std::string::npos);
}

TEST_CASE("dg-sample: outputs and options are checked before the first step", "[dg-sample]") {
  const Setup s("sample_preflight");
  dgtest::write_speech(s.path("speech.wav"), 1.0);
  const std::string base = "--checkpoint " + s.ck + " --audio " + s.path("speech.wav") + " --emotion Happy" + kFast;
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {" --out " + s.path("missing_dir/x.bvh"), "missing_dir does not exist"},
      {" --out " + s.path("x.txt"), "--out " + s.path("x.txt") + ": the file name must end in .bvh"},
      {" --out " + s.path("x.bvh") + " --features-out " + s.path("nowhere/f.npy"), "nowhere does not exist"},
      {" --out " + s.path("x.bvh") + " --features-out " + s.path("f.json"), "must end in .npy or .csv"},
      {" --out " + s.path("x.bvh") + " --emotion2 Joyful", "unknown emotion 'Joyful'"},
      {" --out " + s.path("x.bvh") + " --words " + s.path("absent.TextGrid"), "absent.TextGrid: no such word-timing file"},
  };
  for (const Case& c : cases) {
    INFO(c.args);
    const auto r = dgtest::run_program("dg-sample", base + c.args);
    INFO(r.output);
    CHECK(r.exit_code == 1);
    CHECK(r.output.find(c.message) != std::string::npos);
    CHECK(r.output.find("clip 1/") == std::string::npos);  // no sampling step ran
    CHECK_FALSE(fs::exists(s.path("x.bvh")));
  }
}

TEST_CASE("dg-sample: --features-out .csv writes CSV, .npy writes NPY, the same values", "[dg-sample]") {
  const Setup s("sample_features_out");
  dgtest::write_speech(s.path("speech.wav"), 1.0);
  const std::string base = "--checkpoint " + s.ck + " --audio " + s.path("speech.wav") + " --emotion Happy --seed 4" + kFast;
  REQUIRE(dgtest::run_program("dg-sample", base + " --out " + s.path("a.bvh") + " --features-out " + s.path("f.csv")).exit_code == 0);
  REQUIRE(dgtest::run_program("dg-sample", base + " --out " + s.path("b.bvh") + " --features-out " + s.path("f.npy")).exit_code == 0);
  const std::string csv = read_all(s.path("f.csv"));
  CHECK(csv.find("\x93NUMPY") == std::string::npos);
  const dg::CsvMatrix m = dg::read_csv_matrix(s.path("f.csv"));
  const dg::NpyArray n = dg::read_npy(s.path("f.npy"));
  REQUIRE(n.shape == dg::Shape({m.rows, m.cols}));
  CHECK(m.cols == dg::kZeggsMotionDim);
  for (size_t i = 0; i < m.values.size(); ++i) REQUIRE(m.values[i] == Approx(n.values[i]).margin(1e-6));
}

TEST_CASE("dg-sample: precomputed features default to the frame rate recorded in the checkpoint", "[dg-sample]") {
  const Setup s("sample_recorded_fps");
  dgtest::write_sampling_checkpoint(s.path("pre.h5"), true, 5, 0, [](dg::H5File& f) {
    f.set_attr("/", "audio_feature", std::string("precomputed"));
    f.set_attr("/", "dataset_config", std::string("audio_feature: {kind: precomputed, fps: 25}\n"));
  });
  dg::write_npy(s.path("speech.npy"), dg::Shape({50, 81}), std::vector<double>(50 * 81, 0.1), false);  // 2 s at 25 fps
  const std::string base = "--checkpoint " + s.path("pre.h5") + " --audio " + s.path("speech.npy") + " --emotion Sad" + kFast;
  auto r = dgtest::run_program("dg-sample", base + " --out " + s.path("a.bvh"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(dg::read_bvh(s.path("a.bvh")).frames == 120);
  r = dgtest::run_program("dg-sample", base + " --audio-fps 50 --out " + s.path("b.bvh"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(dg::read_bvh(s.path("b.bvh")).frames == 60);
  CHECK(r.output.find("note: --audio-fps 50, but the training set's speech features were at 25 fps") != std::string::npos);
  dg::write_npy(s.path("short.npy"), dg::Shape({10, 81}), std::vector<double>(10 * 81, 0.1), false);
  r = dgtest::run_program("dg-sample", "--checkpoint " + s.path("pre.h5") + " --audio " + s.path("short.npy") +
                                           " --emotion Sad --audio-fps 1000 --out " + s.path("c.bvh") + kFast);
  CHECK(r.exit_code == 1);
  CHECK(r.output.find("less than one motion frame; is --audio-fps the features' rate?") != std::string::npos);
}

TEST_CASE("dg-sample: clip 0 starts from the emotion's mean seed when the checkpoint has them", "[dg-sample]") {
  const Setup s("sample_emotion_seeds");
  dgtest::write_speech(s.path("speech.wav"), 3.0);
  const dg::DenoiserConfig cfg = dgtest::tiny_sampling_config();
  const auto with_seeds = [&](const std::string& name, dg::Shape shape, double value) {
    dgtest::write_sampling_checkpoint(s.path(name), true, 5, 0, [&](dg::H5File& f) {
      dg::Tensor seeds = dg::Tensor::zeros(shape);
      for (int64_t i = 0; i < seeds.numel(); ++i) seeds[i] = static_cast<dg::real>(value * ((i % 7) - 3));
      f.write(dg::kEmotionSeedsPath, seeds);
    });
    return s.path(name);
  };
  const dg::Shape good{cfg.style_dim(), cfg.n_seed, cfg.motion_dim};
  const std::string seeded = with_seeds("seeded.h5", good, 0.5), zero = with_seeds("zero.h5", good, 0.0);
  const auto run = [&](const std::string& ck, const std::string& extra) {
    const std::string out = s.path("o.bvh");
    const auto r = dgtest::run_program("dg-sample", "--checkpoint " + ck + " --audio " + s.path("speech.wav") +
                                                        " --emotion Sad --seed 3 --out " + out + kFast + extra);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    return read_all(out);
  };
  const std::string plain = run(s.ck, "");  // the same weights (seed 5) without emotion seeds
  CHECK(run(zero, "") == plain);            // zero seeds are the reference's zeros
  const std::string from_seed = run(seeded, "");
  CHECK(from_seed != plain);
  CHECK(run(seeded, " --first-seed zeros") == plain);
  // A table of the wrong shape is refused, naming the key.
  const std::string bad = with_seeds("bad.h5", dg::Shape{cfg.style_dim(), cfg.n_seed + 1, cfg.motion_dim}, 0.5);
  const auto r = dgtest::run_program("dg-sample", "--checkpoint " + bad + " --audio " + s.path("speech.wav") +
                                                      " --emotion Sad --out " + s.path("bad.bvh") + kFast);
  CHECK(r.exit_code != 0);
  CHECK(r.output.find("/sampling/emotion_seeds") != std::string::npos);
  CHECK_FALSE(fs::exists(s.path("bad.bvh")));
}
