"""Synchronized point-to-point motion (thesis §3.5.1, Fig. 3.10).

Every joint moves from rest to rest and all joints start and end together. The leading
joint — the one that alone needs longest — moves time-optimally: constant acceleration at
its limit, constant velocity at its limit (or none: a triangular profile), constant
deceleration at its limit. Every other joint follows the leader's three phase times with
its own peak velocity, acceleration and deceleration, scaled to its own distance (Pilz
instead plans every joint with the strictest limit of all joints, which is slower).

Where a joint cannot follow the leader's phases within its own limits — a slow joint
beside a leader with short acceleration phases — it keeps the common start and end but
uses phases of its own: full acceleration and deceleration and the lowest cruise
velocity that arrives on time. The motion therefore always takes exactly the leader's
time-optimal duration, the lower bound for any synchronized motion within the limits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pianohand.errors import ConfigError
from pianohand.motion.limits import JointLimits
from pianohand.motion.trajectory import JointTrajectory

#: Joints that move less than this (rad or m) count as already there.
POSITION_TOLERANCE = 1e-12


def single_joint_duration(distance, velocity, acceleration, deceleration) -> np.ndarray:
    """Time-optimal rest-to-rest duration of each joint (vectorised): trapezoidal, or
    triangular when the distance is too short to reach ``velocity``."""
    d = np.abs(np.asarray(distance, dtype=float))
    v, a, dd = (np.asarray(x, dtype=float) for x in (velocity, acceleration, deceleration))
    ramp = v * v * (0.5 / a + 0.5 / dd)
    trap = v / a + v / dd + (d - ramp) / v
    tri = np.sqrt(2.0 * d * (a + dd) / (a * dd))
    out = np.where(d >= ramp, trap, tri)
    out = np.where(d <= POSITION_TOLERANCE, 0.0, out)
    return out if out.ndim else float(out)


@dataclass(frozen=True)
class PTPProfile:
    """Per-joint phase times and signed peak velocity, acceleration and deceleration."""

    t_accel: np.ndarray  # end of each joint's acceleration phase
    t_cruise: np.ndarray  # end of each joint's constant-velocity phase
    duration: float
    leader: int  # index of the joint that alone needs longest
    leader_duration: float  # its time-optimal duration (= duration)
    synchronized: np.ndarray  # joints that follow the leader's phase times
    peak_velocity: np.ndarray
    acceleration: np.ndarray
    deceleration: np.ndarray  # signed: opposite to the motion

    def state(self, t: np.ndarray, start: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Exact positions, velocities, and accelerations after and before each time in
        [0, duration] (each (len(t), J)); they differ at phase switches."""
        t = np.asarray(t, dtype=float)[:, None]
        t1, t2 = self.t_accel, self.t_cruise
        v, a, d = self.peak_velocity, self.acceleration, self.deceleration
        ta = np.minimum(t, t1)
        tau = np.maximum(t - t2, 0.0)
        cruise = np.minimum(np.maximum(t - t1, 0.0), t2 - t1)
        pos = start + (0.5 * a) * ta * ta + v * (cruise + tau) + (0.5 * d) * tau * tau
        vel = a * ta + d * tau  # a·t1 is the peak velocity v
        acc_after = np.where(t < t1, a, np.where(t >= t2, d, 0.0))
        acc_before = np.where(t <= t1, a, np.where(t > t2, d, 0.0))
        acc_after[t[:, 0] >= self.duration] = 0.0
        acc_before[t[:, 0] <= 0.0] = 0.0
        return pos, vel, acc_after, acc_before


def ptp_profile(start: np.ndarray, goal: np.ndarray, limits: JointLimits) -> PTPProfile:
    """The synchronized profile from ``start`` to ``goal`` (closed form, see the module doc)."""
    start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    delta = goal - start
    delta[np.abs(delta) <= POSITION_TOLERANCE] = 0.0
    dist = np.abs(delta)
    vmax, amax, dmax = limits.velocity, limits.acceleration, limits.deceleration
    durations = np.atleast_1d(single_joint_duration(dist, vmax, amax, dmax))
    n = dist.size
    zero = np.zeros(n)
    if n == 0 or not np.any(dist > 0):
        return PTPProfile(zero, zero, 0.0, 0, 0.0, np.ones(n, bool), zero, zero, zero)
    lead = int(np.argmax(durations))
    T = float(durations[lead])
    # The leader's own phases.
    vl = min(vmax[lead], float(np.sqrt(2.0 * dist[lead] * amax[lead] * dmax[lead] / (amax[lead] + dmax[lead]))))
    ta, td = vl / amax[lead], vl / dmax[lead]
    # Others on the leader's phases: D = v (T - (ta + td)/2).
    v = dist / (T - 0.5 * (ta + td))
    slack = 1.0 + 1e-12
    synced = (v <= vmax * slack) & (v / ta <= amax * slack) & (v / td <= dmax * slack)
    synced[lead] = True
    own = ~synced
    if own.any():
        # Own phases: full (de)acceleration, the lowest cruise velocity that arrives at T
        # (the smaller root of c·v² − T·v + D = 0, in the form that does not cancel).
        c = 0.5 / amax + 0.5 / dmax
        vo = np.minimum(2.0 * dist / (T + np.sqrt(np.maximum(T * T - 4.0 * c * dist, 0.0))), vmax)
        v = np.where(own, vo, v)
        a = np.where(own, amax, v / ta)
        d = np.where(own, dmax, v / td)
        t1 = np.where(own, vo / amax, ta)
        t2 = np.where(own, T - vo / dmax, T - td)
    else:
        a, d = v / ta, v / td
        t1, t2 = np.full(n, ta), np.full(n, T - td)
    sign = np.sign(delta)
    still = dist == 0
    t2 = np.where(t2 - t1 <= 1e-12 * T, t1, t2)  # no cruise phase (rounding aside)
    return PTPProfile(t1, t2, T, lead, T, synced | still, sign * v, sign * a, -sign * d)  # still: sign 0


def ptp(
    start: np.ndarray,
    goal: np.ndarray,
    limits: JointLimits,
    velocity_scaling: float = 1.0,
    acceleration_scaling: float = 1.0,
    joint_names: tuple[str, ...] | None = None,
) -> JointTrajectory:
    """Synchronized rest-to-rest motion from ``start`` to ``goal`` (see the module doc),
    with knots at every phase switch so the trajectory is the exact profile.

    Scaling factors in (0, 1] multiply every joint's velocity and acceleration limits.
    A goal already reached (within ``POSITION_TOLERANCE``) gives a zero-length trajectory
    (one knot)."""
    names = tuple(joint_names) if joint_names is not None else limits.names
    lim = limits.subset(names).scaled(velocity_scaling, acceleration_scaling)
    start, goal = np.asarray(start, dtype=float).reshape(-1), np.asarray(goal, dtype=float).reshape(-1)
    if start.shape != (len(names),) or goal.shape != (len(names),):
        raise ConfigError(f"start and goal need {len(names)} values each, got {start.size} and {goal.size}")
    if not np.isfinite(start.sum() + goal.sum()):
        raise ConfigError("start and goal must be finite numbers")
    prof = ptp_profile(start, goal, lim)
    zero = np.zeros_like(start)
    if prof.duration == 0.0:
        return JointTrajectory(names, [0.0], [start], [zero], [zero])
    T = prof.duration
    moving = prof.peak_velocity != 0
    own = moving & ~prof.synchronized
    lead = prof.leader
    knots = np.sort(
        np.concatenate([[0.0, prof.t_accel[lead], prof.t_cruise[lead], T], prof.t_accel[own], prof.t_cruise[own]])
    )
    # Drop knots closer than rounding to a neighbour (a cruise phase of zero length).
    keep = np.concatenate([[True], np.diff(knots) > 1e-12 * T])
    keep[-1] = True
    knots = knots[keep]
    if knots.size > 2 and knots[-1] - knots[-2] <= 1e-12 * T:
        knots = np.delete(knots, -2)
    pos, vel, acc, acc_before = prof.state(knots, start)
    pos[-1] = np.where(moving, goal, start)  # land exactly; still joints stay exactly put
    vel[-1] = 0.0
    acc[-1] = 0.0
    return JointTrajectory._trusted(names, knots, pos, vel, acc, acc_before)
