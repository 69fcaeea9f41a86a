"""Reading and checking collected press data."""

from __future__ import annotations

import csv
import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pianohand.errors import ConfigError
from pianohand.fileio import read_text
from pianohand.hand.fingers import parse_finger
from pianohand.press.collect import COLUMNS, read_header
from pianohand.values import integer

INTEGERS = {"attempt": (0, None), "key": (0, 127), "velocity": (0, 127), "others": (0, 127)}  # column: range


@dataclass(frozen=True)
class PressData:
    """Rows of one collection as arrays, with the collection's settings header."""

    header: dict[str, str]
    finger: np.ndarray  # finger codes
    key: np.ndarray
    j2: np.ndarray
    j3: np.ndarray
    j4: np.ndarray
    time_from_start: np.ndarray
    velocity: np.ndarray
    duration: np.ndarray  # NaN where the key did not sound
    sha256: str

    def __len__(self) -> int:
        return int(self.velocity.size)

    def params(self, finger: str, rows: np.ndarray | None = None) -> np.ndarray:
        """Press parameters of ``finger``'s rows (of ``rows``, a mask, when given): (J2, J3,
        time) or, for the thumb, (J4, time)."""
        m = self.finger == finger if rows is None else rows & (self.finger == finger)
        if parse_finger(finger).is_thumb:
            return np.stack([self.j4[m], self.time_from_start[m]], axis=1)
        return np.stack([self.j2[m], self.j3[m], self.time_from_start[m]], axis=1)


def load_press_data(path: str | Path) -> PressData:
    """Read a collection CSV; a clear error for a missing file, an empty one, missing
    columns, unparsable or NaN values, or unknown fingers."""
    path = Path(path)
    fix = "collect data first with `pianohand collect`"
    text = read_text(path, "collection", fix)
    if not text.strip():
        raise ConfigError(f"{path} is empty: {fix}")
    header = read_header(path)
    raw = text.encode("utf-8")
    lines = [ln for ln in text.splitlines() if ln and not ln.startswith("#")]
    reader = csv.reader(lines)
    cols = next(reader, None)
    if cols is None:
        raise ConfigError(f"{path} has no column header: is it a pianohand collection?")
    missing = [c for c in COLUMNS if c not in cols]
    if missing:
        raise ConfigError(f"{path} lacks the column(s) {', '.join(missing)}: is it a pianohand collection?")
    idx = {c: cols.index(c) for c in COLUMNS}
    rows = [r for r in reader if r]
    if not rows:
        raise ConfigError(f"{path} has no press rows: collect some with `pianohand collect`")
    out: dict[str, list] = {c: [] for c in COLUMNS}
    for n, r in enumerate(rows, start=1):
        try:
            for c in COLUMNS:
                v = r[idx[c]]
                if c == "finger":
                    out[c].append(parse_finger(v).code)
                elif c in INTEGERS:
                    out[c].append(integer(v, c, *INTEGERS[c]))
                elif c == "duration_to_signal":
                    out[c].append(float(v) if v else math.nan)
                else:
                    out[c].append(float(v))
        except (IndexError, ValueError) as exc:
            raise ConfigError(f"{path}: row {n} is malformed ({exc}); fix or remove it") from None
        except ConfigError as exc:
            raise ConfigError(f"{path}: row {n}: {exc}") from None
    arrays = {c: np.asarray(v) for c, v in out.items()}
    for c in ("j2", "j3", "j4", "time_from_start", "velocity"):
        if not np.all(np.isfinite(arrays[c].astype(float))):
            k = int(np.flatnonzero(~np.isfinite(arrays[c].astype(float)))[0]) + 1
            raise ConfigError(f"{path}: row {k} has a NaN or infinite {c}; fix or remove it")
    sounded = arrays["velocity"] > 0
    if np.any(sounded & ~np.isfinite(arrays["duration_to_signal"])):
        k = int(np.flatnonzero(sounded & ~np.isfinite(arrays["duration_to_signal"]))[0]) + 1
        raise ConfigError(f"{path}: row {k} sounded but has no duration_to_signal; fix or remove it")
    return PressData(
        header,
        arrays["finger"],
        arrays["key"].astype(int),
        arrays["j2"].astype(float),
        arrays["j3"].astype(float),
        arrays["j4"].astype(float),
        arrays["time_from_start"].astype(float),
        arrays["velocity"].astype(int),
        arrays["duration_to_signal"].astype(float),
        hashlib.sha256(raw).hexdigest(),
    )
