#include "wavlm_speech.hpp"

#include <cstdio>
#include <map>

#include "data/speech_input.hpp"
#include "nn/wavlm_windows.hpp"
#include "tensor/error.hpp"

namespace dg {

std::unique_ptr<WavLM> load_wavlm_verbose(const std::string& path) {
  auto m = WavLM::load(path);
  std::fprintf(stderr, "%s: sha256 %s, %lld layers of %lld (%.0f MB)\n", path.c_str(), m->sha256().c_str(),
               static_cast<long long>(m->config().encoder_layers), static_cast<long long>(m->config().encoder_embed_dim),
               double(m->weight_bytes()) / 1e6);
  return m;
}

const WavLM& cached_wavlm(const std::string& path) {
  static std::map<std::string, std::unique_ptr<WavLM>> models;
  auto& slot = models[path];
  if (!slot) slot = load_wavlm_verbose(path);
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

}  // namespace dg
