"""How far the fingertips stay from the black keys: key-bed geometry, no physics.

A fingertip is a ball of its tip radius around its site; its gap is the distance from the
ball to the nearest black key's box (negative inside it). Only the black keys stand up
from the key bed: a fingertip moving sideways catches them, while over the white keys it
presses one only by moving down.
"""

from __future__ import annotations

import numpy as np

from pianohand.hand.fingers import FINGERS
from pianohand.ik import HandIK

INSIDE = -0.01  # m: the gap of a fingertip centre inside a black key's box
NONE = 1.0  # m: the gap with no black key near
NEAR = 0.05  # m along the keys within which black keys are measured


class KeyBed:
    """The black keys of one scene's keyboard, for the fingertips of one hand."""

    def __init__(self, ik: HandIK):
        scene = ik.scene
        kb, d = scene.keyboard, scene.keyboard.dims
        self.ik = ik
        self._rot = scene.keyboard_pose.rotation()
        self._origin = scene.keyboard_pose.frame_origin(kb)
        x = np.array([k.site[0] for k in kb.keys if k.black])
        half = d.black_width / 2
        self._lo = np.stack(
            [
                x - half,
                np.full_like(x, d.white_length - d.black_length),
                np.full_like(x, d.black_rise - d.black_height),
            ],
            axis=1,
        )
        self._hi = np.stack([x + half, np.full_like(x, d.white_length), np.full_like(x, d.black_rise)], axis=1)
        self._radius = np.array([ik.hand.finger(f).tip_radius for f in FINGERS])

    def tips(self, qs: np.ndarray) -> np.ndarray:
        """(M, 5, 3) fingertips 1-5 at each configuration of ``qs`` (M, nq), in the keyboard
        frame (x along the keys, y from their front, z above the white tops)."""
        world = np.array([self.ik.fingertips(q) for q in np.atleast_2d(qs)])
        return (world - self._origin) @ self._rot

    def gaps(self, tips: np.ndarray) -> np.ndarray:
        """(M, 5) gap of each fingertip of ``tips`` (M, 5, 3; keyboard frame) to the nearest
        black key, in m."""
        # Only the black keys within NEAR along the keys of some tip can be nearest to one
        # nearer than NEAR; farther ones count as NEAR, as far as any gap needs to tell.
        x = tips[..., 0]
        near = (self._hi[:, 0] > x.min() - NEAR) & (self._lo[:, 0] < x.max() + NEAR)
        if not near.any():
            return np.full(tips.shape[:2], NONE)
        lo, hi = self._lo[near], self._hi[near]
        p = tips[..., None, :]
        out = np.maximum(np.maximum(lo - p, p - hi), 0.0)
        dist = np.linalg.norm(out, axis=-1)
        inside = np.all((p > lo) & (p < hi), axis=-1)
        dist = np.where(inside, INSIDE, dist).min(axis=-1)
        return dist - self._radius
