// dg-sample batch JOBS.csv: many files with one model load. The sampler flags apply to every
// job; the CSV gives each job's speech, emotion(s), seed and outputs (see jobs_csv.hpp).
// Every row is checked before the first job runs, and every bad row is reported; a job that
// fails while running is reported and the rest still run; the exit code is 1 if any failed.
#include <cstdio>
#include <cxxopts.hpp>

#include "cli.hpp"
#include "job_transcript.hpp"
#include "jobs_csv.hpp"
#include "settings_flags.hpp"
#include "tensor/error.hpp"
#include "transcript_flags.hpp"

namespace {
using namespace dg;

const cli::Usage kUsage{
    "JOBS.csv --checkpoint CK.h5 [options]",
    {"dg-sample batch jobs.csv --checkpoint runs/zeroeggs/ckpt-00450000.h5"},
    "JOBS.csv has a header row naming its columns, then one job per row:\n"
    "  audio         speech file or precomputed features (required)\n"
    "  emotion       one of the checkpoint's styles (required)\n"
    "  out           output .bvh (required)\n"
    "  words         word timings (TextGrid or 'start end word' lines)\n"
    "  emotion2      second emotion to interpolate with\n"
    "  mix           interpolation gamma in [0, 1], only with emotion2 (default 0.5)\n"
    "  intensity     scale of the emotion one-hot (default 1)\n"
    "  seed          the job's seed (default: --seed)\n"
    "  features_out  also write the normalised features (.npy or .csv)\n"
    "Relative paths are relative to the CSV's folder. Fields may be double-quoted; blank lines and lines\n"
    "starting with # are skipped. For example:\n"
    "  audio,emotion,out,seed\n"
    "  speech/a.wav,Happy,out/a_happy.bvh,1\n"
    "  speech/a.wav,Sad,out/a_sad.bvh,1\n"
    "Every row is checked before the first job runs.\n" +
        std::string(kRecommendedSettingsNote)};

// Alike in shape to dg-sample's own prologue (usage text, then the options); the shared options are settings_flags.
int run(int argc, char** argv) {
  cxxopts::Options opts("dg-sample batch", "run a CSV of sampling jobs with one model load");
  opts.add_options()
    ("jobs", "the job list (CSV, columns below)", cxxopts::value<std::string>());
  cli::add_seed_option(opts, "seed for rows without one", "0");
  opts.add_options()
    ("transcribe", "rows without words: transcribe the speech (PocketSphinx; automatic for text models)");
  add_settings_flags(opts);
  add_transcript_flags(opts);
  opts.parse_positional({"jobs"});
  const auto args = cli::parse(opts, argc, argv, kUsage);
  DG_USAGE_CHECK(args.count("jobs"), "give the job list: dg-sample batch JOBS.csv --checkpoint CK.h5");
  const SampleSettings flags = read_settings_flags(args);
  const std::vector<SampleJob> jobs = read_jobs_csv(args["jobs"].as<std::string>(), args["seed"].as<uint64_t>());
  const SamplingModel model = load_sampling_model(args["checkpoint"].as<std::string>());
  const SampleSettings settings = resolve_settings(model, flags);
  JobTranscriber transcriber(read_transcript_flags(args), args.count("transcribe") > 0, settings.progress,
                             !settings.word_vectors.empty());
  std::string problems;
  size_t bad = 0;
  for (size_t i = 0; i < jobs.size(); ++i) {
    try {
      check_job(model, jobs[i], settings);
    } catch (const Error& e) {
      ++bad;
      problems += "\n  " + jobs[i].where + ": " + e.what();
    }
  }
  DG_CHECK(bad == 0, bad, " of ", jobs.size(), " jobs cannot run; nothing was sampled:", problems);
  int failed = 0;
  double compute = 0, motion = 0;
  for (size_t i = 0; i < jobs.size(); ++i) {
    try {
      SampleJob job = jobs[i];
      job.words = transcriber.words_for(model, job);
      const JobResult r = run_sample_job(model, job, settings);
      compute += r.compute_seconds;
      motion += r.frames_60 / 60.0;
      std::printf("[%zu/%zu] %s\n", i + 1, jobs.size(), job_summary(jobs[i], r, settings).c_str());
    } catch (const Error& e) {
      ++failed;
      std::fprintf(stderr, "dg-sample batch: job %zu (%s) failed: %s\n", i + 1, jobs[i].where.c_str(), e.what());
    }
    std::fflush(stdout);
  }
  std::printf("%zu of %zu jobs done, %.1f s of motion in %.1f s (%.3f s per second of motion)\n",
              jobs.size() - failed, jobs.size(), motion, compute, motion > 0 ? compute / motion : 0.0);
  return failed ? 1 : 0;
}

cli::Register reg("batch", "run a CSV of jobs (audio,emotion,out,...) with one model load", run);
}  // namespace
