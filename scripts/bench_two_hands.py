"""Two hands against one on the 88-key scene: planning time per note and the simulation's
real-time factor, for the bundled two-hand minuet played by both hands and by the right
hand alone (the same notes, the one hand skipping what it cannot hold).

One core (MuJoCo runs single-threaded here); no practice, each plan simulated once.
Usage: python scripts/bench_two_hands.py [--song assets/songs/two_hands.mid]
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

from pianohand.evaluation import evaluate
from pianohand.plan import Planner
from pianohand.plan.two_hands import TwoHandPlanner
from pianohand.scene import build_scene
from pianohand.score import load_score
from pianohand.sim import simulate

SONG = Path(__file__).resolve().parents[1] / "assets" / "songs" / "two_hands.mid"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--song", type=Path, default=SONG)
    args = ap.parse_args()
    score = load_score(args.song)
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    )
    print(
        "| hands | notes planned | planning ms/note | simulation × real time | note F1 (written) |\n|---|---|---|---|---|"
    )
    for side in ("both", "right"):
        scene = build_scene(keyboard="full", side=side)
        planner = TwoHandPlanner(scene) if side == "both" else Planner(scene)
        t0 = time.perf_counter()
        plan = planner.plan(score)
        planning = time.perf_counter() - t0
        rec = simulate(plan, scene)
        report = evaluate(plan, rec)
        print(
            f"| {side} | {len(plan.notes)} | {1e3 * planning / max(len(plan.notes), 1):.1f} | "
            f"{report.realtime_factor:.1f} | {report.note_f1_50ms.f1:.3f} |"
        )


if __name__ == "__main__":
    main()
