// Each emotion's mean seed: the average of the first N normalised frames of that emotion's
// training windows.
//
// Why: sampling a file starts clip 0 without a seed (the reference gives it zeros, the data
// mean). A trained model's posture follows its seed far more than its emotion input (posture
// follows the seed in ~90 % of windows, the emotion only at chance, at quick-start budgets),
// because training sees the emotion alone only in the few windows whose seed was dropped. So
// dg-train stores these means in every checkpoint and dg-sample starts clip 0 from the emotion's
// one: the posture the emotion asks for, in the form the model follows best.
#pragma once
#include <cstdint>

#include "tensor/tensor.hpp"
#include "train/window_dataset.hpp"

DG_NAMESPACE_BEGIN

// Where checkpoints hold them: (S, N, D) float, the model's style order.
inline constexpr const char* kEmotionSeedsPath = "/sampling/emotion_seeds";

// The mean seed of each style over every window of `windows`, in its one-hot order: (S, N, D).
// A style with no window gets zeros (the data mean), as a dropped seed would.
Tensor emotion_seed_means(const WindowDataset& windows, int64_t n_seed, int64_t n_styles);

DG_NAMESPACE_END
