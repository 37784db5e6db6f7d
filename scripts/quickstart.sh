#!/usr/bin/env bash
# The main job on the embedded default: set up (packages, build), make the synthetic dataset if
# it is missing, train the small quick-start model on it and show its loss falling.
# Then the trained model turns a held-out speech clip into a 60 fps BVH with dg-sample, and
# dg-eval measures whether it learned: speech following, emotion accuracy, Fréchet distance.
#
# Extra arguments go to dg-train, e.g. `scripts/quickstart.sh --set train.steps=200`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
BIN=${BUILD_DIR:-build}
DATA=data/synthetic
RUN=runs/quickstart

if [ ! -f "$DATA/dataset.h5" ]; then
  echo "== synthetic dataset (dg-prepare --synthetic) =="
  "$BIN/dg-prepare" --synthetic "$DATA/takes" -o "$DATA/dataset.h5"
fi

echo "== training with configs/quickstart.yaml (dg-train) =="
# A fresh run each time; delete nothing else.
rm -f "$RUN"/ckpt-*.h5 "$RUN"/train_log.jsonl
"$BIN/dg-train" --config configs/quickstart.yaml --set "data.dataset=$DATA/dataset.h5" --set "train.output_dir=$RUN" "$@"

echo "== the loss, from $RUN/train_log.jsonl =="
# Every logged step's training loss (and the validation loss where measured).
awk -F'[:,}]' '
  { step = ""; loss = ""; val = "";
    for (i = 1; i < NF; i++) {
      if ($i ~ /"step"/) step = $(i + 1);
      if ($i ~ /"loss"/ && $i !~ /val/) loss = $(i + 1);
      if ($i ~ /"val_loss"/) val = $(i + 1);
    }
    line = sprintf("step %6d", step);
    if (loss != "") { line = line sprintf("  train loss %.4f", loss); if (first == "") first = loss; last = loss }
    if (val != "") line = line sprintf("  validation loss %.4f", val);
    print line
  }
  END { if (first > 0) printf("training loss %.4f -> %.4f (%.1fx lower)\n", first, last, first / last) }' "$RUN/train_log.jsonl"
echo "checkpoint: $(ls "$RUN"/ckpt-*.h5 | tail -1)"

CKPT=$(ls "$RUN"/ckpt-*.h5 | tail -1)
SPEECH=$(ls "$DATA"/takes/valid/*_Happy_*.wav | head -1)
echo "== sampling: $SPEECH as Happy, as the checkpoint recommends (dg-sample) =="
"$BIN/dg-sample" --checkpoint "$CKPT" --audio "$SPEECH" --emotion Happy --out "$RUN/happy.bvh" --no-progress
"$BIN/dg-render" "$RUN/happy.bvh" --audio "$SPEECH" -o "$RUN/happy.mp4"
echo "wrote $RUN/happy.bvh and, drawn with its speech, $RUN/happy.mp4"

echo "== did it learn? every held-out speech in every emotion (dg-eval learning) =="
"$BIN/dg-eval" learning --checkpoint "$CKPT" --dataset "$DATA/dataset.h5" --json "$RUN/learning.json" --no-progress |
  awk -F= '
    { v[$1] = $2 }
    END {
      printf("speech following   r = %.2f  (another clip'"'"'s speech: %.2f; the recordings: %.2f)\n", v["speech_r"], v["speech_r_control"], v["speech_r_truth"])
      printf("emotion accuracy   %.0f %%  (posture %.0f %%, amplitude %.0f %%, tempo %.0f %%; chance %.0f %%)\n", 100 * v["emotion_accuracy"],
             100 * v["emotion_accuracy_posture"], 100 * v["emotion_accuracy_amplitude"], 100 * v["emotion_accuracy_tempo"], 100 * v["emotion_chance"])
      printf("Frechet distance   %.2f  (train vs valid recordings %.2f, static emotion pose %.2f, mean pose %.2f)\n", v["fd"],
             v["fd_train_valid"], v["fd_static_emotion"], v["fd_mean_pose"])
      printf("jerk vs recordings root %.2fx, wrists %.2fx\n", v["jerk_root_ratio"], v["jerk_wrist_ratio"])
    }'
echo "all figures: $RUN/learning.json"
