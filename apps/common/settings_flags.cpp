#include "settings_flags.hpp"

#include <cmath>
#include <cstdio>

#include "cli.hpp"
#include "smoothing_limits.hpp"
#include "tensor/bf16.hpp"
#include "tensor/error.hpp"

namespace dg {

void add_settings_flags(cxxopts::Options& opts) {
  // "*": where the checkpoint records another value (its training configuration's `sample`
  // section), that is the default instead (resolve_settings).
  opts.add_options("model")
    ("checkpoint", "checkpoint (HDF5) with weights, statistics, skeleton and diffusion schedule", cxxopts::value<std::string>(), "CK.h5")
    ("sampler", "ddim (the recommended setting) | ddpm (ancestral; the reference walks all 1000 steps)",
     cxxopts::value<std::string>()->default_value("ddim"))
    ("steps", "sampling steps (default: 50 for ddim *, all T of the model's diffusion for ddpm); fewer than T "
              "respace the schedule", cxxopts::value<int64_t>(), "N")
    ("eta", "DDIM eta (0 = deterministic, 1 = ancestral noise level) *", cxxopts::value<double>()->default_value("0"))
    ("guidance", "gamma against the masked condition (1 = one conditional pass) *", cxxopts::value<double>()->default_value("1"))
    ("guide-against", "what --guidance contrasts with: style+seed (the condition without them, the reference) | "
                      "style (without the emotion; the seed stays) | silence (the same emotion and seed hearing "
                      "silence: strengthens the gestures the speech drives) *",
     cxxopts::value<std::string>()->default_value("style+seed"))
    ("crossfade", "clip joins: linear (8 frames) | dsg (the released loop)", cxxopts::value<std::string>()->default_value("linear"))
    ("first-seed", "the first clip's seed: emotion (the emotion's mean seed from training, where the checkpoint "
                   "has them) | zeros (the data mean, as the reference)", cxxopts::value<std::string>()->default_value("emotion"))
    ("no-smooth", "skip the Savitzky-Golay smoothing before decoding *")
    ("smooth-window", "Savitzky-Golay window in 20 fps frames (odd) *", cxxopts::value<int>()->default_value("15"), "N")
    ("smooth-order", "Savitzky-Golay polynomial order (< the window) *", cxxopts::value<int>()->default_value("2"), "K")
    ("upsample", "20 -> 60 fps: slerp | linear | repeat (the reference: each pose held 3 frames)",
     cxxopts::value<std::string>()->default_value("slerp"))
    ("audio-fps", "frame rate of precomputed speech features (default: the rate recorded in the checkpoint; "
                  "20 for built-in-feature models)", cxxopts::value<double>(), "FPS")
    ("word-vectors", "fastText .bin or .vec for models with text (default: the file recorded in the checkpoint)",
     cxxopts::value<std::string>(), "FILE")
    ("wavlm", "for a WavLM-feature model: WavLM-Large.pt, so --audio can be a sound file", cxxopts::value<std::string>(),
     "FILE")
    ("no-progress", "no progress bar");
  cli::add_threads_option(opts, "model");
  // Precision of the denoiser's (and WavLM's) products (tensor/bf16.hpp): its own group, apart from the rest.
  opts.add_options("precision")
    ("precision", "float32 | bf16 (the Linear products in bfloat16 with float32 sums, on CPUs with AVX512-BF16; "
                  "elsewhere it falls back to float32 and says so). With --wavlm, WavLM's products too: about 0.6x "
                  "its float32 time, its features within about 1% RMS of float32's",
     cxxopts::value<std::string>()->default_value("float32"));
}

SampleSettings read_settings_flags(const cxxopts::ParseResult& args) {
  SampleSettings s;
  DG_USAGE_CHECK(args.count("checkpoint"), "--checkpoint CK.h5 is required");
  const std::string kind = args["sampler"].as<std::string>();
  DG_USAGE_CHECK(kind == "ddim" || kind == "ddpm", "--sampler must be ddim or ddpm, got '", kind, "'");
  s.sampler.kind = parse_sampler_kind(kind);
  s.sampler.steps = args.count("steps") ? args["steps"].as<int64_t>() : 0;
  DG_USAGE_CHECK(!args.count("steps") || s.sampler.steps >= 1, "--steps must be >= 1, got ", s.sampler.steps);
  s.given = {args.count("eta") > 0, args.count("guidance") > 0, args.count("guide-against") > 0,
             args.count("no-smooth") + args.count("smooth-window") + args.count("smooth-order") > 0};
  s.sampler.eta = args["eta"].as<double>();
  DG_USAGE_CHECK(s.sampler.eta >= 0 && std::isfinite(s.sampler.eta), "--eta must be >= 0, got ", s.sampler.eta);
  DG_USAGE_CHECK(s.sampler.kind == SamplerKind::Ddim || s.sampler.eta == 0, "--eta applies to --sampler ddim only");
  s.guidance = args["guidance"].as<double>();
  DG_USAGE_CHECK(std::isfinite(s.guidance), "--guidance must be a number");
  const std::string against = args["guide-against"].as<std::string>();
  const std::optional<GuideAgainst> guide = parse_guide_against(against);
  DG_USAGE_CHECK(guide.has_value(), "--guide-against must be style+seed, style or silence, got '", against, "'");
  s.guide_against = *guide;
  const std::string cf = args["crossfade"].as<std::string>();
  DG_USAGE_CHECK(cf == "linear" || cf == "dsg", "--crossfade must be linear or dsg, got '", cf, "'");
  s.crossfade = cf == "linear" ? Crossfade::Linear : Crossfade::Dsg;
  const std::string first_seed = args["first-seed"].as<std::string>();
  DG_USAGE_CHECK(first_seed == "emotion" || first_seed == "zeros", "--first-seed must be emotion or zeros, got '",
                 first_seed, "'");
  s.emotion_seed = first_seed == "emotion";
  s.smooth = !args.count("no-smooth");
  s.smooth_window = args["smooth-window"].as<int>();
  s.smooth_order = args["smooth-order"].as<int>();
  DG_USAGE_CHECK(valid_smooth_window(s.smooth_window), "--smooth-window must be an odd number of frames in [3, ",
                 kMaxSmoothWindow, "], got ", s.smooth_window);
  DG_USAGE_CHECK(valid_smooth_order(s.smooth_order, s.smooth_window), "--smooth-order must be in [0, ",
                 s.smooth_window - 1, "] for --smooth-window ", s.smooth_window, ", got ", s.smooth_order);
  s.upsample = args["upsample"].as<std::string>();
  DG_USAGE_CHECK(s.upsample == "repeat" || s.upsample == "linear" || s.upsample == "slerp",
                 "--upsample must be slerp, linear or repeat, got '", s.upsample, "'");
  if (args.count("audio-fps")) {
    s.audio_fps = args["audio-fps"].as<double>();
    DG_USAGE_CHECK(std::isfinite(s.audio_fps) && s.audio_fps > 0 && s.audio_fps <= 1000,
                   "--audio-fps must be in (0, 1000] (WavLM features are 50 fps), got ", s.audio_fps);
  }
  if (args.count("word-vectors")) s.word_vectors = args["word-vectors"].as<std::string>();
  if (args.count("wavlm")) s.wavlm = args["wavlm"].as<std::string>();
  s.progress = !args.count("no-progress");
  try {
    s.precision = parse_precision(args["precision"].as<std::string>(), "--precision");
  } catch (const Error& e) {
    DG_USAGE_CHECK(false, e.what());
  }
  if (const std::string note = precision_fallback_note(s.precision); !note.empty()) std::fprintf(stderr, "%s\n", note.c_str());
  cli::apply_threads_option(args);
  return s;
}

}  // namespace dg
