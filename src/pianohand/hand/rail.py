"""Two carriages on one rail: where a two-hand scene's mounts stand and how far they
slide, and the sensor that counts contacts between the two hands.

Both carriages travel along the keyboard on one axis (world x), each with its own
toward/away, up/down and yaw axes. Their homes lie TWO_HAND_HOME_OFFSET to either side of
the one-hand home, and each slides TWO_HAND_RAIL either way, so that either hand reaches
every key of the 88 (1.22 m wide). Keeping them apart is planning's:
:mod:`pianohand.plan.separation`.
"""

from __future__ import annotations

from dataclasses import replace

import mujoco

from pianohand.hand.mount import Mount
from pianohand.hand.shadow import prefix_for

SIDES = ("right", "left", "both")
TWO_HAND_HOME_OFFSET = 0.35  # m each carriage's home lies to its side of the one-hand home
TWO_HAND_RAIL = 0.95  # m each carriage slides either side of its home


#: The sensor that counts contacts between the two hands (a scene of two hands has it).
HANDS_CONTACT = "hands_contact"


def add_hands_contact(spec: mujoco.MjSpec) -> None:
    """A contact sensor between the two hands' subtrees (carriages, forearms and hands):
    its value is the number of contacts between them at each physics step (0: apart)."""
    sensor = spec.add_sensor(name=HANDS_CONTACT, type=mujoco.mjtSensor.mjSENS_CONTACT)
    sensor.objtype, sensor.objname = mujoco.mjtObj.mjOBJ_XBODY, f"{prefix_for('right')}mount_base"
    sensor.reftype, sensor.refname = mujoco.mjtObj.mjOBJ_XBODY, f"{prefix_for('left')}mount_base"
    sensor.intprm[:3] = [1, 0, 1]  # data: found; no reduction; one contact


def placements(
    side: str, mount: Mount, home: tuple[float, float, float]
) -> list[tuple[str, Mount, tuple[float, float, float]]]:
    """(side, mount, home) of each hand: one at ``home``, or two on one rail (the right hand
    first: planning's default hand)."""
    if side != "both":
        return [(side, mount, home)]
    axes = tuple(replace(a, range=(-TWO_HAND_RAIL, TWO_HAND_RAIL)) if a.name == "x" else a for a in mount.axes)
    rail = replace(mount, axes=axes)
    x, y, z = home
    return [("right", rail, (x + TWO_HAND_HOME_OFFSET, y, z)), ("left", rail, (x - TWO_HAND_HOME_OFFSET, y, z))]
