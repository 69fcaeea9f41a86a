"""The rows of an evaluation: one :class:`Result` per piece, kept in ``results.jsonl`` and
``results.csv``.

Each row is appended to both files as its piece ends (flushed and synced), so an
interrupted run loses at most the row being written. Reading the rows back for a resume
checks every line against the row's schema: a last line cut short by an interruption
(no newline after it, not a row) is dropped, and only that; any other line that is not a
row stops the resume with one line naming it, and the file is left as it was.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

from pianohand.errors import ConfigError
from pianohand.fileio import atomic_open

RESULTS = "results.jsonl"
TABLE = "results.csv"
STATUSES = ("ok", "error", "timeout")
JSON_KINDS = {list: "array", str: "string", int: "number", float: "number", bool: "boolean", type(None): "null"}


@dataclass
class Result:
    """One piece's row: ``status`` "ok", "error" or "timeout" (then ``error`` says what).
    ``path`` is the piece's file as resolved, the row's key; ``folder`` holds its outputs,
    relative to the run's folder."""

    piece: str
    path: str
    status: str
    folder: str = ""
    error: str = ""
    notes: int = 0  # written
    f1: float = float("nan")  # note F1 at 50 ms against the score as written
    f1_plan: float = float("nan")
    f1_offsets: float = float("nan")  # onsets and offsets (mir_eval), against the score as written
    f1_unwarped: float = float("nan")  # onsets at the written times, after the lead-in
    key_press_f1: float = float("nan")  # RoboPianist's, at the written times
    tempo_factor: float = float("nan")
    onset_median_ms: float = float("nan")
    onset_p95_ms: float = float("nan")
    offset_median_ms: float = float("nan")  # against the written offsets
    held_ratio: float = float("nan")  # median held / written duration
    velocity_mae: float = float("nan")
    notes_per_second: float = float("nan")  # written notes over the written length
    planning_s: float = float("nan")  # every run of practice
    simulation_s: float = float("nan")  # the run performed, which simulated simulated_s
    simulated_s: float = float("nan")
    wall_s: float = float("nan")
    skipped: dict = field(default_factory=dict)  # reason kind -> notes


COLUMNS = [f.name for f in fields(Result)]
TEXTS = ("piece", "path", "folder", "error")
FIGURES = tuple(f.name for f in fields(Result) if f.type == "float")


@dataclass(frozen=True)
class Stored:
    """The rows read back from a run's ``results.jsonl``; ``cut``: its last line has no
    newline (an interrupted write: in ``rows`` if it still holds a whole row, else left out)."""

    rows: list[Result]
    cut: bool


def row(data: object) -> Result:
    """The row that one decoded JSON line holds; a ValueError saying what is wrong with it."""
    if not isinstance(data, dict):
        raise ValueError(f"a JSON {JSON_KINDS.get(type(data), 'value')}, not an object")
    missing = [c for c in COLUMNS if c not in data]
    extra = [k for k in data if k not in COLUMNS]
    if missing or extra:
        raise ValueError(f"field {(missing or extra)[0]!r} {'missing' if missing else 'unknown'}")
    for name in TEXTS:
        if not isinstance(data[name], str):
            raise ValueError(f"{name} is not a string")
    if data["status"] not in STATUSES:
        raise ValueError(f"status {data['status']!r} is not one of {', '.join(STATUSES)}")
    if not _count(data["notes"]):
        raise ValueError("notes is not a whole number >= 0")
    for name in FIGURES:
        v = data[name]
        if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v)):
            raise ValueError(f"{name} is not a number or null")
    skipped = data["skipped"]
    if not isinstance(skipped, dict) or not all(_count(v) for v in skipped.values()):
        raise ValueError("skipped is not an object of note counts")
    return Result(**{k: float("nan") if v is None else (float(v) if k in FIGURES else v) for k, v in data.items()})


def stored(out: str | Path) -> Stored:
    """The rows of ``out/results.jsonl`` (none when there is no such file); a ConfigError
    naming the first line that is not a row (see the module doc), or a piece with two rows."""
    path = Path(out) / RESULTS
    if not path.exists():
        return Stored([], False)
    if not path.is_file():
        raise ConfigError(f"{path} is not a file: remove it, or choose another --out")
    raw = path.read_bytes()
    lines = raw.split(b"\n")
    tail = lines.pop()  # b"" when the file ends with a newline, as every row written does
    rows, seen = [], {}
    for n, line in enumerate([*lines, tail] if tail else lines, start=1):
        try:
            result = row(json.loads(line.decode("utf-8")))
        except (UnicodeDecodeError, json.JSONDecodeError, RecursionError, ValueError) as exc:
            if n > len(lines):  # the torn last line of an interrupted write
                break
            reason = "not UTF-8" if isinstance(exc, UnicodeDecodeError) else _reason(exc)
            raise ConfigError(
                f"{path} line {n} is not a row of pianohand evaluate ({reason}): "
                "fix or remove that line, or choose another --out"
            ) from None
        if result.path in seen:
            raise ConfigError(
                f"{path} line {n} is a second row of {result.path} (line {seen[result.path]} is its first): "
                "remove one, or choose another --out"
            )
        seen[result.path] = n
        rows.append(result)
    return Stored(rows, bool(tail))


class Results:
    """The results files of one run: the rows stored (a torn last line cut off, the table
    written anew from them), then each new row appended to both as it comes."""

    def __init__(self, out: str | Path, earlier: Stored):
        self.out = Path(out)
        self.rows = list(earlier.rows)
        if earlier.cut or not (self.out / RESULTS).exists():
            with atomic_open(self.out / RESULTS, "w") as fh:
                fh.writelines(_line(r) for r in self.rows)
        with atomic_open(self.out / TABLE, "w", newline="") as fh:
            csv.writer(fh).writerows([COLUMNS, *(_cells(r) for r in self.rows)])

    def add(self, result: Result) -> None:
        """Append ``result`` to both files, each flushed and synced."""
        self.rows.append(result)
        for name, text in ((RESULTS, _line(result)), (TABLE, _csv(result))):
            with open(self.out / name, "a", newline="") as fh:
                fh.write(text)
                fh.flush()
                os.fsync(fh.fileno())


def _count(v: object) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v >= 0


def _reason(exc: Exception) -> str:
    if isinstance(exc, json.JSONDecodeError):
        return f"not JSON: {exc.msg} at column {exc.colno}"
    if isinstance(exc, RecursionError):
        return "nested too deep"
    return str(exc)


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
