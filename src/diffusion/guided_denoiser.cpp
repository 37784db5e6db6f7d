#include "diffusion/guided_denoiser.hpp"

#include <cstring>

#include "diffusion/gaussian.hpp"
#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {
// `rows` copies of `row` stacked along a new leading axis.  row (...) -> (rows, ...)
Tensor stack_copies(const Tensor& row, int64_t rows, const std::string& name) {
  std::vector<int64_t> dims{rows};
  for (int a = 0; a < row.ndim(); ++a) dims.push_back(row.dim(a));
  Tensor out = Tensor::empty(Shape(dims), name);
  for (int64_t r = 0; r < rows; ++r) std::memcpy(out.data() + r * row.numel(), row.data(), sizeof(real) * row.numel());
  return out;
}
}  // namespace

GuidedDenoiser::GuidedDenoiser(const Denoiser& model, const ClipCondition& c, const GuidanceOptions& g,
                               Precision precision)
    : model_(model), gamma_(g.gamma), batch_(g.mode == TwoPass::None ? 1 : 2) {
  DG_CHECK(!model.training(), "sampling needs the denoiser in eval mode");
  model.pack_weights(precision);  // once per model: every step reuses the packed Linear weights
  const DenoiserConfig& cfg = model.config();
  DG_CHECK(c.style.defined() && c.style.numel() == cfg.style_dim(), "condition style must have ", cfg.style_dim(),
           " values");
  const int64_t B = batch_;
  input_.x_t = Tensor::empty(Shape{B, cfg.n_poses, cfg.motion_dim}, "x_t");  // (B, M, D)
  input_.t.assign(static_cast<size_t>(B), 0);
  input_.style = stack_copies(c.style, B, "style");                            // (B, S)
  input_.seed = stack_copies(c.seed, B, "seed");                               // (B, N, D)
  input_.audio = stack_copies(c.audio, B, "audio");                            // (B, M, A)
  if (c.text.defined()) input_.text = stack_copies(c.text, B, "text");         // (B, M, V)
  input_.style_keep = Tensor::full(Shape{B}, 1, "style_keep");                 // (B,)
  input_.seed_keep = Tensor::full(Shape{B}, 1, "seed_keep");                   // (B,)
  if (g.mode == TwoPass::Guidance && g.silence.defined()) {
    DG_CHECK(g.silence.numel() == cfg.audio_dim, "guidance against silence: the silent speech feature has ",
             g.silence.numel(), " values, the model takes ", cfg.audio_dim);
    real* row1 = input_.audio.data() + cfg.n_poses * cfg.audio_dim;  // (M, A) of row 1
    for (int64_t m = 0; m < cfg.n_poses; ++m)
      std::memcpy(row1 + m * cfg.audio_dim, g.silence.data(), sizeof(real) * cfg.audio_dim);
  } else if (g.mode == TwoPass::Guidance) {
    input_.style_keep[1] = 0;
    input_.seed_keep[1] = g.keep_seed ? 1 : 0;
  } else if (g.mode == TwoPass::Interpolation) {
    DG_CHECK(g.style2.defined() && g.style2.numel() == cfg.style_dim(), "emotion interpolation needs a second style of ",
             cfg.style_dim(), " values");
    std::memcpy(input_.style.data() + cfg.style_dim(), g.style2.data(), sizeof(real) * cfg.style_dim());
  }
  clip_ = std::make_unique<DenoiserClip>(model, input_, precision);  // the per-clip part, once
}

Tensor GuidedDenoiser::operator()(const Tensor& x_t, int64_t t) {
  const DenoiserConfig& cfg = model_.config();
  const int64_t row = input_.x_t.numel() / batch_;
  DG_CHECK(x_t.numel() == row, "guided denoiser: x_t ", x_t.describe(), " is not one clip of ", row, " values");
  std::fill(input_.t.begin(), input_.t.end(), t);
  const Shape one = x_t.shape();
  if (batch_ == 1) return clip_->forward(x_t.reshape(Shape{1, cfg.n_poses, cfg.motion_dim}), input_.t).reshape(one);
  for (int64_t b = 0; b < batch_; ++b) std::memcpy(input_.x_t.data() + b * row, x_t.data(), sizeof(real) * row);
  const Tensor out = clip_->forward(input_.x_t, input_.t);  // (B, M, D)
  return guide(out.rows(0, 1).reshape(one), out.rows(1, 1).reshape(one), gamma_);
}

DG_NAMESPACE_END
