"""Speed of the IK: ms per solve with five fingertip targets, warm and cold.

Warm: from the previous solution (the next chord of a piece, or the same one again).
Cold: from the rest posture. Five-finger positions C4-D4-E4-F4-G4 moved up by a white key
each time, over two octaves.

Usage: python scripts/bench_ik.py [--hand builtin|menagerie] [--repeats 3]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

from pianohand.ik import HandIK
from pianohand.keyboard.notes import is_black
from pianohand.scene import build_scene


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--hand", default="builtin")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    ik = HandIK(build_scene(hand=args.hand))
    whites = [n for n in range(48, 90) if not is_black(n)]
    chords = [{f: whites[i + f - 1] for f in range(1, 6)} for i in range(14)]
    warm, cold, same, fails = [], [], [], 0
    for _ in range(args.repeats):
        q = None
        for chord in chords:
            t0 = time.perf_counter()
            r = ik.solve(chord, previous=q)
            (cold if q is None else warm).append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            ik.solve(chord, previous=r.q)
            same.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            ik.solve(chord)
            cold.append(time.perf_counter() - t0)
            fails += not r.success
            q = r.q
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, hand {args.hand}"
    )
    for label, ts in (("warm, next chord", warm), ("warm, same chord", same), ("cold, from rest", cold)):
        ms = np.array(ts) * 1e3
        print(
            f"{label:18}: median {np.median(ms):6.2f} ms, 90th percentile {np.percentile(ms, 90):6.2f} ms ({ms.size} solves)"
        )
    print(f"five-finger positions not reached: {fails} of {len(chords) * args.repeats}")


if __name__ == "__main__":
    main()
