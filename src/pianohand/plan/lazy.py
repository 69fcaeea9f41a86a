"""References read a block of rows at a time: made as they are read, not kept.

A joint reference is sampled at the control rate wherever something moves: 112 KB a
second of one hand's playing (28 joints, 500 Hz, 8 bytes), 560 MB for 20,000 notes played
four a second, as much again for the actuators'. A planner's plan keeps instead what makes
them — its poses, moves and presses (:meth:`~pianohand.plan.reference.Reference.lazy`) —
and makes the rows asked for (:class:`Rows`): the simulator reads them a chunk at a time,
and so do the stages that put them on another grid (:class:`Resampled`: the pedal's, the
two hands' shared one; :class:`Columns`: the hands side by side). Each row is made from
the same numbers in the same order as in the whole, so it is the whole's to the bit. As an
array (``np.asarray``, indexing, arithmetic) a reference is made whole.
"""

from __future__ import annotations

from typing import Callable, Iterator

import numpy as np
from numpy.lib.mixins import NDArrayOperatorsMixin

BLOCK = 4096  # rows made at once where many are asked for


class Rows(NDArrayOperatorsMixin):
    """A (T, n) float array made a block of rows at a time (subclasses: ``shape``, ``rows``)."""

    ndim = 2
    dtype = np.dtype(float)
    shape: tuple[int, int]

    def rows(self, lo: int, hi: int) -> np.ndarray:
        """Rows ``lo`` to ``hi`` (exclusive; as a slice, no further than the last), made now."""
        raise NotImplementedError

    def __len__(self) -> int:
        return self.shape[0]

    def blocks(self, size: int = BLOCK) -> Iterator[tuple[int, np.ndarray]]:
        """(first row, rows) of every block of ``size`` rows, in order."""
        n = len(self)
        for lo in range(0, n, size):
            yield lo, self.rows(lo, min(lo + size, n))

    def __array__(self, dtype=None, copy=None) -> np.ndarray:
        out = np.empty(self.shape)
        for lo, block in self.blocks():
            out[lo : lo + len(block)] = block
        return out if dtype is None else out.astype(dtype, copy=False)

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        inputs = tuple(np.asarray(x) if isinstance(x, Rows) else x for x in inputs)
        return getattr(ufunc, method)(*inputs, **kwargs)

    def __getitem__(self, key):
        first, rest = (key[0], key[1:]) if isinstance(key, tuple) and key else (key, ())
        if isinstance(first, (int, np.integer)):
            k = range(len(self))[first]  # an IndexError where an array raises one
            return self.rows(k, k + 1)[(0, *rest)]
        if isinstance(first, slice) and first.step in (None, 1):
            lo, hi, _ = first.indices(len(self))
            return self.rows(lo, max(lo, hi))[(slice(None), *rest)]
        return np.asarray(self)[key]

    def __getattr__(self, name: str):
        """Any other array attribute or method (``copy``, ``T``, ``max``): the whole array's."""
        if name.startswith("_") or name in ("shape", "rows"):
            raise AttributeError(name)
        return getattr(np.asarray(self), name)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.shape[0]} x {self.shape[1]}, made as read)"


def rows_of(a: "np.ndarray | Rows", lo: int, hi: int) -> np.ndarray:
    """Rows ``lo`` to ``hi`` of an array or a :class:`Rows`."""
    return a.rows(lo, hi) if isinstance(a, Rows) else np.asarray(a)[lo:hi]


class Made(Rows):
    """The rows ``make(lo, hi)`` makes, of an array of ``shape``."""

    def __init__(self, shape: tuple[int, int], make: Callable[[int, int], np.ndarray]):
        self.shape = (int(shape[0]), int(shape[1]))
        self._make = make

    def rows(self, lo: int, hi: int) -> np.ndarray:
        return self._make(lo, max(lo, min(hi, self.shape[0])))


class Resampled(Rows):
    """``source`` (rows at ``times``) at the times ``at``: linearly interpolated, held beyond
    its ends (:func:`~pianohand.plan.grid.resample`, a block at a time from the source rows
    the block falls between)."""

    def __init__(self, source: "np.ndarray | Rows", times: np.ndarray, at: np.ndarray):
        self.source = source
        self.times = np.asarray(times, dtype=float)
        self.at = np.asarray(at, dtype=float)
        self.shape = (self.at.size, int(source.shape[1]))

    def rows(self, lo: int, hi: int) -> np.ndarray:
        at, times = self.at[lo:hi], self.times
        if times.size == 1:
            return np.tile(rows_of(self.source, 0, 1)[0], (at.size, 1))
        idx = np.clip(np.searchsorted(times, at, side="right") - 1, 0, times.size - 2)
        if not idx.size:
            return np.empty((0, self.shape[1]))
        first = int(idx[0])
        q = rows_of(self.source, first, int(idx[-1]) + 2)
        w = np.clip((at - times[idx]) / (times[idx + 1] - times[idx]), 0.0, 1.0)
        local = idx - first
        return q[local] + w[:, None] * (q[local + 1] - q[local])


class Columns(Rows):
    """Sources side by side: ``parts`` of (first column, source of T rows, or a constant row)."""

    def __init__(self, length: int, width: int, parts: list[tuple[int, "np.ndarray | Rows"]]):
        self.shape = (int(length), int(width))
        self.parts = parts

    def rows(self, lo: int, hi: int) -> np.ndarray:
        hi = max(lo, min(hi, self.shape[0]))
        out = np.zeros((hi - lo, self.shape[1]))
        for col, part in self.parts:
            if isinstance(part, Rows) or np.ndim(part) == 2:
                block = rows_of(part, lo, hi)
            else:
                block = np.asarray(part)
            out[:, col : col + block.shape[-1]] = block
        return out
