"""Quintic polynomials between two states (thesis §2.6, eq. 2.5-2.10)."""

from __future__ import annotations

import numpy as np


def smoothstep5(s: "float | np.ndarray") -> np.ndarray:
    """α(s) = 6s⁵ − 15s⁴ + 10s³ on s clipped to [0, 1] (thesis eq. 3.4): rises from 0 to 1
    with zero velocity and acceleration at both ends."""
    s = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    return s**3 * (10.0 - 15.0 * s + 6.0 * s**2)


def smoothstep5_derivatives(s: "float | np.ndarray") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """α(s), dα/ds and d²α/ds² on s clipped to [0, 1]."""
    s = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    a = s**3 * (10.0 - 15.0 * s + 6.0 * s**2)
    da = 30.0 * s**2 * (1.0 - s) ** 2
    dda = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s)
    return a, da, dda


def quintic_coefficients(p0, v0, a0, p1, v1, a1, duration: "float | np.ndarray" = 1.0) -> np.ndarray:
    """Coefficients b0..b5 (last axis) of x(s) = Σ bₖ sᵏ on s = t/duration ∈ [0, 1] that
    meet position, velocity and acceleration at both ends (thesis eq. 2.10).

    Velocities and accelerations are per unit time; they are scaled by ``duration`` and
    ``duration²`` into the normalised parameter s, where eq. 2.10 holds as printed.
    Broadcasts over any leading shape.
    """
    h = np.asarray(duration, dtype=float)
    p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    v0, v1 = np.asarray(v0, dtype=float) * h, np.asarray(v1, dtype=float) * h
    a0, a1 = np.asarray(a0, dtype=float) * h * h, np.asarray(a1, dtype=float) * h * h
    b0 = p0
    b1 = v0
    b2 = 0.5 * a0
    b3 = -10 * p0 - 6 * v0 - 1.5 * a0 + 10 * p1 - 4 * v1 + 0.5 * a1
    b4 = 15 * p0 + 8 * v0 + 1.5 * a0 - 15 * p1 + 7 * v1 - a1
    b5 = -6 * p0 - 3 * v0 - 0.5 * a0 + 6 * p1 - 3 * v1 + 0.5 * a1
    return np.stack(np.broadcast_arrays(b0, b1, b2, b3, b4, b5), axis=-1)


def quintic_evaluate(
    coefficients: np.ndarray, s: np.ndarray, duration: "float | np.ndarray" = 1.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity and acceleration (per unit time) of the quintic with
    ``coefficients`` (…, 6) at normalised times ``s`` (broadcast against …)."""
    b = np.asarray(coefficients, dtype=float)
    s = np.asarray(s, dtype=float)
    h = np.asarray(duration, dtype=float)
    b0, b1, b2, b3, b4, b5 = (b[..., k] for k in range(6))
    p = b0 + s * (b1 + s * (b2 + s * (b3 + s * (b4 + s * b5))))
    v = b1 + s * (2 * b2 + s * (3 * b3 + s * (4 * b4 + s * 5 * b5)))
    a = 2 * b2 + s * (6 * b3 + s * (12 * b4 + s * 20 * b5))
    return p, v / h, a / (h * h)
