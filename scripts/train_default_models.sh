#!/usr/bin/env bash
# Collect press data and train the default press models shipped in assets/models/.
# Fixed seeds: running it again gives the same data and (on the same machine) the same model.
# Usage: scripts/train_default_models.sh [COUNT] [WORKERS] [BLACK] [HAND]
#   (defaults: 40000 presses on white keys, 2 workers, 20000 presses on black keys, the builtin hand;
#   HAND=menagerie needs MENAGERIE_ROOT)
# 40,000: the middle finger sounds in only a fifth of its presses, and its delay regressor
# needs the presses near the edge of its reach (20,000 left its test p95 above 15 ms).
# Black keys sound in half or more of the presses: 20,000 give each finger 2,000 or more.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
count="${1:-40000}"
workers="${2:-2}"
black="${3:-20000}"
hand="${4:-builtin}"
data="${PIANOHAND_DATA:-$here/pianohand-out/press_data_$hand.csv}"
black_data="${data%.csv}_black.csv"
model="$here/assets/models/press_$hand.pt"
mkdir -p "$(dirname "$data")"
# Presses as fast as 0.08 s (the thesis: 0.2 s) reach velocities up to ~100 instead of ~60.
for file in "$data" "$black_data"; do
  resume=""
  [ -s "$file" ] && resume="--resume"
  if [ "$file" = "$data" ]; then
    pianohand collect "$file" --count "$count" --workers "$workers" --seed 2019 --hand "$hand" --time-range 0.08,1.75 $resume
  else
    pianohand collect "$file" --count "$black" --workers "$workers" --seed 2020 --hand "$hand" --time-range 0.08,1.75 \
      --keys C#4,D#4,F#4,G#4 $resume
  fi
done
# The white-key networks, then the black-key ones beside them (calibrated together); the
# shipped file is written only by the last step.
white_model="$(dirname "$data")/press_${hand}_white.pt"
pianohand train-mdn "$data" --out "$white_model" --seed 2019 --hand "$hand" --no-calibrate
pianohand train-mdn "$black_data" --base "$white_model" --out "$model" --seed 2019 --hand "$hand"
