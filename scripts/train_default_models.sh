#!/usr/bin/env bash
# Collect press data and train the default press models shipped in assets/models/.
# Fixed seeds: running it again gives the same data and (on the same machine) the same model.
# Usage: scripts/train_default_models.sh [COUNT] [WORKERS]   (defaults: 20000 presses, 2 workers)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
count="${1:-20000}"
workers="${2:-2}"
data="${PIANOHAND_DATA:-$here/pianohand-out/press_data_builtin.csv}"
mkdir -p "$(dirname "$data")"
resume=""
[ -s "$data" ] && resume="--resume"
# Presses as fast as 0.08 s (the thesis: 0.2 s) reach velocities up to ~100 instead of ~60.
pianohand collect "$data" --count "$count" --workers "$workers" --seed 2019 --hand builtin --time-range 0.08,1.75 $resume
pianohand train-mdn "$data" --out "$here/assets/models/press_builtin.pt" --seed 2019
