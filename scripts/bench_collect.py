"""Press-collection speed: simulated press attempts per second on one core.

Usage: python scripts/bench_collect.py [--presses 100] [--keyboard 53-72]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

from pianohand.hand.fingers import parse_finger
from pianohand.press.collect import CollectSettings, Presser, draw
from pianohand.scene import build_scene


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--presses", type=int, default=100)
    ap.add_argument("--keyboard", default="53-72")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    settings = CollectSettings(seed=args.seed, keyboard=args.keyboard)
    presser = Presser(build_scene(keyboard=args.keyboard), settings)
    t0 = time.perf_counter()
    for f in settings.fingers:  # hover poses (IK + settling) once per finger and key
        for k in settings.keys:
            presser.hover_state(parse_finger(f), k)
    setup = time.perf_counter() - t0
    t0 = time.perf_counter()
    sounded = sum(presser.press(draw(settings, i)).velocity > 0 for i in range(args.presses))
    wall = time.perf_counter() - t0
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}; "
        f"keyboard {args.keyboard}"
    )
    print(f"hover poses: {len(settings.fingers) * len(settings.keys)} in {setup:.1f} s")
    print(
        f"presses: {args.presses} in {wall:.1f} s = {args.presses / wall:.1f} presses/s on one core ({sounded} sounded)"
    )


if __name__ == "__main__":
    main()
