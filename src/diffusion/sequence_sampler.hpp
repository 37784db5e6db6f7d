// A whole file of motion from per-frame conditions (SPEC §4): K = ⌈frames/80⌉ clips of M = 88
// frames, each sampled with the seed chained from the previous clip's raw output, joined by
// ClipStitcher (root snapping, crossfade), the zero-speech prefix dropped and the length cut.
//
// Clips depend on each other through the seed, so they run one after another; the work inside
// a clip (the 1 or 2 rows of every forward) is batched by GuidedDenoiser.
#pragma once
#include <cstdint>
#include <functional>

#include "diffusion/guided_denoiser.hpp"
#include "diffusion/sampler.hpp"
#include "diffusion/stitch.hpp"

DG_NAMESPACE_BEGIN

struct SequenceCondition {
  Tensor audio;  // (F, A) speech features at the motion rate; frames beyond F count as silence
  // Optional (K, M, A): clip k's own speech features (a model trained on per-window features,
  // e.g. DSG's WavLM windows), used instead of clip k's rows of `audio`.
  Tensor audio_clips;
  Tensor text;   // (F, V) word vectors; undefined for models without text
  Tensor style;  // (S)
  // Optional (N, D): clip 0's seed. Undefined = zeros, the data mean (the reference). A trained
  // model follows its seed's posture closely, so starting from the emotion's mean seed (what
  // dg-train stores as /sampling/emotion_seeds) gives the posture of the emotion asked for.
  Tensor first_seed;
};

struct SequenceOptions {
  SamplerOptions sampler;
  GuidanceOptions guidance;
  Crossfade crossfade = Crossfade::Linear;
  Precision precision = Precision::Float32;  // of the denoiser's Linear products (GuidedDenoiser)
};

// Called after every step with (clip, step done in that clip, steps per clip, clips).
using SequenceProgress = std::function<void(int64_t clip, int64_t step, int64_t steps, int64_t clips)>;

// The normalised motion of `frames` frames.  -> (frames, D)
// `base` is the model's T-step schedule; `gen` supplies x_T and the step noise of each clip in
// order, so equal generator states give equal outputs.
Tensor sample_sequence(const Denoiser& model, const NoiseSchedule& base, const SequenceCondition& condition,
                       int64_t frames, const SequenceOptions& options, Generator& gen,
                       const SequenceProgress& progress = {});

DG_NAMESPACE_END
