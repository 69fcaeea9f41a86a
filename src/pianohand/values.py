"""Values a user types (CLI options, fields of input files): read and checked in one place.

Each reader returns the value or raises a :class:`~pianohand.errors.ConfigError` whose one
line names the option, what was given and what to give instead.
"""

from __future__ import annotations

import math
import re

from pianohand.bounds import TEMPO_RANGE
from pianohand.errors import ConfigError

_INTEGER = re.compile(r"[+-]?[0-9]+")  # ASCII only: str.isdigit() also takes '²', which int() refuses


def is_integer(text: str) -> bool:
    """True when ``text`` is a plain decimal integer (ASCII digits, optional sign)."""
    return _INTEGER.fullmatch(text.strip()) is not None


def integer(value: "int | str", what: str, low: int | None = None, high: int | None = None) -> int:
    """An integer within ``low..high`` from an int or a decimal string (not a bool or float)."""
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, str))
        or (isinstance(value, str) and not is_integer(value))
    ):
        raise ConfigError(f"{what} must be a whole number, got {value!r}")
    n = int(value)
    if (low is not None and n < low) or (high is not None and n > high):
        span = (
            f"{low}..{high}" if low is not None and high is not None else (f"≥ {low}" if high is None else f"≤ {high}")
        )
        raise ConfigError(f"{what} must be {span}, got {n}")
    return n


def number(value: "float | int | str", what: str, low: float | None = None, high: float | None = None) -> float:
    """A finite number within ``[low, high]`` from a number or a string (not a bool)."""
    try:
        if isinstance(value, bool):
            raise TypeError
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ConfigError(f"{what} must be a number, got {_short(value)}") from None
    if not math.isfinite(x):
        raise ConfigError(f"{what} must be a finite number, got {_short(value)}")
    if (low is not None and x < low) or (high is not None and x > high):
        span = (
            f"{low:g}..{high:g}"
            if low is not None and high is not None
            else (f"≥ {low:g}" if high is None else f"≤ {high:g}")
        )
        raise ConfigError(f"{what} must be {span}, got {x:.6g}")
    return x


def pair(text: str, what: str, low: float | None = None, high: float | None = None) -> tuple[float, float]:
    """'LOW,HIGH': two finite numbers within ``[low, high]``, LOW ≤ HIGH."""
    parts = str(text).split(",")
    if len(parts) != 2:
        raise ConfigError(f"{what} must be LOW,HIGH (two numbers), got {_short(text)}")
    lo, hi = (number(p, what, low, high) for p in parts)
    if lo > hi:
        raise ConfigError(f"{what} must be LOW,HIGH with LOW ≤ HIGH, got {_short(text)}")
    return lo, hi


def track(value: "int | str | None") -> "int | str | None":
    """A track: its index (a whole number ≥ 0) or its name."""
    if value is None or (isinstance(value, str) and not is_integer(value)):
        return value
    return integer(value, "--track", low=0)


def tempo(value: "str | float") -> "str | float":
    """'score', 'max', or a BPM within TEMPO_RANGE."""
    if isinstance(value, str) and value.strip().lower() in ("score", "max"):
        return value.strip().lower()
    lo, hi = TEMPO_RANGE
    try:
        return number(value, "--tempo", lo, hi)
    except ConfigError as exc:
        raise ConfigError(f"{exc} (or 'score', or 'max')") from None


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."
