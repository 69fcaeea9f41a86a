"""Moves between hover poses: synchronized PTP, over the keys where a straight move would
catch them.

A move whose mount travels more than HOP along the keyboard goes over the keys: the mount
up HOP_HEIGHT above the higher pose, across, and down, three PTPs, with the fingers as they
were until the descent, when they take their new posture. Where a fingertip near the keys
would sweep along them (from white keys to black ones, say), and into or out of a hand
press, the hand goes up OVER_HEIGHT even where it stays, the fingers change posture up
there, and it comes down SETTLE after they have. The legs are not blended: at full speed no
blend window stays within the limits (no junction blended at 80-100 % speed, and legs
slowed to 70 % so that they blend took longer than these unblended ones).
"""

from __future__ import annotations

import numpy as np

from pianohand.ik import HandIK
from pianohand.motion.limits import JointLimits
from pianohand.motion.ptp import ptp, single_joint_duration
from pianohand.motion.trajectory import JointTrajectory
from pianohand.plan.durations import SETTLE
from pianohand.plan.joints import JointMap
from pianohand.plan.memo import Memo
from pianohand.scene import Scene

HOP = 0.03  # m of mount travel along the keyboard above which the hand lifts over the keys
HOP_HEIGHT = 0.015  # m
OVER_HEIGHT = 0.03  # m the hand rises to change posture over the keys (fingers swing lower on the way)


class Mover:
    """Moves of one hand between poses (kept: pieces return to the same poses)."""

    def __init__(self, scene: Scene, ik: HandIK, joints: JointMap, limits: JointLimits):
        self.scene = scene
        self.ik = ik
        self.joints = joints
        self.limits = limits
        self._moves: Memo[JointTrajectory] = Memo()
        self._routes: Memo[tuple[bool, bool]] = Memo()

    def move(self, a: np.ndarray, b: np.ndarray, over: bool = False) -> JointTrajectory:
        """The move from pose ``a`` to pose ``b``; with ``over``, over the keys whatever the
        distance (see the module doc)."""
        return self._moves.get((a.tobytes(), b.tobytes(), over), lambda: self._plan(a, b, over))

    def leader(self, a: np.ndarray, b: np.ndarray) -> str:
        """What limits the move from pose ``a`` to ``b``: the joint that alone needs longest
        within its limits, or the way over the keys."""
        lim = self.limits
        durations = np.atleast_1d(
            single_joint_duration(np.abs(b - a), lim.velocity, lim.acceleration, lim.deceleration)
        )
        name = self.joints.names[int(np.argmax(durations))].removeprefix(self.scene.hand.prefix)
        across_keys = self.scene.keyboard_pose.rotation()[:2, 0]
        if abs(float(np.dot(b[self.joints.mount_xy] - a[self.joints.mount_xy], across_keys))) > HOP:
            return f"over the keys: the mount up, across and down at its limits, {name} leading"
        return f"{name} at its limits"

    def sweeping(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether a fingertip near the keys at both ends moves more than HOP along them from
        ``a`` to ``b``: moved straight, it would catch the keys on the way."""
        rot = self.scene.keyboard_pose.rotation()
        low = self.scene.keyboard_pose.z + self.scene.keyboard.dims.black_rise + 2.0 * self.ik.spec.height
        for f in range(1, 6):
            ta, tb = self.ik.fingertip(a, f), self.ik.fingertip(b, f)
            if max(ta[2], tb[2]) < low and float(np.linalg.norm((rot.T @ (tb - ta))[:2])) > HOP:
                return True
        return False

    def rises(self, a: np.ndarray, b: np.ndarray, over: bool = False) -> bool:
        """Whether the move from ``a`` to ``b`` (``over``: as :meth:`move`) goes over the keys,
        its first leg lifting the hand straight up."""
        return self._route(a, b, over)[0]

    def _route(self, a: np.ndarray, b: np.ndarray, over: bool) -> tuple[bool, bool]:
        """(whether the move goes over the keys, whether the fingers change posture up there),
        decided once per pair of poses."""
        return self._routes.get((a.tobytes(), b.tobytes(), over), lambda: self._choose_route(a, b, over))

    def _choose_route(self, a: np.ndarray, b: np.ndarray, over: bool) -> tuple[bool, bool]:
        across_keys = self.scene.keyboard_pose.rotation()[:2, 0]
        travel = abs(float(np.dot(b[self.joints.mount_xy] - a[self.joints.mount_xy], across_keys)))
        high = over or self.sweeping(a, b)
        return travel > HOP or high, high

    def _plan(self, a: np.ndarray, b: np.ndarray, over: bool) -> JointTrajectory:
        rises, high = self._route(a, b, over)
        if not rises:
            return ptp(a, b, self.limits, joint_names=self.joints.names)
        return self._hop(a, b, high)

    def _hop(self, a: np.ndarray, b: np.ndarray, over: bool) -> JointTrajectory:
        """The mount up, across and down; the rest of the hand changes posture as it comes
        down over the new keys, or — ``over`` — up there."""
        names = self.joints.names
        z = self.joints.mount_z
        mount = list(self.joints.mount_xy) + [z]
        rest = [i for i in range(len(names)) if i not in mount]
        m_names, r_names = tuple(names[i] for i in mount), tuple(names[i] for i in rest)
        # Across at one height above both poses: the hand comes down only over the new keys.
        up_a, top_b = a[mount].copy(), b[mount].copy()
        up_a[2] = top_b[2] = max(a[z], b[z]) + (OVER_HEIGHT if over else HOP_HEIGHT)
        legs = [
            ptp(x, y, self.limits, joint_names=m_names) for x, y in ((a[mount], up_a), (up_a, top_b), (top_b, b[mount]))
        ]
        posture = ptp(a[rest], b[rest], self.limits, joint_names=r_names)
        if over:
            # Over the keys the fingers change posture; the hand comes down once they have,
            # and have caught up with it (their servos lag).
            wait = posture.duration + SETTLE - legs[1].duration
            if wait > 1e-9:
                still = np.zeros((2, len(mount)))
                legs.insert(2, JointTrajectory(m_names, [0.0, wait], np.tile(top_b, (2, 1)), still, still))
            path = JointTrajectory.concatenate([leg for leg in legs if leg.duration > 0] or legs[:1])
            return JointTrajectory.stack([(path, 0.0), (posture, legs[0].duration)], names)
        path = JointTrajectory.concatenate([leg for leg in legs if leg.duration > 0] or legs[:1])
        return JointTrajectory.stack([(path, 0.0), (posture, max(0.0, path.duration - legs[-1].duration))], names)
