"""A plan's actuator references, made from its joint references as they are read.

The actuator references are the joint references through the scene's transmissions,
``q @ matrix.T + offset`` (:class:`~pianohand.plan.joints.ActuatorMap`), the pedal's servo
set where the pedal is down. :class:`Controls` keeps none of them: it makes the rows asked
for from the joint references' (:mod:`~pianohand.plan.lazy`). They are the numbers of the
whole product: where each actuator follows at most two joints, with weight 1 (the hands'
transmissions), every order of the sums gives the same bits; another map is made whole once.
"""

from __future__ import annotations

import numpy as np

from pianohand.plan.lazy import Rows, rows_of


def exact(matrix: np.ndarray) -> bool:
    """Whether every row of ``q @ matrix.T`` is the same whichever rows are computed with it:
    weights 0 or 1, at most two of them 1 in each row of ``matrix``."""
    return bool(np.isin(matrix, (0.0, 1.0)).all() and ((matrix != 0).sum(axis=1) <= 2).all())


class Controls(Rows):
    """Actuator references (T, nu) of joint references ``q`` (T, nq, an array or
    :class:`~pianohand.plan.lazy.Rows`): ``q @ matrix.T + offset``, column ``pedal[0]`` set to
    ``pedal[1]`` where ``pedal[2]`` (T,) is true and 0 elsewhere (no pedal: None)."""

    def __init__(self, q: "np.ndarray | Rows", matrix: np.ndarray, offset: np.ndarray, pedal: tuple | None = None):
        self.q = q
        self.matrix = matrix
        self.offset = offset
        self.pedal = pedal
        self.shape = (len(q), matrix.shape[0])
        self.derived = exact(matrix)
        self._whole = None if self.derived else self._make(0, len(q))

    def of(self, q: "np.ndarray | Rows") -> Controls:
        """The references of other joint references ``q``, through the same map (no pedal)."""
        return Controls(q, self.matrix, self.offset)

    def pedalled(self, column: int, value: float, down: np.ndarray) -> Controls:
        """These references with actuator ``column`` at ``value`` where ``down``, else 0."""
        return Controls(self.q, self.matrix, self.offset, (column, value, down))

    def rows(self, lo: int, hi: int) -> np.ndarray:
        if self._whole is not None:
            return self._whole[lo:hi]
        return self._make(lo, hi)

    def _make(self, lo: int, hi: int) -> np.ndarray:
        hi = max(lo, min(hi, self.shape[0]))
        out = rows_of(self.q, lo, hi) @ self.matrix.T + self.offset
        if self.pedal is not None:
            column, value, down = self.pedal
            out[:, column] = np.where(down[lo:hi], value, 0.0)
        return out
