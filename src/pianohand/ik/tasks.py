"""Small custom mink tasks: keep a phalanx heading along a key, and couple J1 = J2."""

from __future__ import annotations

import mink
import numpy as np
from mink.tasks.task import Task


class HeadingTask(Task):
    """Keep a frame's local ``axis`` (the distal phalanx) in the vertical plane along a
    key: the error is the axis' component across the keyboard, ``a·x``, minus a dead band
    of ``sin(tolerance)`` inside which it costs nothing (the thesis' tolerant orientation
    goal, §3.8.4)."""

    k: int = 1

    def __init__(
        self,
        frame_name: str,
        frame_type: str = "site",
        axis=(0.0, 0.0, 1.0),
        cost: float = 1.0,
        tolerance: float = 0.0,
        lm_damping: float = 0.0,
    ):
        super().__init__(cost=np.array([cost]), gain=1.0, lm_damping=lm_damping)
        self.frame_name, self.frame_type = frame_name, frame_type
        self.axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        self.band = float(np.sin(tolerance))
        self.across = np.array([1.0, 0.0, 0.0])

    def set_target(self, across: np.ndarray) -> None:
        """``across``: the keyboard's horizontal direction along the keys' row."""
        self.across = np.asarray(across, dtype=float) / np.linalg.norm(across)

    def _raw(self, configuration: mink.Configuration) -> tuple[float, np.ndarray]:
        rot = configuration.get_transform_frame_to_world(self.frame_name, self.frame_type).rotation().as_matrix()
        return float(self.across @ rot @ self.axis), rot

    def compute_error(self, configuration: mink.Configuration) -> np.ndarray:
        e, _ = self._raw(configuration)
        return np.array([np.sign(e) * max(abs(e) - self.band, 0.0)])

    def compute_jacobian(self, configuration: mink.Configuration) -> np.ndarray:
        e, rot = self._raw(configuration)
        if abs(e) <= self.band:
            return np.zeros((1, configuration.nv))
        jac = configuration.get_frame_jacobian(self.frame_name, self.frame_type)  # local [v; ω]
        a = self.axis
        skew = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
        # d(x·R a) = x·R (ω × a) = −x·R [a]× ω
        return (-(self.across @ rot) @ skew @ jac[3:])[None, :]


class CouplingTask(Task):
    """Keep linear combinations of joint positions at zero: rows of ``coefficients`` over
    qpos, e.g. J1 − J2 = 0 for the Shadow Hand's coupled finger joints. Needs a model of
    hinge and slide joints only (qpos and dofs then coincide)."""

    def __init__(self, coefficients: np.ndarray, cost: float = 1.0):
        self.matrix = np.asarray(coefficients, dtype=float)
        self.k = self.matrix.shape[0]
        super().__init__(cost=np.full(self.k, cost), gain=1.0, lm_damping=0.0)

    def compute_error(self, configuration: mink.Configuration) -> np.ndarray:
        return self.matrix @ configuration.q

    def compute_jacobian(self, configuration: mink.Configuration) -> np.ndarray:
        return self.matrix


class PositionTask(Task):
    """A frame's origin at a world point: error p − target, Jacobian the frame's linear
    Jacobian in the world (usable as an equality constraint: 3 rows, no orientation)."""

    k: int = 3

    def __init__(self, frame_name: str, frame_type: str = "site", cost: float = 1.0, lm_damping: float = 0.0):
        super().__init__(cost=np.full(3, cost), gain=1.0, lm_damping=lm_damping)
        self.frame_name, self.frame_type = frame_name, frame_type
        self.target = np.zeros(3)

    def set_target(self, point: np.ndarray) -> None:
        self.target = np.asarray(point, dtype=float).copy()

    def compute_error(self, configuration: mink.Configuration) -> np.ndarray:
        tf = configuration.get_transform_frame_to_world(self.frame_name, self.frame_type)
        return tf.translation() - self.target

    def compute_jacobian(self, configuration: mink.Configuration) -> np.ndarray:
        rot = configuration.get_transform_frame_to_world(self.frame_name, self.frame_type).rotation().as_matrix()
        return rot @ configuration.get_frame_jacobian(self.frame_name, self.frame_type)[:3]
