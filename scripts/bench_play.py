"""Playing speed on a long piece: planning time per note and the simulation's real-time factor.

Generates a right-hand piece (seeded): a melody walking by steps and small leaps over
C4-C6 in eighth notes at 100 BPM, with velocities from 30 to 90 and a triad every eight
notes, then plans it, simulates it and prints the figures with the report's F1.

Usage: python scripts/bench_play.py [--notes 500] [--seed 0] [--rehearse]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from pianohand.evaluation import evaluate
from pianohand.performance import keyboard_for
from pianohand.plan import Planner
from pianohand.scene import build_scene
from pianohand.score import Note, Score
from pianohand.sim import simulate

WHITE = [p for p in range(60, 85) if p % 12 in (0, 2, 4, 5, 7, 9, 11)]


def piece(n: int, seed: int, bpm: float = 100.0) -> Score:
    rng = np.random.default_rng(seed)
    eighth = 30.0 / bpm
    notes, k, t = [], 7, 0.0
    while len(notes) < n:
        k = int(np.clip(k + rng.choice([-2, -1, -1, 1, 1, 2, 3, -3]), 0, len(WHITE) - 5))
        vel = int(rng.integers(30, 91))
        if len(notes) % 8 == 7 and len(notes) + 3 <= n:
            for d in (0, 2, 4):
                notes.append(Note(t, t + 1.8 * eighth, WHITE[k + d], vel))
            t += 2 * eighth
        else:
            notes.append(Note(t, t + 0.9 * eighth, WHITE[k], vel))
            t += eighth
    return Score(tuple(notes[:n]), name=f"bench-{n}", tempi=(bpm,))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--notes", type=int, default=500)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--rehearse", action="store_true", help="rehearse every chord off its press poses")
    args = ap.parse_args()
    score = piece(args.notes, args.seed)
    scene = build_scene(keyboard=keyboard_for(score))  # as `pianohand play` simulates it
    t = time.perf_counter()
    planner = Planner(scene, rehearse=True if args.rehearse else None)
    setup = time.perf_counter() - t
    plan = planner.plan(score)
    rec = simulate(plan, scene)
    r = evaluate(plan, rec)
    print(f"keyboard simulated: {scene.keyboard.describe()}")
    print(
        f"piece: {len(score)} notes, {score.duration:.1f} s written at {score.tempo:g} BPM; "
        f"played at {plan.played_tempo:.1f} BPM ({plan.duration:.1f} s)"
    )
    print(f"planner setup (IK model, press model): {setup:.2f} s")
    print(f"planning: {plan.planning_seconds:.2f} s = {plan.planning_seconds / len(score) * 1e3:.2f} ms per note")
    print(
        f"simulation: {r.simulation_seconds:.2f} s wall for {r.simulated_seconds:.1f} s = "
        f"{r.realtime_factor:.1f}x real time"
    )
    print(
        f"note F1 (50 ms) {r.note_f1_50ms.f1:.3f}, onset error median {r.onset_error_ms['median']:.1f} ms, "
        f"velocity MAE {r.velocity_mae:.2f}, skipped {len(plan.skipped)}"
    )


if __name__ == "__main__":
    main()
