"""Scripted presses: move a fingertip over a key with the mount, then ramp its press actuators.

A building block for tests, benchmarks and data collection before planning exists: the
hand's other joints hold the ``hover`` posture; the press ramps each press actuator by
``amount`` (rad) over ``ramp`` seconds, holds, and releases.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pianohand.errors import ConfigError
from pianohand.hand.fingers import Finger, parse_finger
from pianohand.motion import smoothstep5
from pianohand.scene import Scene
from pianohand.sim import Recording, Simulator

#: Default press amounts (rad) per press actuator: fingers (J3, J0), thumb (J4,).
FINGER_PRESS = (0.9, 0.0)
THUMB_PRESS = (0.6,)
#: Where the fingertip site waits: along the key from its front edge, and above its top.
HOVER_DEPTH = 0.045
HOVER_HEIGHT = 0.026
#: The thumb tip swings about 8 mm toward higher keys as THJ4 presses, and its distal
#: capsule lies across the keys: waiting 11 mm to the left makes it land on its own key.
THUMB_LATERAL = -0.011


@dataclass(frozen=True)
class PressResult:
    recording: Recording
    press_start: float  # simulation time the ramp began


def press_reference(
    scene: Scene,
    finger: "Finger | int | str",
    note: int,
    ramp: float,
    hold: float = 0.2,
    amount: tuple[float, ...] | None = None,
    approach: float = 0.4,
    release: float = 0.3,
    control_dt: float = 0.002,
    data=None,
    lateral: float | None = None,
) -> tuple[np.ndarray, np.ndarray, float]:
    """Reference (times, ctrl) that brings ``finger`` over ``note`` and presses it; the
    fingertip waits ``lateral`` (m) to the right of the key's centre line (default: 0, and
    ``THUMB_LATERAL`` for the thumb, whose tip swings sideways as it presses).

    Returns the times, the controls and the time the press ramp starts."""
    if ramp <= 0 or hold < 0:
        raise ConfigError("ramp must be positive and hold not negative")
    f = parse_finger(finger)
    hand = scene.hand
    parts = hand.finger(f)
    d = data if data is not None else scene.make_data()
    key = scene.keyboard.key(note)
    site = scene.key_site(d, note)
    c, s = np.cos(scene.keyboard_pose.yaw), np.sin(scene.keyboard_pose.yaw)
    if lateral is None:
        lateral = THUMB_LATERAL if f.is_thumb else 0.0
    target = (
        site
        + np.array([-s, c, 0.0]) * (0.03 if key.black else HOVER_DEPTH)
        + np.array([c, s, 0.0]) * lateral
        + np.array([0.0, 0.0, HOVER_HEIGHT])
    )
    tip = scene.fingertip(d, f)
    mount_adr = [scene.qpos_adr(j) for j in hand.mount_joints[:3]]
    offset = target - tip + d.qpos[mount_adr]
    u0 = scene.hold_ctrl(d)
    mount_act = [scene.actuator_id(a) for a in hand.mount_actuators[:3]]
    press_act = [scene.actuator_id(a) for a in parts.press_actuators]
    amount = amount if amount is not None else (THUMB_PRESS if f.is_thumb else FINGER_PRESS)
    if len(amount) != len(press_act):
        raise ConfigError(f"finger {f.code} has {len(press_act)} press actuators, got {len(amount)} amounts")
    t_press = approach
    t_end = approach + ramp + hold + release + 0.3
    times = np.arange(0.0, t_end + control_dt / 2, control_dt)
    ctrl = np.tile(u0, (times.size, 1))
    sm = smoothstep5(times / (approach * 0.75))
    for k, a in enumerate(mount_act):
        ctrl[:, a] = u0[a] + sm * (offset[k] - u0[a])
    knots = [0.0, t_press, t_press + ramp, t_press + ramp + hold, t_press + ramp + hold + release]
    for a, delta in zip(press_act, amount):
        ctrl[:, a] = np.interp(times, knots, [u0[a], u0[a], u0[a] + delta, u0[a] + delta, u0[a]])
    lo, hi = scene.model.actuator_ctrlrange[press_act, 0], scene.model.actuator_ctrlrange[press_act, 1]
    ctrl[:, press_act] = np.clip(ctrl[:, press_act], lo, hi)
    return times, ctrl, t_press


def scripted_press(scene: Scene, finger: "Finger | int | str", note: int, ramp: float, **kwargs) -> PressResult:
    """Simulate one scripted press from rest and return what the keyboard emitted. For the
    thumb, the thumb is angled and the other fingers raised, clear of the keys."""
    f = parse_finger(finger)
    others = {o: ("angled" if o == f else "raised") for o in scene.hand.fingers} if f.is_thumb else None
    sim = Simulator(scene, scene.make_data(fingers=others))
    times, ctrl, t_press = press_reference(scene, finger, note, ramp, data=sim.data, **kwargs)
    rec = sim.track(times, ctrl)
    rec.events += sim.finish()
    return PressResult(recording=rec, press_start=t_press)
