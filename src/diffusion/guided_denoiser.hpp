// The denoiser as an X0Predictor for one clip (SPEC §2 guidance and emotion interpolation).
//
// One pass:  x̂0 = G(x_t, t, c).
// Two passes, evaluated as ONE batch of 2 (row 0 = c, row 1 = c'):  x̂0 = γ·G(c) + (1 − γ)·G(c'),
//   Guidance:       c' = c with style and seed dropped (the masked condition c∅); γ = 1 is the
//                   plain conditional pass, γ > 1 extrapolates away from c∅.
//                   [ours] With keep_seed, c' drops the style only: γ > 1 then strengthens the
//                   emotion alone, while the seed (the continuity between clips) stays a plain
//                   condition.
//                   [ours] With `silence`, c' keeps style and seed and hears silence instead of
//                   the speech: γ > 1 then strengthens what the speech adds to the motion (the
//                   gestures), and nothing where the speech is silent anyway. Silence is a
//                   condition the model has seen (every pause), unlike a zeroed feature.
//   Interpolation:  c' = c with the second emotion; γ = 1 gives the first, γ = 0 the second.
// The condition tensors are assembled once per clip, and what depends on them alone (the style,
// seed and speech embeddings: DenoiserClip) is computed once; every step runs the rest in eval
// mode without building a graph.
#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "nn/denoiser.hpp"

DG_NAMESPACE_BEGIN

enum class TwoPass { None, Guidance, Interpolation };

// One clip's condition (batch 1 in the caller's view).
struct ClipCondition {
  Tensor style;  // (S) one-hot, scaled one-hot or any mix
  Tensor seed;   // (N, D) normalised seed frames
  Tensor audio;  // (M, A) speech features
  Tensor text;   // (M, V) word vectors; undefined for models without text
};

struct GuidanceOptions {
  TwoPass mode = TwoPass::None;
  double gamma = 1.0;
  bool keep_seed = false;  // Guidance only: c' keeps the seed and drops the style alone
  Tensor silence;          // (A) Guidance only: when defined, c' is c with this speech feature in every frame
  Tensor style2;  // (S) the second emotion, Interpolation only
};

class GuidedDenoiser {
 public:
  // The model must be in eval mode (no dropout, no random masks). Its Linear weights are packed
  // once in `precision` (bf16: the VDPBF16PS products, where the CPU has them; Module::pack_weights).
  GuidedDenoiser(const Denoiser& model, const ClipCondition& condition, const GuidanceOptions& guidance,
                 Precision precision = Precision::Float32);
  // x_t (1, M, D) at timestep t of the original process -> x̂0 (1, M, D)
  Tensor operator()(const Tensor& x_t, int64_t t);
  int64_t batch() const { return batch_; }  // 1 or 2 rows per forward

 private:
  const Denoiser& model_;
  double gamma_;
  int64_t batch_;
  DenoiserInput input_;  // x_t (B, M, D) rewritten per step (B = 2); the condition rows fixed
  std::unique_ptr<DenoiserClip> clip_;  // what the steps share, computed once from input_
};

DG_NAMESPACE_END
