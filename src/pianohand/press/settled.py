"""A hand position settled in the scene, and a control reference followed from it.

:func:`settle` places the hand at a :class:`~pianohand.ik.ready.Position` and lets its
servos settle, keys up; :func:`perform` follows a reference from that state and returns the
keyboard's MIDI events. Strokes (:mod:`pianohand.press.phrase`) move only their fingers'
servos (:func:`finger_rows`); every other servo holds.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from pianohand.hand.fingers import Finger
from pianohand.ik.ready import Position, finger_joints
from pianohand.ik.solver import HandIK
from pianohand.keyboard.sensing import NoteEvent
from pianohand.scene import Scene
from pianohand.sim import Simulator

SETTLE_TIME = 0.3  # s the servos hold a new position before its first press
RATE = 500.0  # Hz of a stroke's reference
REST = 0.15  # s simulated after the last lift, so that a late note-off is seen
_STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS


@dataclass(frozen=True, eq=False)
class Ready:
    """A position settled in the scene: its physics ``state`` and the controls ``hold`` that
    keep it; ``A`` maps the IK's joints to the servos' lengths."""

    position: Position
    state: np.ndarray
    hold: np.ndarray
    A: np.ndarray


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
