"""Moves between hover poses: straight, arcing or hopping over the keys, clear of the black
keys as the servos follow them.

Every move of the hand is checked against the black keys (:mod:`~pianohand.plan.clearance`)
as the servos follow it, not as planned: the fingers FINGER_LAG behind their reference and,
as the move starts, up to LIFT_DROP below it (a finger just lifted has not risen yet). No
fingertip may come nearer a black key than CLEARANCE, or than it stands at either end of
the move where nearer. The shortest move that passes is taken: the synchronized PTP, or an
arc — the same PTP starting up to the last of DELAYS late and slowed where it must be, with
the mount's height raised on the way by one of ARC_HEIGHTS along one of BUMPS. Where none
passes, and into or out of a hand press, the hand hops: the mount up (HOP_HEIGHT above the
higher pose, OVER_HEIGHT where the fingers change posture up there), across and down, three
PTPs, the fingers coming down SETTLE after they have. Moves that must not arc (notes held
through them; the fingers moving while the hand stays) go straight unless they travel more
than HOP along the keyboard or sweep along the keys, and then hop. Neither an arc nor a
straight move lifts a finger off its key: they start once the fingers have risen. The
hop's legs are not blended: at full speed no blend window stays within the limits (no
junction blended at 80-100 % speed, and legs slowed to 70 % so that they blend took longer
than these unblended ones).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pianohand.ik import HandIK
from pianohand.motion.bump import Bump
from pianohand.motion.limits import JointLimits
from pianohand.motion.ptp import ptp, single_joint_duration
from pianohand.motion.trajectory import JointTrajectory
from pianohand.plan.clearance import KeyBed
from pianohand.plan.durations import FINGER_LAG, SETTLE
from pianohand.plan.joints import JointMap
from pianohand.plan.memo import Memo
from pianohand.scene import Scene

HOP = 0.03  # m of mount travel along the keyboard above which the hand lifts over the keys
HOP_HEIGHT = 0.015  # m
OVER_HEIGHT = 0.03  # m the hand rises to change posture over the keys (fingers swing lower on the way)
ARC_HEIGHTS = (0.005, 0.01, 0.015, 0.025)  # m the mount's height may bump above its straight path, tried in order
CLEARANCE = 0.004  # m every fingertip keeps from the black keys along a move
GAP_TOLERANCE = 0.0005  # m a fingertip may come nearer a black key than it stood (the geometry is a ball's)
LIFT_DROP = 0.015  # m a finger just lifted may still stand below its hover point as a move starts (measured: 13 mm)
ARC_SAMPLES = 24  # instants of an arc whose clearance is checked
BUMPS = (Bump(3, 3), Bump(3, 6), Bump(6, 3))  # the bump's shapes: peaking halfway, early, late
DELAYS = (0.0, 0.02, 0.04, 0.06, 0.08, 0.1, 0.12)  # s the move along the keys may wait for its rise to start


@dataclass(frozen=True)
class Route:
    """How a move goes: it ``hops`` over the keys (``high``: the fingers change posture up
    there), or follows :meth:`Mover.arc` (``far``: where a straight move of the old kind
    would catch the keys), or goes straight."""

    hops: bool = False
    high: bool = False
    arc: bool = False
    far: bool = False


class Mover:
    """Moves of one hand between poses (kept: pieces return to the same poses)."""

    def __init__(self, scene: Scene, ik: HandIK, joints: JointMap, limits: JointLimits):
        self.scene = scene
        self.ik = ik
        self.joints = joints
        self.limits = limits
        self.bed = KeyBed(ik)
        self._moves: Memo[JointTrajectory] = Memo()
        self._routes: Memo[Route] = Memo()
        self._arcs: Memo[JointTrajectory | None] = Memo()
        self._straights: Memo[JointTrajectory] = Memo()

    def move(self, a: np.ndarray, b: np.ndarray, over: bool = False, arcs: bool = True) -> JointTrajectory:
        """The move from pose ``a`` to pose ``b``; with ``over``, a hop over the keys whatever
        the distance; without ``arcs``, a hop where a straight move would catch the keys
        (notes held through the move: an arc would lift their fingers; see the module doc)."""
        return self._moves.get((a.tobytes(), b.tobytes(), over, arcs), lambda: self._plan(a, b, over, arcs))

    def leader(self, a: np.ndarray, b: np.ndarray, over: bool = False, arcs: bool = True) -> str:
        """What limits the move from pose ``a`` to ``b`` (``over``, ``arcs``: as :meth:`move`):
        the joint that alone needs longest within its limits, or the way over the keys."""
        lim = self.limits
        durations = np.atleast_1d(
            single_joint_duration(np.abs(b - a), lim.velocity, lim.acceleration, lim.deceleration)
        )
        name = self.joints.names[int(np.argmax(durations))].removeprefix(self.scene.hand.prefix)
        route = self._route(a, b, over, arcs)
        if route.hops:
            return f"over the keys: the mount up, across and down at its limits, {name} leading"
        arc = self.arc(a, b) if route.arc else None
        if arc is not None and arc.duration > float(np.max(durations)) + 1e-6:
            return f"arcing over the keys, clear of them as the fingers' servos lag, {name} leading"
        return f"{name} at its limits"

    def sweeping(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether a fingertip near the keys at both ends moves more than HOP along them from
        ``a`` to ``b``: moved straight, it would catch the keys on the way."""
        rot = self.scene.keyboard_pose.rotation()
        low = self.scene.keyboard_pose.z + self.scene.keyboard.dims.black_rise + 2.0 * self.ik.spec.height
        for ta, tb in zip(self.ik.fingertips(a), self.ik.fingertips(b)):
            if max(ta[2], tb[2]) < low and float(np.linalg.norm((rot.T @ (tb - ta))[:2])) > HOP:
                return True
        return False

    def rises(self, a: np.ndarray, b: np.ndarray, over: bool = False, arcs: bool = True) -> bool:
        """Whether the move from ``a`` to ``b`` (``over``, ``arcs``: as :meth:`move`) hops
        over the keys, its first leg lifting the hand straight up."""
        return self._route(a, b, over, arcs).hops

    def bends(self, a: np.ndarray, b: np.ndarray, over: bool = False, arcs: bool = True) -> bool:
        """Whether the move from ``a`` to ``b`` (``over``, ``arcs``: as :meth:`move`) goes,
        fast, where a straight move of the old kind would catch the keys (far along them,
        or sweeping along them), as :meth:`arc` instead of hopping."""
        route = self._route(a, b, over, arcs)
        return route.arc and route.far

    def _route(self, a: np.ndarray, b: np.ndarray, over: bool, arcs: bool) -> Route:
        """How the move goes, decided once per pair of poses."""
        key = (a.tobytes(), b.tobytes(), over, arcs)
        return self._routes.get(key, lambda: self._choose_route(a, b, over, arcs))

    def _choose_route(self, a: np.ndarray, b: np.ndarray, over: bool, arcs: bool) -> Route:
        """With ``arcs``, :meth:`arc` where one is clear, else the hop; without, straight
        unless it travels far along the keys or sweeps along them, else the hop; the
        fingers change posture up there when they would sweep."""
        if over:
            return Route(hops=True, high=True)
        across_keys = self.scene.keyboard_pose.rotation()[:2, 0]
        travel = abs(float(np.dot(b[self.joints.mount_xy] - a[self.joints.mount_xy], across_keys)))
        sweeps = self.sweeping(a, b)
        far = travel > HOP or sweeps
        if arcs and self.arc(a, b) is not None:
            return Route(arc=True, far=far)
        return Route(hops=True, high=sweeps) if far or arcs else Route()

    def arc(self, a: np.ndarray, b: np.ndarray) -> JointTrajectory | None:
        """The fastest move from ``a`` to ``b`` that keeps clear of the keys: straight, or
        arcing over them (see the module doc); None when none within the limits does."""
        return self._arcs.get((a.tobytes(), b.tobytes()), lambda: self._plan_arc(a, b))

    def _straight(self, a: np.ndarray, b: np.ndarray) -> JointTrajectory:
        """The synchronized PTP from ``a`` to ``b``."""
        key = (a.tobytes(), b.tobytes())
        return self._straights.get(key, lambda: ptp(a, b, self.limits, joint_names=self.joints.names))

    def _plan_arc(self, a: np.ndarray, b: np.ndarray) -> JointTrajectory | None:
        """The first clear of the shapes (height, bump, delay), shortest first. The mount's
        height moves the whole hand up and down, so the fingertips of a bumped shape are
        those of its path raised by the bump: each path's are computed once."""
        straight = self._straight(a, b)
        if straight.duration <= 0:
            return straight
        z = self.joints.mount_z
        zv, za = self.limits.velocity[z], self.limits.acceleration[z]
        shapes = [(0.0, BUMPS[0], d) for d in DELAYS]
        shapes += [(h, bump, d) for h in ARC_HEIGHTS for bump in BUMPS for d in DELAYS]
        shapes.sort(key=lambda s: max(straight.duration + s[2], s[1].shortest(s[0], zv, za)))
        paths: dict[tuple[float, float], tuple[JointTrajectory, np.ndarray, np.ndarray]] = {}
        u = np.linspace(0.0, straight.duration, 201)
        own = straight.sample(u)
        height_profile = (u, own.velocities[:, z], own.accelerations[:, z])
        for height, bump, delay in shapes:
            end = self._arc_duration(straight, height_profile, height, bump, delay)
            if end is None:
                continue
            key = (delay, end)
            if key not in paths:
                path = self._slowed(a, b, straight, delay, end)
                paths[key] = (path, *self._servo_tips(path, delay, end))
            path, t, tips = paths[key]
            raised = tips.copy()
            raised[..., 2] += height * bump(t / end)[0][:, None]
            if self._clear(raised):
                arc = self._arced(a, b, path, height, bump, delay)
                if arc.limit_violation(self.limits) is None:
                    return arc
        return None

    def _arc_duration(
        self,
        straight: JointTrajectory,
        profile: tuple[np.ndarray, np.ndarray, np.ndarray],
        height: float,
        bump: Bump,
        delay: float,
    ) -> float | None:
        """The shortest duration of the path ``delay`` s late with the mount's height raised by
        ``height`` times ``bump`` that keeps the height within its limits (the other joints
        follow the PTP, slowed: within theirs); None if none within 3× the least does.
        ``profile``: times along ``straight`` and its height's velocity and acceleration there."""
        z = self.joints.mount_z
        zv, za = self.limits.velocity[z], self.limits.acceleration[z]
        fastest = max(straight.duration + delay, bump.shortest(height, zv, za))
        if height == 0.0:
            return fastest
        u, v0, a0 = profile
        for slower in np.linspace(1.0, 3.0, 21):
            end = fastest * slower
            k = _speed(straight, delay, end)
            t = delay + u / k  # where the slowed PTP passes the straight one's samples
            _, db, d2b = bump(t / end)
            if np.all(np.abs(k * v0 + height * db / end) <= zv) and np.all(
                np.abs(k * k * a0 + height * d2b / end**2) <= za
            ):
                return float(end)
        return None

    def _slowed(
        self, a: np.ndarray, b: np.ndarray, straight: JointTrajectory, delay: float, end: float
    ) -> JointTrajectory:
        """The PTP from ``a`` to ``b`` slowed so that, ``delay`` s late, it ends at ``end``."""
        if delay == 0.0 and end == straight.duration:
            return straight
        k = _speed(straight, delay, end)
        return ptp(a, b, self.limits, k, k * k, joint_names=self.joints.names)

    def _servo_tips(self, path: JointTrajectory, delay: float, end: float) -> tuple[np.ndarray, np.ndarray]:
        """ARC_SAMPLES instants of ``path`` started ``delay`` s late (ending at ``end``) and the
        fingertips there as the servos follow it (keyboard frame): the fingers FINGER_LAG
        behind their reference, and at first up to LIFT_DROP lower still (a finger just
        lifted has not risen yet)."""
        t = np.linspace(0.0, end, ARC_SAMPLES)
        q = path.sample(t - delay).positions.copy()
        fingers = [i for idx in self.joints.fingers.values() for i in idx]
        q[:, fingers] = path.sample(t - delay - FINGER_LAG).positions[:, fingers]
        tips = self.bed.tips(q)
        tips[..., 2] -= LIFT_DROP * np.clip(1.0 - t / FINGER_LAG, 0.0, None)[:, None]
        return t, tips

    def _clear(self, tips: np.ndarray) -> bool:
        """Whether no fingertip of ``tips`` (instants × fingers, keyboard frame) comes nearer a
        black key than CLEARANCE, or than it stands at the first or last instant if nearer."""
        gap = self.bed.gaps(tips)
        need = np.minimum(CLEARANCE, np.minimum(gap[0], gap[-1]))
        return bool(np.all(gap >= need - GAP_TOLERANCE))

    def _arced(
        self, a: np.ndarray, b: np.ndarray, path: JointTrajectory, height: float, bump: Bump, delay: float
    ) -> JointTrajectory:
        """``path`` (from ``a`` to ``b``) starting ``delay`` s late, the mount's height raised
        by ``height`` times ``bump`` on the way."""
        if height == 0.0 and delay == 0.0:
            return path
        z = self.joints.mount_z
        end = float(path.times[-1]) + delay
        times = np.unique(np.concatenate([[0.0], path.times + delay, np.linspace(0.0, end, 17)[1:-1]]))
        after, before = path.sample(times - delay), path.sample(times - delay, side="left")
        p, v, acc = bump(times / end)
        pos, vel = after.positions.copy(), after.velocities.copy()
        acc_after, acc_before = after.accelerations.copy(), before.accelerations.copy()
        acc_before[times <= delay + 1e-12] = 0.0  # at rest until the path starts
        pos[:, z] += height * p
        vel[:, z] += height * v / end
        acc_after[:, z] += height * acc / end**2
        acc_before[:, z] += height * acc / end**2
        pos[0], pos[-1] = a, b  # exactly: bumps and waits end where they start
        return JointTrajectory(path.joint_names, times, pos, vel, acc_after, acc_before)

    def _plan(self, a: np.ndarray, b: np.ndarray, over: bool, arcs: bool) -> JointTrajectory:
        route = self._route(a, b, over, arcs)
        if route.hops:
            return self._hop(a, b, route.high)
        return self.arc(a, b) if route.arc else self._straight(a, b)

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


def _speed(straight: JointTrajectory, delay: float, end: float) -> float:
    """The velocity scaling that slows ``straight`` so that, ``delay`` s late, it ends at
    ``end`` (its acceleration scaling: the square)."""
    return min(1.0, straight.duration / (end - delay))
