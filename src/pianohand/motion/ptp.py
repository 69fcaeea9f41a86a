"""Synchronized point-to-point motion (thesis §3.5.1, Fig. 3.10).

Every joint moves from rest to rest through the same three phases — constant
acceleration, constant velocity, constant deceleration — that start and end at the same
times, each joint within its own limits. The phase times are the time-optimal ones for
the leading joint (the one that alone needs longest) whenever every other joint can follow
them within its own limits; Pilz instead plans every joint with the strictest limit of all
joints. Where the leader's phases are too short for another joint (a slow joint beside a
fast leader), the phases are the shortest common ones the joints allow (closed form below).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pianohand.errors import ConfigError
from pianohand.motion.limits import JointLimits
from pianohand.motion.trajectory import JointTrajectory


#: Joints that move less than this (rad or m) count as already there.
POSITION_TOLERANCE = 1e-12


def single_joint_duration(distance: float, velocity: float, acceleration: float, deceleration: float) -> float:
    """Time-optimal rest-to-rest duration of one joint: trapezoidal, or triangular when the
    distance is too short to reach ``velocity``."""
    d = abs(float(distance))
    if d <= POSITION_TOLERANCE:
        return 0.0
    ramp = velocity * velocity * (0.5 / acceleration + 0.5 / deceleration)
    if d >= ramp:
        return velocity / acceleration + velocity / deceleration + (d - ramp) / velocity
    peak = math.sqrt(2.0 * d * acceleration * deceleration / (acceleration + deceleration))
    return peak / acceleration + peak / deceleration


@dataclass(frozen=True)
class PTPProfile:
    """The common phase times and each joint's own peak velocity and (de)acceleration."""

    t_accel: float  # end of the acceleration phase
    t_cruise: float  # end of the constant-velocity phase
    duration: float
    leader: int  # index of the joint that alone needs longest
    leader_duration: float  # its time-optimal duration (≤ duration)
    peak_velocity: np.ndarray  # signed, per joint
    acceleration: np.ndarray  # signed, per joint
    deceleration: np.ndarray  # signed (opposite to the motion), per joint


def ptp_profile(start: np.ndarray, goal: np.ndarray, limits: JointLimits) -> PTPProfile:
    """Phase times of the synchronized motion from ``start`` to ``goal`` (closed form).

    With ``u = T − (t_a + t_d)/2`` every joint covers ``D_i = v_i·u``; its limits ask
    ``u ≥ D_i/vmax_i``, ``t_a·u ≥ D_i/amax_i`` and ``t_d·u ≥ D_i/dmax_i``, and the cruise
    phase cannot be negative, ``u ≥ (t_a + t_d)/2``. The smallest T is at
    ``u = max(max D/vmax, sqrt((max D/amax + max D/dmax)/2))``, ``t_a = max(D/amax)/u``,
    ``t_d = max(D/dmax)/u``; it equals the leader's own optimum when the leader binds."""
    start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    delta = goal - start
    delta[np.abs(delta) <= POSITION_TOLERANCE] = 0.0
    dist = np.abs(delta)
    durations = np.array([single_joint_duration(d, v, a, dd) for d, v, a, dd in
                          zip(dist, limits.velocity, limits.acceleration, limits.deceleration)])
    leader = int(np.argmax(durations)) if durations.size else 0
    if dist.size == 0 or not np.any(dist > 0):
        z = np.zeros_like(dist)
        return PTPProfile(0.0, 0.0, 0.0, leader, 0.0, z, z, z)
    need_v = float(np.max(dist / limits.velocity))
    need_a = float(np.max(dist / limits.acceleration))
    need_d = float(np.max(dist / limits.deceleration))
    u = max(need_v, math.sqrt(0.5 * (need_a + need_d)))
    t_a, t_d = need_a / u, need_d / u
    duration = u + 0.5 * (t_a + t_d)
    t_c = duration - t_a - t_d
    if t_c <= 1e-12 * duration or t_a + t_c == t_a:  # no cruise phase (rounding aside)
        t_c = 0.0
    sign = np.sign(delta)
    v = dist / u
    return PTPProfile(
        t_accel=t_a, t_cruise=t_a + t_c, duration=t_a + t_c + t_d, leader=leader,
        leader_duration=float(durations[leader]), peak_velocity=sign * v,
        acceleration=sign * v / t_a, deceleration=-sign * v / t_d,
    )


def ptp(start: np.ndarray, goal: np.ndarray, limits: JointLimits, velocity_scaling: float = 1.0,
        acceleration_scaling: float = 1.0, joint_names: tuple[str, ...] | None = None) -> JointTrajectory:
    """Synchronized rest-to-rest motion from ``start`` to ``goal`` (see the module doc).

    Scaling factors in (0, 1] multiply every joint's velocity and acceleration limits.
    A goal already reached (within ``POSITION_TOLERANCE``) gives a zero-length trajectory
    (one knot)."""
    names = tuple(joint_names) if joint_names is not None else limits.names
    lim = limits.subset(names).scaled(velocity_scaling, acceleration_scaling)
    start, goal = np.asarray(start, dtype=float).reshape(-1), np.asarray(goal, dtype=float).reshape(-1)
    if start.shape != (len(names),) or goal.shape != (len(names),):
        raise ConfigError(f"start and goal need {len(names)} values each, got {start.size} and {goal.size}")
    if not (np.all(np.isfinite(start)) and np.all(np.isfinite(goal))):
        raise ConfigError("start and goal must be finite numbers")
    prof = ptp_profile(start, goal, lim)
    zero = np.zeros_like(start)
    if prof.duration == 0.0:
        return JointTrajectory(names, [0.0], [start], [zero], [zero])
    t_a, t_c, t_end = prof.t_accel, prof.t_cruise, prof.duration
    v, a, d = prof.peak_velocity, prof.acceleration, prof.deceleration
    p_a = start + 0.5 * a * t_a * t_a
    p_c = p_a + v * (t_c - t_a)
    times, pos, vel, acc, before = [0.0, t_a], [start, p_a], [zero, v], [a, zero], [zero, a]
    if t_c > t_a:
        times.append(t_c)
        pos.append(p_c)
        vel.append(v)
        acc.append(d)
        before.append(zero)
    else:
        acc[-1] = d
    times.append(t_end)
    pos.append(np.where(prof.peak_velocity == 0.0, start, goal))  # still joints stay exactly put
    vel.append(zero)
    acc.append(zero)
    before.append(d)
    return JointTrajectory(names, times, pos, vel, acc, before)
