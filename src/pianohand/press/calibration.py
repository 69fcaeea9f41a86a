"""Reading a press model's calibration: which calibrated presses may be played, and which
one plays a velocity best.

A calibration (made by :mod:`pianohand.press.calibrate`) holds, per finger, the MDN inputs
it tried and what each one's most likely press played in simulation: the velocity, the
delay to the note-on, the release delay after the long hold and after short holds, and
the hold reference — under ``fingers`` as pressed over the finger's white reference key,
and under ``black`` over its black one (a black key, shorter and pressed from its own
pose, plays the same press otherwise). A calibration without ``black`` rows serves both
colours from the white ones. These look-ups are plain numpy on that plain data.
"""

from __future__ import annotations

import numpy as np

FLOOR = 1  # the sensor's lowest velocity: slower keys read 1 too


def usable(rows: dict) -> np.ndarray:
    """Which calibrated presses a performance may use: they sounded and released after
    the long hold and after every short one."""
    ok = (np.asarray(rows["played"]) > 0) & np.isfinite(rows["delay"]) & np.isfinite(rows["release"])
    if rows.get("release_short"):
        ok &= np.isfinite(np.asarray(rows["release_short"], dtype=float)).all(axis=1)
    return ok


def table(calibration: dict, finger: str, black: bool = False) -> dict | None:
    """The finger's calibrated presses over keys of one colour, or None. On black keys the
    white ones serve where the calibration has no black ones, or where none of those
    played above the sensor's floor (the thumb: from its pose over C#4 its presses creep
    through the switches or do not release; a performance places it otherwise)."""
    rows = calibration.get("black", {}).get(finger) if black else None
    if rows is not None and np.any(np.asarray(rows["played"])[usable(rows)] > FLOOR):
        return rows
    return calibration["fingers"].get(finger)


def choose(calibration: dict, finger: str, velocity: float, black: bool = False) -> int | None:
    """Index of the usable calibrated input whose press played closest to ``velocity``
    (ties to the input nearest ``velocity``) over keys of that colour, or None."""
    rows = table(calibration, finger, black)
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


def played_range(calibration: dict, finger: str, black: bool = False) -> tuple[int, int] | None:
    """The lowest and highest velocity the finger's usable calibrated presses played over
    keys of that colour."""
    rows = table(calibration, finger, black)
    if not rows:
        return None
    played = np.asarray(rows["played"])[usable(rows)]
    return (int(played.min()), int(played.max())) if played.size else None


def release_delays(calibration: dict, finger: str, k: int, black: bool = False) -> tuple[tuple[float, float], ...]:
    """(hold, release delay) pairs (s) of calibrated press ``k`` (over keys of that
    colour), by rising hold."""
    rows = table(calibration, finger, black)
    pairs = [(float(calibration["hold"]), float(rows["release"][k]))]
    if rows.get("release_short"):
        pairs += list(zip((float(h) for h in calibration["short_holds"]), (float(r) for r in rows["release_short"][k])))
    return tuple(sorted(pairs))


def calibration_summary(calibration: dict, black: bool = False) -> dict[str, dict[str, float]]:
    """Per finger, over keys of one colour: the range played, and the mean |played − asked|
    of the presses chosen for every velocity in that range."""
    out = {}
    for code in calibration["fingers"]:
        r = played_range(calibration, code, black)
        if r is None:
            continue
        played = np.asarray(table(calibration, code, black)["played"], dtype=float)
        errs = [abs(played[choose(calibration, code, v, black)] - v) for v in range(r[0], r[1] + 1)]
        out[code] = {"low": r[0], "high": r[1], "mae": float(np.mean(errs))}
    return out
