// dg-prepare audio SPEECH -o OUT.npy|OUT.csv: the built-in 81-d speech feature of one file, so
// the representation can be inspected and compared with other implementations.
#include <cxxopts.hpp>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <iomanip>

#include "cli.hpp"
#include "data/speech_feature.hpp"
#include "data/speech_input.hpp"
#include "tensor/atomic_file.hpp"
#include "tensor/error.hpp"
#include "tensor/npy.hpp"
#include "wavlm_speech.hpp"

namespace {

void write_csv(const std::string& path, const dg::FeatureMatrix& m) {
  std::ostringstream out;
  out << std::setprecision(9);
  for (int64_t t = 0; t < m.rows(); ++t)
    for (int64_t c = 0; c < m.cols(); ++c) out << m(t, c) << (c + 1 == m.cols() ? '\n' : ',');
  dg::write_file_atomically(path, out.str());
}

int write_wavlm_features(const std::string& model_path, const std::string& in, const std::string& out, bool windows,
                         dg::Precision precision) {
  DG_CHECK(out.size() >= 4 && out.compare(out.size() - 4, 4, ".npy") == 0, "output '", out, "' must end in .npy");
  const auto model = dg::load_wavlm_verbose(model_path, precision);
  const dg::Tensor f = dg::wavlm_speech_features(*model, in, windows ? dg::WavLMMode::DsgWindows : dg::WavLMMode::Whole);
  dg::write_npy(out, f);
  std::printf("%s: WavLM features %s -> %s\n", in.c_str(), f.shape().str().c_str(), out.c_str());
  return 0;
}

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-prepare audio", "the built-in 81-d speech feature (ZeroEGGS log-mel + energy) of one file");
  opts.add_options()
    ("input", "speech file (wav, flac, ogg, ...)", cxxopts::value<std::string>())
    ("o,output", "output .npy (float32, frames x 81) or .csv", cxxopts::value<std::string>())
    ("fps", "output frame rate", cxxopts::value<double>()->default_value("20"))
    ("frames", "number of output frames (default: floor(seconds * fps))", cxxopts::value<int64_t>())
    ("no-static-gain", "skip our static EBU R128 gain to -23 LUFS")
    ("no-zeggs-loudnorm", "skip ZeroEGGS' -20 LUFS normalisation before the log-mel")
    ("wavlm", "instead: WavLM final-layer features from this WavLM .pt (e.g. WavLM-Large.pt), "
              "(frames, dim) float32 .npy at 50 fps", cxxopts::value<std::string>(), "FILE")
    ("dsg-windows", "with --wavlm: DSG's per-window features, (windows, 88, dim), one 4.4 s window per 4 s")
    ("precision", "with --wavlm: float32 | bf16 (WavLM's products in bfloat16 with float32 sums on CPUs with "
                  "AVX512-BF16: about 0.6x the float32 time, features within about 1% RMS of float32's; elsewhere "
                  "float32, with a note)", cxxopts::value<std::string>()->default_value("float32"));
  opts.parse_positional({"input"});
  const auto args = dg::cli::parse(opts, argc, argv,
                                   {"SPEECH -o OUT.npy|OUT.csv [--wavlm WavLM-Large.pt [--dsg-windows]] [options]",
                                    {"dg-prepare audio speech.wav -o speech_features.npy",
                                     "dg-prepare audio speech.wav --wavlm WavLM-Large.pt -o speech_wavlm.npy"}, ""});
  DG_USAGE_CHECK(args.count("input"), "no input file: dg-prepare audio SPEECH -o OUT.npy");
  DG_USAGE_CHECK(args.count("output"), "no output file: give -o OUT.npy or OUT.csv");
  const std::string in = args["input"].as<std::string>(), out = args["output"].as<std::string>();
  DG_USAGE_CHECK((out.size() >= 4 && out.compare(out.size() - 4, 4, ".csv") == 0) ||
                     (out.size() >= 4 && out.compare(out.size() - 4, 4, ".npy") == 0),
                 "the output '", out, "' must end in .npy or .csv");
  const dg::Precision precision = dg::parse_precision(args["precision"].as<std::string>(), "--precision");
  if (args.count("wavlm"))
    return write_wavlm_features(args["wavlm"].as<std::string>(), in, out, args.count("dsg-windows") > 0, precision);
  DG_USAGE_CHECK(!args.count("dsg-windows"), "--dsg-windows needs --wavlm");
  DG_USAGE_CHECK(!args.count("precision"), "--precision needs --wavlm (the built-in feature has no products)");
  const double fps = args["fps"].as<double>();
  DG_USAGE_CHECK(std::isfinite(fps) && fps > 0 && fps <= 1000, "--fps must be in (0, 1000], got ", fps);
  DG_USAGE_CHECK(!args.count("frames") || (args["frames"].as<int64_t>() >= 1 && args["frames"].as<int64_t>() <= 100000000),
                 "--frames must be in [1, 1e8], got ", args["frames"].as<int64_t>());

  dg::SpeechInputOptions input;
  input.normalise_loudness = !args.count("no-static-gain");
  const dg::Audio speech = dg::prepare_speech(in, input);
  dg::SpeechFeatureConfig cfg;
  cfg.loudness_normalise = !args.count("no-zeggs-loudnorm");
  DG_CHECK(!cfg.loudness_normalise || speech.samples.size() >= static_cast<size_t>(0.4 * speech.rate), in, ": ",
           speech.seconds(), " s of speech; ZeroEGGS' loudness normalisation measures at least 400 ms (give "
           "--no-zeggs-loudnorm to skip it)");
  const int64_t frames = args.count("frames") ? args["frames"].as<int64_t>()
                                              : dg::frames_covered(speech.samples.size(), speech.rate, fps);
  const dg::FeatureMatrix f = dg::zeggs_speech_feature(speech.samples, fps, frames, cfg);  // (frames, 81)

  if (out.size() >= 4 && out.compare(out.size() - 4, 4, ".csv") == 0) {
    write_csv(out, f);
  } else {
    DG_CHECK(out.size() >= 4 && out.compare(out.size() - 4, 4, ".npy") == 0, "output '", out, "' must end in .npy or .csv");
    dg::write_npy(out, {f.rows(), f.cols()}, std::vector<double>(f.data(), f.data() + f.size()), false);
  }
  std::printf("%s: %.2f s of speech -> %lld x %lld features at %g fps -> %s\n", in.c_str(), speech.seconds(),
              static_cast<long long>(f.rows()), static_cast<long long>(f.cols()), fps, out.c_str());
  return 0;
}

dg::cli::Register reg("audio", "the built-in 81-d speech feature of one file (.npy/.csv)", run);

}  // namespace
