# The quick start (scripts/quickstart.sh): the same code as the paper's model at a smaller size,
# trained on the synthetic dataset of `dg-prepare --synthetic` (built-in 81-d speech feature, no
# text) with a higher learning rate, so that it learns visibly in about ten minutes on 2 cores.
# Settings that differ from DSG's (configs/zeroeggs.yaml keeps DSG's): the speech feature is
# z-scored, the cross-local attention keeps a residual path, the seed is dropped half the time,
# the loss has a frame-difference term, the checkpoints hold an average of the weights, and the
# model is sampled with 100 DDIM steps with noise (η = 1), guidance against silence and lighter
# smoothing (the sample section, recorded in the checkpoint).
# Each was chosen by measurement (dg-eval learning on the synthetic set of a fresh clone, 6
# held-out speeches × 6 emotions, 2000 steps unless said; README.md has the table):
#   without velocity_loss, sampled η 0, SG 15: speech r 0.13, emotion 47 %, FD 109
#     (unsmoothed it follows the speech, r 0.52, but jitters: root jerk 10× the data's)
#   velocity_loss 10, same sampling:           speech r 0.16, emotion 31 %, FD 53 (jitter gone)
#   + η 1, SG 7, guidance 1.5 against silence: speech r 0.40, emotion 78 %, FD 53
#   + ema_decay 0.998:                         speech r 0.45, emotion 89 %, FD 47
#   + guidance 2:                              speech r 0.48, emotion 86 %, FD 57
#   + 2400 steps, sampled with 100 DDIM steps: speech r 0.53, emotion 86 %, FD 54
#     (three sampling seeds: r 0.53, 0.51, 0.54; 2400 steps with 50 DDIM steps: 0.50)
#   (tried and left out: dropout 0, r 0.48 but emotion 42 %; a cosine learning-rate decay,
#   r 0.42, emotion 89 %, FD 64, validation loss worse; attention_window 22 with dropout 0;
#   beats on the locally loudest words in the synthetic data, r 0.48 as before)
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
  steps: 2400
  p_style_mask: 0.1
  p_seed_mask: 0.5  # the style is learned only from seed-dropped windows (DSG: 0.1)
  velocity_loss: 10  # charge frame-to-frame error: without it the raw output jitters (DSG: 0)
  ema_decay: 0.998  # checkpoints hold the weights averaged over about the last 500 steps (DSG: none)
  seed: 0
  threads: 0
  log_every: 50
  val_every: 500
  val_batches: 2
  checkpoint_every: 1000
  keep_last: 2
  output_dir: runs/quickstart
sample:  # dg-sample's and dg-eval's defaults for this model (the checkpoint records them)
  steps: 100  # DDIM steps: 50 follow the speech less (r 0.50 against 0.53)
  eta: 1  # DDIM with the ancestral noise level: η 0 gives gestures 0.7x the data's size
  guidance: 2
  guide_against: silence  # strengthen what the speech adds (γ 3 loses the emotion: 56 %, on a weight average)
  smooth_window: 7  # SG 15 at 20 fps removes half of the beats
  smooth_order: 2
