#include "diffusion/sequence_sampler.hpp"

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

Tensor sample_sequence(const Denoiser& model, const NoiseSchedule& base, const SequenceCondition& condition,
                       int64_t frames, const SequenceOptions& options, Generator& gen,
                       const SequenceProgress& progress) {
  const DenoiserConfig& cfg = model.config();
  DG_CHECK(frames >= 1, "sample_sequence: at least one frame is needed, got ", frames);
  DG_CHECK(condition.audio.defined() && condition.audio.ndim() == 2 && condition.audio.dim(1) == cfg.audio_dim,
           "speech features must be (frames, ", cfg.audio_dim, ") for this model, got ",
           condition.audio.defined() ? condition.audio.describe() : std::string("nothing"));
  if (cfg.has_text())
    DG_CHECK(condition.text.defined() && condition.text.ndim() == 2 && condition.text.dim(1) == cfg.text_dim,
             "word vectors must be (frames, ", cfg.text_dim, ") for this model");

  const ClipLayout layout{cfg.n_poses, cfg.n_seed};
  const NoiseSchedule schedule = sampling_schedule(base, options.sampler);
  ClipStitcher stitcher(layout, options.crossfade);
  const int64_t clips = layout.clips_for(frames);
  if (condition.audio_clips.defined())
    DG_CHECK(condition.audio_clips.shape() == Shape({clips, cfg.n_poses, cfg.audio_dim}), "per-clip speech features must be (",
             clips, ", ", cfg.n_poses, ", ", cfg.audio_dim, ") for ", frames, " frames, got ",
             condition.audio_clips.describe());
  if (condition.first_seed.defined())
    DG_CHECK(condition.first_seed.shape() == Shape({cfg.n_seed, cfg.motion_dim}), "the first clip's seed must be (",
             cfg.n_seed, ", ", cfg.motion_dim, ") for this model, got ", condition.first_seed.describe());
  const Shape clip_shape{1, cfg.n_poses, cfg.motion_dim};  // (1, M, D)
  for (int64_t k = 0; k < clips; ++k) {
    ClipCondition c;
    c.style = condition.style;
    c.seed = k == 0 && condition.first_seed.defined() ? condition.first_seed.clone("seed")
                                                      : stitcher.next_seed(cfg.motion_dim);  // (N, D)
    c.audio = condition.audio_clips.defined() ? condition.audio_clips.rows(k, 1).reshape(Shape{cfg.n_poses, cfg.audio_dim})
                                              : layout.clip_condition(condition.audio, k);  // (M, A)
    if (cfg.has_text()) c.text = layout.clip_condition(condition.text, k);  // (M, V)
    GuidedDenoiser predictor(model, c, options.guidance, options.precision);
    StepCallback on_step;
    if (progress) on_step = [&](int64_t done, int64_t total) { progress(k, done, total, clips); };
    const Tensor clip = sample_loop(
        schedule, options.sampler, [&](const Tensor& x_t, int64_t t) { return predictor(x_t, t); }, clip_shape, gen,
        on_step);
    stitcher.push(clip.reshape(Shape{cfg.n_poses, cfg.motion_dim}));
  }
  return stitcher.finish(frames);
}

DG_NAMESPACE_END
