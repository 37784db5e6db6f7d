// One dg-sample job: a speech file (+ transcript) and an emotion -> a BVH (and optionally the
// normalised 20 fps features). Jobs share one loaded SamplingModel and the sampler settings.
#pragma once
#include <cstdint>
#include <optional>
#include <string>

#include "diffusion/sequence_sampler.hpp"
#include "progress.hpp"
#include "sampling_model.hpp"

namespace dg {

struct SampleJob {
  std::string audio;        // .wav/.flac/... (built-in feature) or .npy/.h5 (precomputed features)
  std::string words;        // TextGrid or "start end word" lines; "" = none
  std::string emotion;      // required: never taken from the file name
  std::string emotion2;     // "" = no interpolation
  double mix = 0.5;         // γ of the interpolation, in [0, 1]: 1 = emotion, 0 = emotion2
  double intensity = 1.0;   // the one-hot is scaled by this
  uint64_t seed = 0;
  std::string out;          // .bvh
  std::string where;        // "jobs.csv:3" for messages about a batch row; "" on the command line
  std::string features_out; // "" = none; else (frames, D) normalised 20 fps features, .npy or .csv
};

// The second pass of --guidance: the condition with style and seed dropped (the reference), with
// the style dropped, or with silence in place of the speech.
enum class GuideAgainst { StyleSeed, Style, Silence };
// "style+seed" | "style" | "silence" (the option's and the checkpoint attribute's spelling); nullopt otherwise.
std::optional<GuideAgainst> parse_guide_against(const std::string& name);

// Which of the settings below the command line set; the others take the checkpoint's recorded
// recommendation (SamplingModel::recommended) in resolve_settings, where it has one.
struct SettingsGiven {
  bool eta = false, guidance = false, guide_against = false, smoothing = false;
};

struct SampleSettings {
  SamplerOptions sampler{SamplerKind::Ddim, 0, 0.0};  // ddpm/ddim, steps (0 = the default, see resolve_settings), η
  double guidance = 1.0;       // γ against the masked condition; 1 = one conditional pass
  GuideAgainst guide_against = GuideAgainst::StyleSeed;  // what --guidance's second pass changes
  Crossfade crossfade = Crossfade::Linear;
  bool smooth = true;          // Savitzky–Golay (smooth_window, smooth_order) before decoding
  int smooth_window = 15;      // frames at 20 fps, odd
  int smooth_order = 2;        // polynomial order, < smooth_window
  std::string upsample = "slerp";   // 20 -> 60 fps: repeat | linear | slerp
  double audio_fps = 0;        // frame rate of precomputed speech features; 0 = as recorded in the checkpoint
  std::string word_vectors;    // fastText .bin / .vec for text models
  std::string wavlm;           // WavLM .pt: turns a sound file into a WavLM model's speech features
  bool emotion_seed = true;    // clip 0 starts from the emotion's mean seed when the checkpoint has them; false: zeros
  bool progress = true;
  Precision precision = Precision::Float32;  // --precision: the denoiser's Linear products, and WavLM's (--wavlm)
  SettingsGiven given;         // what the command line set (the rest may come from the checkpoint)
};

struct JobResult {
  int64_t frames_60 = 0;       // BVH frames written
  int64_t frames_20 = 0;       // feature frames sampled
  int64_t clips = 0;
  double speech_seconds = 0;
  double compute_seconds = 0;  // sampling and decoding
};

// The settings completed from the model and checked against it: --steps 0 becomes 50 for DDIM
// and the model's T for DDPM, and may not exceed T; --word-vectors defaults to the file the
// training set was built with; a --audio-fps unlike the training set's is noted.
SampleSettings resolve_settings(const SamplingModel& model, SampleSettings settings);

// Whether --audio names speech features (.npy, .h5, .hdf5) rather than a sound file.
bool is_feature_file(const std::string& path);

// Everything about one job that can be checked before sampling: value ranges, the inputs exist,
// the emotions are the model's, the outputs' folders exist and are writable, their extensions.
void check_job(const SamplingModel& model, const SampleJob& job, const SampleSettings& settings);

// check_job, then reads the inputs, samples, decodes and writes the outputs atomically. Bad
// inputs are dg::Errors naming the file.
JobResult run_sample_job(const SamplingModel& model, const SampleJob& job, const SampleSettings& settings);

// "wrote speech.bvh: 600 frames (10.00 s at 60 fps), 3 clips x 50 steps in 1.2 s = 0.12 s per
// second of motion (8.3x faster than real time)"
std::string job_summary(const SampleJob& job, const JobResult& r, const SampleSettings& settings);

}  // namespace dg
