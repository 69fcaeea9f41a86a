"""Straight presses from press-ready hand positions, finger by finger: what they sound.

Each position is solved press-ready (pianohand.ik.ready), settled, and each of its fingers
presses its key straight down (pianohand.press.straight) at every speed and overshoot;
every press starts from the settled position. Per finger (the thumb on its own line) it
prints the presses, the share that sounded their key, the share that sounded
another key, the velocity range, and the press delay (stroke start to note-on) of the
presses at velocity 30 or less. The positions are five-finger groups and chords of white
and black keys (exercises, not the repertoire kept for testing).

Usage: python scripts/straight_presses.py [--hand builtin|menagerie] [--side right|left]
       [--positions "D4 E4 F#4 G4 A4;..."]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from pianohand.errors import ConfigError
from pianohand.hand.fingers import FINGERS
from pianohand.ik import HandIK
from pianohand.ik.ready import press_ready
from pianohand.keyboard.notes import parse_note
from pianohand.press.settled import settle
from pianohand.press.straight import Stroke, press_path
from pianohand.press.trial import run_press
from pianohand.scene import build_scene

POSITIONS = {
    "right": "C4 D4 E4 F4 G4; D4 E4 F#4 G4 A4; E4 F#4 G#4 A4 B4; - C#4 D#4 F#4 -; A3 C4 E4 - A4; - D4 F4 A4 -",
    "left": "G3 F3 E3 D3 C3; A3 G3 F#3 E3 D3; B3 A3 G#3 F#3 E3; - A#3 G#3 F#3 -; - E3 C3 A2 -",
}
SPEEDS = (0.02, 0.03, 0.05, 0.08, 0.12, 0.18, 0.25, 0.35, 0.5, 0.7)  # m/s through the key's travel
OVERSHOOTS = (0.010, 0.020)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hand", default="builtin")
    ap.add_argument("--side", default="right", choices=sorted(POSITIONS))
    ap.add_argument("--positions", help="';'-separated, a key or '-' for each finger 1-5 (default: the side's)")
    args = ap.parse_args()
    scene = build_scene(keyboard="24-96", hand=args.hand, side=args.side)
    ik = HandIK(scene)
    rows: dict[int, list] = {f.number: [] for f in FINGERS}
    t0, n_paths = time.perf_counter(), 0
    for spec in (args.positions or POSITIONS[args.side]).split(";"):
        keys = spec.split()
        targets = {i + 1: parse_note(k) for i, k in enumerate(keys) if k != "-"}
        try:
            position = press_ready(ik, targets)
        except ConfigError as exc:
            print(f"{spec.strip()}: {exc}")
            continue
        ready = settle(scene, ik, position)
        for finger in position.targets:
            for overshoot in OVERSHOOTS:
                path = press_path(ik, position, finger, overshoot=overshoot)
                n_paths += 1
                for speed in SPEEDS:
                    rows[finger.number].append(run_press(scene, ik, ready, path, Stroke(speed=speed)))
    print(
        f"{args.hand} {args.side} hand, {sum(map(len, rows.values()))} presses, {n_paths} paths, {time.perf_counter() - t0:.0f} s"
    )
    print(
        "| finger | presses | sounded | another key | held and released | velocity | delay at v<=30: median / max (ms) |"
    )
    print("|---|---|---|---|---|---|---|")
    for number, trials in rows.items():
        if not trials:
            continue
        sounded = [t for t in trials if t.velocity > 0]
        soft = [t.delay * 1e3 for t in sounded if t.velocity <= 30]
        v = [t.velocity for t in sounded]
        print(
            f"| {number}{' (thumb)' if number == 1 else ''} | {len(trials)} | {len(sounded) / len(trials):.1%} | "
            f"{sum(bool(t.others) for t in trials) / len(trials):.1%} | "
            f"{sum(t.held and t.released for t in sounded) / max(len(sounded), 1):.1%} | "
            f"{min(v, default=0)}-{max(v, default=0)} | "
            f"{np.median(soft) if soft else float('nan'):.0f} / {max(soft, default=float('nan')):.0f} |"
        )


if __name__ == "__main__":
    main()
