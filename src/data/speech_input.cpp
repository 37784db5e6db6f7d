#include "data/speech_input.hpp"

#include "data/loudness.hpp"

DG_NAMESPACE_BEGIN

Audio prepare_speech(const std::string& path, const SpeechInputOptions& options) {
  Audio a = load_speech(path, options.rate);
  if (options.normalise_loudness && a.samples.size() >= static_cast<size_t>(0.4 * a.rate))
    normalize_loudness_ebur128(a.samples, a.rate, options.target_lufs);
  return a;
}

DG_NAMESPACE_END
