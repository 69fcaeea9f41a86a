"""``pianohand evaluate``: a repertoire played on local workers or Ray, resumable, summarized."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from pianohand.errors import ConfigError, PianohandError
from pianohand.performance import PlayOptions
from pianohand.repertoire import RESULTS, Result, Results, finished, pieces
from pianohand.summary import write_summary
from pianohand.workers import run_local, run_ray


@dataclass(frozen=True)
class Batch:
    """How to run an evaluation: ``workers`` local processes, or Ray (``ray``; at
    ``ray_address``, else ``RAY_ADDRESS`` or a local Ray of ``workers`` CPUs); each piece
    within ``timeout`` s (None: no limit); ``resume``: keep the rows of an earlier run."""

    workers: int = 1
    ray: bool = False
    ray_address: str | None = None
    timeout: float | None = None
    resume: bool = False


@dataclass(frozen=True)
class Evaluation:
    rows: list[Result]
    skipped: int  # pieces that had rows from an earlier run
    wall: float
    summary: Path


def evaluate_repertoire(
    paths: list[str], out: str | Path, options: PlayOptions, batch: Batch, progress: Callable | None = None
) -> Evaluation:
    """Play every piece under ``paths`` into ``out`` (see :mod:`~pianohand.repertoire`);
    ``progress(total)`` gives a callback called with each new row."""
    if batch.workers < 1:
        raise ConfigError(f"--workers must be at least 1, got {batch.workers}")
    if batch.timeout is not None and batch.timeout <= 0:
        raise ConfigError(f"--timeout must be positive, got {batch.timeout:g} s")
    out = Path(out)
    todo = pieces(paths)
    earlier = finished(out) if batch.resume else []
    if not batch.resume and (out / RESULTS).exists():
        raise ConfigError(f"{out} holds the results of an earlier run: add --resume to go on with it, or choose --out")
    done = {r.piece for r in earlier}
    names = {p.name for p in todo}
    kept = [r for r in earlier if r.piece in names]
    # Longest first (by file size, a stand-in for notes): no long piece left alone at the end.
    left = sorted((p for p in todo if p.name not in done), key=lambda p: -_size(p.path))
    results = Results(out, earlier)  # every earlier row stays in the files, of these pieces or not
    tick = progress(len(todo), len(kept)) if progress else None

    def report(result: Result) -> None:
        results.add(result)
        if tick:
            tick(result)

    t0 = time.perf_counter()
    try:
        if left and (batch.ray or batch.ray_address):
            run_ray(left, str(out), options, batch.ray_address, batch.workers, batch.timeout, report)
        elif left:
            run_local(left, str(out), options, batch.workers, batch.timeout, report)
    except KeyboardInterrupt:
        raise PianohandError(
            f"interrupted: {sum(r.piece in names for r in results.rows)} of {len(todo)} pieces have their rows in "
            f"{out / RESULTS}; "
            "run the same command with --resume to go on"
        ) from None
    wall = time.perf_counter() - t0
    order = {p.name: k for k, p in enumerate(todo)}
    rows = sorted((r for r in results.rows if r.piece in names), key=lambda r: order[r.piece])
    return Evaluation(rows, len(kept), wall, write_summary(rows, out, wall))


def _size(path: str) -> int:
    try:
        return Path(path).stat().st_size
    except OSError:
        return 0
