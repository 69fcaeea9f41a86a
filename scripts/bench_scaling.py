"""Cost against the piece's length: planning time per note and the simulation's real-time factor
at 100, 1,000 and 10,000 notes, each also as a ratio to its value at 100 notes (goal: within 1.5×).

The piece is a chorale melody (``../shared/repertoire/one-hand/chorale_bwv347_soprano.mid`` when
it lies beside the checkout, else the bundled Alle meine Entchen) tiled: played again and
again, a beat apart, until it has the notes asked for. Each length is planned and simulated
as ``pianohand play`` would (its keyboard, the default press model and rehearsal setting) in
a fresh process, so that no length inherits another's warm caches; the peak memory of that
process is printed too.

Usage: python scripts/bench_scaling.py [--notes 100,1000,10000] [--song PATH]
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

from pianohand.performance import keyboard_for
from pianohand.plan import Planner
from pianohand.scene import build_scene
from pianohand.score import Note, Score, load_score
from pianohand.sim import simulate

ROOT = Path(__file__).resolve().parents[1]
CHORALE = ROOT.parent / "shared" / "repertoire" / "one-hand" / "chorale_bwv347_soprano.mid"
FALLBACK = ROOT / "assets" / "songs" / "alle_meine_entchen.mid"


def tiled(song: Path, count: int) -> Score:
    """The melody of ``song`` repeated, a beat apart, to ``count`` notes."""
    score = load_score(song)
    beat = 60.0 / score.tempo
    length = max(n.offset for n in score.notes) - min(n.onset for n in score.notes) + beat
    first = min(n.onset for n in score.notes)
    notes: list[Note] = []
    k = 0
    while len(notes) < count:
        shift = k * length - first
        notes += [Note(n.onset + shift, n.offset + shift, n.pitch, n.velocity) for n in score.notes]
        k += 1
    return Score(tuple(notes[:count]), name=f"{song.stem}x{count}", tempi=(score.tempo,))


def measure(song: Path, count: int) -> dict:
    """Plan and simulate the tiled piece in this process."""
    score = tiled(song, count)
    scene = build_scene(keyboard=keyboard_for(score))
    planner = Planner(scene)
    t0 = time.perf_counter()
    plan = planner.plan(score)
    planning = time.perf_counter() - t0
    rec = simulate(plan, scene)
    wall = rec.info["wall"]
    return {
        "notes": count,
        "planned": len(plan.notes),
        "planning_s": planning,
        "ms_per_note": planning / count * 1e3,
        "simulated_s": rec.duration,
        "simulation_s": wall,
        "realtime": rec.duration / wall,
        "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--notes", default="100,1000,10000")
    ap.add_argument("--song", default=None, help="the melody to tile (default: the chorale, else Alle meine Entchen)")
    ap.add_argument("--one", type=int, default=None, help=argparse.SUPPRESS)  # a child process: one length
    args = ap.parse_args()
    song = Path(args.song) if args.song else (CHORALE if CHORALE.is_file() else FALLBACK)
    if args.one is not None:
        print(json.dumps(measure(song, args.one)))
        return
    counts = [int(x) for x in args.notes.split(",") if x.strip()]
    print(f"melody: {song.name}, tiled; each length in its own process")
    print(
        f"{'notes':>7} {'planning s':>11} {'ms/note':>8} {'× at first':>10} {'simulated s':>12} {'sim wall s':>11} "
        f"{'real time':>10} {'× at first':>10} {'peak MB':>8}"
    )
    first = None
    for n in counts:
        done = subprocess.run(
            [sys.executable, __file__, "--song", str(song), "--one", str(n)], capture_output=True, text=True
        )
        if done.returncode != 0:
            print(f"{n:>7} FAILED: {done.stderr.strip().splitlines()[-1] if done.stderr.strip() else done.returncode}")
            continue
        r = json.loads(done.stdout.strip().splitlines()[-1])
        first = first or r
        print(
            f"{n:>7} {r['planning_s']:>11.2f} {r['ms_per_note']:>8.2f} {r['ms_per_note'] / first['ms_per_note']:>10.2f} "
            f"{r['simulated_s']:>12.1f} {r['simulation_s']:>11.1f} {r['realtime']:>9.1f}x "
            f"{first['realtime'] / r['realtime']:>10.2f} {r['peak_mb']:>8.0f}",
            flush=True,
        )


if __name__ == "__main__":
    main()
