// dg-prepare (default subcommand): build the one-file HDF5 training dataset.
//
//   dg-prepare DIR -o data.h5                 trimmed takes: <stem>.bvh + <stem>.wav [+ transcript]
//   dg-prepare --zeggs-release DIR -o data.h5 the raw ZeroEGGS release (original/ + info.csv)
//   dg-prepare --synthetic DIR [-o data.h5]   write a synthetic dataset (and build it with -o)
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cxxopts.hpp>
#include <cstdio>
#include <ctime>
#include <sstream>

#include "cli.hpp"
#include "data/dataset_builder.hpp"
#include "synthetic.hpp"
#include "tensor/error.hpp"
#include "tensor/threads.hpp"
#include "transcript_flags.hpp"
#include "words.hpp"

namespace {

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

// A one-line bar on a terminal, nothing otherwise (logs stay clean).
void draw_progress(size_t done, size_t total, const std::string& clip) {
  static const bool tty = isatty(fileno(stderr));
  if (!tty) return;
  const int width = 30, filled = static_cast<int>(width * done / std::max<size_t>(total, 1));
  std::fprintf(stderr, "\r[%s%s] %zu/%zu %-40.40s", std::string(filled, '#').c_str(),
               std::string(width - filled, '.').c_str(), done, total, clip.c_str());
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

std::string config_yaml(const cxxopts::ParseResult& args, const dg::DatasetBuildOptions& o, const std::string& input,
                        const std::string& mode) {
  YAML::Emitter y;
  y << YAML::BeginMap;
  y << YAML::Key << "input" << YAML::Value << input << YAML::Key << "mode" << YAML::Value << mode;
  y << YAML::Key << "fps" << YAML::Value << o.clip.fps;
  y << YAML::Key << "window" << YAML::Value << o.windows.window << YAML::Key << "stride" << YAML::Value
    << o.windows.stride;
  y << YAML::Key << "styles" << YAML::Value << YAML::Flow << o.styles.styles;
  y << YAML::Key << "style_token" << YAML::Value << o.styles.token;
  y << YAML::Key << "style_aliases" << YAML::Value << YAML::Flow << o.styles.aliases;
  // A level in LUFS, or "off".
  auto lufs = [&](bool on, double value) {
    if (on) y << value;
    else y << "off";
  };
  y << YAML::Key << "speech" << YAML::Value << YAML::BeginMap << YAML::Key << "rate" << YAML::Value
    << o.clip.speech.rate << YAML::Key << "static_gain_lufs" << YAML::Value;
  lufs(o.clip.speech.normalise_loudness, o.clip.speech.target_lufs);
  y << YAML::EndMap;
  if (o.clip.precomputed_dir.empty()) {
    y << YAML::Key << "audio_feature" << YAML::Value << YAML::BeginMap << YAML::Key << "kind" << YAML::Value
      << "zeggs-logmel81" << YAML::Key << "zeggs_loudnorm_lufs" << YAML::Value;
    lufs(o.clip.builtin.loudness_normalise, o.clip.builtin.loudness_lufs);
    y << YAML::EndMap;
  } else {
    y << YAML::Key << "audio_feature" << YAML::Value << YAML::BeginMap << YAML::Key << "kind" << YAML::Value
      << "precomputed" << YAML::Key << "dir" << YAML::Value << o.clip.precomputed_dir << YAML::Key << "ext"
      << YAML::Value << o.clip.precomputed_ext << YAML::Key << "fps" << YAML::Value << o.clip.precomputed_fps
      << YAML::EndMap;
  }
  y << YAML::Key << "text" << YAML::Value << YAML::BeginMap << YAML::Key << "word_vectors" << YAML::Value
    << (o.word_vectors.empty() ? std::string("none") : o.word_vectors) << YAML::Key << "subwords" << YAML::Value
    << o.subword_vectors << YAML::Key << "tier" << YAML::Value << o.clip.textgrid_tier << YAML::EndMap;
  if (args.count("ratios")) y << YAML::Key << "ratios" << YAML::Value << args["ratios"].as<std::string>();
  y << YAML::Key << "strict" << YAML::Value << o.strict;
  y << YAML::EndMap;
  return y.c_str();
}

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-prepare", "build the HDF5 training dataset from BVH + speech (+ transcripts)");
  opts.add_options()
    ("input", "folder of trimmed takes (<stem>.bvh + <stem>.wav, optionally in train/ and valid/)",
     cxxopts::value<std::string>())
    ("o,output", "output HDF5 file", cxxopts::value<std::string>())
    ("zeggs-release", "the raw ZeroEGGS release folder (original/ + info.csv)", cxxopts::value<std::string>())
    ("info", "info.csv of the release (default: <release>/info.csv)", cxxopts::value<std::string>())
    ("ratios", "release speed ratios", cxxopts::value<std::string>()->default_value("0.9,1.0,1.1"))
    ("transcripts", "release: folder of <bvh stem>.TextGrid transcripts", cxxopts::value<std::string>())
    ("synthetic", "write a synthetic dataset into this folder (then build it if -o is given)",
     cxxopts::value<std::string>())
    ("valid", "trimmed folder: comma-separated stems that go to valid", cxxopts::value<std::string>())
    ("styles", "styles kept, in one-hot order ('all' = every style found)",
     cxxopts::value<std::string>()->default_value("Happy,Sad,Neutral,Old,Angry,Relaxed"))
    ("style-token", "which '_' field of the file name is the style", cxxopts::value<int>()->default_value("1"))
    ("style-alias", "renamings FROM=TO,... applied to the style field", cxxopts::value<std::string>())
    ("fps", "dataset frame rate", cxxopts::value<double>()->default_value("20"))
    ("window", "training window (frames)", cxxopts::value<int64_t>()->default_value("88"))
    ("stride", "window stride (frames)", cxxopts::value<int64_t>()->default_value("10"))
    ("no-static-gain", "skip the static EBU R128 gain to -23 LUFS")
    ("no-zeggs-loudnorm", "skip ZeroEGGS' -20 LUFS normalisation inside the built-in feature")
    ("audio-features", "folder of precomputed speech features <clip>.npy|.h5 (e.g. WavLM)", cxxopts::value<std::string>())
    ("audio-ext", "extension of the precomputed features", cxxopts::value<std::string>()->default_value(".npy"))
    ("audio-fps", "frame rate of the precomputed features", cxxopts::value<double>()->default_value("50"))
    ("audio-dataset", "HDF5 dataset inside precomputed .h5 files", cxxopts::value<std::string>()->default_value("/features"))
    ("word-vectors", "fastText .bin or .vec: adds text features", cxxopts::value<std::string>())
    ("subwords", "with a .bin model, give unknown words their subword vector (the reference uses zeros)")
    ("tier", "TextGrid tier with the words", cxxopts::value<std::string>()->default_value("words"))
    ("strict", "a failing clip stops the build (default: report and skip it)")
    ("transcribe", "transcribe takes without a TextGrid/.words.tsv (PocketSphinx) into <output>.words/")
    ("h,help", "show this help");
  // The flags of --synthetic (read by synthetic.cpp), declared here so they parse as flags.
  opts.add_options("synthetic")
    ("seed", "synthetic: random seed", cxxopts::value<uint64_t>()->default_value("1"))
    ("train-takes", "synthetic: train takes per style", cxxopts::value<int>()->default_value("3"))
    ("valid-takes", "synthetic: valid takes per style", cxxopts::value<int>()->default_value("1"))
    ("seconds", "synthetic: length of each take", cxxopts::value<double>()->default_value("12"))
    ("skeleton", "synthetic: rest-pose BVH for the offsets", cxxopts::value<std::string>());
  dg::add_transcript_flags(opts);
  opts.parse_positional({"input"});
  opts.positional_help("DIR");
  auto args = opts.parse(argc, argv);
  if (args.count("help")) {
    std::printf("%s\n", opts.help().c_str());
    return 0;
  }
  if (args.count("synthetic")) {
    const int rc = dg::prepare::run_synthetic(argc, argv);
    if (rc != 0 || !args.count("output")) return rc;
  }
  DG_CHECK(args.count("output"), "no output file: give -o data.h5");

  dg::DatasetBuildOptions o;
  o.clip.fps = args["fps"].as<double>();
  o.windows.window = args["window"].as<int64_t>();
  o.windows.stride = args["stride"].as<int64_t>();
  o.clip.speech.normalise_loudness = !args.count("no-static-gain");
  o.clip.builtin.loudness_normalise = !args.count("no-zeggs-loudnorm");
  if (args.count("audio-features")) {
    o.clip.precomputed_dir = args["audio-features"].as<std::string>();
    o.clip.precomputed_ext = args["audio-ext"].as<std::string>();
    o.clip.precomputed_fps = args["audio-fps"].as<double>();
    o.clip.precomputed_h5_dataset = args["audio-dataset"].as<std::string>();
  }
  if (args.count("word-vectors")) o.word_vectors = args["word-vectors"].as<std::string>();
  o.subword_vectors = args.count("subwords") > 0;
  o.clip.textgrid_tier = args["tier"].as<std::string>();
  o.strict = args.count("strict") > 0;
  o.styles.token = args["style-token"].as<int>();
  const std::string styles = args["styles"].as<std::string>();
  if (styles != "all") o.styles.styles = split_list(styles);
  if (args.count("style-alias"))
    for (const std::string& pair : split_list(args["style-alias"].as<std::string>())) {
      const size_t eq = pair.find('=');
      DG_CHECK(eq != std::string::npos && eq > 0, "--style-alias: expected FROM=TO, got '", pair, "'");
      o.styles.aliases[pair.substr(0, eq)] = pair.substr(eq + 1);
    }

  std::vector<dg::ClipSource> sources;
  std::string input, mode;
  if (args.count("zeggs-release")) {
    input = args["zeggs-release"].as<std::string>(), mode = "zeggs-release";
    std::vector<double> ratios;
    for (const std::string& r : split_list(args["ratios"].as<std::string>())) ratios.push_back(std::stod(r));
    sources = dg::scan_zeggs_release(input, ratios, args.count("info") ? args["info"].as<std::string>() : "",
                                     args.count("transcripts") ? args["transcripts"].as<std::string>() : "");
  } else {
    DG_CHECK(args.count("input") || args.count("synthetic"), "no input: give a folder, --zeggs-release or --synthetic");
    input = args.count("input") ? args["input"].as<std::string>() : args["synthetic"].as<std::string>();
    mode = "trimmed";
    sources = dg::scan_trimmed_folder(input, args.count("valid") ? split_list(args["valid"].as<std::string>())
                                                                  : std::vector<std::string>{});
  }
  const std::string out = args["output"].as<std::string>();
  if (args.count("transcribe")) {
    if (o.word_vectors.empty()) std::printf("dg-prepare: note: --transcribe without --word-vectors: the transcripts are written but not used\n");
    dg::prepare::transcribe_takes_without_words(sources, out, dg::read_transcript_flags(args));
  }
  o.config_yaml = config_yaml(args, o, input, mode);
  std::printf("dg-prepare: %zu candidate clips from %s (%s), %d threads\n", sources.size(), input.c_str(),
              mode.c_str(), dg::num_threads());
  const std::clock_t cpu0 = std::clock();
  const dg::DatasetBuildReport r = dg::build_dataset(sources, o, out, draw_progress);
  const double cpu_seconds = double(std::clock() - cpu0) / CLOCKS_PER_SEC;

  for (const auto& [clip, message] : r.failures) std::fprintf(stderr, "dg-prepare: skipped clip %s: %s\n", clip.c_str(), message.c_str());
  std::printf("\n%-10s %7s %7s %9s %9s %9s\n", "style", "train", "valid", "minutes", "train_win", "valid_win");
  dg::StyleSummary total{"total"};
  for (const dg::StyleSummary& s : r.styles) {
    std::printf("%-10s %7lld %7lld %9.1f %9lld %9lld\n", s.style.c_str(), (long long)s.train_clips,
                (long long)s.valid_clips, s.minutes, (long long)s.train_windows, (long long)s.valid_windows);
    total.train_clips += s.train_clips, total.valid_clips += s.valid_clips, total.minutes += s.minutes;
    total.train_windows += s.train_windows, total.valid_windows += s.valid_windows;
  }
  std::printf("%-10s %7lld %7lld %9.1f %9lld %9lld\n", "total", (long long)total.train_clips,
              (long long)total.valid_clips, total.minutes, (long long)total.train_windows,
              (long long)total.valid_windows);
  const double minutes = r.source_seconds / 60.0;
  std::printf("\n%lld clips written to %s (%lld filtered by style, %zu failed)\n", (long long)r.clips, out.c_str(),
              (long long)r.filtered_by_style, r.failures.size());
  std::printf("throughput: %.1f min of mocap + speech in %.1f s wall (%.0fx real time), %.1f s CPU; "
              "an hour takes %.1f s wall, %.1f s CPU\n",
              minutes, r.wall_seconds, r.source_seconds / std::max(r.wall_seconds, 1e-9), cpu_seconds,
              r.wall_seconds * 60.0 / std::max(minutes, 1e-9), cpu_seconds * 60.0 / std::max(minutes, 1e-9));
  return 0;
}

dg::cli::Register reg("", "build the HDF5 training dataset: DIR -o data.h5", run);

}  // namespace
