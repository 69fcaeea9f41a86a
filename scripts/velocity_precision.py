"""Velocity precision (thesis §4.1): each finger over its key among C4-G4 plays target
velocities 1, 5, 10, ..., 125 with the most likely press of the press model; the
simulated keyboard's MIDI velocity is compared with the target. ``--side left`` plays the
left hand over the mirrored keys (thumb E4 ... little finger A3) with the same model: how
well the right hand's model serves its mirror image.

Writes a CSV of every press and a PNG of box plots per finger (like thesis Fig. 4.3-4.5),
and prints the reachable range and the mean absolute error per finger over it.

Usage: python scripts/velocity_precision.py [--model assets/models/press_builtin.pt]
       [--repeats 5] [--out pianohand-out/velocity] [--side right|left] [--hand builtin|menagerie]
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from pianohand.experiments.velocity import KEYS, TARGETS  # the experiment's keys and targets
from pianohand.fileio import atomic_open
from pianohand.hand.fingers import MIRROR
from pianohand.press.collect import CollectSettings, PressAttempt, Presser, hover_settings
from pianohand.press.model import PressModel
from pianohand.scene import build_scene


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", default=None)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--out", default="pianohand-out/velocity")
    ap.add_argument("--keyboard", default="48-96")
    ap.add_argument("--octave", type=int, default=0, help="Play the keys this many octaves higher (C5-G5: 1).")
    ap.add_argument(
        "--uncalibrated",
        action="store_true",
        help="The MDN's most likely press alone, without the model's simulated calibration.",
    )
    ap.add_argument("--side", choices=("right", "left"), default="right")
    ap.add_argument(
        "--hand", choices=("builtin", "menagerie"), default="builtin", help="menagerie: set MENAGERIE_ROOT."
    )
    args = ap.parse_args()
    model = PressModel.load(args.model, hand=args.hand) if args.model else PressModel.default(args.hand)
    head = model.contents.get("data_header", {})
    presser = Presser(
        build_scene(keyboard=args.keyboard, side=args.side, hand=args.hand),
        CollectSettings(keyboard=args.keyboard, **hover_settings(head)),
    )
    rows = []
    for finger, key in KEYS.items():
        if finger not in model.fingers:
            continue
        key += 12 * args.octave
        key = MIRROR - key if args.side == "left" else key
        for target in TARGETS:
            p = model.press_params(finger, target, calibrated=not args.uncalibrated)
            for rep in range(args.repeats):
                a = presser.press(PressAttempt(len(rows), finger, key, p.j2, p.j3, p.j4, p.time_from_start))
                rows.append(
                    (
                        finger,
                        key,
                        target,
                        p.velocity,
                        p.clamped,
                        rep,
                        a.velocity,
                        a.duration_to_signal,
                        model.press_delay(finger, p),
                    )
                )
    out = Path(args.out)
    with atomic_open(out / "velocity.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["finger", "key", "target", "asked", "clamped", "repeat", "played", "delay_s", "predicted_delay_s"])
        w.writerows(rows)
    print(f"{'finger':6} {'range':>8} {'MAE in range':>13} {'MAE all':>8} {'delay err median (ms)':>22}")
    summary = {}
    for finger in KEYS:
        r = [x for x in rows if x[0] == finger]
        if not r:
            continue
        lo, hi = model.velocity_range(finger, calibrated=not args.uncalibrated)
        inr = [x for x in r if lo <= x[2] <= hi]
        mae_in = float(np.mean([abs(x[6] - x[2]) for x in inr])) if inr else float("nan")
        mae_all = float(np.mean([abs(x[6] - x[2]) for x in r]))
        derr = [abs(x[7] - x[8]) * 1e3 for x in r if x[6] > 0]
        summary[finger] = (lo, hi, mae_in)
        print(
            f"{finger:6} {lo:>3}-{hi:<4} {mae_in:13.2f} {mae_all:8.2f} {np.median(derr) if derr else float('nan'):22.2f}"
        )
    bins = [(1, 20), (21, 40), (41, 60), (61, 80), (81, 100), (101, 127)]
    print("MAE per target bin (all fingers, targets inside each finger's range):")
    for a, b in bins:
        sel = [
            abs(x[6] - x[2])
            for x in rows
            if a <= x[2] <= b
            and model.velocity_range(x[0], not args.uncalibrated)[0]
            <= x[2]
            <= model.velocity_range(x[0], not args.uncalibrated)[1]
        ]
        print(f"  {a:>3}-{b:<3}: " + (f"{np.mean(sel):.2f} ({len(sel)} presses)" if sel else "outside every range"))
    _plot(rows, model, out / "velocity.png")
    print(f"wrote {out / 'velocity.csv'} and {out / 'velocity.png'}")


def _plot(rows, model, path: Path) -> None:
    fingers = [f for f in KEYS if any(x[0] == f for x in rows)]
    fig = Figure(figsize=(11, 2.6 * len(fingers)))
    axes = fig.subplots(len(fingers), 1, sharex=True)
    for ax, f in zip(np.atleast_1d(axes), fingers):
        data = [[x[6] for x in rows if x[0] == f and x[2] == t] for t in TARGETS]
        ax.boxplot(data, positions=TARGETS, widths=3)
        ax.plot([0, 127], [0, 127], "k--", lw=0.8)
        lo, hi = model.velocity_range(f)
        ax.axvspan(lo, hi, color="0.9", zorder=0)
        ax.set_ylabel(f"{f}: played")
        ax.set_ylim(-3, 130)
    np.atleast_1d(axes)[-1].set_xlabel("target MIDI velocity (grey: the finger's reachable range)")
    fig.tight_layout()
    with atomic_open(path, "wb") as fh:
        fig.savefig(fh, format="png", dpi=100)


if __name__ == "__main__":
    main()
