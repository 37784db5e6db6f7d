# The quick start (scripts/quickstart.sh): the same code as the paper's model at a smaller size,
# trained on the synthetic dataset of `dg-prepare --synthetic` (built-in 81-d speech feature, no
# text) with a higher learning rate, so that it learns visibly in about ten minutes on 2 cores.
# Two settings differ from DSG's (configs/zeroeggs.yaml keeps DSG's): the speech feature is
# z-scored, and the cross-local attention keeps a residual path. Width and seed dropout were
# chosen by measurement (dg-eval learning on the synthetic set, same data, 50-step DDIM):
#   latent 64, 3000 steps, seed dropped 10 %:  speech r 0.14 (control 0.06), FD 71.9
#   latent 128, 2000 steps, seed dropped 50 %: speech r 0.31 (control 0.06), FD 39.7
# (emotion accuracy near 0.28 in both, chance 0.17). On the synthetic set whose voice no longer
# names the emotion, with dg-sample's emotion seed, the 2000-step model gives speech r 0.13
# (control -0.03), emotion accuracy 0.47 (posture 0.92), FD 109: see README.md.
model:
  motion_dim: 1141
  n_poses: 88
  n_seed: 8
  latent_dim: 128
  style_latent: 32
  audio_latent: 64
  layers: 2
  heads: 4
  ff_size: 512
  local_heads: 4  # 32 channels per head, as DSG (256 / 8)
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
  steps: 2000
  p_style_mask: 0.1
  p_seed_mask: 0.5  # the style is learned only from seed-dropped windows (DSG: 0.1)
  seed: 0
  threads: 0
  log_every: 50
  val_every: 500
  val_batches: 2
  checkpoint_every: 1000
  keep_last: 2
  output_dir: runs/quickstart
