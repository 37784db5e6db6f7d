// dg-eval learning: sample a dataset's held-out speeches in every emotion of a checkpoint and
// measure, from the BVHs, whether the motion follows the speech and the emotion (see
// docs/eval.md).
//   dg-eval learning --checkpoint ck.h5 --dataset data/synthetic/dataset.h5 --sampler ddim --steps 50 --json l.json
#include <cstdio>
#include <cxxopts.hpp>

#include "cli.hpp"
#include "held_out_flags.hpp"
#include "settings_flags.hpp"
#include "learning_eval.hpp"
#include "tensor/error.hpp"
#include "tensor/atomic_file.hpp"

namespace {
using namespace dg;

const cli::Usage kUsage{
    kHeldOutSynopsis,
    {"dg-eval learning --checkpoint runs/quickstart/ckpt-000800.h5 --dataset data/synthetic/dataset.h5 \\\n"
     "    --sampler ddim --steps 50 --json runs/quickstart/learning.json"},
    "The emotion classifier is fitted on the dataset's train clips.\n"
    "Prints key=value lines (speech_r, emotion_accuracy, fd, jerk_*_ratio, ...); docs/eval.md explains them.\n" +
        std::string(kRecommendedSettingsNote)};

// Alike in shape to sample-and-score's prologue (usage text, then the options); what they share is add_held_out_flags.
int run(int argc, char** argv) {
  cxxopts::Options opts("dg-eval learning",
                        "sample every held-out clip's speech in every emotion and measure speech following, emotion, "
                        "distribution and jerk from the BVHs");
  add_held_out_flags(opts, "held-out clip c is sampled with seed + c in every emotion", "<clip>_<emotion>.bvh");
  opts.add_options()
    ("segment", "seconds per classifier segment", cxxopts::value<double>()->default_value("4"))
    ("pca", "principal components for the Fréchet distance", cxxopts::value<int>()->default_value("16"));
  const auto args = cli::parse(opts, argc, argv, kUsage);
  const HeldOutSampling h = read_held_out_flags(args);
  LearningRunOptions o;
  o.settings = h.settings;
  o.out_dir = h.out_dir;
  o.seed = h.seed;
  o.max_clips = h.max_clips;
  o.measure.segments.seconds = args["segment"].as<double>();
  DG_USAGE_CHECK(o.measure.segments.seconds >= o.measure.segments.min_seconds, "--segment must be >= ",
                 o.measure.segments.min_seconds, " s, got ", o.measure.segments.seconds);
  o.measure.pca_components = args["pca"].as<int>();
  DG_USAGE_CHECK(o.measure.pca_components >= 1, "--pca must be >= 1, got ", o.measure.pca_components);

  const SamplingModel model = load_sampling_model(h.checkpoint);
  const LearningReport r = run_learning_eval(model, h.dataset, o);
  if (!h.json.empty()) write_file_atomically(h.json, learning_report_json(r));
  std::fputs(format_learning_report(r).c_str(), stdout);
  return 0;
}

cli::Register reg("learning", "does a checkpoint follow the speech and the emotion? (samples the held-out clips)", run);
}  // namespace
