"""What a repertoire's evaluation measured, over its pieces: the summary table and summary.md.

Figures over the pieces that played (mean, median and the 10th and 90th percentiles of note
F1, tempo factor, onset error and velocity error), the pieces that failed or timed out, the
notes skipped by reason, and the costs: planning per note and the simulation's real-time
factor over all pieces. ``summary.md`` holds the same table and three plots beside it: the
F1 histogram, F1 against the notes per second, and the tempo factor of every piece.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from pianohand.fileio import atomic_open
from pianohand.rows import Result

SUMMARY = "summary.md"
PLOTS = ("f1.png", "f1_density.png", "tempo.png")

FIGURES = (
    ("f1", "note F1 (50 ms)"),
    ("f1_offsets", "note F1, onsets and offsets"),
    ("f1_unwarped", "note F1 at the written times (unwarped)"),
    ("key_press_f1", "key-press F1 at the written times (RoboPianist's)"),
    ("tempo_factor", "tempo factor"),
    ("onset_median_ms", "onset error median (ms)"),
    ("offset_median_ms", "offset error median vs the score (ms)"),
    ("held_ratio", "held / written duration (median)"),
    ("velocity_mae", "velocity MAE"),
)


def summary(rows: list[Result]) -> list[tuple[str, str]]:
    """(measure, value) rows of the summary table."""
    ok = [r for r in rows if r.status == "ok"]
    out = [("pieces played / failed / timed out", f"{len(ok)} / {_count(rows, 'error')} / {_count(rows, 'timeout')}")]
    for key, label in FIGURES:
        v = np.array([getattr(r, key) for r in ok], dtype=float)
        v = v[np.isfinite(v)]
        if v.size:
            p10, med, p90 = np.percentile(v, [10, 50, 90])
            out.append((label, f"mean {v.mean():.3f}, median {med:.3f} (10-90 %: {p10:.3f}-{p90:.3f})"))
    if ok:
        at_tempo = sum(r.tempo_factor <= 1.05 for r in ok)
        out.append(("pieces at their written tempo (factor <= 1.05)", f"{at_tempo} of {len(ok)}"))
        notes = sum(r.notes for r in ok)
        skipped = Counter()
        for r in ok:
            skipped.update(r.skipped)
        out.append(
            ("notes written / skipped", f"{notes} / " + (", ".join(f"{v} {k}" for k, v in skipped.items()) or "0"))
        )
        planning, simulation = sum(r.planning_s for r in ok), sum(r.simulation_s for r in ok)
        out.append(("planning per note (all runs of practice)", f"{1e3 * planning / max(notes, 1):.1f} ms"))
        out.append(("simulation", f"{sum(r.simulated_s for r in ok) / max(simulation, 1e-9):.1f}x real time"))
        out.append(("wall time of the pieces (summed)", f"{sum(r.wall_s for r in ok):.1f} s"))
    for r in rows:
        if r.status != "ok":
            out.append((f"{r.status}: {r.piece}", r.error))
    return out


def write_summary(rows: list[Result], out: str | Path, wall: float) -> Path:
    """``out/summary.md`` with its plots (``f1.png``, ``f1_density.png``, ``tempo.png``)."""
    out = Path(out)
    ok = [r for r in rows if r.status == "ok"]
    lines = ["# Evaluation", "", f"{len(rows)} pieces in {wall:.1f} s.", "", "| measure | value |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in summary(rows)]
    lines += [
        "",
        "| piece | notes | F1 | F1 on+off | F1 unwarped | key-press F1 | tempo factor | onset median ms | "
        "offset median ms | held / written | velocity MAE | status |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {_cell(r.piece)} | {r.notes} | {r.f1:.3f} | {r.f1_offsets:.3f} | {r.f1_unwarped:.3f} | "
            f"{r.key_press_f1:.3f} | {r.tempo_factor:.2f} | {r.onset_median_ms:.1f} | {r.offset_median_ms:.1f} | "
            f"{r.held_ratio:.2f} | {r.velocity_mae:.2f} | {r.status}{': ' + _cell(r.error) if r.error else ''} |"
        )
    if ok:
        _plots(ok, out)
        lines += ["", "![F1 histogram](f1.png)", "", "![F1 against notes per second](f1_density.png)", ""]
        lines += ["![tempo factor per piece](tempo.png)"]
    path = out / SUMMARY
    with atomic_open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return path


def _plots(ok: list[Result], out: Path) -> None:
    f1 = [r.f1 for r in ok]
    fig = Figure(figsize=(5, 3.2))
    ax = fig.subplots()
    ax.hist(f1, bins=np.linspace(0, 1, 21), color="tab:blue")
    ax.set_xlabel("note F1 (50 ms) against the score as written")
    ax.set_ylabel("pieces")
    _save(fig, out / PLOTS[0])
    fig = Figure(figsize=(5, 3.2))
    ax = fig.subplots()
    ax.scatter([r.notes_per_second for r in ok], f1, s=14)
    ax.set_xlabel("written notes per second")
    ax.set_ylabel("note F1 (50 ms)")
    ax.set_ylim(0, 1.02)
    _save(fig, out / PLOTS[1])
    fig = Figure(figsize=(max(5, 0.3 * len(ok)), 3.4))
    ax = fig.subplots()
    ax.bar(range(len(ok)), [r.tempo_factor for r in ok], color="tab:orange")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xticks(range(len(ok)), [r.piece.split("/")[-1] for r in ok], rotation=70, fontsize=6)
    ax.set_ylabel("tempo factor (1: as written)")
    _save(fig, out / PLOTS[2])


def _save(fig: Figure, path: Path) -> None:
    fig.tight_layout()
    with atomic_open(path, "wb") as fh:
        fig.savefig(fh, format="png", dpi=100)


def _cell(text: str) -> str:
    """``text`` as one cell of a Markdown table (its pipes escaped, on one line)."""
    return " ".join(text.replace("|", "\\|").split())


def _count(rows: list[Result], status: str) -> int:
    return sum(r.status == status for r in rows)
