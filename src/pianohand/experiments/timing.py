"""Timing precision (thesis §4.2, first part; Fig. 4.7-4.8).

C4 (finger 2), D4 (finger 3) and C5 (finger 4) at equal intervals — the hand must move
between D4 and C5 — played as fast as the hand can, with trajectory scaling (one tempo
factor, eq. 3.5, so the intervals stay equal) and without (each note as soon as the hand
gets there). The error is (D4 − C4) − (C5 − D4) of the played onsets; every repetition
meets the keyboard at another seeded random placement.
"""

from __future__ import annotations

import math

from pianohand.experiments.base import (
    Experiment,
    Settings,
    Stage,
    error_boxplot,
    figure,
    onsets_of,
    save,
    select,
    stats,
)
from pianohand.score.score import Note, Score

NOTES = ((60, 2), (62, 3), (72, 4))  # (pitch, finger)
BPM = 60.0
THESIS = {"mean_error_scaled_s": "< 0.1", "mean_error_unscaled_s": "> 0.4", "repeats": 50}


def score() -> Score:
    beat = 60.0 / BPM
    return Score(
        tuple(Note(k * beat, (k + 0.9) * beat, p, 64, finger=f) for k, (p, f) in enumerate(NOTES)),
        name="timing",
        tempi=(BPM,),
    )


def _rows(settings: Settings, progress):
    stage = Stage(settings.seed)
    for rep in range(settings.count(50)):
        for scaled in (True, False):
            plan, rec, report = stage.perform(score(), rep, tempo="max", scaling=scaled)
            t = onsets_of(rec, plan, report)
            first, second = t[1] - t[0], t[2] - t[1]
            yield {
                "repeat": rep,
                "scaling": int(scaled),
                "c4_onset_s": t[0],
                "d4_onset_s": t[1],
                "c5_onset_s": t[2],
                "interval_1_s": first,
                "interval_2_s": second,
                "error_s": first - second,
                "played_tempo_bpm": plan.played_tempo,
                "f1": report.note_f1_50ms.f1,
            }
            progress(1)


def _summary(rows: list[dict], settings: Settings) -> dict:
    out = {}
    for scaled, name in ((1, "scaled"), (0, "unscaled")):
        sel = select(rows, scaling=float(scaled))
        errs = [abs(r["error_s"]) * 1e3 for r in sel]
        out[name] = {
            "abs_error_ms": stats(errs),
            "mean_abs_error_ms": stats(errs).get("mean", math.nan),
            "interval_ms": stats([r["interval_1_s"] * 1e3 for r in sel] + [r["interval_2_s"] * 1e3 for r in sel]),
            "min_f1": min((r["f1"] for r in sel), default=math.nan),
        }
    out["jnd_ms"] = 10.0
    return out


def _plot(rows: list[dict], summary: dict, path) -> None:
    fig, axes = figure(1, 2, (10, 4))
    ax = axes[0, 0]
    for scaled, colour, label in ((1, "tab:blue", "with scaling"), (0, "tab:red", "without scaling")):
        sel = select(rows, scaling=float(scaled))
        ax.scatter([r["interval_1_s"] for r in sel], [r["interval_2_s"] for r in sel], c=colour, s=14, label=label)
    ax.set_xlabel("C4 → D4 (s)")
    ax.set_ylabel("D4 → C5 (s)")
    ax.legend(fontsize=8)
    ax.set_title("intervals between onsets (thesis Fig. 4.7)", fontsize=9)
    ax = axes[0, 1]
    error_boxplot(
        ax,
        [[r["error_s"] for r in select(rows, scaling=float(s))] for s in (1, 0)],
        ["with scaling", "without"],
        "(D4 − C4) − (C5 − D4) (s)",
        "interval error (thesis Fig. 4.8)",
    )
    save(fig, path)


EXPERIMENT = Experiment(
    "timing",
    "Timing precision with and without trajectory scaling",
    (
        "repeat",
        "scaling",
        "c4_onset_s",
        "d4_onset_s",
        "c5_onset_s",
        "interval_1_s",
        "interval_2_s",
        "error_s",
        "played_tempo_bpm",
        "f1",
    ),
    _rows,
    _summary,
    _plot,
    steps=lambda s: 2 * s.count(50),
    thesis=THESIS,
)
