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

const cli::Usage kUsage{
    "--checkpoint CK.h5 --audio SPEECH --emotion E --out OUT.bvh [options]",
    {"dg-sample --checkpoint runs/quickstart/ckpt-00001000.h5 --audio speech.wav --emotion Happy --out happy.bvh",
     "dg-sample --checkpoint ck.h5 --audio speech_wavlm.npy --emotion Sad --emotion2 Happy --mix 0.3 --out mixed.bvh"},
    "The default sampler is 50-step DDIM; --sampler ddpm walks the model's whole diffusion (T steps, 20x slower).\n"
    "Every input, output folder, emotion and option is checked before the first sampling step.\n"
    "Many files with one model load: dg-sample batch JOBS.csv (see dg-sample batch --help).\n" +
        std::string(kRecommendedSettingsNote)};

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-sample", "speech (+ transcript) + emotion -> a BVH of any length");
  opts.add_options()
    ("audio", "speech (wav, flac, ...) or precomputed features (.npy, .h5)", cxxopts::value<std::string>(), "SPEECH")
    ("words", "word timings: TextGrid or 'start end word' lines", cxxopts::value<std::string>(), "FILE")
    ("transcribe", "no --words: transcribe the speech (PocketSphinx; automatic for text models) into <out>.words.tsv")
    ("emotion", "the emotion (one of the checkpoint's styles)", cxxopts::value<std::string>(), "E")
    ("emotion2", "second emotion to interpolate with (see --mix)", cxxopts::value<std::string>(), "E")
    ("mix", "with --emotion2: interpolation gamma in [0, 1]; 1 = --emotion, 0 = --emotion2 (default: 0.5)",
     cxxopts::value<double>(), "GAMMA")
    ("intensity", "scale of the emotion one-hot (> 0)", cxxopts::value<double>()->default_value("1"));
  cli::add_seed_option(opts, "random seed", "0");
  opts.add_options()
    ("out", "output BVH (60 fps)", cxxopts::value<std::string>(), "OUT.bvh")
    ("features-out", "also write the model's normalised 20 fps features (.npy or .csv; decode them with "
                     "dg-prepare bvh F --stats CK.h5)", cxxopts::value<std::string>(), "F");
  add_settings_flags(opts);
  add_transcript_flags(opts);
  const auto args = cli::parse(opts, argc, argv, kUsage);
  DG_USAGE_CHECK(args.count("audio"), "--audio is required");
  DG_USAGE_CHECK(args.count("emotion"), "--emotion is required (it is never taken from the file name)");
  DG_USAGE_CHECK(args.count("out"), "--out is required");
  DG_USAGE_CHECK(!args.count("mix") || args.count("emotion2"), "--mix needs --emotion2 (the emotion to mix with)");
  const SampleSettings flags = read_settings_flags(args);
  SampleJob job;
  job.audio = args["audio"].as<std::string>();
  if (args.count("words")) job.words = args["words"].as<std::string>();
  job.emotion = args["emotion"].as<std::string>();
  if (args.count("emotion2")) job.emotion2 = args["emotion2"].as<std::string>();
  if (args.count("mix")) job.mix = args["mix"].as<double>();
  DG_USAGE_CHECK(job.mix >= 0 && job.mix <= 1, "--mix must be in [0, 1] (1 = --emotion, 0 = --emotion2), got ", job.mix);
  job.intensity = args["intensity"].as<double>();
  DG_USAGE_CHECK(job.intensity > 0, "--intensity must be > 0, got ", job.intensity);
  job.seed = args["seed"].as<uint64_t>();
  job.out = args["out"].as<std::string>();
  if (args.count("features-out")) job.features_out = args["features-out"].as<std::string>();

  const SamplingModel model = load_sampling_model(args["checkpoint"].as<std::string>());
  const SampleSettings settings = resolve_settings(model, flags);
  check_job(model, job, settings);
  JobTranscriber transcriber(read_transcript_flags(args), args.count("transcribe") > 0, settings.progress,
                             !settings.word_vectors.empty());
  job.words = transcriber.words_for(model, job);
  const JobResult r = run_sample_job(model, job, settings);
  std::printf("%s\n", job_summary(job, r, settings).c_str());
  return 0;
}

cli::Register reg("", "sample one file (default)", run);
}  // namespace
