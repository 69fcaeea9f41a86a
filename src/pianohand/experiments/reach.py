"""Reachability (thesis §3.8.4): the widest interval each finger pair hovers over at once
(to a white and to a black key, and with both fingers pointing along their keys),
crossings over the thumb, and a few chords."""

from __future__ import annotations

import numpy as np

from pianohand.experiments.base import Experiment, Settings, figure, save, select
from pianohand.ik import HandIK
from pianohand.ik.reach import draw_heatmap, reach_table
from pianohand.scene import build_scene

BASE = 60
MAX_INTERVAL = 24
THESIS = {"span": "similar to a human hand's", "crossing": "a finger over the thumb is hardly possible"}


def _rows(settings: Settings, progress):
    table = reach_table(HandIK(build_scene()), BASE, 12 if settings.quick else MAX_INTERVAL)
    progress(1)
    for p in table.pairs:
        yield {
            "kind": "pair",
            "fingers": f"{p.low}-{p.high}",
            "widest_white": p.widest_white,
            "widest_black": p.widest_black,
            "widest_comfortable": p.widest_comfortable,
            "detail": " ".join(map(str, p.reached)),
        }
    for f, k in table.crossings.items():
        yield {
            "kind": "crossing",
            "fingers": f"{f} over 1",
            "widest_white": k,
            "success": int(k > 0),
            "detail": "semitones below the thumb",
        }
    for name, (ok, reason) in table.chords.items():
        yield {"kind": "chord", "fingers": name, "success": int(ok), "detail": reason}


def _summary(rows: list[dict], settings: Settings) -> dict:
    pairs = select(rows, kind="pair")
    return {
        "pairs": {
            r["fingers"]: {
                "white": r["widest_white"],
                "black": r["widest_black"],
                "comfortable": r["widest_comfortable"],
            }
            for r in pairs
        },
        "widest_span_semitones": max(r["widest_white"] for r in pairs),
        "crossings": {r["fingers"]: r["widest_white"] for r in select(rows, kind="crossing")},
        "chords_reached": sum(int(r["success"]) for r in select(rows, kind="chord")),
        "chords": len(select(rows, kind="chord")),
    }


def _plot(rows: list[dict], summary: dict, path) -> None:
    grid = np.full((5, 5), np.nan)
    for r in select(rows, kind="pair"):
        a, b = (int(x) for x in r["fingers"].split("-"))
        grid[a - 1, b - 1] = r["widest_white"]
        grid[b - 1, a - 1] = r["widest_comfortable"]
    fig, axes = figure(1, 1, (5.6, 4.8))
    ax = axes[0, 0]
    im = draw_heatmap(ax, grid)
    ax.set_title(
        "widest interval from C4 (semitones): upper triangle any white key,\n"
        "lower triangle with both fingers along their keys",
        fontsize=9,
    )
    fig.colorbar(im, ax=ax)
    save(fig, path)


EXPERIMENT = Experiment(
    "reach",
    "Reachability of finger pairs",
    ("kind", "fingers", "widest_white", "widest_black", "widest_comfortable", "success", "detail"),
    _rows,
    _summary,
    _plot,
    steps=lambda s: 1,
    thesis=THESIS,
)
