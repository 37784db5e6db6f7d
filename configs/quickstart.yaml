# The quick start (scripts/quickstart.sh): the same code as the paper's model at a smaller size,
# trained on the synthetic dataset of `dg-prepare --synthetic` (built-in 81-d speech feature, no
# text) with a higher learning rate, so that it learns visibly in a few minutes on 2 cores.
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
train:
  batch_size: 32
  lr: 1.0e-3
  weight_decay: 0.0
  steps: 800
  p_style_mask: 0.1
  p_seed_mask: 0.1
  seed: 0
  threads: 0
  log_every: 50
  val_every: 200
  val_batches: 2
  checkpoint_every: 400
  keep_last: 2
  output_dir: runs/quickstart
