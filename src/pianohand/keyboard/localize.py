"""Localize the keyboard from key presses (thesis §3.3) — pure geometry, no simulation.

Poses are planar: the keyboard stands upright, so its pose is the position of its frame
origin in the world (x, y) and its yaw about the vertical.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from pianohand.errors import ConfigError


@dataclass(frozen=True)
class PlanarPose:
    """Keyboard frame origin in the world (x, y) and its yaw (rad)."""

    x: float
    y: float
    yaw: float

    def to_world(self, points: np.ndarray) -> np.ndarray:
        """Keyboard-frame xy points (…, 2) in world xy."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        p = np.asarray(points, dtype=float)
        return np.stack([self.x + c * p[..., 0] - s * p[..., 1], self.y + s * p[..., 0] + c * p[..., 1]], axis=-1)

    def to_keyboard(self, points: np.ndarray) -> np.ndarray:
        """World xy points (…, 2) in keyboard-frame xy."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        p = np.asarray(points, dtype=float) - [self.x, self.y]
        return np.stack([c * p[..., 0] + s * p[..., 1], -s * p[..., 0] + c * p[..., 1]], axis=-1)


def two_key_origin(key1: np.ndarray, key2: np.ndarray, model1: np.ndarray, model2: np.ndarray) -> PlanarPose:
    """The thesis' two-key method (eq. 3.1-3.2).

    ``key1``/``key2`` are measured world xy positions of two keys' frames, ``model1``/``model2``
    the same frames in the keyboard model (keyboard-frame xy). The triangle key1-key2-origin
    gives the origin relative to key1 along the key1->key2 line (eq. 3.1, ``C_x`` from the
    three side lengths), which is then rotated into place and added to key1 (eq. 3.2).

    The triangle's height ``C_y`` is taken from the model (the signed distance of the origin
    from the model's key1->key2 line) rather than as ``sqrt(b² - C_x²)``: the two agree
    when the measured lengths match the model, but where the origin is nearly on the line
    through the keys — here it is, all three lie on the front edge — the square root turns
    a 0.03 mm length error into a 5 mm height error.
    """
    k1, k2 = np.asarray(key1, float)[:2], np.asarray(key2, float)[:2]
    m1, m2 = np.asarray(model1, float)[:2], np.asarray(model2, float)[:2]
    c = float(np.linalg.norm(k2 - k1))  # measured key1 -> key2
    c_model = float(np.linalg.norm(m2 - m1))
    if c < 1e-6 or c_model < 1e-6:
        raise ConfigError("the two keys are at the same place: press two different keys")
    b = float(np.linalg.norm(m1))  # key1 -> origin, from the model
    a = float(np.linalg.norm(m2))  # key2 -> origin, from the model
    cx = (b * b + c * c - a * a) / (2 * c)  # eq. 3.1
    u = (m2 - m1) / c_model
    cy = float(u[0] * (0 - m1)[1] - u[1] * (0 - m1)[0])  # signed height of the origin
    diff = k2 - k1
    theta = math.atan2(diff[1], diff[0])  # eq. 3.2: direction of the key1->key2 vector
    rot = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    origin = k1 + rot @ np.array([cx, cy])
    # The model's key1->key2 direction may not be the keyboard x axis exactly (keys at other depths).
    model_dir = math.atan2(u[1], u[0])
    return PlanarPose(float(origin[0]), float(origin[1]), theta - model_dir)


@dataclass(frozen=True)
class LineObservation:
    """A world xy point known to lie on a keyboard-frame line ``coord == value``
    (``axis`` 0: a line x = value, along the keys; 1: a line y = value, along the keyboard)."""

    point: tuple[float, float]
    axis: int
    value: float


def fit_pose(observations: list[LineObservation], guess: PlanarPose) -> PlanarPose:
    """Least-squares keyboard pose from points on known keyboard lines (N ≥ 2 keys)."""
    if len({o.axis for o in observations}) < 2 or len(observations) < 3:
        raise ConfigError("localization needs at least two key centre lines and one front-edge point")
    pts = np.array([o.point for o in observations], dtype=float)
    axes = np.array([o.axis for o in observations])
    values = np.array([o.value for o in observations])

    def residual(p: np.ndarray) -> np.ndarray:
        local = PlanarPose(*p).to_keyboard(pts)
        return local[np.arange(len(pts)), axes] - values

    sol = least_squares(residual, np.array([guess.x, guess.y, guess.yaw]), xtol=1e-12, ftol=1e-12, gtol=1e-12)
    return PlanarPose(*map(float, sol.x))
