"""``pianohand evaluate``: a repertoire played on local workers or Ray, resumable, summarized.

Everything that can be checked is checked before the first piece: the batch's settings,
every play option (:func:`~pianohand.options.check_options`, as ``pianohand play`` does,
and the press model loaded),
``--out`` and the files of the run in it, the paths given, and, on a resume, the rows kept
(:func:`~pianohand.rows.stored`) and the settings they were played with
(:mod:`~pianohand.settings`). An interrupt (SIGINT, or SIGTERM through the CLI) stops the
workers and leaves every finished row in place for ``--resume``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from pianohand import values
from pianohand.bounds import MAX_TIMEOUT, MAX_WORKERS
from pianohand.errors import ConfigError, PianohandError
from pianohand.options import PlayOptions, check_options, load_model
from pianohand.repertoire import Piece, pieces
from pianohand.rows import RESULTS, TABLE, Result, Results, stored
from pianohand.settings import RUN, check_same, record
from pianohand.summary import PLOTS, SUMMARY, write_summary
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


def check_batch(batch: Batch) -> None:
    """A ConfigError naming the first setting of ``batch`` out of its range."""
    values.integer(batch.workers, "--workers", 1, MAX_WORKERS)
    if batch.timeout is not None:
        values.number(batch.timeout, "--timeout", 0.0, MAX_TIMEOUT)
        if batch.timeout <= 0:
            raise ConfigError(f"--timeout must be positive, got {batch.timeout:g} s")


def evaluate_repertoire(
    paths: list[str], out: str | Path, options: PlayOptions, batch: Batch, progress: Callable | None = None
) -> Evaluation:
    """Play every piece under ``paths`` into ``out`` (see :mod:`~pianohand.repertoire`);
    ``progress(total, done)`` gives a callback called with each new row."""
    check_batch(batch)
    check_options(options)
    load_model(options)  # the model file given, or the shipped one, loads for the hand
    out = Path(out)
    _check_out(out)
    todo = pieces(paths, out)
    earlier = _earlier(out, options, batch.resume)
    keys = {p.path for p in todo}
    done = {r.path for r in earlier.rows}
    kept = sum(r.path in keys for r in earlier.rows)
    # Longest first (by file size, a stand-in for notes): no long piece left alone at the end.
    left = sorted((p for p in todo if p.path not in done), key=lambda p: -_size(p.source))
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"cannot make --out {out} ({exc.strerror}): choose another folder") from None
    if not (out / RUN).exists():
        record(out, options)
    results = Results(out, earlier)  # every earlier row stays in the files, of these pieces or not
    tick = progress(len(todo), kept) if progress else None

    def report(result: Result) -> None:
        results.add(result)
        if tick:
            tick(result)

    t0 = time.perf_counter()
    try:
        _run(left, out, options, batch, report)
        wall = time.perf_counter() - t0
        order = {p.path: k for k, p in enumerate(todo)}
        rows = sorted((r for r in results.rows if r.path in keys), key=lambda r: order[r.path])
        return Evaluation(rows, kept, wall, write_summary(rows, out, wall))
    except KeyboardInterrupt:
        have = sum(r.path in keys for r in results.rows)
        where = "while the summary was written" if have == len(todo) else ""
        raise PianohandError(
            f"interrupted{' ' + where if where else ''}: {have} of {len(todo)} pieces have their rows in "
            f"{out / RESULTS}; run the same command with --resume to go on"
        ) from None


def _run(left: list[Piece], out: Path, options: PlayOptions, batch: Batch, report: Callable) -> None:
    if left and (batch.ray or batch.ray_address):
        run_ray(left, str(out), options, batch.ray_address, batch.workers, batch.timeout, report)
    elif left:
        run_local(left, str(out), options, batch.workers, batch.timeout, report)


def _check_out(out: Path) -> None:
    """A ConfigError when ``out`` is not a folder, or one of the run's files in it is one."""
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out names the file {out}: give a folder for the results")
    for name in (RESULTS, TABLE, RUN, SUMMARY, *PLOTS):
        if (out / name).is_dir():
            raise ConfigError(
                f"{out / name} is a folder, where the run writes its {name}: remove it, or choose another --out"
            )


def _earlier(out: Path, options: PlayOptions, resume: bool):
    """The rows of the run in ``out`` to keep (none when it holds no run); a ConfigError
    when it holds one and ``resume`` is not set, or one played otherwise."""
    begun = (out / RESULTS).exists() or (out / RUN).exists()
    if begun and not resume:
        raise ConfigError(f"{out} holds the results of an earlier run: add --resume to go on with it, or choose --out")
    if begun:
        if not (out / RUN).exists():
            raise ConfigError(f"{out} holds rows but no {RUN} (the settings they were played with): choose a new --out")
        check_same(out, options)
    return stored(out)


def _size(path: str) -> int:
    try:
        return Path(path).stat().st_size
    except OSError:
        return 0
