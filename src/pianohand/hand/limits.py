"""Velocity and acceleration limits that planned motion of a mounted hand respects.

The mount's come from its axes. The hand's are set well inside what the position servos
track with a small lag (a finger joint moves 1 rad in 0.2 s): faster references
would make the simulated joints lag the plan and so miss its timing.
"""

from __future__ import annotations

from pianohand.hand.mount import Mount
from pianohand.motion.limits import JointLimits

FINGER_VELOCITY = 8.0  # rad/s
FINGER_ACCELERATION = 100.0  # rad/s²
WRIST_VELOCITY = 2.5
WRIST_ACCELERATION = 25.0


def hand_joint_limits(prefix: str, mount: Mount, joint_names: "tuple[str, ...] | list[str]") -> JointLimits:
    """Limits of ``joint_names`` (prefixed joint names of one hand and its mount)."""
    axes = {Mount.joint_name(prefix, a): a for a in mount.axes}
    vel, acc = [], []
    for name in joint_names:
        if name in axes:
            vel.append(axes[name].max_velocity)
            acc.append(axes[name].max_acceleration)
        elif name.removeprefix(prefix).startswith("WR"):
            vel.append(WRIST_VELOCITY)
            acc.append(WRIST_ACCELERATION)
        else:
            vel.append(FINGER_VELOCITY)
            acc.append(FINGER_ACCELERATION)
    return JointLimits(tuple(joint_names), vel, acc)
