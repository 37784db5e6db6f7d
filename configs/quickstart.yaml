# The quick start (scripts/quickstart.sh): the same code as the paper's model at a smaller size,
# trained on the synthetic dataset of `dg-prepare --synthetic` (built-in 81-d speech feature, no
# text) with a higher learning rate, so that it learns visibly in a few minutes on 2 cores.
# Two settings differ from DSG's (configs/zeroeggs.yaml keeps DSG's): the speech feature is
# z-scored, and the cross-local attention keeps a residual path. Measured on the synthetic set
# (3000 steps): the x0 error on clean input falls from 0.45 to 0.25 (window-mean baseline 0.78),
# its per-frame (high-pass) part from 0.28 to 0.10, and swapping the speech moves the prediction
# 0.12 instead of 0.02.
model:
  motion_dim: 1141
  n_poses: 88
  n_seed: 8
  latent_dim: 64
  style_latent: 16
  audio_latent: 32
  layers: 2
  heads: 4
  ff_size: 256
  local_heads: 8
  attention_window: 11
  local_residual: true  # keep each frame's detail through the cross-local attention (DSG: false)
  dropout: 0.1
  styles: [Happy, Sad, Neutral, Old, Angry, Relaxed]
diffusion:
  steps: 1000
  schedule: cosine
data:
  dataset: data/synthetic/dataset.h5
  audio_feature: zeggs-logmel81
  audio_dim: 81
  text: false
  load: auto  # memory up to 2 GiB of clips, else read each batch from the file (memory | stream)
  audio_normalization: zscore  # the built-in feature z-scored with the dataset's /stats/audio
train:
  batch_size: 32
  lr: 1.0e-3
  weight_decay: 0.0
  steps: 3000
  p_style_mask: 0.1
  p_seed_mask: 0.1
  seed: 0
  threads: 0
  log_every: 50
  val_every: 500
  val_batches: 2
  checkpoint_every: 1000
  keep_last: 2
  output_dir: runs/quickstart
