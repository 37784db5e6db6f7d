#include "diffusion/stitch.hpp"

#include <algorithm>
#include <cstring>

DG_NAMESPACE_BEGIN

int64_t ClipLayout::clips_for(int64_t frames) const {
  DG_CHECK(n_poses > n_seed && n_seed >= 0, "clip layout: n_poses (", n_poses, ") must exceed n_seed (", n_seed, ")");
  return std::max<int64_t>(1, (frames + stride() - 1) / stride());
}

Tensor ClipLayout::clip_condition(const Tensor& per_frame, int64_t clip) const {
  DG_CHECK(per_frame.ndim() == 2, "clip_condition: per-frame features must be (frames, C), got ", per_frame.describe());
  const int64_t frames = per_frame.dim(0), C = per_frame.dim(1);
  Tensor out = Tensor::zeros({n_poses, C}, per_frame.name() + ".clip" + std::to_string(clip));
  const int64_t first = stride() * clip - n_seed;
  for (int64_t r = 0; r < n_poses; ++r) {
    const int64_t src = first + r;
    if (src >= 0 && src < frames) std::memcpy(out.data() + r * C, per_frame.data() + src * C, sizeof(real) * C);
  }
  return out;
}

ClipStitcher::ClipStitcher(ClipLayout layout, Crossfade mode, int64_t root_dims)
    : layout_(layout), mode_(mode), root_dims_(root_dims) {}

Tensor ClipStitcher::next_seed(int64_t feature_dim) const {
  if (!previous_raw_.defined()) return Tensor::zeros({layout_.n_seed, feature_dim}, "seed");
  return previous_raw_.rows(layout_.n_poses - layout_.n_seed, layout_.n_seed).clone("seed");
}

void ClipStitcher::push(const Tensor& clip) {
  const int64_t M = layout_.n_poses, N = layout_.n_seed;
  DG_CHECK(clip.ndim() == 2 && clip.dim(0) == M, "stitch: a clip must be (", M, ", D), got ", clip.describe());
  const int64_t D = clip.dim(1);
  if (!previous_raw_.defined()) {
    dim_ = D;
    joined_.assign(clip.data(), clip.data() + M * D);
    rows_ = M;
    previous_raw_ = clip.clone("previous_clip");
    return;
  }
  DG_CHECK(D == dim_, "stitch: clip width ", D, " differs from the previous clips' ", dim_);
  // Root snapping: shift the clip's root position so its frame 0 lands on frame M − N of the
  // previous clip as it stands in the output.
  Tensor cur = clip.clone("clip");
  const real* anchor = joined_.data() + (rows_ - N) * D;
  for (int64_t d = 0; d < std::min(root_dims_, D); ++d) {
    const real shift = anchor[d] - cur[d];
    for (int64_t r = 0; r < M; ++r) cur[r * D + d] += shift;
  }
  // Blend the N overlapping frames into the clip's first N, then replace the previous clip's
  // last N frames with them.
  for (int64_t j = 0; j < N; ++j) {
    double w_old;
    if (mode_ == Crossfade::Linear) w_old = static_cast<double>(N - j) / (N + 1);
    else w_old = j == 0 ? 0.5 : 0.0;
    const real* old_row = joined_.data() + (rows_ - N + j) * D;
    real* row = cur.data() + j * D;
    for (int64_t d = 0; d < D; ++d) row[d] = static_cast<real>(w_old * old_row[d] + (1 - w_old) * row[d]);
  }
  joined_.resize((rows_ - N) * D);
  joined_.insert(joined_.end(), cur.data(), cur.data() + M * D);
  rows_ += M - N;
  previous_raw_ = clip.clone("previous_clip");
}

Tensor ClipStitcher::finish(int64_t frames) const {
  const int64_t N = layout_.n_seed;
  DG_CHECK(rows_ > 0, "stitch: no clips were generated");
  DG_CHECK(frames >= 0 && frames <= rows_ - N, "stitch: ", frames, " frames requested but the clips cover only ",
           rows_ - N);
  Tensor out = Tensor::empty({frames, dim_}, "motion");
  std::memcpy(out.data(), joined_.data() + N * dim_, sizeof(real) * frames * dim_);
  return out;
}

DG_NAMESPACE_END
