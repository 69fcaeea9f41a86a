"""Smooth bumps: a rest-to-rest excursion added to one joint of a move (pure numpy).

``b(s) = c · s^rise · (1 - s)^fall`` on s in [0, 1], scaled so that its peak is 1. With both
exponents at least 3 it starts and ends with zero velocity and acceleration, so adding
``height · b(t / T)`` to a joint of a rest-to-rest move keeps the move rest-to-rest and its
acceleration continuous at both ends. A larger ``fall`` peaks earlier (``s = rise / (rise +
fall)``): the excursion comes early in the move, where the danger is at its start.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Bump:
    """``s^rise (1-s)^fall``, its peak scaled to 1 (see the module doc)."""

    rise: int = 3
    fall: int = 3
    scale: float = field(init=False)
    peak_speed: float = field(init=False)  # max |db/ds|
    peak_acceleration: float = field(init=False)  # max |d²b/ds²|

    def __post_init__(self) -> None:
        if self.rise < 3 or self.fall < 3:
            raise ValueError(f"a bump needs exponents of at least 3, got {self.rise} and {self.fall}")
        top = self.rise / (self.rise + self.fall)
        object.__setattr__(self, "scale", 1.0 / (top**self.rise * (1 - top) ** self.fall))
        _, v, a = self(np.linspace(0.0, 1.0, 4001))
        object.__setattr__(self, "peak_speed", float(np.max(np.abs(v))))
        object.__setattr__(self, "peak_acceleration", float(np.max(np.abs(a))))

    def __call__(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """b(s) and its first two derivatives in s."""
        m, n, c = self.rise, self.fall, self.scale
        s = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
        u = 1.0 - s
        b = c * s**m * u**n
        db = c * s ** (m - 1) * u ** (n - 1) * (m * u - n * s)
        d2b = c * s ** (m - 2) * u ** (n - 2) * (m * (m - 1) * u * u - 2 * m * n * s * u + n * (n - 1) * s * s)
        return b, db, d2b

    def shortest(self, height: float, velocity: float, acceleration: float) -> float:
        """The shortest duration over which a bump of ``height`` stays within ``velocity`` and
        ``acceleration`` on its own."""
        return max(height * self.peak_speed / velocity, float(np.sqrt(height * self.peak_acceleration / acceleration)))
