// dg-eval (default subcommand): score a folder of generated motions against a folder of real
// ones, matched by name (docs/eval.md).
//   dg-eval --real data/valid --generated runs/samples [--audio data/valid] [--checkpoint ck.h5] --json score.json
#include <cstdio>
#include <cxxopts.hpp>
#include <filesystem>
#include <map>

#include "cli.hpp"
#include "data/norm_stats.hpp"
#include "data/speech_input.hpp"
#include "feature_sets.hpp"
#include "gesture_encoder.hpp"
#include "score_output.hpp"
#include "tensor/error.hpp"
#include "tensor/atomic_file.hpp"

namespace {
using namespace dg;
namespace fs = std::filesystem;

std::string stem_of(const std::string& path) { return fs::path(path).stem().string(); }

// The n-th '_'-separated token of a name ("001_Happy_0_x_1_0", 1 -> "Happy"); "" if n < 0.
std::string token_of(const std::string& name, int n) {
  if (n < 0) return "";
  size_t start = 0;
  for (int i = 0; i < n; ++i) {
    start = name.find('_', start);
    if (start == std::string::npos) return "";
    ++start;
  }
  return name.substr(start, name.find('_', start) - start);
}

ScoredMotion score_file(const std::string& path, const std::string& name, const std::vector<double>& onsets,
                        const ScoreOptions& o) {
  if (fs::path(path).extension() == ".bvh") return score_bvh(read_bvh(path), name, onsets, o);
  return score_features(read_feature_set(path), name, o);
}

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-eval", "score generated motion files against real ones, matched by name");
  opts.add_options()
    ("real", "folder of real motions (.bvh, or .npy raw 1141-d features at 20 fps)", cxxopts::value<std::string>())
    ("generated", "folder of generated motions; NAME.bvh or NAME.<tag>.bvh match the real NAME.bvh",
     cxxopts::value<std::string>())
    ("audio", "folder with NAME.wav for each real NAME (beat consistency)", cxxopts::value<std::string>()->default_value(""))
    ("stats", "normalise the features for MSE and FGD with these statistics (dataset, checkpoint or folder)",
     cxxopts::value<std::string>()->default_value(""))
    ("checkpoint", "take the statistics from this checkpoint (as --stats)", cxxopts::value<std::string>()->default_value(""))
    ("emotion-token", "the emotion is this '_'-separated token of the real file names (ZeroEGGS: 1); -1 = none",
     cxxopts::value<int>()->default_value("-1"))
    ("encoder", "also FGD in this gesture autoencoder's embedding (dg-eval train-encoder)",
     cxxopts::value<std::string>()->default_value(""))
    ("json", "also write the figures as JSON", cxxopts::value<std::string>()->default_value(""));
  const auto args = cli::parse(
      opts, argc, argv,
      {"--real DIR --generated DIR [options]",
       {"dg-eval --real data/synthetic/takes/valid --generated runs/quickstart/samples \\\n"
        "    --audio data/synthetic/takes/valid --checkpoint runs/quickstart/ckpt-000800.h5 --json score.json"},
       "Other commands: dg-eval fgd | learning | sample-and-score | train-encoder (dg-eval <command> --help)"});
  DG_CHECK(args.count("real") && args.count("generated"), "give --real DIR and --generated DIR (or a command; see --help)");
  std::string stats_path = args["stats"].as<std::string>();
  const std::string ck = args["checkpoint"].as<std::string>();
  DG_CHECK(stats_path.empty() || ck.empty(), "give --stats or --checkpoint, not both");
  if (!ck.empty()) stats_path = ck;
  NormStats stats;
  ScoreOptions o;
  if (!stats_path.empty()) {
    DG_CHECK(fs::exists(stats_path), stats_path, ": no such file or folder");
    stats = load_norm_stats(stats_path);
    o.stats = &stats;
  }
  GestureEncoderFile encoder;
  if (!args["encoder"].as<std::string>().empty()) {
    encoder = load_gesture_encoder(args["encoder"].as<std::string>());
    o.embed = [&](const FeatureMatrix& raw) { return embed_motion(encoder, raw); };
  }
  const std::string audio = args["audio"].as<std::string>();
  DG_CHECK(audio.empty() || fs::is_directory(audio), "--audio ", audio, ": no such folder");
  const int token = args["emotion-token"].as<int>();

  std::vector<ScoredMotion> real, gen;
  std::vector<std::string> names;
  std::map<std::string, std::vector<double>> onsets;
  for (const std::string& f : motion_files(args["real"].as<std::string>())) {
    const std::string name = stem_of(f);
    if (!audio.empty()) {
      const std::string wav = (fs::path(audio) / (name + ".wav")).string();
      DG_CHECK(fs::exists(wav), wav, ": no speech for the real motion ", f, " (--audio)");
      const Audio a = prepare_speech(wav);
      onsets[name] = speech_onsets(a.samples, a.rate);
    }
    real.push_back(score_file(f, name, onsets[name], o));
    real.back().emotion = token_of(name, token);
    names.push_back(name);
  }
  for (const std::string& f : motion_files(args["generated"].as<std::string>())) {
    const std::string name = match_real_name(stem_of(f), names);
    DG_CHECK(!name.empty(), f, ": no real motion of this name in ", args["real"].as<std::string>());
    gen.push_back(score_file(f, name, onsets[name], o));
  }
  const ScoreReport r = score_sets(real, gen, o);
  const std::string json = args["json"].as<std::string>();
  if (!json.empty()) write_file_atomically(json, score_json(r));
  std::fputs(format_score(r).c_str(), stdout);
  return 0;
}

cli::Register reg("", "score --generated DIR against --real DIR (default)", run);
}  // namespace
