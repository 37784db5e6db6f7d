#!/usr/bin/env bash
# Installs the Debian 12 packages the project needs (only those missing), then configures and
# builds into ./build. Idempotent: a second run with nothing changed takes seconds.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev libhdf5-dev libsndfile1-dev libsoxr-dev libebur128-dev
  libfasttext-dev libcxxopts-dev catch2 libyaml-cpp-dev
  # Automatic transcripts: the PocketSphinx decoder and its US-English model.
  libpocketsphinx-dev pocketsphinx-en-us
  # dg-render: drawing (Cairo) and video (FFmpeg's libraries; Debian's libavcodec has libx264).
  libcairo2-dev libavformat-dev libavcodec-dev libswscale-dev libavutil-dev
  # PyTorch .pt checkpoints are zip archives (dg-import, WavLM).
  libzip-dev
  # Data-parallel training over several processes or machines (mpirun dg-train; DG_MPI).
  libopenmpi-dev openmpi-bin
  # Test reference only (PyTorch parity tests and the side-by-side benchmarks).
  python3 python3-numpy python3-h5py python3-scipy python3-torch
  # PyTorch's BLAS: without it Debian's torch falls back to the reference BLAS (~5 GFLOP/s).
  libopenblas0-pthread
  # Fuzzing (scripts/fuzz.sh, the ctest `fuzz`): clang with libFuzzer and its OpenMP.
  clang libclang-rt-14-dev libomp-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

BUILD_DIR=${BUILD_DIR:-build}
if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
  cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release ${DG_CMAKE_ARGS:-}
fi
cmake --build "$BUILD_DIR" -j "$(nproc)"
