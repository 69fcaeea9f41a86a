"""Velocity range each finger reaches with scripted presses: fastest and slowest ramp.

Usage: python scripts/finger_velocity_range.py [--hand builtin|menagerie]
"""

from __future__ import annotations

import argparse

from pianohand.scene import build_scene
from pianohand.scripted import scripted_press

KEYS = {"th": 60, "ff": 60, "mf": 62, "rf": 64, "lf": 65}
RAMPS = (0.01, 0.02, 0.05, 0.1, 0.2, 0.4, 0.8, 1.2)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--hand", default="builtin")
    args = ap.parse_args()
    scene = build_scene(hand=args.hand)
    print(f"{'finger':6} {'key':4} {'ramp (s)':>8} {'notes sounded (note:velocity)'}")
    for finger, note in KEYS.items():
        target = []
        stray = 0
        for ramp in RAMPS:
            rec = scripted_press(scene, finger, note, ramp).recording
            ons = rec.note_ons()
            print(f"{finger:6} {note:<4} {ramp:8.2f} {' '.join(f'{e.note}:{e.velocity}' for e in ons) or '-'}")
            target += [e.velocity for e in ons if e.note == note]
            stray += sum(1 for e in ons if e.note != note)
        clean = (
            "target never sounded"
            if not target
            else ("only the target" if not stray else f"{stray} other notes also sounded")
        )
        if target:
            print(f"  -> {finger}: velocity {min(target)}..{max(target)} on {note} ({clean})")
        else:
            print(f"  -> {finger}: {clean}")


if __name__ == "__main__":
    main()
