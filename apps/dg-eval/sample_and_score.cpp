// dg-eval sample-and-score: sample every held-out clip's speech in its own emotion (with several
// seeds) and score the samples against the recordings in one go (docs/eval.md).
//   dg-eval sample-and-score --checkpoint ck.h5 --dataset data/synthetic/dataset.h5 --sampler ddim --steps 50
#include <cstdio>
#include <cxxopts.hpp>
#include <filesystem>

#include "cli.hpp"
#include "data/speech_input.hpp"
#include "eval_dataset.hpp"
#include "gesture_encoder.hpp"
#include "held_out_flags.hpp"
#include "settings_flags.hpp"
#include "score_output.hpp"
#include "tensor/error.hpp"
#include "tensor/atomic_file.hpp"

namespace {
using namespace dg;
namespace fs = std::filesystem;

const cli::Usage kUsage{
    kHeldOutSynopsis,
    {"dg-eval sample-and-score --checkpoint runs/quickstart/ckpt-000800.h5 \\\n"
     "    --dataset data/synthetic/dataset.h5 --sampler ddim --steps 50 --json score.json"},
    "MSE and fgd_features are in the space normalised with the checkpoint's statistics.\n" +
        std::string(kRecommendedSettingsNote)};

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-eval sample-and-score",
                        "sample the held-out speeches of a dataset in their own emotion and score them against the "
                        "recordings");
  add_held_out_flags(opts, "the first seed", "<clip>.seed<k>.bvh");
  opts.add_options()
    ("seeds", "samples per speech (seeds seed, seed+1, ...); 2 or more give diversity",
     cxxopts::value<int>()->default_value("2"))
    ("encoder", "also FGD in this gesture autoencoder's embedding (dg-eval train-encoder)",
     cxxopts::value<std::string>()->default_value(""));
  const auto args = cli::parse(opts, argc, argv, kUsage);
  HeldOutSampling h = read_held_out_flags(args);
  SampleSettings& settings = h.settings;
  const int seeds = args["seeds"].as<int>();
  DG_USAGE_CHECK(seeds >= 1, "--seeds must be >= 1, got ", seeds);

  const SamplingModel model = load_sampling_model(h.checkpoint);
  const EvalDataset data(h.dataset, model);
  std::vector<StoredClip> valid = data.clips("valid");
  DG_CHECK(!valid.empty(), data.path(), ": no held-out (split = valid) clips to sample");
  if (h.max_clips > 0 && static_cast<int64_t>(valid.size()) > h.max_clips) valid.resize(h.max_clips);
  settings.audio_fps = data.header().fps;  // the stored speech is frame-aligned with the motion

  ScoreOptions o;
  o.stats = &model.stats;
  GestureEncoderFile encoder;
  if (!args["encoder"].as<std::string>().empty()) {
    encoder = load_gesture_encoder(args["encoder"].as<std::string>());
    o.embed = [&](const FeatureMatrix& raw) { return embed_motion(encoder, raw); };
  }
  ScratchFolder dir(h.out_dir);
  std::vector<ScoredMotion> real, gen;
  int skipped = 0;
  for (const StoredClip& c : valid) {
    if (data.emotion_of(c) < 0) {
      std::fprintf(stderr, "dg-eval: note: %s's emotion '%s' is not one of the model's; skipped\n", c.name.c_str(),
                   c.style.c_str());
      ++skipped;
      continue;
    }
    const std::string wav = data.waveform(c);
    std::vector<double> onsets;
    if (!wav.empty()) {
      const Audio a = prepare_speech(wav);
      onsets = speech_onsets(a.samples, a.rate);
    }
    real.push_back(score_bvh(data.truth_bvh(c, settings), c.name, onsets, o));
    real.back().emotion = model.config().styles[data.emotion_of(c)];
    const std::string speech = (fs::path(dir.path()) / (c.name + ".speech.npy")).string();
    data.write_speech_npy(c, speech);
    for (int k = 0; k < seeds; ++k) {
      SampleJob job;
      job.audio = speech;
      job.emotion = real.back().emotion;
      job.seed = h.seed + static_cast<uint64_t>(k);
      job.out = (fs::path(dir.path()) / (c.name + ".seed" + std::to_string(job.seed) + ".bvh")).string();
      const JobResult r = run_sample_job(model, job, settings);
      if (settings.progress) std::fprintf(stderr, "%s\n", job_summary(job, r, settings).c_str());
      gen.push_back(score_bvh(read_bvh(job.out), c.name, onsets, o));
    }
    fs::remove(speech);
  }
  DG_CHECK(!real.empty(), data.path(), ": none of the held-out clips has one of the model's emotions");
  ScoreReport report = score_sets(real, gen, o);
  report.notes.emplace_back("beat_onsets", real.empty() || std::isnan(real[0].beat_consistency) ? "none" : "waveform");
  report.figures.emplace_back("skipped_clips", skipped);
  if (!h.json.empty()) write_file_atomically(h.json, score_json(report));
  std::fputs(format_score(report).c_str(), stdout);
  return 0;
}

cli::Register reg("sample-and-score", "sample the held-out speeches and score them against the recordings", run);
}  // namespace
