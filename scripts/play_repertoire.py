"""Play every MIDI file of a folder as `pianohand play` does and print a table per piece.

Per piece: note F1 at 50 ms against the score as written (a skipped note is a miss) and
against the plan; the field's measures (note F1 with offsets, RoboPianist's key-press F1 at
the written times, the unwarped note F1), the offset error against the score, the median of
held / written durations and the notes cut by more than 20 % of their length; the tempo
factor (played length / written length; 1.0 is the written tempo), onset error (median / p95 over matched notes), velocity MAE, the notes skipped by
reason, the places slowed down for the hand, the times two hands touched (a fault), the practice (runs made, the one performed,
velocity MAE by run), planning time per note over every run, the simulation's real-time
factor and the wall time of the whole play; then the means. A file that cannot be played
gets its one-line error.

Usage: python scripts/play_repertoire.py [FOLDER ...] [--tempo score|max|BPM] [--uniform]
[--practice RUNS] [--hands auto|both|right|left] (default: ../shared/repertoire/one-hand
beside the project; 3 runs; the hands as `pianohand play` chooses them).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from pianohand.errors import PianohandError
from pianohand.performance import PlayOptions, play
from pianohand.practice import RUNS

DEFAULT = Path(__file__).resolve().parents[2] / "shared" / "repertoire" / "one-hand"
COLUMNS = (
    "piece",
    "notes",
    "F1 50 ms (written / plan)",
    "F1 onsets + offsets",
    "key-press F1 (RoboPianist's)",
    "unwarped F1",
    "offset error vs score, median ms",
    "held / written, median",
    "cut > 20 %",
    "tempo factor",
    "onset error median / p95 ms",
    "velocity MAE",
    "skipped",
    "slowed",
    "hands touched",
    "practice: runs, performed (velocity MAE by run)",
    "planning ms/note",
    "sim × real time",
    "wall s",
)


def row(path: Path, options: PlayOptions) -> tuple[list[str], dict | None]:
    """The table row of one file, and its figures for the means (None: it failed)."""
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        try:
            perf = play(path, tmp, options)
        except PianohandError as exc:
            return [path.stem, "", f"error: {exc}"] + [""] * (len(COLUMNS) - 3), None
    wall = time.perf_counter() - t0
    r, plan, practice = perf.report, perf.plan, perf.info["practice"]
    slowed = sum(1 for a in plan.adjustments if a.kind == "slowed")
    cut = sum(1 for n in plan.notes if n.shortened > 0.2 * (n.written_offset - n.onset))
    o = r.onset_error_ms
    figures = {
        "f1": r.note_f1_50ms.f1,
        "f1_plan": r.note_f1_plan_50ms.f1,
        "f1_offsets": r.note_f1_offsets.f1,
        "key_press": r.key_press_f1.f1,
        "unwarped": r.note_f1_unwarped.f1,
        "offset": r.offset_error_ms["median"],
        "held": r.durations["median_ratio"],
        "tempo": r.tempo_factor,
        "median": o["median"],
        "p95": o["p95"],
        "mae": r.velocity_mae,
        "ms_per_note": 1e3 * practice.planning_seconds / max(r.notes_planned, 1),
        "realtime": r.realtime_factor,
        "wall": wall,
    }
    maes = " → ".join(f"{run.velocity_mae:.1f}" for run in practice.runs)
    cells = [
        path.stem,
        str(r.notes_written),
        f"{r.note_f1_50ms.f1:.3f} / {r.note_f1_plan_50ms.f1:.3f}",
        f"{r.note_f1_offsets.f1:.3f}",
        f"{r.key_press_f1.f1:.3f}",
        f"{r.note_f1_unwarped.f1:.3f}",
        f"{r.offset_error_ms['median']:.0f}",
        f"{r.durations['median_ratio']:.2f}",
        str(cut),
        f"{r.tempo_factor:.2f}",
        f"{o['median']:.1f} / {o['p95']:.1f}",
        f"{r.velocity_mae:.2f}",
        ", ".join(f"{v} {k}" for k, v in r.skipped.items()) or "0",
        str(slowed),
        str(len(r.hands_touched)),
        f"{len(practice.runs)}, {practice.chosen + 1} ({maes})",
        f"{figures['ms_per_note']:.1f}",
        f"{r.realtime_factor:.1f}",
        f"{wall:.1f}",
    ]
    return cells, figures


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="*", type=Path, default=[DEFAULT])
    ap.add_argument("--tempo", default="score")
    ap.add_argument("--uniform", action="store_true", help="the thesis' uniform scaling")
    ap.add_argument("--practice", type=int, default=RUNS, help="runs of practice (1: play once)")
    ap.add_argument("--hands", default="auto", help="auto, both, right or left (as pianohand play --hands)")
    args = ap.parse_args()
    options = PlayOptions(tempo=args.tempo, uniform=args.uniform, practice=args.practice, hands=args.hands)
    files = sorted(f for folder in args.folders for f in folder.glob("*.mid"))
    if not files:
        raise SystemExit(f"no MIDI files in {', '.join(map(str, args.folders))}: pass a folder of .mid files")
    print("| " + " | ".join(COLUMNS) + " |")
    print("|" + "---|" * len(COLUMNS))
    done = []
    for f in files:
        cells, figures = row(f, options)
        print("| " + " | ".join(cells) + " |", flush=True)
        if figures is not None:
            done.append(figures)
    if done:
        m = {k: float(np.mean([d[k] for d in done])) for k in done[0]}
        print(
            f"| mean of {len(done)} of {len(files)} | | {m['f1']:.3f} / {m['f1_plan']:.3f} | {m['f1_offsets']:.3f} | "
            f"{m['key_press']:.3f} | {m['unwarped']:.3f} | {m['offset']:.0f} | {m['held']:.2f} | | {m['tempo']:.2f} | "
            f"{m['median']:.1f} / {m['p95']:.1f} | {m['mae']:.2f} | | | | {m['ms_per_note']:.1f} | {m['realtime']:.1f} | "
            f"{m['wall']:.1f} |"
        )


if __name__ == "__main__":
    main()
