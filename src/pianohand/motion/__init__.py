"""Motion generation in joint space: pure numpy, never imports MuJoCo."""

from __future__ import annotations

import numpy as np


def smoothstep5(s: "float | np.ndarray") -> np.ndarray:
    """α(s) = 6s⁵ − 15s⁴ + 10s³ on s clipped to [0, 1] (thesis eq. 3.4): rises from 0 to 1
    with zero velocity and acceleration at both ends."""
    s = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    return s**3 * (10.0 - 15.0 * s + 6.0 * s**2)


__all__ = ["smoothstep5"]
