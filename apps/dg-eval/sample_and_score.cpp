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
#include "score_output.hpp"
#include "settings_flags.hpp"
#include "tensor/error.hpp"
#include "text_output.hpp"

namespace {
using namespace dg;
namespace fs = std::filesystem;

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-eval sample-and-score",
                        "sample the held-out speeches of a dataset in their own emotion and score them against the "
                        "recordings");
  opts.add_options()
    ("dataset", "dg-prepare dataset (HDF5); its valid clips are sampled", cxxopts::value<std::string>())
    ("seeds", "samples per speech (seeds seed, seed+1, ...); 2 or more give diversity",
     cxxopts::value<int>()->default_value("2"))
    ("seed", "the first seed", cxxopts::value<uint64_t>()->default_value("0"))
    ("max-clips", "sample only the first N held-out clips (0 = all)", cxxopts::value<int64_t>()->default_value("0"))
    ("out-dir", "keep the sampled BVHs here (<clip>.seed<k>.bvh); default: a temporary folder",
     cxxopts::value<std::string>()->default_value(""))
    ("encoder", "also FGD in this gesture autoencoder's embedding (dg-eval train-encoder)",
     cxxopts::value<std::string>()->default_value(""))
    ("json", "also write the figures as JSON", cxxopts::value<std::string>()->default_value(""))
    ("h,help", "show this help");
  add_settings_flags(opts);
  auto args = cli::parse_options(opts, argc, argv);
  if (args.count("help")) {
    std::puts(opts.help({"", "model"}).c_str());
    std::puts("Example:\n  dg-eval sample-and-score --checkpoint runs/quickstart/ckpt-000800.h5 \\\n"
              "    --dataset data/synthetic/dataset.h5 --sampler ddim --steps 50 --json score.json\n"
              "MSE and fgd_features are in the space normalised with the checkpoint's statistics.");
    return 0;
  }
  SampleSettings settings = read_settings_flags(args);
  DG_CHECK(args.count("dataset"), "--dataset is required");
  const int seeds = args["seeds"].as<int>();
  DG_CHECK(seeds >= 1, "--seeds must be >= 1, got ", seeds);
  const int64_t max_clips = args["max-clips"].as<int64_t>();
  DG_CHECK(max_clips >= 0, "--max-clips must be >= 0, got ", max_clips);
  const uint64_t seed = args["seed"].as<uint64_t>();
  const std::string json = args["json"].as<std::string>();
  cli::apply_threads_option(args);

  const SamplingModel model = load_sampling_model(args["checkpoint"].as<std::string>());
  const EvalDataset data(args["dataset"].as<std::string>(), model);
  std::vector<StoredClip> valid = data.clips("valid");
  DG_CHECK(!valid.empty(), data.path(), ": no held-out (split = valid) clips to sample");
  if (max_clips > 0 && static_cast<int64_t>(valid.size()) > max_clips) valid.resize(max_clips);
  settings.audio_fps = data.header().fps;  // the stored speech is frame-aligned with the motion

  ScoreOptions o;
  o.stats = &model.stats;
  GestureEncoderFile encoder;
  if (!args["encoder"].as<std::string>().empty()) {
    encoder = load_gesture_encoder(args["encoder"].as<std::string>());
    o.embed = [&](const FeatureMatrix& raw) { return embed_motion(encoder, raw); };
  }
  ScratchFolder dir(args["out-dir"].as<std::string>());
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
      job.seed = seed + static_cast<uint64_t>(k);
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
  if (!json.empty()) write_text_file(json, score_json(report));
  std::fputs(format_score(report).c_str(), stdout);
  return 0;
}

cli::Register reg("sample-and-score", "sample the held-out speeches and score them against the recordings", run);
}  // namespace
