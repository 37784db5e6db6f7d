// dg-eval learning: sample a dataset's held-out speeches in every emotion of a checkpoint and
// measure, from the BVHs, whether the motion follows the speech and the emotion (see
// docs/eval.md).
//   dg-eval learning --checkpoint ck.h5 --dataset data/synthetic/dataset.h5 --sampler ddim --steps 50 --json l.json
#include <cstdio>
#include <cxxopts.hpp>

#include "cli.hpp"
#include "learning_eval.hpp"
#include "settings_flags.hpp"
#include "tensor/error.hpp"
#include "text_output.hpp"

namespace {
using namespace dg;

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-eval learning",
                        "sample every held-out clip's speech in every emotion and measure speech following, emotion, "
                        "distribution and jerk from the BVHs");
  opts.add_options()
    ("dataset", "dg-prepare dataset (HDF5) whose valid clips are sampled and whose train clips fit the classifier",
     cxxopts::value<std::string>())
    ("out-dir", "keep the sampled BVHs here (<clip>_<emotion>.bvh); default: a temporary folder",
     cxxopts::value<std::string>()->default_value(""))
    ("json", "also write the figures as JSON to this file", cxxopts::value<std::string>()->default_value(""))
    ("seed", "held-out clip c is sampled with seed + c in every emotion", cxxopts::value<uint64_t>()->default_value("0"))
    ("max-clips", "sample only the first N held-out clips (0 = all)", cxxopts::value<int64_t>()->default_value("0"))
    ("segment", "seconds per classifier segment", cxxopts::value<double>()->default_value("4"))
    ("pca", "principal components for the Fréchet distance", cxxopts::value<int>()->default_value("16"))
    ("h,help", "show this help");
  add_settings_flags(opts);
  auto args = cli::parse_options(opts, argc, argv);
  if (args.count("help")) {
    std::puts(opts.help({"", "model"}).c_str());
    std::puts("Example:\n  dg-eval learning --checkpoint runs/quickstart/ckpt-000800.h5 --dataset data/synthetic/dataset.h5 \\\n"
              "    --sampler ddim --steps 50 --json runs/quickstart/learning.json\n"
              "Prints key=value lines (speech_r, emotion_accuracy, fd, jerk_*_ratio, ...); docs/eval.md explains them.");
    return 0;
  }
  LearningRunOptions o;
  o.settings = read_settings_flags(args);
  DG_CHECK(args.count("dataset"), "--dataset is required");
  o.out_dir = args["out-dir"].as<std::string>();
  o.seed = args["seed"].as<uint64_t>();
  o.max_clips = args["max-clips"].as<int64_t>();
  DG_CHECK(o.max_clips >= 0, "--max-clips must be >= 0, got ", o.max_clips);
  o.measure.segments.seconds = args["segment"].as<double>();
  DG_CHECK(o.measure.segments.seconds >= o.measure.segments.min_seconds, "--segment must be >= ",
           o.measure.segments.min_seconds, " s, got ", o.measure.segments.seconds);
  o.measure.pca_components = args["pca"].as<int>();
  DG_CHECK(o.measure.pca_components >= 1, "--pca must be >= 1, got ", o.measure.pca_components);
  const std::string json = args["json"].as<std::string>();
  cli::apply_threads_option(args);

  const SamplingModel model = load_sampling_model(args["checkpoint"].as<std::string>());
  const LearningReport r = run_learning_eval(model, args["dataset"].as<std::string>(), o);
  if (!json.empty()) write_text_file(json, learning_report_json(r));
  std::fputs(format_learning_report(r).c_str(), stdout);
  return 0;
}

cli::Register reg("learning", "does a checkpoint follow the speech and the emotion? (samples the held-out clips)", run);
}  // namespace
