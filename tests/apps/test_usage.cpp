// The conventions every program keeps: --version, --help with an example, exit code 2 for
// every usage error (unknown option, a value that does not parse — named —, a stray argument,
// an absurd --threads), and no cxxopts leftovers in the help texts.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <string>
#include <vector>

#include "run_program.hpp"

namespace {
const std::vector<std::string> kPrograms = {"dg-prepare", "dg-train", "dg-sample", "dg-forward", "dg-demo"};
const std::vector<std::string> kCommands = {
    "dg-prepare", "dg-prepare features", "dg-prepare bvh", "dg-prepare audio", "dg-prepare words", "dg-train",
    "dg-sample", "dg-sample batch", "dg-forward", "dg-demo", "dg-render", "dg-import dsg", "dg-import deepgesture",
    "dg-eval", "dg-eval fgd", "dg-eval learning", "dg-eval sample-and-score", "dg-eval train-encoder",
    "dg-bench gemm", "dg-bench model", "dg-bench audio", "dg-bench motion", "dg-bench render", "dg-bench sample",
    "dg-bench train", "dg-bench transcribe", "dg-bench wavlm"};
}  // namespace

TEST_CASE("every program prints its version and exits 0", "[usage]") {
  for (const std::string& p : kPrograms) {
    INFO(p);
    const auto r = dgtest::run_program(p, "--version");
    CHECK(r.exit_code == 0);
    CHECK(r.output == p + " " + DG_VERSION_STRING + "\n");
  }
}

TEST_CASE("every command's --help has an example and no option-parser leftovers", "[usage]") {
  for (const std::string& c : kCommands) {
    INFO(c);
    const size_t space = c.find(' ');
    const std::string program = c.substr(0, space), sub = space == std::string::npos ? "" : c.substr(space + 1);
    const auto r = dgtest::run_program(program, sub + " --help");
    INFO(r.output);
    CHECK(r.exit_code == 0);
    CHECK(r.output.find("example") != std::string::npos);
    CHECK(r.output.find("  " + c + " ") != std::string::npos);  // an example command line
    CHECK(r.output.find("(=)") == std::string::npos);
    CHECK(r.output.find("(default: \"\")") == std::string::npos);
    CHECK(r.output.find("SPEC") == std::string::npos);
    CHECK(r.output.find("--version") != std::string::npos);
  }
  const auto train = dgtest::run_program("dg-train", "--help");
  CHECK(train.output.find("--print-config") != std::string::npos);
  CHECK(train.output.find("docs/configuration.md") != std::string::npos);
  const auto batch = dgtest::run_program("dg-sample", "batch --help");
  for (const char* column : {"audio", "emotion", "out", "words", "emotion2", "mix", "intensity", "seed", "features_out"})
    CHECK(batch.output.find(std::string("  ") + column + " ") != std::string::npos);
  CHECK(batch.output.find("relative to the CSV's folder") != std::string::npos);
  const auto sample = dgtest::run_program("dg-sample", "--help");
  const size_t fps = sample.output.find("--audio-fps");
  REQUIRE(fps != std::string::npos);
  CHECK(sample.output.find("(default: 0)", fps) == std::string::npos);  // one default, described in words
}

TEST_CASE("usage errors exit 2 and name the option or the argument", "[usage]") {
  struct Case {
    std::string program, args, message;
  };
  const std::vector<Case> cases = {
      {"dg-train", "a.yaml b.yaml", "unexpected argument 'b.yaml'"},
      {"dg-train", "-c a.yaml b.yaml", "unexpected argument 'b.yaml'"},
      {"dg-train", "a.yaml --threads abc", "--threads: 'abc' is not a valid value"},
      {"dg-train", "a.yaml --threads=abc", "--threads: 'abc' is not a valid value"},
      {"dg-train", "a.yaml --threads 100000", "use at most"},
      {"dg-train", "a.yaml --resume --overwrite", "exclude each other"},
      {"dg-train", "a.yaml --no-such-option", "no-such-option"},
      {"dg-sample", "--checkpoint c.h5 --audio a.wav --emotion Happy --out o.bvh stray.wav", "unexpected argument 'stray.wav'"},
      {"dg-sample", "--checkpoint c.h5 --audio a.wav --emotion Happy --out o.bvh --steps x", "--steps: 'x' is not a valid value"},
      {"dg-sample", "--checkpoint c.h5 --audio a.wav --emotion Happy --out o.bvh --seed -3x", "--seed: '-3x' is not a valid value"},
      {"dg-sample", "--checkpoint c.h5 --audio a.wav --emotion Happy --out o.bvh --mix 0.3", "--mix needs --emotion2"},
      {"dg-sample", "--checkpoint c.h5 --audio a.wav --emotion Happy --emotion2 Sad --mix 1.5 --out o.bvh", "--mix must be in [0, 1]"},
      {"dg-sample", "--checkpoint c.h5 --audio a.npy --emotion Happy --out o.bvh --audio-fps 1e9", "--audio-fps must be in (0, 1000]"},
      {"dg-sample", "--checkpoint c.h5 --audio a.wav --emotion Happy --out o.bvh --threads 100000", "--threads 100000"},
      {"dg-sample", "batch jobs.csv --checkpoint c.h5 --intensity 2", "intensity"},
      {"dg-sample", "--checkpoint c.h5 --audio a.wav --emotion Happy --out o.bvh --first-seed mean", "--first-seed must be emotion or zeros"},
      {"dg-sample", "--checkpoint c.h5 --audio a.wav --emotion Happy --out o.bvh --guide-against seed", "--guide-against must be style+seed, style or silence"},
      {"dg-sample", "--checkpoint c.h5 --audio a.wav --emotion Happy --out o.bvh --smooth-window 8", "--smooth-window must be an odd number"},
      {"dg-sample", "--checkpoint c.h5 --audio a.wav --emotion Happy --out o.bvh --smooth-window 5 --smooth-order 5", "--smooth-order must be in [0, 4]"},
      {"dg-forward", "--init x.h5 stray", "unexpected argument 'stray'"},
      {"dg-forward", "--init x.h5 --seed abc", "--seed: 'abc' is not a valid value"},
      {"dg-prepare", "takes -o x.h5 --styles ''", "--styles '' lists no style"},
      {"dg-prepare", "takes -o x.h5 --window 0", "--window must be at least 2"},
      {"dg-prepare", "takes -o x.h5 --stride 0", "--stride must be at least 1"},
      {"dg-prepare", "takes -o x.h5 --fps 0", "--fps must be in (0, 1000]"},
      {"dg-prepare", "takes -o x.h5 --fps abc", "--fps: 'abc' is not a valid value"},
      {"dg-prepare", "takes more -o x.h5", "unexpected argument 'more'"},
      {"dg-prepare", "--synthetic s --train-takes 0", "--train-takes must be >= 1"},
      {"dg-prepare", "bvh f.npy --fps 0 -o x.bvh", "--fps must be in (0, 1000]"},
      {"dg-prepare", "features c.bvh --fps x -o x.npy", "--fps: 'x' is not a valid value"},
      {"dg-demo", "--steps many", "--steps: 'many' is not a valid value"},
  };
  for (const Case& c : cases) {
    INFO(c.program << " " << c.args);
    const auto r = dgtest::run_program(c.program, c.args);
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(c.message) != std::string::npos);
    CHECK(r.output.find("usage error") != std::string::npos);
  }
}

TEST_CASE("the programs' OpenMP threads sleep while they wait, unless the user sets OMP_WAIT_POLICY", "[usage]") {
  // libgomp prints its settings with OMP_DISPLAY_ENV=verbose; spin count 0 = passive waiting.
  const auto settings = [](const std::string& env) {
    const std::string cmd = "env -u OMP_WAIT_POLICY " + env + " OMP_DISPLAY_ENV=verbose " + std::string(DG_BINARY_DIR) +
                            "/dg-demo --version 2>&1";
    std::string out;
    FILE* p = popen(cmd.c_str(), "r");
    REQUIRE(p);
    char buf[4096];
    for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
    pclose(p);
    return out;
  };
  const std::string by_default = settings("");
  INFO(by_default);
  CHECK(by_default.find("GOMP_SPINCOUNT = '0'") != std::string::npos);
  CHECK(by_default.find("dg-demo " + std::string(DG_VERSION_STRING)) != std::string::npos);
  const std::string active = settings("OMP_WAIT_POLICY=ACTIVE");
  INFO(active);
  CHECK(active.find("OMP_WAIT_POLICY = 'ACTIVE'") != std::string::npos);
}

TEST_CASE("the README and docs/ document the formats without citing the unpublished spec", "[usage]") {
  namespace fs = std::filesystem;
  std::vector<fs::path> files = {fs::path(DG_SOURCE_DIR) / "README.md"};
  for (const char* doc : {"dataset.md", "checkpoint.md", "features.md", "configuration.md"}) {
    INFO(doc);
    REQUIRE(fs::exists(fs::path(DG_SOURCE_DIR) / "docs" / doc));
    files.push_back(fs::path(DG_SOURCE_DIR) / "docs" / doc);
  }
  for (const fs::path& f : files) {
    INFO(f);
    std::ifstream in(f);
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    CHECK(text.find("SPEC \xc2\xa7") == std::string::npos);
    CHECK(text.find("SPEC.md") == std::string::npos);
  }
}
