"""The sustain pedal: a sprung lever under the keyboard, a servo as the foot, and its sensor.

The lever is hinged at its back end just above the floor, PEDAL_DROP below the white keys' tops,
and its front travels PEDAL_TRAVEL down to a hard stop. A return spring holds it up, free of
its stops (a constraint at rest would cost every step); the position servo
``sustain_pedal`` pushes it down onto the stop. Like a digital piano's switch
pedal, the sensor sends MIDI CC64 127 when the lever passes PEDAL_DOWN of its travel going
down, and CC64 0 when it rises back above PEDAL_UP (crossings interpolated between
physics steps).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from pianohand import collision
from pianohand.keyboard.layout import Keyboard
from pianohand.score.pedal import SUSTAIN_CC as SUSTAIN

PEDAL = "sustain_pedal"  # the joint, the servo and the body
PEDAL_LENGTH = 0.26  # m, hinge to front edge
PEDAL_TRAVEL = 0.012  # m the front edge goes down
PEDAL_DROP = 0.70  # m from the white keys' tops to the floor
PEDAL_RISE = 0.03  # m the hinge stands above the floor
PEDAL_MASS = 0.5  # kg
PEDAL_STIFFNESS = 20.0  # N m / rad, return spring
PEDAL_SLACK = 0.01  # rad the lever could rise above its rest before its upper stop
PEDAL_KP = 300.0  # N m / rad, the foot's servo
PEDAL_DAMPING = 2.5  # N m s / rad
PEDAL_DOWN, PEDAL_UP = 0.5, 0.4  # shares of the travel at which the switch closes and opens
PEDAL_RGBA = (0.78, 0.64, 0.30, 1.0)


def pedal_angle() -> float:
    """The lever's travel as a hinge angle (rad)."""
    return math.asin(PEDAL_TRAVEL / PEDAL_LENGTH)


def add_pedal(spec: mujoco.MjSpec, root: mujoco.MjsBody, keyboard: Keyboard) -> None:
    """Add the pedal under ``keyboard`` (its root body ``root``), right of the keyboard's
    middle as a piano's, with its servo."""
    top = pedal_angle()
    x = keyboard.width / 2 + 0.06
    body = root.add_body(name=PEDAL, pos=[x, 0.10, -PEDAL_DROP + PEDAL_RISE])
    body.gravcomp = 1.0  # its weight is the spring's preload: at rest it stands free of both stops
    body.add_joint(
        name=PEDAL,
        type=mujoco.mjtJoint.mjJNT_HINGE,
        axis=[1.0, 0.0, 0.0],
        range=[-PEDAL_SLACK, top],
        limited=mujoco.mjtLimited.mjLIMITED_TRUE,
        stiffness=PEDAL_STIFFNESS,
        springref=0.0,
        damping=PEDAL_DAMPING,
        solref_limit=[0.004, 1.0],
    )
    body.add_geom(
        name=PEDAL,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        pos=[0.0, -PEDAL_LENGTH / 2, 0.0],
        size=[0.035, PEDAL_LENGTH / 2, 0.006],
        mass=PEDAL_MASS,
        rgba=list(PEDAL_RGBA),
        contype=collision.CASE_CONTYPE,
        conaffinity=collision.CASE_CONAFFINITY,
    )
    act = spec.add_actuator(name=PEDAL, target=PEDAL, trntype=mujoco.mjtTrn.mjTRN_JOINT)
    act.set_to_position(kp=PEDAL_KP)
    act.ctrlrange = [0.0, 1.25 * top]
    act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE


@dataclass(frozen=True)
class ControlEvent:
    """A MIDI control change the keyboard emitted (the pedal: CC64, 127 down, 0 up)."""

    time: float
    control: int
    value: int


class PedalSensor:
    """Turns pedal angle samples into CC64 events; feed it consecutive chunks of samples."""

    def __init__(self) -> None:
        top = pedal_angle()
        self.down_at, self.up_at = PEDAL_DOWN * top, PEDAL_UP * top
        self.down = False
        self._last: tuple[float, float] | None = None

    def feed(self, times: np.ndarray, angles: np.ndarray) -> list[ControlEvent]:
        """Process pedal angles (T,) taken at ``times`` (T,); return new events."""
        t = np.asarray(times, float)
        a = np.asarray(angles, float)
        if self._last is not None:
            t, a = np.concatenate([[self._last[0]], t]), np.concatenate([[self._last[1]], a])
        if t.size:
            self._last = (float(t[-1]), float(a[-1]))
        events = []
        # Only where the lever crosses one of the two switch points can the switch change.
        for edge in sorted(self._crossings(a)):
            step, level = edge
            if level == self.down_at and not self.down and a[step + 1] >= level:
                self.down = True
            elif level == self.up_at and self.down and a[step + 1] < level:
                self.down = False
            else:
                continue
            a0, a1 = a[step], a[step + 1]
            when = t[step] + (t[step + 1] - t[step]) * (level - a0) / (a1 - a0)
            events.append(ControlEvent(float(when), SUSTAIN, 127 if self.down else 0))
        return events

    def _crossings(self, a: np.ndarray) -> list[tuple[int, float]]:
        """(step, switch point) wherever the angle passes one from sample ``step`` to the next."""
        out = []
        for level in (self.down_at, self.up_at):
            above = a >= level
            out += [(int(k), level) for k in np.flatnonzero(above[1:] != above[:-1])]
        return out

    def finish(self, time: float) -> list[ControlEvent]:
        """The pedal's release at ``time`` if it is still down (end of a recording)."""
        if not self.down:
            return []
        self.down = False
        return [ControlEvent(float(time), SUSTAIN, 0)]
