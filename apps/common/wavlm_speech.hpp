// Speech features from a sound file with our WavLM (nn/wavlm), shared by dg-prepare and dg-sample.
// The waveform is read as DSG's sample.py reads it: mono, resampled to 16 kHz, not normalised.
#pragma once
#include <memory>
#include <string>

#include "data/dataset_builder.hpp"
#include "nn/wavlm.hpp"

namespace dg {

enum class WavLMMode {
  Whole,       // extract_features on the whole file: (frames, dim) at 50 fps
  DsgWindows,  // DSG's 4.4 s windows, 88 frames each: (windows, 88, dim)
};

// dg-prepare's --wavlm-mode names: "dsg-windows" | "whole"; anything else is a usage error naming the option.
WavLMMode parse_wavlm_mode(const std::string& name);
const char* wavlm_mode_name(WavLMMode mode);

// Loads the model and prints "WAVLM.pt: sha256 <hex>, <layers> layers of <dim> (<MB> MB, <precision>)"
// to stderr, after a note when bf16 was asked for on a CPU without it. precision: of the packed
// products (WavLM's constructor): bf16 takes about 0.6x float32's time, its features within about
// 1% RMS of float32's.
std::unique_ptr<WavLM> load_wavlm_verbose(const std::string& path, Precision precision = Precision::Float32);

// The model at `path` in that precision, loaded (verbosely) on first use and kept for the
// program's lifetime, so a batch of sampling jobs loads WavLM once.
const WavLM& cached_wavlm(const std::string& path, Precision precision = Precision::Float32);

// The features of one speech file; a dg::Error naming the file when it is too short.
Tensor wavlm_speech_features(const WavLM& model, const std::string& speech, WavLMMode mode);

// dg-prepare --wavlm: the dataset's speech features from `model` (kept alive by the caller).
//   DsgWindows: every training window's own features, as DSG's training cache holds them
//               (dsg_wavlm_training_windows), in /audio_windows; the frame-aligned /audio from
//               DSG's sampling windows (dsg_wavlm_frames), what dg-sample feeds such a model.
//   Whole:      extract_features on the clip's whole speech, 50 fps resampled to `fps`.
// DsgWindows needs DSG's grid: 20 fps, 88-frame windows.
SpeechEncoder wavlm_dataset_encoder(const WavLM& model, WavLMMode mode, double fps, const WindowSpec& windows,
                                    double tolerance_s);

}  // namespace dg
