#include "settings_flags.hpp"

#include <cmath>

#include "tensor/error.hpp"
#include "tensor/threads.hpp"

namespace dg {

void add_settings_flags(cxxopts::Options& opts) {
  opts.add_options("model")
    ("checkpoint", "checkpoint (HDF5) with weights, statistics and skeleton", cxxopts::value<std::string>())
    ("sampler", "ddpm (ancestral) | ddim", cxxopts::value<std::string>()->default_value("ddpm"))
    ("steps", "sampling steps; 1000 = the reference, fewer respace the schedule", cxxopts::value<int64_t>()->default_value("1000"))
    ("eta", "DDIM eta (0 = deterministic, 1 = ancestral noise level)", cxxopts::value<double>()->default_value("0"))
    ("guidance", "gamma against the masked condition (1 = one conditional pass)", cxxopts::value<double>()->default_value("1"))
    ("crossfade", "clip joins: linear (8 frames) | dsg (the released loop)", cxxopts::value<std::string>()->default_value("linear"))
    ("no-smooth", "skip the Savitzky-Golay smoothing before decoding")
    ("upsample", "20 -> 60 fps: repeat | linear | slerp", cxxopts::value<std::string>()->default_value("repeat"))
    ("audio-fps", "frame rate of precomputed speech features (default: 20 for built-in-feature models, 50 otherwise)",
     cxxopts::value<double>()->default_value("0"))
    ("word-vectors", "fastText .bin or .vec for models with text", cxxopts::value<std::string>()->default_value(""))
    ("wavlm", "for a WavLM-feature model: WavLM-Large.pt, so --audio can be a sound file",
     cxxopts::value<std::string>()->default_value(""))
    ("threads", "threads (0 = all cores)", cxxopts::value<int>()->default_value("0"))
    ("no-progress", "no progress bar");
}

SampleSettings read_settings_flags(const cxxopts::ParseResult& args) {
  SampleSettings s;
  DG_CHECK(args.count("checkpoint"), "--checkpoint is required");
  s.sampler.kind = parse_sampler_kind(args["sampler"].as<std::string>());
  s.sampler.steps = args["steps"].as<int64_t>();
  DG_CHECK(s.sampler.steps >= 1 && s.sampler.steps <= 1000, "--steps must be in [1, 1000], got ", s.sampler.steps);
  s.sampler.eta = args["eta"].as<double>();
  DG_CHECK(s.sampler.eta >= 0 && std::isfinite(s.sampler.eta), "--eta must be >= 0, got ", s.sampler.eta);
  DG_CHECK(s.sampler.kind == SamplerKind::Ddim || s.sampler.eta == 0, "--eta applies to --sampler ddim only");
  s.guidance = args["guidance"].as<double>();
  DG_CHECK(std::isfinite(s.guidance), "--guidance must be a number");
  const std::string cf = args["crossfade"].as<std::string>();
  DG_CHECK(cf == "linear" || cf == "dsg", "--crossfade must be linear or dsg, got '", cf, "'");
  s.crossfade = cf == "linear" ? Crossfade::Linear : Crossfade::Dsg;
  s.smooth = !args.count("no-smooth");
  s.upsample = args["upsample"].as<std::string>();
  DG_CHECK(s.upsample == "repeat" || s.upsample == "linear" || s.upsample == "slerp",
           "--upsample must be repeat, linear or slerp, got '", s.upsample, "'");
  s.audio_fps = args["audio-fps"].as<double>();
  DG_CHECK(s.audio_fps >= 0, "--audio-fps must be > 0");
  s.word_vectors = args["word-vectors"].as<std::string>();
  s.wavlm = args["wavlm"].as<std::string>();
  s.progress = !args.count("no-progress");
  return s;
}

void apply_threads_flag(const cxxopts::ParseResult& args) {
  const int n = args["threads"].as<int>();
  DG_CHECK(n >= 0, "--threads must be >= 0, got ", n);
  set_num_threads(n > 0 ? n : default_num_threads());
}

}  // namespace dg
