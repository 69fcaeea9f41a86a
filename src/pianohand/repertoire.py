"""Whole repertoires: every MIDI file under some paths, each played as ``pianohand play`` plays it.

Each piece is played in a worker of its own (:mod:`~pianohand.workers`: local processes, or
tasks on a Ray cluster) into ``out/<piece>/`` (``played.mid``, ``report.json``, the roll if
asked), and becomes one :class:`Result` — its figures, or its one-line error: a file that is
not MIDI, a piece that raises or outlives its timeout is a row, never the end of the run.
Rows are appended to ``results.jsonl`` and ``results.csv`` as pieces finish, so an
interrupted run resumes where it stopped: ``resume`` skips the pieces that already have a
row. A piece plays the same wherever it runs: its plan and simulation
depend on nothing but the piece and the options.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import time
import traceback
from collections import Counter
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Iterable

from pianohand.errors import ConfigError, PianohandError
from pianohand.fileio import atomic_open
from pianohand.performance import PlayOptions, play

SUFFIXES = (".mid", ".midi")
RESULTS = "results.jsonl"
TABLE = "results.csv"


@dataclass(frozen=True)
class Piece:
    """A file to play and the name of its row (its path under the folder given, no suffix)."""

    name: str
    path: str


@dataclass
class Result:
    """One piece's row: ``status`` "ok", "error" or "timeout" (then ``error`` says what)."""

    piece: str
    path: str
    status: str
    error: str = ""
    notes: int = 0  # written
    f1: float = float("nan")  # note F1 at 50 ms against the score as written
    f1_plan: float = float("nan")
    tempo_factor: float = float("nan")
    onset_median_ms: float = float("nan")
    onset_p95_ms: float = float("nan")
    velocity_mae: float = float("nan")
    notes_per_second: float = float("nan")  # written notes over the written length
    planning_s: float = float("nan")  # every run of practice
    simulation_s: float = float("nan")  # the run performed, which simulated simulated_s
    simulated_s: float = float("nan")
    wall_s: float = float("nan")
    skipped: dict = field(default_factory=dict)  # reason kind -> notes


def pieces(paths: Iterable[str | Path]) -> list[Piece]:
    """The pieces under ``paths``: a file as it is (MIDI or not: it gets its row), a folder's
    MIDI files (SUFFIXES) recursively; in order, each once; a ConfigError for a path that
    does not exist or a folder with no MIDI file."""
    out: dict[str, Piece] = {}
    for given in map(Path, paths):
        if given.is_dir():
            found = sorted(p for p in given.rglob("*") if p.is_file() and p.suffix.lower() in SUFFIXES)
            if not found:
                raise ConfigError(f"{given} holds no MIDI file ({', '.join(SUFFIXES)}): give a folder of pieces")
            for p in found:
                name = p.relative_to(given).with_suffix("").as_posix()
                out.setdefault(str(p.resolve()), Piece(f"{given.resolve().name or 'root'}/{name}", str(p)))
        elif given.is_file():
            out.setdefault(str(given.resolve()), Piece(given.stem, str(given)))
        else:
            raise ConfigError(f"{given} does not exist: give MIDI files or folders of them")
    counts = Counter(p.name for p in out.values())
    dupes = {n for n, k in counts.items() if k > 1}
    return [replace(p, name=f"{p.name}~{k}") if p.name in dupes else p for k, p in enumerate(out.values())]


def play_piece(piece: Piece, out: str, options: PlayOptions) -> Result:
    """``piece`` played into ``out/<piece>/`` as ``pianohand play`` plays it (its piano roll
    there too when ``options.plot`` is set), as a row."""
    t0 = time.perf_counter()
    folder = Path(out) / piece.name
    options = replace(options, force=True, plot=str(folder / "roll.png") if options.plot else None)
    try:
        perf = play(piece.path, folder, options)
    except PianohandError as exc:
        return Result(piece.name, piece.path, "error", error=str(exc).splitlines()[0])
    except Exception as exc:  # a bug: the row says where, and the run goes on
        where = traceback.extract_tb(exc.__traceback__)[-1]
        text = f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''} ({Path(where.filename).name}:{where.lineno})"
        return Result(piece.name, piece.path, "error", error=text)
    r = perf.report
    length = perf.score.duration - min((n.onset for n in perf.score.notes), default=0.0)
    return Result(
        piece.name,
        piece.path,
        "ok",
        notes=r.notes_written,
        f1=r.note_f1_50ms.f1,
        f1_plan=r.note_f1_plan_50ms.f1,
        tempo_factor=r.tempo_factor,
        onset_median_ms=r.onset_error_ms["median"],
        onset_p95_ms=r.onset_error_ms["p95"],
        velocity_mae=r.velocity_mae,
        notes_per_second=r.notes_written / length if length > 0 else float("nan"),
        planning_s=perf.info["practice"].planning_seconds,
        simulation_s=r.simulation_seconds,
        simulated_s=r.simulated_seconds,
        wall_s=time.perf_counter() - t0,
        skipped=dict(r.skipped),
    )


def timed_out(piece: Piece, seconds: float) -> Result:
    return Result(piece.name, piece.path, "timeout", error=f"did not finish within its timeout of {seconds:g} s")


def finished(out: str | Path) -> list[Result]:
    """The rows already in ``out/results.jsonl`` (a last line cut short by an interruption dropped)."""
    path = Path(out) / RESULTS
    if not path.is_file():
        return []
    rows = []
    for line in path.read_text().splitlines():
        try:
            d = json.loads(line)
            rows.append(Result(**{k: float("nan") if v is None else v for k, v in d.items()}))
        except (json.JSONDecodeError, TypeError):
            continue
    return rows


class Results:
    """The results files of one run: the rows kept rewritten once, then each new row appended
    to both as it comes."""

    def __init__(self, out: str | Path, rows: list[Result]):
        self.out = Path(out)
        self.out.mkdir(parents=True, exist_ok=True)
        self.rows = list(rows)
        with atomic_open(self.out / RESULTS, "w") as fh:  # the rows kept, without a torn last line
            fh.writelines(_line(r) for r in self.rows)
        with atomic_open(self.out / TABLE, "w", newline="") as fh:
            csv.writer(fh).writerows([COLUMNS, *(_cells(r) for r in self.rows)])

    def add(self, result: Result) -> None:
        self.rows.append(result)
        for name, text in ((RESULTS, _line(result)), (TABLE, _csv(result))):
            with open(self.out / name, "a", newline="") as fh:
                fh.write(text)
                fh.flush()
                os.fsync(fh.fileno())


COLUMNS = [f.name for f in fields(Result)]


def _cells(r: Result) -> list:
    d = asdict(r)
    d["skipped"] = "; ".join(f"{v} {k}" for k, v in r.skipped.items())
    return [d[n] for n in COLUMNS]


def _csv(r: Result) -> str:
    buf = io.StringIO()
    csv.writer(buf).writerow(_cells(r))
    return buf.getvalue()


def _line(r: Result) -> str:
    """A row as one line of standard JSON (a figure not measured: null)."""
    d = {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in asdict(r).items()}
    return json.dumps(d, allow_nan=False) + "\n"
