"""Trill (thesis §4.3, Fig. 4.12): D4 and E4 alternating, fingers 2 and 3, 36 notes per
round, 5 rounds (each at another seeded random keyboard placement) — as fast as the hand
can (``--tempo max``) and at set inter-onset intervals (planned strictly, so the interval
is the one asked for or the round is reported as too fast)."""

from __future__ import annotations

import math

from pianohand.experiments.base import Experiment, Settings, Stage, boxplot, figure, save, select, stats
from pianohand.plan import TempoError
from pianohand.score.score import Note, Score

NOTES = 36
PAIR = ((62, 2), (64, 3))
INTERVALS = (0.3, 0.2, 0.15)  # s, besides "max"
HOLD = 0.8  # of the interval
THESIS = {"median_ioi_s": 0.3, "notes_per_round": 36, "rounds": 5}


def score(ioi: float = 0.375) -> Score:
    notes = [
        Note(k * ioi, (k + HOLD) * ioi, pitch, 64, finger=finger)
        for k, (pitch, finger) in ((k, PAIR[k % 2]) for k in range(NOTES))
    ]
    return Score(tuple(notes), name="trill", tempi=(60.0 / (2 * ioi),))  # eighth notes


def modes(settings: Settings) -> list[str]:
    return ["max"] + [f"{i:.3f}" for i in (INTERVALS[-1:] if settings.quick else INTERVALS)]


def _rows(settings: Settings, progress):
    stage = Stage(settings.seed)
    for mode in modes(settings):
        for rnd in range(settings.count(5)):
            try:
                if mode == "max":
                    plan, rec, report = stage.perform(score(), rnd, tempo="max")
                else:
                    plan, rec, report = stage.perform(score(float(mode)), rnd, strict=True)
            except TempoError:
                yield {"mode": mode, "round": rnd, "index": -1, "f1": math.nan, "note": "too fast for the plan"}
                progress(1)
                continue
            played = [x for x in rec.notes_played()]
            for k, (on, off, pitch, vel) in enumerate(played):
                yield {
                    "mode": mode,
                    "round": rnd,
                    "index": k,
                    "pitch": pitch,
                    "onset_s": on,
                    "ioi_s": on - played[k - 1][0] if k else math.nan,
                    "velocity": vel,
                    "planned_ioi_s": plan.notes[1].onset - plan.notes[0].onset,
                    "f1": report.note_f1_50ms.f1,
                }
            progress(1)


def _summary(rows: list[dict], settings: Settings) -> dict:
    out = {}
    for mode in modes(settings):
        sel = select(rows, mode=mode if mode == "max" else float(mode))
        played = [r for r in sel if r["index"] >= 0]
        f1 = [r["f1"] for r in played]
        out[mode] = {
            "ioi_ms": stats([r["ioi_s"] * 1e3 for r in played]),
            "min_f1": min(f1) if f1 else math.nan,
            "too_fast_rounds": sum(1 for r in sel if r["index"] < 0),
        }
    clean = [
        (v["ioi_ms"]["median"], m)
        for m, v in out.items()
        if v["ioi_ms"].get("n") and v["min_f1"] == 1.0 and not v["too_fast_rounds"]
    ]
    out["fastest_clean_median_ioi_ms"] = min(clean)[0] if clean else math.nan
    return out


def _plot(rows: list[dict], summary: dict, path) -> None:
    ms = [m for m in summary["results"] if m != "fastest_clean_median_ioi_ms"]
    fig, axes = figure(1, 1, (7, 4))
    ax = axes[0, 0]
    data = [[r["ioi_s"] for r in select(rows, mode=m if m == "max" else float(m)) if r["index"] > 0] for m in ms]
    boxplot(ax, data, [("as fast as possible" if m == "max" else f"{float(m) * 1e3:.0f} ms asked") for m in ms])
    ax.set_ylabel("onset to next onset (s)")
    ax.set_title("trill D4-E4, fingers 2 and 3 (thesis Fig. 4.12: median ≈ 0.3 s)", fontsize=9)
    save(fig, path)


EXPERIMENT = Experiment(
    "trill",
    "Trill with fingers 2 and 3",
    ("mode", "round", "index", "pitch", "onset_s", "ioi_s", "velocity", "planned_ioi_s", "f1", "note"),
    _rows,
    _summary,
    _plot,
    steps=lambda s: len(modes(s)) * s.count(5),
    thesis=THESIS,
)
