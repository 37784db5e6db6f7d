// dg-sample batch JOBS.csv: many files with one model load. The sampler flags apply to every
// job; the CSV gives each job's speech, emotion(s), seed and outputs (see jobs_csv.hpp).
// A failing job is reported and the rest still run; the exit code is 1 if any failed.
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

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-sample batch", "run a CSV of sampling jobs with one model load");
  opts.add_options()
    ("jobs", "CSV: audio,emotion,out[,words,emotion2,mix,intensity,seed,features_out]", cxxopts::value<std::string>())
    ("seed", "seed for rows without one", cxxopts::value<uint64_t>()->default_value("0"))
    ("transcribe", "rows without words: transcribe the speech (PocketSphinx; automatic for text models)")
    ("h,help", "show this help");
  add_settings_flags(opts);
  add_transcript_flags(opts);
  opts.parse_positional({"jobs"});
  opts.positional_help("JOBS.csv");
  auto args = opts.parse(argc, argv);
  if (args.count("help")) {
    std::puts(opts.help({"", "model", "transcript"}).c_str());
    return 0;
  }
  DG_CHECK(args.count("jobs"), "give the job list: dg-sample batch JOBS.csv --checkpoint ck.h5");
  const SampleSettings settings = read_settings_flags(args);
  const std::vector<SampleJob> jobs = read_jobs_csv(args["jobs"].as<std::string>(), args["seed"].as<uint64_t>());
  apply_threads_flag(args);
  JobTranscriber transcriber(read_transcript_flags(args), args.count("transcribe") > 0, settings.progress,
                             !settings.word_vectors.empty());
  const SamplingModel model = load_sampling_model(args["checkpoint"].as<std::string>());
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
      std::fprintf(stderr, "dg-sample batch: job %zu (%s) failed: %s\n", i + 1, jobs[i].audio.c_str(), e.what());
    }
    std::fflush(stdout);
  }
  std::printf("%zu of %zu jobs done, %.1f s of motion in %.1f s (%.3f s per second of motion)\n",
              jobs.size() - failed, jobs.size(), motion, compute, motion > 0 ? compute / motion : 0.0);
  return failed ? 1 : 0;
}

cli::Register reg("batch", "run a CSV of jobs (audio,emotion,out,...) with one model load", run);
}  // namespace
