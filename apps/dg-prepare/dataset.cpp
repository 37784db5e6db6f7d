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
#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>

#include "cli.hpp"
#include "data/dataset_builder.hpp"
#include "synthetic.hpp"
#include "tensor/error.hpp"
#include "tensor/threads.hpp"
#include "transcript_flags.hpp"
#include "wavlm_speech.hpp"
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
  if (!o.encoder.wavlm.empty()) {
    y << YAML::Key << "audio_feature" << YAML::Value << YAML::BeginMap << YAML::Key << "kind" << YAML::Value << "wavlm"
      << YAML::Key << "mode" << YAML::Value << o.encoder.wavlm.mode << YAML::Key << "fps" << YAML::Value << 50
      << YAML::Key << "file" << YAML::Value
      << o.encoder.wavlm.file << YAML::Key << "sha256" << YAML::Value << o.encoder.wavlm.sha256 << YAML::EndMap;
  } else if (o.clip.precomputed_dir.empty()) {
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
  if (mode == "zeggs-release") y << YAML::Key << "ratios" << YAML::Value << args["ratios"].as<std::string>();
  y << YAML::Key << "strict" << YAML::Value << o.strict;
  y << YAML::EndMap;
  return y.c_str();
}

const dg::cli::Usage kUsage{
    "DIR -o data.h5 | --zeggs-release DIR -o data.h5 | --synthetic DIR [-o data.h5]  [options]",
    {"dg-prepare takes/ -o data.h5",
     "dg-prepare ZEGGS/trimmed --styles all --audio-features wavlm/ --audio-fps 50 -o zeggs.h5",
     "dg-prepare --zeggs-release ZEGGS/ --word-vectors cc.en.300.bin -o zeggs_text.h5",
     "dg-prepare ZEGGS/trimmed --styles all --wavlm WavLM-Large.pt -o zeggs_wavlm.h5",
     "dg-prepare --zeggs-release ZEGGS/ --wavlm WavLM-Large.pt --wavlm-mode whole -o zeggs_wavlm_whole.h5",
     "dg-prepare --synthetic data/synthetic/takes -o data/synthetic/dataset.h5"},
    "A folder of trimmed takes holds <stem>.bvh + <stem>.wav (+ <stem>.TextGrid or .words.tsv), directly or in\n"
    "train/ and valid/ or test/ subfolders (other subfolders are skipped with a note). A folder without a\n"
    "valid/ or test/ subfolder and without --valid gets a held-out split of --valid-fraction of each style.\n"
    "The style is the --style-token'th '_' field of the file name (003_Happy_0 -> Happy). A clip that fails\n"
    "is reported and skipped (--strict stops instead). The file layout is in docs/dataset.md.\n"
    "--wavlm computes WavLM features in the build (docs/dataset.md). dsg-windows (the default) runs WavLM\n"
    "on every training window's own 4.4 s of speech, as DSG's training cache does: a window every 0.5 s, so\n"
    "WavLM-Large takes about 190 s of CPU per minute of speech (about half that in wall time on 2 free cores;\n"
    "the ZeroEGGS release's 3 speed ratios triple the speech). whole runs it once over each clip: about 31 s\n"
    "of CPU per minute, but the features then differ from what DSG trains on.\n"
    "Subcommands: dg-prepare features | bvh | audio (see dg-prepare --help)."};

// Every problem found before the build, reported together.
struct Problems {
  std::vector<std::string> list;
  void add(const std::string& p) { list.push_back(p); }
  void raise() const {
    if (list.empty()) return;
    std::string all = list.size() == 1 ? list[0] : std::to_string(list.size()) + " problems:";
    if (list.size() > 1)
      for (const std::string& p : list) all += "\n  - " + p;
    DG_FAIL(all);
  }
};

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

// The style filter's effect, before any work: the styles found, what is dropped, and why
// nothing would be left.
void check_styles(const std::vector<dg::ClipSource>& sources, const dg::StyleMapping& wanted, Problems& problems) {
  dg::StyleMapping every = wanted;
  every.styles.clear();
  std::vector<dg::ClipSource> probe = sources;
  dg::filter_by_style(probe, every);
  std::map<std::string, int> found;
  for (const dg::ClipSource& s : probe) ++found[s.style];
  std::vector<std::string> found_list, dropped, missing;
  int kept = 0;
  for (const auto& [style, n] : found) {
    found_list.push_back(style + " (" + std::to_string(n) + ")");
    if (wanted.styles.empty() || wanted.index_of(style) >= 0) kept += n;
    else dropped.push_back(style);
  }
  for (const std::string& st : wanted.styles)
    if (!found.count(st)) missing.push_back(st);
  const std::string where = "the style is field " + std::to_string(wanted.token) + " of the file name (--style-token)";
  if (kept == 0) {
    problems.add("no clip has one of the kept styles (--styles " + joined(wanted.styles) + "); the clips' styles are " +
                 (found_list.empty() ? std::string("none: the names have too few '_' fields") : joined(found_list)) +
                 ", where " + where + ". Keep them with --styles all" +
                 (dropped.empty() ? std::string() : " or --styles " + joined(dropped)));
    return;
  }
  if (!dropped.empty())
    std::fprintf(stderr, "dg-prepare: note: the clips of styles %s are left out (not in --styles; --styles all keeps every style)\n",
                 joined(dropped).c_str());
  if (!missing.empty())
    std::fprintf(stderr, "dg-prepare: note: no clip has style %s; its one-hot slot stays unused\n", joined(missing).c_str());
}

double parse_ratio(const std::string& text) {
  double v = 0;
  DG_USAGE_CHECK(dg::cli::parse_number(text, v) && v > 0 && v < 10, "--ratios: '", text,
                 "' is not a speed ratio (e.g. 0.9,1.0,1.1)");
  return v;
}

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-prepare", "build the HDF5 training dataset from BVH + speech (+ transcripts)");
  opts.add_options()
    ("input", "folder of trimmed takes", cxxopts::value<std::string>())
    ("o,output", "output HDF5 file", cxxopts::value<std::string>(), "FILE")
    ("zeggs-release", "the raw ZeroEGGS release folder (original/ + info.csv)", cxxopts::value<std::string>(), "DIR")
    ("info", "info.csv of the release (default: <release>/info.csv)", cxxopts::value<std::string>(), "FILE")
    ("ratios", "release speed ratios", cxxopts::value<std::string>()->default_value("0.9,1.0,1.1"))
    ("transcripts", "release: folder of <bvh stem>.TextGrid transcripts", cxxopts::value<std::string>(), "DIR")
    ("synthetic", "write a synthetic dataset into this folder (then build it if -o is given)",
     cxxopts::value<std::string>(), "DIR")
    ("valid", "trimmed folder: comma-separated stems that go to valid", cxxopts::value<std::string>(), "STEMS")
    ("valid-fraction", "trimmed folder without valid/ or test/ and without --valid: the share of each style's "
                       "clips held out for valid (0 = none)", cxxopts::value<double>()->default_value("0.1"))
    ("styles", "styles kept, in one-hot order ('all' = every style found)",
     cxxopts::value<std::string>()->default_value("Happy,Sad,Neutral,Old,Angry,Relaxed"))
    ("style-token", "which '_' field of the file name is the style", cxxopts::value<int>()->default_value("1"))
    ("style-alias", "renamings FROM=TO,... applied to the style field", cxxopts::value<std::string>(), "PAIRS")
    ("fps", "dataset frame rate", cxxopts::value<double>()->default_value("20"))
    ("window", "training window (frames)", cxxopts::value<int64_t>()->default_value("88"))
    ("stride", "window stride (frames)", cxxopts::value<int64_t>()->default_value("10"))
    ("no-static-gain", "skip the static EBU R128 gain to -23 LUFS")
    ("no-zeggs-loudnorm", "skip ZeroEGGS' -20 LUFS normalisation inside the built-in feature")
    ("audio-features", "folder of precomputed speech features <clip>.npy|.h5 (e.g. WavLM)", cxxopts::value<std::string>(), "DIR")
    ("audio-ext", "extension of the precomputed features", cxxopts::value<std::string>()->default_value(".npy"))
    ("audio-fps", "frame rate of the precomputed features", cxxopts::value<double>()->default_value("50"))
    ("audio-dataset", "HDF5 dataset inside precomputed .h5 files", cxxopts::value<std::string>()->default_value("/features"))
    ("wavlm", "compute the speech features with this WavLM .pt (e.g. WavLM-Large.pt) instead", cxxopts::value<std::string>(), "FILE")
    ("wavlm-mode", "with --wavlm: dsg-windows (each training window's own features, as DSG trains) or whole "
                   "(the whole clip once, about 8x cheaper)", cxxopts::value<std::string>()->default_value("dsg-windows"), "MODE")
    ("word-vectors", "fastText .bin or .vec: adds text features", cxxopts::value<std::string>(), "FILE")
    ("subwords", "with a .bin model, give unknown words their subword vector (the reference uses zeros)")
    ("tier", "TextGrid tier with the words", cxxopts::value<std::string>()->default_value("words"))
    ("strict", "a failing clip stops the build (default: report and skip it)")
    ("transcribe", "transcribe takes without a TextGrid/.words.tsv (PocketSphinx) into <output>.words/");
  dg::cli::add_threads_option(opts);
  dg::prepare::add_synthetic_flags(opts);
  dg::add_transcript_flags(opts);
  opts.parse_positional({"input"});
  const auto args = dg::cli::parse(opts, argc, argv, kUsage);
  dg::cli::apply_threads_option(args);
  const int sources_given = static_cast<int>(args.count("input") + args.count("zeggs-release") + args.count("synthetic"));
  DG_USAGE_CHECK(sources_given == 1, sources_given == 0 ? "no input: give a folder, --zeggs-release DIR or --synthetic DIR"
                                                        : "give one input: a folder, --zeggs-release DIR or --synthetic DIR");
  DG_USAGE_CHECK(args.count("output") || args.count("synthetic"), "no output file: give -o data.h5");

  dg::DatasetBuildOptions o;
  o.clip.fps = args["fps"].as<double>();
  DG_USAGE_CHECK(o.clip.fps > 0 && o.clip.fps <= 1000, "--fps must be in (0, 1000], got ", o.clip.fps);
  o.windows.window = args["window"].as<int64_t>();
  o.windows.stride = args["stride"].as<int64_t>();
  DG_USAGE_CHECK(o.windows.window >= 2, "--window must be at least 2 frames, got ", o.windows.window);
  DG_USAGE_CHECK(o.windows.stride >= 1, "--stride must be at least 1 frame, got ", o.windows.stride);
  o.clip.speech.normalise_loudness = !args.count("no-static-gain");
  o.clip.builtin.loudness_normalise = !args.count("no-zeggs-loudnorm");
  if (args.count("audio-features")) {
    o.clip.precomputed_dir = args["audio-features"].as<std::string>();
    o.clip.precomputed_ext = args["audio-ext"].as<std::string>();
    o.clip.precomputed_fps = args["audio-fps"].as<double>();
    DG_USAGE_CHECK(o.clip.precomputed_fps > 0 && o.clip.precomputed_fps <= 1000, "--audio-fps must be in (0, 1000], got ",
                   o.clip.precomputed_fps);
    o.clip.precomputed_h5_dataset = args["audio-dataset"].as<std::string>();
  }
  DG_USAGE_CHECK(!args.count("wavlm-mode") || args.count("wavlm"), "--wavlm-mode needs --wavlm WavLM-Large.pt");
  DG_USAGE_CHECK(!args.count("wavlm") || !args.count("audio-features"),
                 "--wavlm and --audio-features both give the speech features; use one");
  const dg::WavLMMode wavlm_mode = dg::parse_wavlm_mode(args["wavlm-mode"].as<std::string>());
  const std::string wavlm_path = args.count("wavlm") ? args["wavlm"].as<std::string>() : "";
  DG_USAGE_CHECK(wavlm_path.empty() || std::filesystem::is_regular_file(wavlm_path), "--wavlm ", wavlm_path,
                 ": no such file");
  if (args.count("word-vectors")) o.word_vectors = args["word-vectors"].as<std::string>();
  o.subword_vectors = args.count("subwords") > 0;
  o.clip.textgrid_tier = args["tier"].as<std::string>();
  o.strict = args.count("strict") > 0;
  o.styles.token = args["style-token"].as<int>();
  DG_USAGE_CHECK(o.styles.token >= 0, "--style-token must be >= 0, got ", o.styles.token);
  const std::string styles = args["styles"].as<std::string>();
  if (styles != "all") o.styles.styles = split_list(styles);
  DG_USAGE_CHECK(styles == "all" || !o.styles.styles.empty(), "--styles '", styles,
                 "' lists no style; give a comma-separated list (e.g. Happy,Sad) or 'all'");
  if (args.count("style-alias"))
    for (const std::string& pair : split_list(args["style-alias"].as<std::string>())) {
      const size_t eq = pair.find('=');
      DG_USAGE_CHECK(eq != std::string::npos && eq > 0, "--style-alias: expected FROM=TO, got '", pair, "'");
      o.styles.aliases[pair.substr(0, eq)] = pair.substr(eq + 1);
    }
  const double valid_fraction = args["valid-fraction"].as<double>();
  DG_USAGE_CHECK(valid_fraction >= 0 && valid_fraction < 1, "--valid-fraction must be in [0, 1), got ", valid_fraction);
  std::vector<double> ratios;
  for (const std::string& r : split_list(args["ratios"].as<std::string>())) ratios.push_back(parse_ratio(r));
  DG_USAGE_CHECK(!ratios.empty(), "--ratios lists no ratio");

  if (args.count("synthetic")) {
    dg::prepare::run_synthetic(args);
    if (!args.count("output")) return 0;
  }

  std::vector<dg::ClipSource> sources;
  std::string input, mode;
  dg::TrimmedScanNotes notes;
  Problems problems;
  const std::vector<std::string> valid_stems =
      args.count("valid") ? split_list(args["valid"].as<std::string>()) : std::vector<std::string>{};
  DG_USAGE_CHECK(!args.count("valid") || !valid_stems.empty(), "--valid lists no stem");
  if (args.count("zeggs-release")) {
    input = args["zeggs-release"].as<std::string>(), mode = "zeggs-release";
    DG_USAGE_CHECK(!args.count("valid"), "--valid applies to a folder of trimmed takes; the release's info.csv gives the split");
    sources = dg::scan_zeggs_release(input, ratios, args.count("info") ? args["info"].as<std::string>() : "",
                                     args.count("transcripts") ? args["transcripts"].as<std::string>() : "");
  } else {
    input = args.count("input") ? args["input"].as<std::string>() : args["synthetic"].as<std::string>();
    mode = "trimmed";
    sources = dg::scan_trimmed_folder(input, valid_stems, &notes);
    for (const std::string& f : notes.skipped_folders)
      std::fprintf(stderr, "dg-prepare: note: skipped the folder %s (only train/, valid/ and test/ are read)\n", f.c_str());
    for (const std::string& stem : valid_stems) {
      const bool known = std::any_of(sources.begin(), sources.end(), [&](const dg::ClipSource& c) { return c.name == stem; });
      if (!known)
        problems.add("--valid: no take is named '" + stem + "' (the names are the .bvh file stems, e.g. " +
                     sources.front().name + ")");
    }
  }
  check_styles(sources, o.styles, problems);
  if (problems.list.empty()) {
    dg::filter_by_style(sources, o.styles);  // fills o.styles.styles for 'all'; build_dataset's pass is then a no-op
    if (mode == "trimmed" && !notes.split_folders && valid_stems.empty()) {
      const int64_t held = dg::hold_out_valid(sources, valid_fraction);
      if (held > 0)
        std::printf("dg-prepare: %s has no valid/ or test/ subfolder: %lld of %zu clips held out for valid "
                    "(--valid-fraction %g, evenly over each style's names)\n",
                    input.c_str(), static_cast<long long>(held), sources.size(), valid_fraction);
    }
    if (std::none_of(sources.begin(), sources.end(), [](const dg::ClipSource& c) { return c.split == "valid"; }))
      std::fprintf(stderr, "dg-prepare: note: the valid split is empty; dg-train then needs train.val_every: 0 "
                           "(give valid/ or test/ takes, --valid STEMS or --valid-fraction)\n");
  }
  problems.raise();
  const std::string out = args["output"].as<std::string>();
  // WavLM last among the checks: loading WavLM-Large takes seconds and 1.3 GB.
  std::unique_ptr<dg::WavLM> wavlm;
  if (!wavlm_path.empty()) {
    wavlm = dg::load_wavlm_verbose(wavlm_path);
    o.encoder = dg::wavlm_dataset_encoder(*wavlm, wavlm_mode, o.clip.fps, o.windows, o.clip.max_length_mismatch_s);
  }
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
