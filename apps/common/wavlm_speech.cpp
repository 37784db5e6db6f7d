#include "wavlm_speech.hpp"

#include <cstdio>
#include <map>

#include "cli.hpp"
#include "data/precomputed_features.hpp"
#include "data/speech_input.hpp"
#include "nn/wavlm_windows.hpp"
#include "tensor/error.hpp"

namespace dg {

std::unique_ptr<WavLM> load_wavlm_verbose(const std::string& path, Precision precision) {
  const std::string fallback = precision_fallback_note(precision);
  if (!fallback.empty()) std::fprintf(stderr, "%s: %s\n", path.c_str(), fallback.c_str());
  auto m = WavLM::load(path, precision);
  std::fprintf(stderr, "%s: sha256 %s, %lld layers of %lld (%.0f MB, %s)\n", path.c_str(), m->sha256().c_str(),
               static_cast<long long>(m->config().encoder_layers), static_cast<long long>(m->config().encoder_embed_dim),
               double(m->weight_bytes()) / 1e6, precision_name(m->precision()));
  return m;
}

const WavLM& cached_wavlm(const std::string& path, Precision precision) {
  static std::map<std::pair<std::string, Precision>, std::unique_ptr<WavLM>> models;
  auto& slot = models[{path, effective_precision(precision)}];
  if (!slot) slot = load_wavlm_verbose(path, precision);
  return *slot;
}

Tensor wavlm_speech_features(const WavLM& model, const std::string& speech, WavLMMode mode) {
  SpeechInputOptions input;
  input.normalise_loudness = false;  // DSG feeds WavLM the waveform as it is
  const Audio a = prepare_speech(speech, input);
  std::vector<real> s(a.samples.begin(), a.samples.end());
  try {
    if (mode == WavLMMode::DsgWindows) return dsg_wavlm_windows(model, s);
    return model.extract_features(s.data(), static_cast<int64_t>(s.size()));
  } catch (const Error& e) {
    DG_FAIL(speech, ": ", e.what());
  }
}

WavLMMode parse_wavlm_mode(const std::string& name) {
  DG_USAGE_CHECK(name == "dsg-windows" || name == "whole", "--wavlm-mode: '", name,
                 "' is not a mode (expected dsg-windows or whole)");
  return name == "whole" ? WavLMMode::Whole : WavLMMode::DsgWindows;
}

const char* wavlm_mode_name(WavLMMode mode) { return mode == WavLMMode::DsgWindows ? "dsg-windows" : "whole"; }

namespace {
FeatureMatrix to_matrix(const Tensor& t, int64_t rows) {  // (rows, numel / rows), float64
  FeatureMatrix m(rows, t.numel() / rows);
  for (int64_t i = 0; i < t.numel(); ++i) m.data()[i] = t[i];
  return m;
}
}  // namespace

SpeechEncoder wavlm_dataset_encoder(const WavLM& model, WavLMMode mode, double fps, const WindowSpec& windows,
                                    double tolerance_s) {
  if (mode == WavLMMode::DsgWindows)
    DG_USAGE_CHECK(fps == 20 && windows.window == kDsgWindowFrames, "--wavlm-mode dsg-windows works on DSG's grid: "
                   "--fps 20 and --window 88 (got --fps ", fps, ", --window ", windows.window,
                   "); use --wavlm-mode whole for another grid");
  SpeechEncoder e;
  e.audio_windows = mode == WavLMMode::DsgWindows;
  e.wavlm.mode = wavlm_mode_name(mode);
  e.wavlm.sha256 = model.sha256();
  e.wavlm.file = model.source_path();
  e.encode = [&model, mode, fps, windows, tolerance_s](PreparedClip& c) {
    const int64_t F = c.frames();
    const std::vector<real>& s = c.speech_16k;
    if (mode == WavLMMode::Whole) {
      const Tensor f = model.extract_features(s.data(), static_cast<int64_t>(s.size()));  // (T, D), 50 fps for Large
      c.audio = precomputed_to_motion_rate(to_matrix(f, f.dim(0)), model.config().frame_rate(), fps, F,
                                           c.name + ": WavLM features", tolerance_s);
      return;
    }
    std::vector<int64_t> starts;
    for (int64_t k = 0; k < windows.count(F); ++k) starts.push_back(k * windows.stride);
    const Tensor w = dsg_wavlm_training_windows(model, s, F, starts);  // (n, 88, D)
    c.audio_windows = to_matrix(w, w.dim(0) * w.dim(1));
    c.audio = to_matrix(dsg_wavlm_frames(model, s, F), F);  // (F, D)
  };
  return e;
}

}  // namespace dg
