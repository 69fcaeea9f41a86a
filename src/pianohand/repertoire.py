"""Whole repertoires: every MIDI file under some paths, each played as ``pianohand play`` plays it.

Each piece is played in a worker of its own (:mod:`~pianohand.workers`: local processes, or
tasks on a Ray cluster) into its own folder, ``out/pieces/<name>-<digest>/`` (``played.mid``,
``report.json``, the roll if asked), and becomes one :class:`~pianohand.rows.Result` — its
figures, or its one-line error: a file that is not MIDI, a piece that raises or outlives its
timeout is a row, never the end of the run. A piece is known by its file's resolved path,
never by its name: the name is for reading, the path is the row's key, and the folder is
derived from both so that it stays inside ``out`` and apart from every other piece's. A
piece plays the same wherever it runs: its plan and simulation depend on nothing but the
piece and the options.
"""

from __future__ import annotations

import errno
import hashlib
import os
import re
import shutil
import stat
import time
import traceback
from collections import Counter
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Iterable

from pianohand.errors import ConfigError, PianohandError
from pianohand.outputs import STAGING
from pianohand.performance import PlayOptions, play
from pianohand.rows import Result

SUFFIXES = (".mid", ".midi")
PIECES = "pieces"  # the folder of --out that holds each piece's own folder
DIGEST = 12  # hex digits of a piece's path that end its folder's name
FIX = "give MIDI files or folders of them"


@dataclass(frozen=True)
class Piece:
    """A file to play: ``name`` for its row (its path under the folder given, no suffix;
    unique in the run), ``path`` as resolved (its row's key), ``source`` as found (what is
    read and named in messages), ``folder`` for its outputs under ``--out``
    (``pieces/<name, made safe>-<digest of path>``: inside ``--out`` and unique, whatever
    the names)."""

    name: str
    path: str
    source: str
    folder: str


def pieces(paths: Iterable[str | Path], out: str | Path | None = None) -> list[Piece]:
    """The pieces under ``paths``: a file named as it is (MIDI or not: it gets its row), a
    folder's entries with a MIDI suffix (SUFFIXES), recursively, symbolic links followed
    (a FIFO, a broken link or a link loop among them gets its row); in order, each file
    once (by its shortest name, if the paths reach it twice); ``out`` (the run's folder) and its ``pieces/`` never searched. A ConfigError for a
    path named that is missing, a link loop, not a file or folder, or a folder with no
    MIDI file."""
    found: dict[str, tuple[str, str]] = {}  # resolved path -> (name, source)
    skip = set() if out is None else {os.path.realpath(Path(out) / PIECES), os.path.realpath(out)}
    for given in map(Path, paths):
        real = os.path.realpath(given)
        if out is not None and _within(real, os.path.realpath(Path(out) / PIECES)):
            raise ConfigError(
                f"{_shown(given)} is inside --out's {PIECES}/, the outputs of the pieces: {FIX} from elsewhere"
            )
        if _kind(given) == "folder":
            entries = _midi_files(given, skip - {real})
            if not entries:
                raise ConfigError(
                    f"{_shown(given)} holds no MIDI file ({', '.join(SUFFIXES)}): give a folder of pieces"
                )
            for p in entries:
                name = p.relative_to(given).with_suffix("").as_posix()
                _add(found, os.path.realpath(p), f"{Path(real).name or 'root'}/{name}", str(p))
        else:
            _add(found, real, _stem(given), str(given))
    return _named(found)


def _add(found: dict[str, tuple[str, str]], key: str, name: str, source: str) -> None:
    """Add a file reached by another path too under one name whatever the paths' order: the
    shortest (then first in order) of the names it was reached by."""
    if key not in found or (len(name), name, source) < (len(found[key][0]), *found[key]):
        found[key] = (name, source)


def _within(path: str, folder: str) -> bool:
    return path == folder or path.startswith(folder.rstrip(os.sep) + os.sep)


def _kind(path: Path) -> str:
    """'folder' or 'file' for a path named on the command line; a ConfigError for anything else."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        broken = os.path.islink(path)
        raise ConfigError(
            f"{_shown(path)} {'is a broken symbolic link' if broken else 'does not exist'}: {FIX}"
        ) from None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise ConfigError(f"{_shown(path)} is a symbolic link loop: {FIX}") from None
        raise ConfigError(f"cannot read {_shown(path)} ({exc.strerror}): {FIX}") from None
    if stat.S_ISDIR(mode):
        return "folder"
    if not stat.S_ISREG(mode):
        raise ConfigError(f"{_shown(path)} is not a regular file (a FIFO, socket or device): {FIX}")
    return "file"


def _midi_files(folder: Path, skip: set[str]) -> list[Path]:
    """The entries with a MIDI suffix under ``folder`` that are no folders (links followed,
    each folder walked once; the folders ``skip`` left out), sorted."""
    out, seen = [], set()

    def refuse(exc: OSError) -> None:
        raise ConfigError(f"cannot read the folder {_shown(exc.filename)} ({exc.strerror}): {FIX}")

    for top, dirs, files in os.walk(folder, onerror=refuse, followlinks=True):
        real = os.path.realpath(top)
        if real in seen or real in skip:
            dirs[:] = []
            continue
        seen.add(real)
        dirs.sort()
        out += [Path(top) / f for f in files if Path(f).suffix.lower() in SUFFIXES]
    return sorted(out)


def _named(found: dict[str, tuple[str, str]]) -> list[Piece]:
    """Pieces whatever their names: a name two files share gets each file's digest, and a
    folder is named by the digest of the file's resolved path."""
    counts = Counter(name for name, _ in found.values())
    out = []
    for key, (name, source) in found.items():
        digest = hashlib.sha256(key.encode("utf-8", "surrogateescape")).hexdigest()[:DIGEST]
        shown = f"{name}~{digest}" if counts[name] > 1 else name
        out.append(Piece(shown, key, source, f"{PIECES}/{_safe(name)}-{digest}"))
    if len({p.folder for p in out}) < len(out):  # two resolved paths of one digest: never seen
        raise ConfigError("two pieces' paths share a digest: evaluate them in separate runs")
    return out


def _safe(name: str) -> str:
    """``name`` as a folder name: letters, digits, '.', '_' and '-' only, not hidden, at most 64 characters."""
    text = re.sub(r"[^A-Za-z0-9._-]+", "_", name).lstrip(".-_")[:64]
    return text or "piece"


def _stem(path: Path) -> str:
    stem = path.stem if path.suffix.lower() in SUFFIXES else path.name
    return stem if stem.strip(".") else path.name


def _shown(path: str | Path) -> str:
    """A path for a one-line message: at most 100 characters."""
    text = str(path)
    return text if len(text) <= 100 else f"{text[:48]}...{text[-48:]}"


def play_piece(piece: Piece, out: str, options: PlayOptions) -> Result:
    """``piece`` played into its folder under ``out`` as ``pianohand play`` plays it (its
    piano roll there too when ``options.plot`` is set), as a row."""
    t0 = time.perf_counter()
    folder = Path(out) / piece.folder
    options = replace(options, force=True, plot=str(folder / "roll.png") if options.plot else None)
    try:
        perf = play(piece.source, folder, options)
    except PianohandError as exc:
        return failed(piece, "error", str(exc).splitlines()[0])
    except Exception as exc:  # a bug: the row says where, and the run goes on
        where = traceback.extract_tb(exc.__traceback__)[-1]
        text = str(exc).splitlines()[0] if str(exc) else ""
        return failed(piece, "error", f"{type(exc).__name__}: {text} ({Path(where.filename).name}:{where.lineno})")
    r = perf.report
    length = perf.score.duration - min((n.onset for n in perf.score.notes), default=0.0)
    return Result(
        piece.name,
        piece.path,
        "ok",
        folder=piece.folder,
        notes=r.notes_written,
        f1=r.note_f1_50ms.f1,
        f1_plan=r.note_f1_plan_50ms.f1,
        f1_offsets=r.note_f1_offsets.f1,
        f1_unwarped=r.note_f1_unwarped.f1,
        key_press_f1=r.key_press_f1.f1,
        tempo_factor=r.tempo_factor,
        onset_median_ms=r.onset_error_ms["median"],
        onset_p95_ms=r.onset_error_ms["p95"],
        offset_median_ms=r.offset_error_ms["median"],
        held_ratio=r.durations["median_ratio"],
        velocity_mae=r.velocity_mae,
        notes_per_second=r.notes_written / length if length > 0 else float("nan"),
        planning_s=perf.info["practice"].planning_seconds,
        simulation_s=r.simulation_seconds,
        simulated_s=r.simulated_seconds,
        wall_s=time.perf_counter() - t0,
        skipped=dict(r.skipped),
    )


def failed(piece: Piece, status: str, error: str) -> Result:
    """The row of a piece that did not play: ``status`` "error" or "timeout", ``error`` why."""
    return Result(piece.name, piece.path, status, folder=piece.folder, error=error)


def timed_out(piece: Piece, seconds: float) -> Result:
    return failed(piece, "timeout", f"did not finish within its timeout of {seconds:g} s")


def sweep(out: str | Path, piece: Piece) -> None:
    """Remove what a stopped piece left in its folder: the staging folders of outputs never
    committed, and the folder itself when nothing else is in it."""
    folder = Path(out) / piece.folder
    for stage in folder.glob(f"{STAGING}*"):
        shutil.rmtree(stage, ignore_errors=True)
    try:
        folder.rmdir()
    except OSError:  # it holds an earlier run's outputs, or never was
        pass
