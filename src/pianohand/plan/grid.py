"""The reference's sample times: every control period where something moves, only the
ends of a stretch where nothing does, so memory grows with the notes, not the seconds.

The times kept are exactly those of the dense grid ``k / rate`` at the indices kept, and
in a still stretch the reference holds one value, so interpolating between its ends
gives what the dense grid would (``Planner(dense=True)`` samples every period).
"""

from __future__ import annotations

import math
from typing import Iterable

import numpy as np

STILL = 0.1  # s: a stretch with nothing moving at least this long keeps only its ends
PAD = 3  # samples kept either side of a motion, so a gradient at the edge sees only still samples
BLOCK = 65536  # samples resampled at once


def sample_times(spans: Iterable[tuple[float, float]], end: float, rate: float, dense: bool = False) -> np.ndarray:
    """Times ``k / rate`` from 0 to ``end`` (as ``np.arange(0, end + dt / 2, dt)``): all of
    them within PAD samples of a span in which something moves (``spans``: (begin, end)
    in s), and the first and last of each still stretch; all of them with ``dense``."""
    dt = 1.0 / rate
    n = int(math.ceil((end + dt / 2) / dt))
    if dense:
        return np.arange(n) * dt
    gap = max(int(round(STILL / dt)), 2 * PAD)
    runs: list[list[int]] = []
    for a, b in sorted((max(0, math.floor(a / dt) - PAD), min(n - 1, math.ceil(b / dt) + PAD)) for a, b in spans):
        if a > b:
            continue
        if runs and a <= runs[-1][1] + gap:
            runs[-1][1] = max(runs[-1][1], b)
        else:
            runs.append([a, b])
    pieces = [np.array([0, n - 1])] + [np.arange(a, b + 1) for a, b in runs]
    return np.unique(np.concatenate(pieces)) * dt


def resample(times: np.ndarray, q: np.ndarray, at: np.ndarray) -> np.ndarray:
    """A reference ``q`` (T, n) sampled at ``times``, at the times ``at``: linearly
    interpolated, held beyond its ends (as the simulator reads a reference)."""
    if times.size == 1:
        return np.tile(q[0], (np.size(at), 1))
    at = np.asarray(at, dtype=float)
    out = np.empty((at.size, q.shape[1]), dtype=np.result_type(q, at))
    for lo in range(0, at.size, BLOCK):  # a block at a time: a few arrays of its size, not of the whole
        t = at[lo : lo + BLOCK]
        idx = np.clip(np.searchsorted(times, t, side="right") - 1, 0, times.size - 2)
        w = np.clip((t - times[idx]) / (times[idx + 1] - times[idx]), 0.0, 1.0)
        out[lo : lo + BLOCK] = q[idx] + w[:, None] * (q[idx + 1] - q[idx])
    return out
