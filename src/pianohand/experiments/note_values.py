"""Note values (thesis §4.2, second part; Fig. 4.10-4.11).

D4 quarter (finger 2), E4 half (finger 3), F4 whole (finger 4), four times per
iteration (and a closing D4, so the last whole note has an end), ten iterations, each at
another seeded random keyboard placement. Each half and whole note's played length — its
onset to the next onset — is compared with 2 and 4 times the quarter note played just
before it (the played quarter is the ground truth, as in the thesis).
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

GROUP = ((62, 2, 1.0, "quarter"), (64, 3, 2.0, "half"), (65, 4, 4.0, "whole"))  # pitch, finger, beats, value
GROUPS = 4
BPM = 120.0
THESIS = {"mean_error_s": 0.13, "iterations": 10, "jnd": "5 % of the duration"}


def score() -> Score:
    beat = 60.0 / BPM
    notes, t = [], 0.0
    for _ in range(GROUPS):
        for pitch, finger, beats, _name in GROUP:
            notes.append(Note(t * beat, (t + 0.9 * beats) * beat, pitch, 64, finger=finger))
            t += beats
    notes.append(Note(t * beat, (t + 0.9) * beat, GROUP[0][0], 64, finger=GROUP[0][1]))
    return Score(tuple(notes), name="note_values", tempi=(BPM,))


def _rows(settings: Settings, progress):
    stage = Stage(settings.seed)
    for it in range(settings.count(10)):
        plan, rec, report = stage.perform(score(), it)
        t = onsets_of(rec, plan, report)
        for g in range(GROUPS):
            k = 3 * g
            quarter = t[k + 1] - t[k]
            for j, (pitch, finger, beats, name) in enumerate(GROUP):
                played = t[k + j + 1] - t[k + j]
                expected = beats * quarter
                yield {
                    "iteration": it,
                    "group": g,
                    "value": name,
                    "pitch": pitch,
                    "finger": finger,
                    "written_s": beats * 60.0 / BPM * plan.tempo_factor,
                    "played_s": played,
                    "expected_s": expected,
                    "error_s": played - expected,
                    "relative_error": (played - expected) / expected if expected > 0 else math.nan,
                    "f1": report.note_f1_50ms.f1,
                }
        progress(1)


def _summary(rows: list[dict], settings: Settings) -> dict:
    out = {}
    for name in ("half", "whole"):
        sel = select(rows, value=name)
        out[name] = {
            "abs_error_ms": stats([abs(r["error_s"]) * 1e3 for r in sel]),
            "mean_abs_error_percent": stats([abs(r["relative_error"]) * 100 for r in sel]).get("mean", math.nan),
            "played_s": stats([r["played_s"] for r in sel]),
        }
    out["quarter_played_s"] = stats([r["played_s"] for r in select(rows, value="quarter")])
    out["min_f1"] = min(r["f1"] for r in rows)
    out["jnd_percent"] = 5.0
    return out


def _plot(rows: list[dict], summary: dict, path) -> None:
    fig, axes = figure(1, 2, (10, 4))
    ax = axes[0, 0]
    first = select(rows, iteration=0.0)
    ax.plot([r["played_s"] for r in first], "o-", label="played")
    ax.plot([r["expected_s"] for r in first], "x--", label="from the played quarter")
    ax.set_xticks(range(len(first)), [r["value"][0] for r in first])
    ax.set_ylabel("onset to next onset (s)")
    ax.set_title("one iteration (thesis Fig. 4.10)", fontsize=9)
    ax.legend(fontsize=8)
    ax = axes[0, 1]
    error_boxplot(
        ax,
        [[r["error_s"] for r in select(rows, value=v)] for v in ("half", "whole")],
        ["half", "whole"],
        "played − expected (s)",
        "error against the played quarter (thesis Fig. 4.11)",
    )
    save(fig, path)


EXPERIMENT = Experiment(
    "note-values",
    "Quarter, half and whole notes",
    (
        "iteration",
        "group",
        "value",
        "pitch",
        "finger",
        "written_s",
        "played_s",
        "expected_s",
        "error_s",
        "relative_error",
        "f1",
    ),
    _rows,
    _summary,
    _plot,
    steps=lambda s: s.count(10),
    thesis=THESIS,
)
