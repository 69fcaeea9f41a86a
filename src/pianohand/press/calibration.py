"""Reading a press model's calibration: which calibrated presses may be played, and which
one plays a velocity best.

A calibration (made by :mod:`pianohand.press.calibrate`) holds, per finger, the MDN inputs
it tried and what each one's most likely press played in simulation: the velocity, the
delay to the note-on, the release delay after the long hold and after short holds, and
the hold reference. These look-ups are plain numpy on that plain data.
"""

from __future__ import annotations

import numpy as np


def usable(rows: dict) -> np.ndarray:
    """Which calibrated presses a performance may use: they sounded and released after
    the long hold and after every short one."""
    ok = (np.asarray(rows["played"]) > 0) & np.isfinite(rows["delay"]) & np.isfinite(rows["release"])
    if rows.get("release_short"):
        ok &= np.isfinite(np.asarray(rows["release_short"], dtype=float)).all(axis=1)
    return ok


def choose(calibration: dict, finger: str, velocity: float) -> int | None:
    """Index of the usable calibrated input whose press played closest to ``velocity``
    (ties to the input nearest ``velocity``), or None."""
    rows = calibration["fingers"].get(finger)
    if not rows:
        return None
    ok = usable(rows)
    if not ok.any():
        return None
    played = np.asarray(rows["played"], dtype=float)
    err = np.where(ok, np.abs(played - velocity), np.inf)
    best = np.flatnonzero(err == err.min())
    inputs = np.asarray(rows["input"], dtype=float)
    return int(best[np.argmin(np.abs(inputs[best] - velocity))])


def played_range(calibration: dict, finger: str) -> tuple[int, int] | None:
    """The lowest and highest velocity the finger's usable calibrated presses played."""
    rows = calibration["fingers"].get(finger)
    if not rows:
        return None
    played = np.asarray(rows["played"])[usable(rows)]
    return (int(played.min()), int(played.max())) if played.size else None


def release_delays(calibration: dict, finger: str, k: int) -> tuple[tuple[float, float], ...]:
    """(hold, release delay) pairs (s) of calibrated press ``k``, by rising hold."""
    rows = calibration["fingers"][finger]
    pairs = [(float(calibration["hold"]), float(rows["release"][k]))]
    if rows.get("release_short"):
        pairs += list(zip((float(h) for h in calibration["short_holds"]), (float(r) for r in rows["release_short"][k])))
    return tuple(sorted(pairs))


def calibration_summary(calibration: dict) -> dict[str, dict[str, float]]:
    """Per finger: the range played, and the mean |played − asked| of the presses chosen
    for every velocity in that range."""
    out = {}
    for code, rows in calibration["fingers"].items():
        r = played_range(calibration, code)
        if r is None:
            continue
        played = np.asarray(rows["played"], dtype=float)
        errs = [abs(played[choose(calibration, code, v)] - v) for v in range(r[0], r[1] + 1)]
        out[code] = {"low": r[0], "high": r[1], "mae": float(np.mean(errs))}
    return out
