// dg-sample (default subcommand): one speech file + emotion -> one BVH.
//   dg-sample --checkpoint ck.h5 --audio speech.wav [--words speech.TextGrid] --emotion Happy --out speech.bvh
#include <cstdio>
#include <cxxopts.hpp>

#include "cli.hpp"
#include "job_transcript.hpp"
#include "transcript_flags.hpp"
#include "settings_flags.hpp"
#include "tensor/error.hpp"

namespace {
using namespace dg;

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-sample", "speech (+ transcript) + emotion -> a BVH of any length (SPEC §4)");
  opts.add_options()
    ("audio", "speech (wav, flac, ...) or precomputed features (.npy, .h5)", cxxopts::value<std::string>())
    ("words", "word timings: TextGrid or 'start end word' lines", cxxopts::value<std::string>()->default_value(""))
    ("transcribe", "no --words: transcribe the speech (PocketSphinx; automatic for text models) into <out>.words.tsv")
    ("emotion", "the emotion (one of the checkpoint's styles)", cxxopts::value<std::string>())
    ("emotion2", "second emotion to interpolate with", cxxopts::value<std::string>()->default_value(""))
    ("mix", "interpolation gamma: 1 = --emotion, 0 = --emotion2", cxxopts::value<double>()->default_value("0.5"))
    ("intensity", "scale of the emotion one-hot", cxxopts::value<double>()->default_value("1"))
    ("seed", "random seed", cxxopts::value<uint64_t>()->default_value("0"))
    ("out", "output BVH", cxxopts::value<std::string>())
    ("features-out", "also write the normalised 20 fps features (.npy)", cxxopts::value<std::string>()->default_value(""))
    ("h,help", "show this help");
  add_settings_flags(opts);
  add_transcript_flags(opts);
  auto args = opts.parse(argc, argv);
  if (args.count("help")) {
    std::puts(opts.help({"", "model", "transcript"}).c_str());
    std::puts("Subcommands: dg-sample batch JOBS.csv [flags] (see dg-sample batch --help)");
    return 0;
  }
  const SampleSettings settings = read_settings_flags(args);
  DG_CHECK(args.count("audio"), "--audio is required");
  DG_CHECK(args.count("emotion"), "--emotion is required (it is never taken from the file name)");
  DG_CHECK(args.count("out"), "--out is required");
  SampleJob job;
  job.audio = args["audio"].as<std::string>();
  job.words = args["words"].as<std::string>();
  job.emotion = args["emotion"].as<std::string>();
  job.emotion2 = args["emotion2"].as<std::string>();
  job.mix = args["mix"].as<double>();
  job.intensity = args["intensity"].as<double>();
  job.seed = args["seed"].as<uint64_t>();
  job.out = args["out"].as<std::string>();
  job.features_out = args["features-out"].as<std::string>();
  apply_threads_flag(args);

  JobTranscriber transcriber(read_transcript_flags(args), args.count("transcribe") > 0, settings.progress,
                             !settings.word_vectors.empty());
  const SamplingModel model = load_sampling_model(args["checkpoint"].as<std::string>());
  job.words = transcriber.words_for(model, job);
  const JobResult r = run_sample_job(model, job, settings);
  std::printf("%s\n", job_summary(job, r, settings).c_str());
  return 0;
}

cli::Register reg("", "sample one file (default)", run);
}  // namespace
