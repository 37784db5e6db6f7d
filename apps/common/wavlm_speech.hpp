// Speech features from a sound file with our WavLM (nn/wavlm), shared by dg-prepare and dg-sample.
// The waveform is read as DSG's sample.py reads it: mono, resampled to 16 kHz, not normalised.
#pragma once
#include <memory>
#include <string>

#include "nn/wavlm.hpp"

namespace dg {

enum class WavLMMode {
  Whole,       // extract_features on the whole file: (frames, dim) at 50 fps
  DsgWindows,  // DSG's 4.4 s windows, 88 frames each: (windows, 88, dim)
};

// Loads the model and prints "WAVLM.pt: sha256 <hex>, <layers> layers of <dim> (<MB> MB)" to stderr.
std::unique_ptr<WavLM> load_wavlm_verbose(const std::string& path);

// The model at `path`, loaded (verbosely) on first use and kept for the program's lifetime, so a
// batch of sampling jobs loads WavLM once.
const WavLM& cached_wavlm(const std::string& path);

// The features of one speech file; a dg::Error naming the file when it is too short.
Tensor wavlm_speech_features(const WavLM& model, const std::string& speech, WavLMMode mode);

}  // namespace dg
