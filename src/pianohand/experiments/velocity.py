"""Velocity precision (thesis §4.1, Fig. 4.3-4.5): each finger over its key among C4-G4
plays target velocities 1, 5, 10, ..., 125 with the press model's most likely press
(from its simulated calibration), 5 repeats (19 for the first finger on D4, as the thesis
did); the keyboard's MIDI velocity is compared with the target. The simulation is
deterministic, so repeats differ only where the hand's state before a press does."""

from __future__ import annotations

import math

from pianohand.experiments.base import Experiment, Settings, boxplot, figure, save, select, stats
from pianohand.press.collect import CollectSettings, PressAttempt, Presser, hover_settings
from pianohand.press.model import PressModel
from pianohand.scene import build_scene

KEYS = {"th": 60, "ff": 62, "mf": 64, "rf": 65, "lf": 67}
TARGETS = (1,) + tuple(range(5, 126, 5))
QUICK_TARGETS = (1, 40, 80, 125)
BINS = ((1, 20), (21, 40), (41, 60), (61, 80), (81, 100), (101, 127))
KEYBOARD = "48-96"
THESIS = {"missed": "targets 15-40 never played", "highest": "~70", "repeats": "5 (19 for the first finger on D4)"}


def targets(settings: Settings) -> tuple[int, ...]:
    return QUICK_TARGETS if settings.quick else TARGETS


def _repeats(settings: Settings, finger: str) -> int:
    return settings.count(19 if finger == "ff" else 5)


def _rows(settings: Settings, progress):
    model = PressModel.default()
    head = model.contents.get("data_header", {})
    presser = Presser(build_scene(keyboard=KEYBOARD), CollectSettings(keyboard=KEYBOARD, **hover_settings(head)))
    n = 0
    for finger, key in KEYS.items():
        lo, hi = model.velocity_range(finger)
        for target in targets(settings):
            p = model.press_params(finger, target)
            for rep in range(_repeats(settings, finger)):
                a = presser.press(PressAttempt(n, finger, key, p.j2, p.j3, p.j4, p.time_from_start))
                n += 1
                yield {
                    "finger": finger,
                    "key": key,
                    "target": target,
                    "asked": p.velocity,
                    "in_range": int(lo <= target <= hi),
                    "range_low": lo,
                    "range_high": hi,
                    "repeat": rep,
                    "played": a.velocity,
                    "delay_s": a.duration_to_signal,
                    "calibrated_delay_s": p.press_delay,
                }
            progress(1)


def _summary(rows: list[dict], settings: Settings) -> dict:
    fingers = {}
    for f in KEYS:
        sel = select(rows, finger=f)
        inside = [r for r in sel if r["in_range"]]
        fingers[f] = {
            "range": [int(sel[0]["range_low"]), int(sel[0]["range_high"])],
            "mae_in_range": stats([abs(r["played"] - r["target"]) for r in inside]).get("mean", math.nan),
            "mae_all_targets": stats([abs(r["played"] - r["target"]) for r in sel]).get("mean", math.nan),
            "sounded": sum(1 for r in sel if r["played"] > 0) / len(sel),
        }
    bins = {}
    for a, b in BINS:
        sel = [abs(r["played"] - r["target"]) for r in rows if r["in_range"] and a <= r["target"] <= b]
        bins[f"{a}-{b}"] = stats(sel).get("mean", math.nan)
    return {
        "fingers": fingers,
        "mae_per_bin_in_range": bins,
        "mae_in_range_all": stats([abs(r["played"] - r["target"]) for r in rows if r["in_range"]]).get(
            "mean", math.nan
        ),
    }


def _plot(rows: list[dict], summary: dict, path) -> None:
    fingers = [f for f in KEYS if select(rows, finger=f)]
    fig, axes = figure(len(fingers), 1, (11, 2.4 * len(fingers)))
    ts = sorted({int(r["target"]) for r in rows})
    for ax, f in zip(axes[:, 0], fingers):
        sel = select(rows, finger=f)
        boxplot(ax, [[r["played"] for r in sel if r["target"] == t] for t in ts], [], positions=ts, widths=3)
        ax.plot([0, 127], [0, 127], "k--", lw=0.8)
        lo, hi = summary["results"]["fingers"][f]["range"]
        ax.axvspan(lo, hi, color="0.9", zorder=0)
        ax.set_ylabel(f"{f} on {sel[0]['key']:.0f}: played")
        ax.set_ylim(-3, 130)
        ax.set_xlim(-3, 130)
    axes[-1, 0].set_xlabel("target MIDI velocity (grey: the finger's reachable range; dashed: played = target)")
    save(fig, path)


EXPERIMENT = Experiment(
    "velocity",
    "Velocity precision",
    (
        "finger",
        "key",
        "target",
        "asked",
        "in_range",
        "range_low",
        "range_high",
        "repeat",
        "played",
        "delay_s",
        "calibrated_delay_s",
    ),
    _rows,
    _summary,
    _plot,
    steps=lambda s: len(KEYS) * len(targets(s)),
    thesis=THESIS,
)
