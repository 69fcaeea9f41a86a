"""What every experiment shares: its settings, its files, and the random keyboard placements.

An experiment yields rows (plain dicts); :func:`run` writes them to ``NAME.csv``, reads
that file back and computes the summary from it (so the JSON always agrees with the CSV),
writes ``NAME.json`` and draws ``NAME.png`` from the same rows.
"""

from __future__ import annotations

import csv
import json
import math
import os
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable

import numpy as np
from matplotlib.figure import Figure

from pianohand.errors import ConfigError
from pianohand.evaluation import evaluate
from pianohand.fileio import atomic_open
from pianohand.outputs import Outputs
from pianohand.plan import Planner
from pianohand.scene import KeyboardPose, build_scene
from pianohand.sim import simulate
from pianohand.version import __version__

Progress = Callable[[int], None]  # advance a progress bar by n steps

#: Largest random offsets of the keyboard from its nominal place in a repetition: the
#: hand meets the keys somewhere else each time, as a robot does after localization.
PLACEMENT_X = 0.01  # m along the keys
PLACEMENT_Y = 0.005  # m toward the fallboard
PLACEMENT_YAW = math.radians(1.0)
KEYBOARD = "48-84"  # C3-C6: room around the experiments' keys for the placements


@dataclass(frozen=True)
class Settings:
    """``reps`` None: the thesis' count; ``quick``: a small run that only checks the outputs."""

    out: Path = Path("pianohand-out/experiments")
    reps: int | None = None
    seed: int = 2019
    quick: bool = False

    def __post_init__(self) -> None:
        if self.reps is not None and self.reps < 1:
            raise ConfigError(f"--reps must be at least 1, got {self.reps}")

    def count(self, thesis: int, quick: int = 1) -> int:
        """Repetitions to run: ``reps`` when given, else ``quick`` or the thesis' number."""
        if self.reps is not None:
            return self.reps
        return quick if self.quick else thesis


@dataclass(frozen=True)
class Experiment:
    """One experiment: how to run it, how to summarize its CSV rows, how to draw them."""

    name: str
    title: str
    columns: tuple[str, ...]
    rows: Callable[[Settings, Progress], Iterable[dict]]
    summarize: Callable[[list[dict], Settings], dict]
    plot: Callable[[list[dict], dict, Path], None]
    steps: Callable[[Settings], int] = lambda s: 0  # progress-bar length (0: unknown)
    thesis: dict = field(default_factory=dict)


def placement(seed: int, rep: int) -> KeyboardPose:
    """A seeded random keyboard pose for repetition ``rep`` (repetition 0: nominal)."""
    if rep == 0:
        return KeyboardPose()
    rng = np.random.default_rng([seed, rep])
    return KeyboardPose(
        float(rng.uniform(-PLACEMENT_X, PLACEMENT_X)),
        float(rng.uniform(-PLACEMENT_Y, PLACEMENT_Y)),
        0.0,
        float(rng.uniform(-PLACEMENT_YAW, PLACEMENT_YAW)),
    )


def read_rows(path: Path) -> list[dict]:
    """The CSV's rows, numbers as floats (empty cells: NaN), other cells as text."""
    with open(path, newline="") as fh:
        return [{k: _value(v) for k, v in r.items()} for r in csv.DictReader(fh)]


def _value(text: str):
    if text == "":
        return math.nan
    try:
        return float(text)
    except ValueError:
        return text


def write_rows(path: Path, columns: tuple[str, ...], rows: Iterable[dict]) -> None:
    with atomic_open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(columns), extrasaction="raise")
        w.writeheader()
        for r in rows:
            w.writerow({k: _cell(r.get(k, "")) for k in columns})


def _cell(v):
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.6g}"
    if isinstance(v, (bool, np.bool_)):
        return int(v)
    return v


def machine() -> str:
    return f"{platform.system()} {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"


def run(exp: Experiment, settings: Settings, progress: Progress = lambda n: None) -> dict:
    """Run ``exp``; write its CSV, JSON summary (computed from the CSV) and PNG into
    ``settings.out``, the three together or none; return the summary."""
    out = Path(settings.out)
    targets = {ext: out / f"{exp.name}.{ext}" for ext in ("csv", "json", "png")}
    with Outputs(targets, {ext: f"--out's {p.name}" for ext, p in targets.items()}, force=True) as outputs:
        return _run(exp, settings, progress, outputs)


def _run(exp: Experiment, settings: Settings, progress: Progress, outputs: Outputs) -> dict:
    """The rows, then the CSV, the summary from it and the figure, to their staging paths."""
    t0 = time.perf_counter()
    rows = list(exp.rows(settings, progress))
    wall = time.perf_counter() - t0
    if not rows:
        raise ConfigError(f"experiment {exp.name} produced no results")
    csv_path, json_path, png_path = (outputs.path(ext) for ext in ("csv", "json", "png"))
    write_rows(csv_path, exp.columns, rows)
    back = read_rows(csv_path)
    summary = {
        "experiment": exp.name,
        "title": exp.title,
        "command": f"pianohand experiment {exp.name} --seed {settings.seed}"
        + (f" --reps {settings.reps}" if settings.reps else "")
        + (" --quick" if settings.quick else ""),
        "seed": settings.seed,
        "quick": settings.quick,
        "rows": len(back),
        "wall_seconds": round(wall, 2),
        "pianohand": __version__,
        "machine": machine(),
        "date": time.strftime("%Y-%m-%d"),
        "thesis": exp.thesis,
        "results": exp.summarize(back, settings),
        "files": {"csv": csv_path.name, "png": png_path.name},
    }
    with atomic_open(json_path, "w") as fh:
        json.dump(finite(summary), fh, indent=2)
        fh.write("\n")
    exp.plot(back, summary, png_path)
    return summary


def finite(x):
    """JSON without NaN/inf (as null)."""
    if isinstance(x, dict):
        return {k: finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [finite(v) for v in x]
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    return x


def figure(rows: int = 1, cols: int = 1, size: tuple[float, float] = (8, 4)) -> tuple[Figure, np.ndarray]:
    """A matplotlib figure (no pyplot: nothing global) and its axes (rows, cols)."""
    fig = Figure(figsize=size)
    return fig, fig.subplots(rows, cols, squeeze=False)


def save(fig: Figure, path: Path) -> None:
    fig.tight_layout()
    with atomic_open(path, "wb") as fh:
        fig.savefig(fh, format="png", dpi=100)


def boxplot(ax, data: list, labels: list[str], positions=None, widths=0.5) -> None:
    """Box plots in the thesis' style: median line, quartile box, 1.5 IQR whiskers, mean triangle."""
    data = [d if len(d) else [np.nan] for d in data]
    ax.boxplot(
        data, positions=positions, widths=widths, showmeans=True, tick_labels=labels if positions is None else None
    )


def error_boxplot(ax, data: list, labels: list[str], ylabel: str, title: str) -> None:
    """Box plots of signed errors (thesis style) with the zero line."""
    boxplot(ax, data, labels)
    ax.axhline(0, color="k", lw=0.6)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)


def stats(values) -> dict:
    """Mean, median, p95, min, max and count of finite values."""
    a = np.asarray([v for v in values if isinstance(v, (int, float)) and math.isfinite(v)], dtype=float)
    if not a.size:
        return {"n": 0}
    return {
        "n": int(a.size),
        "mean": float(a.mean()),
        "median": float(np.median(a)),
        "p95": float(np.percentile(a, 95)),
        "min": float(a.min()),
        "max": float(a.max()),
    }


def select(rows: list[dict], **match) -> list[dict]:
    return [r for r in rows if all(r.get(k) == v for k, v in match.items())]


class Stage:
    """Scenes and planners per repetition's keyboard placement (built once each)."""

    def __init__(self, seed: int, keyboard: str = KEYBOARD):
        self.seed = seed
        self.keyboard = keyboard
        self._planners: dict = {}

    def planner(self, rep: int) -> Planner:
        if rep not in self._planners:
            self._planners[rep] = Planner(build_scene(keyboard=self.keyboard, keyboard_pose=placement(self.seed, rep)))
        return self._planners[rep]

    def perform(self, score, rep: int, **plan_options):
        """Plan and simulate ``score`` at repetition ``rep``'s placement: (plan, recording, report)."""
        planner = self.planner(rep)
        plan = planner.plan(score, **plan_options)
        rec = simulate(plan, planner.scene)
        return plan, rec, evaluate(plan, rec)


def onsets_of(recording, plan, report) -> list[float]:
    """The played onset matched to each planned note (NaN: not played), in plan order."""
    played = recording.notes_played()
    match = {ri: ei for ri, ei, _, _ in report.matches}
    return [played[match[i]][0] if i in match else math.nan for i in range(len(plan.notes))]
