# DiffuseStyleGesture on ZeroEGGS: the reference hyper-parameters of SPEC §3.
# WavLM-Large features (1024-d), no text. DSG's released checkpoint is at 450k steps.
model:
  motion_dim: 1141
  n_poses: 88
  n_seed: 8
  latent_dim: 256
  style_latent: 64
  audio_latent: 64
  layers: 8
  heads: 4
  ff_size: 1024
  local_heads: 8
  attention_window: 11
  dropout: 0.1
  styles: [Happy, Sad, Neutral, Old, Angry, Relaxed]
diffusion:
  steps: 1000
  schedule: cosine
data:
  dataset: data/zeroeggs/zeroeggs_wavlm.h5
  audio_feature: precomputed  # WavLM-Large last layer
  audio_dim: 1024
  text: false
  load: auto  # memory up to 2 GiB of clips, else read each batch from the file (memory | stream)
train:
  batch_size: 300
  lr: 3.0e-5
  weight_decay: 0.0
  beta1: 0.9
  beta2: 0.999
  eps: 1.0e-8
  steps: 450000
  p_style_mask: 0.1
  p_seed_mask: 0.1
  seed: 0
  threads: 0
  log_every: 100
  val_every: 5000
  val_batches: 4
  checkpoint_every: 10000
  keep_last: 3
  output_dir: runs/zeroeggs
