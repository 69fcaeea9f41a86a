"""Straight presses simulated from a settled press-ready position: what each sounded.

:func:`settle` places the hand at a :class:`~pianohand.ik.ready.Position` and lets its
servos settle, keys up; :func:`run_press` plays one :class:`~pianohand.press.straight.Stroke`
of one finger from there (only that finger's servos move) and reads the keyboard's MIDI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from pianohand.hand.fingers import Finger
from pianohand.ik.ready import Position, finger_joints
from pianohand.ik.solver import HandIK
from pianohand.keyboard.sensing import NoteEvent
from pianohand.press.straight import PressPath, Stroke, depth_profile, timing
from pianohand.scene import Scene
from pianohand.sim import Simulator

SETTLE_TIME = 0.3  # s the servos hold a new position before its first press
RATE = 500.0  # Hz of the press reference
REST = 0.15  # s simulated after the lift, so that a late note-off is seen
_STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS


@dataclass(frozen=True, eq=False)
class Ready:
    """A position settled in the scene: its physics ``state`` and the controls ``hold`` that
    keep it; ``A`` maps the IK's joints to the servos' lengths."""

    position: Position
    state: np.ndarray
    hold: np.ndarray
    A: np.ndarray


@dataclass(frozen=True)
class Trial:
    """What one press sounded: its key's first ``velocity`` (0: silent), the ``delay`` (s)
    from the stroke's start to that note-on (NaN: silent), the ``others`` it sounded
    ((note, velocity), in order), whether the key stayed down until the lift (``held``) and
    was ``released`` after it."""

    note: int
    velocity: int
    delay: float
    others: tuple[tuple[int, int], ...]
    held: bool
    released: bool

    @property
    def clean(self) -> bool:
        """Sounded its key and no other, held it until the lift and let it go."""
        return self.velocity > 0 and not self.others and self.held and self.released


def settle(scene: Scene, ik: HandIK, position: Position, seconds: float = SETTLE_TIME) -> Ready:
    """``scene`` at rest at ``position``, servos holding it for ``seconds``."""
    data = scene.make_data()
    data.qpos[:] = scene.parked(data.qpos, ik.joint_names)
    ik.to_scene_qpos(position.q, data)
    mujoco.mj_forward(scene.model, data)
    data.ctrl[:] = scene.hold_ctrl(data)
    Simulator(scene, data).track(np.array([0.0, seconds]), np.tile(data.ctrl, (2, 1)))
    state = np.empty(mujoco.mj_stateSize(scene.model, _STATE))
    mujoco.mj_getState(scene.model, data, state, _STATE)
    A, _ = scene.actuator_map(ik.joint_names)
    return Ready(position, state, scene.hold_ctrl(data), A)


def reference(ready: Ready, ik: HandIK, path: PressPath, stroke: Stroke) -> tuple[np.ndarray, np.ndarray]:
    """(times, controls) at RATE of ``stroke`` along ``path``: the finger's servos follow
    its joints, every other servo holds."""
    times = np.arange(0.0, timing(path, stroke).duration + REST + 0.5 / RATE, 1.0 / RATE)
    q = path.at(depth_profile(path, stroke, times))
    rows = finger_rows(ready, ik, path.finger)
    ctrl = np.tile(ready.hold, (times.size, 1))
    ctrl[:, rows] += (q - ready.position.q) @ ready.A[rows].T
    return times, ctrl


def finger_rows(ready: Ready, ik: HandIK, finger: Finger) -> np.ndarray:
    """The servos (control rows) that ``finger``'s press joints drive."""
    moved = [ik.joint_names.index(j) for j in finger_joints(ik, finger)]
    return np.flatnonzero(np.any(np.abs(ready.A[:, moved]) > 1e-9, axis=1))


def perform(scene: Scene, ready: Ready, times: np.ndarray, ctrl: np.ndarray) -> list[NoteEvent]:
    """``ctrl`` at ``times`` followed from ``ready``: the keyboard's events, times from the start."""
    data = mujoco.MjData(scene.model)
    mujoco.mj_setState(scene.model, data, ready.state, _STATE)
    data.ctrl[:] = ready.hold
    mujoco.mj_forward(scene.model, data)
    start = float(data.time)
    events = Simulator(scene, data).track(times, ctrl, angles=False).events
    return [NoteEvent(e.time - start, e.note, e.velocity, e.on) for e in events]


def run_press(scene: Scene, ik: HandIK, ready: Ready, path: PressPath, stroke: Stroke) -> Trial:
    """``stroke`` of ``path``'s finger from ``ready``, simulated: what the keyboard sounded."""
    events = perform(scene, ready, *reference(ready, ik, path, stroke))
    ons = [e for e in events if e.on and e.note == path.note]
    lift = timing(path, stroke).edges[3]
    offs = [e.time for e in events if not e.on and e.note == path.note]
    held = bool(ons) and not any(t < lift for t in offs)
    released = bool(ons) and any(t >= lift for t in offs)
    return Trial(
        path.note,
        int(ons[0].velocity) if ons else 0,
        float(ons[0].time) if ons else math.nan,
        tuple((e.note, int(e.velocity)) for e in events if e.on and e.note != path.note),
        held,
        released,
    )
