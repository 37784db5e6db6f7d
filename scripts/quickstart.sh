#!/usr/bin/env bash
# The main job on the embedded default: set up (packages, build), then run the engine demo.
# (Replaced by synthetic-data training + sampling once the trainer and sampler land.)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
exec "${BUILD_DIR:-build}/dg-demo" "$@"
