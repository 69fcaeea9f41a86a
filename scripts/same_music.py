"""The music a change must not alter: sha256 of ``played.mid`` for every bundled song and the
500-note benchmark piece, at the written tempo and at ``--tempo max``, with the report's figures.

Each bundled song is played as ``pianohand play SONG [--tempo max]`` plays it; the benchmark
piece (``scripts/bench_play.py``'s, seed 0) as that script plans it, on the keys
``pianohand play`` would simulate. Run it before and after a change and compare the lines
(``--json`` writes them for a diff).

With ``--arrays DIR`` each plan's sample times, joint and actuator references and planned
notes are saved as ``DIR/NAME-TEMPO.npz``, to find where two versions part.

Usage: python scripts/same_music.py [--json out.json] [--arrays DIR] [--only alle,trill]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import tempfile
from pathlib import Path

import numpy as np

from bench_play import piece
from pianohand.evaluation import evaluate
from pianohand.performance import PlayOptions, keyboard_for, play
from pianohand.plan import Planner
from pianohand.scene import build_scene
from pianohand.sim import simulate

SONGS = Path(__file__).resolve().parents[1] / "assets" / "songs"
NAMES = ("alle_meine_entchen", "c_major_scale", "chord_study", "triads", "legato_staccato", "trill")


def figures(report) -> dict:
    o = report.onset_error_ms
    return {
        "f1": round(report.note_f1_50ms.f1, 6),
        "onset_median_ms": round(o["median"], 3),
        "onset_p95_ms": round(o["p95"], 3),
        "velocity_mae": round(report.velocity_mae, 4),
        "played_tempo": round(report.played_tempo, 4),
        "skipped": sum(report.skipped.values()),
    }


def save_arrays(path: Path, plan) -> None:
    """A plan's references and planned notes (onset, offset, press start, lift start, pitch, finger)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    notes = np.array(
        [
            [
                n.onset,
                n.offset,
                n.press_start,
                n.lift_start,
                n.note.pitch,
                n.note.finger,
            ]
            for n in plan.notes
        ]
    )
    np.savez(path, times=plan.times, q=plan.q, ctrl=plan.ctrl, notes=notes)


def sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--json", default=None)
    ap.add_argument("--arrays", default=None, help="a folder for each plan's arrays (.npz)")
    ap.add_argument("--only", default="", help="comma-separated name prefixes")
    args = ap.parse_args()
    only = [x.strip() for x in args.only.split(",") if x.strip()]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in NAMES + ("bench500",):
            if only and not any(name.startswith(o) for o in only):
                continue
            for tempo in ("score", "max"):
                out = Path(tmp) / f"{name}-{tempo}"
                if name == "bench500":
                    score = piece(500, 0)
                    scene = build_scene(keyboard=keyboard_for(score))
                    plan = Planner(scene).plan(score, tempo=tempo)
                    rec = simulate(plan, scene)
                    report = evaluate(plan, rec)
                    out.mkdir()
                    rec.save_midi(out / "played.mid")
                else:
                    perf = play(SONGS / f"{name}.mid", out, PlayOptions(tempo=tempo))
                    plan, report = perf.plan, perf.report
                if args.arrays:
                    save_arrays(Path(args.arrays) / f"{name}-{tempo}.npz", plan)
                row = {"piece": name, "tempo": tempo, "sha256": sha(out / "played.mid"), **figures(report)}
                rows.append(row)
                print(
                    f"{name:20} {tempo:5} {row['sha256']}  F1 {row['f1']:.3f}  onset {row['onset_median_ms']:.1f}/"
                    f"{row['onset_p95_ms']:.1f} ms  vel MAE {row['velocity_mae']:.2f}  "
                    f"{row['played_tempo']:.1f} BPM  skipped {row['skipped']}",
                    flush=True,
                )
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
