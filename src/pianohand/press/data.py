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
from pianohand.keyboard.layout import Keyboard
from pianohand.press.collect import COLUMNS, header_ranges, outside, read_header, torn_row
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


def _key_range(path: Path, header: dict[str, str]) -> tuple[int, int, str]:
    """The keys a collection may hold (MIDI numbers) and a text for them: those of the
    keyboard its header names, else MIDI's 0..127."""
    if "keyboard" not in header:
        return 0, 127, "0..127 (MIDI)"
    try:
        kb = Keyboard.parse(header["keyboard"])
    except ConfigError as exc:
        raise ConfigError(f"{path}: the header's keyboard {header['keyboard']!r} is not one ({exc}): fix it") from None
    return kb.lowest, kb.highest, f"{kb.lowest}..{kb.highest} (the collected keyboard {header['keyboard']})"


def _cell(v: str) -> str:
    """A cell for a message, shortened."""
    return v if len(v) <= 24 else v[:21] + "..."


def load_press_data(path: str | Path) -> PressData:
    """Read a collection CSV; a clear error for a missing file, an empty one, missing
    columns, a torn last row, unparsable or NaN values, unknown fingers, header ranges or
    values outside their physical ranges (:func:`~pianohand.press.collect.outside`: joint
    targets within the hand's joint ranges, a time_from_start in (0, MAX_PRESS_SECONDS], a
    press sounding no later than it was watched) or keys off the collected keyboard."""
    path = Path(path)
    fix = "collect data first with `pianohand collect`"
    text = read_text(path, "collection", fix)
    if not text.strip():
        raise ConfigError(f"{path} is empty: {fix}")
    header = read_header(path)
    try:
        header_ranges(header)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}; fix the header or collect again") from None
    key_lo, key_hi, keys = _key_range(path, header)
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
    if torn_row(text) is not None:
        raise ConfigError(
            f"{path}: row {len(rows)} has no newline after it: the file was cut off mid-write (an interrupted "
            "collection?), so the row may be too; `pianohand collect --resume` drops it, or remove it"
        )
    out: dict[str, list] = {c: [] for c in COLUMNS}
    for n, r in enumerate(rows, start=1):
        try:
            got = {}
            for c in COLUMNS:
                v = r[idx[c]]
                if c == "finger":
                    got[c] = parse_finger(v).code
                elif c in INTEGERS:
                    got[c] = integer(v, c, *INTEGERS[c])
                elif c == "duration_to_signal":
                    got[c] = float(v) if v else math.nan
                else:
                    got[c] = float(v)
        except ConfigError as exc:  # before ValueError, which it is
            raise ConfigError(f"{path}: row {n}: {exc}; fix or remove it") from None
        except (IndexError, ValueError) as exc:
            raise ConfigError(f"{path}: row {n} is malformed ({exc}); fix or remove it") from None
        for c in ("j2", "j3", "j4", "time_from_start", "duration_to_signal"):
            x = got[c]
            if c == "duration_to_signal" and math.isnan(x):
                if got["velocity"] > 0:
                    raise ConfigError(f"{path}: row {n} sounded but has no duration_to_signal; fix or remove it")
                continue
            if not math.isfinite(x):
                raise ConfigError(f"{path}: row {n} has a NaN or infinite {c}; fix or remove it")
            text_range = outside(c, x, got["time_from_start"])
            if text_range is not None:
                raise ConfigError(
                    f"{path}: row {n}: {c} {_cell(r[idx[c]])} lies outside {text_range}; fix or remove it"
                )
        if not key_lo <= got["key"] <= key_hi:
            raise ConfigError(f"{path}: row {n}: key {got['key']} lies outside {keys}; fix or remove it")
        for c in COLUMNS:
            out[c].append(got[c])
    arrays = {c: np.asarray(v) for c, v in out.items()}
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
