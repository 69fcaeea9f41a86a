#!/usr/bin/env bash
# Collect press data and train the default press models shipped in assets/models/.
# Fixed seeds: running it again gives the same data and (on the same machine) the same model.
# Usage: scripts/train_default_models.sh [COUNT] [WORKERS]   (defaults: 40000 presses, 2 workers)
# 40,000: the middle finger sounds in only a fifth of its presses, and its delay regressor
# needs the presses near the edge of its reach (20,000 left its test p95 above 15 ms).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
count="${1:-40000}"
workers="${2:-2}"
data="${PIANOHAND_DATA:-$here/pianohand-out/press_data_builtin.csv}"
mkdir -p "$(dirname "$data")"
resume=""
[ -s "$data" ] && resume="--resume"
# Presses as fast as 0.08 s (the thesis: 0.2 s) reach velocities up to ~100 instead of ~60.
pianohand collect "$data" --count "$count" --workers "$workers" --seed 2019 --hand builtin --time-range 0.08,1.75 $resume
pianohand train-mdn "$data" --out "$here/assets/models/press_builtin.pt" --seed 2019
