// The dg-eval programs end to end: fgd on .npy sets, the folder comparison and sample-and-score,
// with their error cases (nothing written on error).
#include <stdlib.h>

#include <catch2/catch.hpp>
#include <filesystem>

#include "../apps/run_program.hpp"
#include "eval/frechet.hpp"
#include "learning_fixture.hpp"
#include "tensor/npy.hpp"

namespace fs = std::filesystem;

namespace {

// The value of "key=" in a program's output (NaN when absent).
double value_of(const std::string& output, const std::string& key) {
  const std::string k = "\n" + key + "=";
  const std::string text = "\n" + output;
  const size_t at = text.find(k);
  if (at == std::string::npos) return std::nan("");
  return std::stod(text.substr(at + k.size()));
}

void save(const std::string& path, const dg::FeatureMatrix& x) {
  std::vector<double> v(x.data(), x.data() + x.size());
  dg::write_npy(path, dg::Shape{x.rows(), x.cols()}, v);
}

}  // namespace

TEST_CASE("dg-eval fgd: the value of frechet_distance, and errors for 1-sample sets, width mismatches and missing files",
          "[eval]") {
  const std::string dir = dgtest::scratch_dir("eval_fgd_cli");
  dg::FeatureMatrix a(5, 2), b(4, 2);
  a << 0, 0, 1, 0, 0, 1, 1, 1, 0.5, 0.2;
  b << 2, 2, 3, 2, 2, 4, 3.5, 3;
  save(dir + "/a.npy", a);
  save(dir + "/b.npy", b);
  save(dir + "/one.npy", a.topRows(1));
  save(dir + "/wide.npy", dg::FeatureMatrix::Ones(4, 3));
  const auto ok = dgtest::run_program("dg-eval", "fgd " + dir + "/a.npy " + dir + "/b.npy --json " + dir + "/f.json");
  INFO(ok.output);
  REQUIRE(ok.exit_code == 0);
  // float32 on disk: compare with the value of the stored numbers.
  const dg::FeatureMatrix a32 = a.cast<float>().cast<double>(), b32 = b.cast<float>().cast<double>();
  CHECK(value_of(ok.output, "fgd") == Approx(dg::frechet_distance(a32, b32)).epsilon(1e-7));
  CHECK_THAT(dgtest::read_text(dir + "/f.json"), Catch::StartsWith("{\"fgd\": "));

  fs::remove(dir + "/f.json");
  const auto one = dgtest::run_program("dg-eval", "fgd " + dir + "/a.npy " + dir + "/one.npy --json " + dir + "/f.json");
  CHECK(one.exit_code != 0);
  CHECK_THAT(one.output, Catch::Contains("one.npy") && Catch::Contains("at least 2"));
  const auto wide = dgtest::run_program("dg-eval", "fgd " + dir + "/a.npy " + dir + "/wide.npy --json " + dir + "/f.json");
  CHECK(wide.exit_code != 0);
  CHECK_THAT(wide.output, Catch::Contains("wide.npy") && Catch::Contains("3-d"));
  const auto missing = dgtest::run_program("dg-eval", "fgd " + dir + "/a.npy " + dir + "/nope.npy");
  CHECK(missing.exit_code != 0);
  CHECK_THAT(missing.output, Catch::Contains("nope.npy"));
  const auto args = dgtest::run_program("dg-eval", "fgd " + dir + "/a.npy");
  CHECK(args.exit_code != 0);
  CHECK(!fs::exists(dir + "/f.json"));
}

TEST_CASE("dg-eval --real/--generated: copies of the real takes score as identical, unmatched names are errors",
          "[eval]") {
  const dgtest::LearningInputs& in = dgtest::learning_inputs();
  const std::string real = in.dir + "/takes/valid", gen = in.dir + "/generated_copies";
  fs::remove_all(gen);
  fs::create_directories(gen);
  int n = 0;
  for (const auto& e : fs::directory_iterator(real))
    if (e.path().extension() == ".bvh") {
      // Each take twice: as NAME.bvh and as another seed NAME.b.bvh.
      fs::copy_file(e.path(), gen + "/" + e.path().filename().string());
      fs::copy_file(e.path(), gen + "/" + e.path().stem().string() + ".b.bvh");
      ++n;
    }
  REQUIRE(n == 6);
  const std::string json = in.dir + "/score.json";
  fs::remove(json);
  const auto r = dgtest::run_program("dg-eval", "--real " + real + " --generated " + gen + " --audio " + real +
                                                    " --stats " + in.dataset + " --emotion-token 1 --json " + json);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(value_of(r.output, "mse") == 0);
  CHECK(value_of(r.output, "mse.Happy") == 0);
  CHECK(value_of(r.output, "diversity") == 0);
  CHECK(value_of(r.output, "diversity_speeches") == 6);
  CHECK(value_of(r.output, "generated") == 12);
  // The same frames twice: only the covariances' n − 1 differs.
  CHECK(value_of(r.output, "fgd_features") < 1e-3);
  CHECK(value_of(r.output, "fgd_rotations") < 1e-3);
  for (const char* g : {"root", "spine", "head", "arms", "hands"}) {
    INFO(g);
    CHECK(value_of(r.output, std::string("hellinger.") + g) == Approx(0).margin(1e-6));
    CHECK(value_of(r.output, std::string("speed.") + g + ".generated") ==
          Approx(value_of(r.output, std::string("speed.") + g + ".real")));
  }
  CHECK(value_of(r.output, "speed.hands.real") > 5);
  const double bc = value_of(r.output, "beat_consistency.real");
  CHECK(bc > 0);
  CHECK(bc <= 1);
  CHECK(value_of(r.output, "beat_consistency.generated") == Approx(bc));
  CHECK_THAT(r.output, Catch::Contains("features_space=normalised"));
  CHECK_THAT(dgtest::read_text(json), Catch::Contains("\"mse\": 0"));

  // A generated file of no real name; an empty folder; a missing speech file. No JSON.
  fs::remove(json);
  fs::copy_file(real + "/" + fs::directory_iterator(real)->path().filename().string(), gen + "/stranger.bvh",
                fs::copy_options::overwrite_existing);
  const auto stray = dgtest::run_program("dg-eval", "--real " + real + " --generated " + gen + " --json " + json);
  CHECK(stray.exit_code != 0);
  CHECK_THAT(stray.output, Catch::Contains("stranger.bvh"));
  fs::create_directories(in.dir + "/empty");
  const auto empty = dgtest::run_program("dg-eval", "--real " + real + " --generated " + in.dir + "/empty");
  CHECK(empty.exit_code != 0);
  CHECK_THAT(empty.output, Catch::Contains("empty") && Catch::Contains("no .bvh"));
  const auto no_audio = dgtest::run_program("dg-eval", "--real " + real + " --generated " + real + " --audio " + in.dir +
                                                           "/empty --json " + json);
  CHECK(no_audio.exit_code != 0);
  CHECK_THAT(no_audio.output, Catch::Contains(".wav"));
  CHECK(!fs::exists(json));
}

TEST_CASE("dg-eval sample-and-score: samples with two seeds, scores in the normalised space", "[eval]") {
  const dgtest::LearningInputs& in = dgtest::learning_inputs();
  const std::string out = in.dir + "/sample_and_score";
  fs::remove_all(out);
  const auto r = dgtest::run_program("dg-eval", "sample-and-score --checkpoint " + in.checkpoint + " --dataset " +
                                                    in.dataset + " --sampler ddim --steps 2 --seeds 2 --max-clips 2 "
                                                    "--no-progress --out-dir " + out);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(value_of(r.output, "real") == 2);
  CHECK(value_of(r.output, "generated") == 4);
  CHECK(value_of(r.output, "mse") > 0);
  CHECK(value_of(r.output, "diversity") > 0);  // two seeds differ
  CHECK(value_of(r.output, "fgd_features") > 0);
  CHECK(std::isfinite(value_of(r.output, "fgd_rotations")));
  CHECK(std::isfinite(value_of(r.output, "beat_consistency.real")));
  CHECK_THAT(r.output, Catch::Contains("features_space=normalised"));
  int bvhs = 0;
  for (const auto& e : fs::directory_iterator(out)) bvhs += e.path().extension() == ".bvh";
  CHECK(bvhs == 4);
}

TEST_CASE("dg-eval train-encoder: the reconstruction loss falls, its embedding is an FGD space, bad files are errors",
          "[eval]") {
  const dgtest::LearningInputs& in = dgtest::learning_inputs();
  const std::string enc = in.dir + "/encoder.h5";
  fs::remove(enc);
  const auto t = dgtest::run_program("dg-eval", "train-encoder --dataset " + in.dataset + " -o " + enc +
                                                    " --steps 40 --batch 8 --checkpoint-every 20");
  INFO(t.output);
  REQUIRE(t.exit_code == 0);
  // "loss FIRST -> LAST; wrote ..."
  const size_t at = t.output.rfind("loss ");
  REQUIRE(at != std::string::npos);
  const double first = std::stod(t.output.substr(at + 5));
  const double last = std::stod(t.output.substr(t.output.find("-> ", at) + 3));
  CHECK(last < 0.8 * first);
  CHECK_THAT(t.output, Catch::Contains("validation loss"));
  REQUIRE(fs::exists(enc));

  // Real takes against copies of themselves: the embeddings agree.
  const std::string real = in.dir + "/takes/valid";
  const auto r = dgtest::run_program("dg-eval", "--real " + real + " --generated " + real + " --encoder " + enc);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(value_of(r.output, "fgd_encoder") == Approx(0).margin(1e-6));
  const auto bad = dgtest::run_program("dg-eval", "--real " + real + " --generated " + real + " --encoder " + in.dataset);
  CHECK(bad.exit_code != 0);
  CHECK_THAT(bad.output, Catch::Contains("not a gesture encoder"));
  const auto no_data = dgtest::run_program("dg-eval", "train-encoder --dataset " + in.dir + "/nope.h5 -o " + in.dir + "/e2.h5");
  CHECK(no_data.exit_code != 0);
  CHECK_THAT(no_data.output, Catch::Contains("nope.h5"));
  CHECK(!fs::exists(in.dir + "/e2.h5"));
}
