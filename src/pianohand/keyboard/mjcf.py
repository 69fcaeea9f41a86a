"""MuJoCo model of a keyboard: hinged, spring-loaded keys with hard stops, a case and the
sustain pedal (:mod:`~pianohand.keyboard.pedal`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from pianohand import collision
from pianohand.keyboard.layout import Key, Keyboard
from pianohand.keyboard.pedal import add_pedal

GRAVITY = 9.81
WHITE_RGBA = (0.95, 0.94, 0.90, 1.0)
BLACK_RGBA = (0.08, 0.08, 0.09, 1.0)
CASE_RGBA = (0.18, 0.18, 0.20, 1.0)
# Hard stops: stiff, critically damped limit constraints.
STOP_SOLREF = (0.004, 1.0)


def key_body_name(note: int) -> str:
    return f"key_{note}"


def key_joint_name(note: int) -> str:
    return f"key_{note}"


def key_site_name(note: int) -> str:
    return f"key_{note}"


@dataclass(frozen=True)
class KeySpring:
    """Hinge spring of one key: torque = -stiffness * (angle - springref)."""

    stiffness: float
    springref: float
    damping: float


def key_spring(key: Key, keyboard: Keyboard, gravity: float = GRAVITY) -> KeySpring:
    """Spring that needs ``rest_force`` at the front edge to start the key moving and
    ``bottom_force`` to hold it at its stop, gravity included."""
    d = keyboard.dims
    vols = np.array([np.prod(b.half_size) for b in key.boxes])
    com_y = float(np.dot(vols, [b.center[1] for b in key.boxes]) / vols.sum())
    gravity_torque = key.mass * gravity * abs(com_y)
    stiffness = (d.bottom_force - d.rest_force) * key.length / key.max_angle
    preload = d.rest_force * key.length + gravity_torque
    damping = d.damping * (key.length / d.white_length) ** 2
    return KeySpring(stiffness=stiffness, springref=-preload / stiffness, damping=damping)


def add_keyboard(
    spec: mujoco.MjSpec,
    keyboard: Keyboard,
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0),
    yaw: float = 0.0,
    name: str = "keyboard",
) -> mujoco.MjsBody:
    """Add ``keyboard`` to ``spec`` with its frame at ``pos`` rotated by ``yaw`` (rad) about z.

    Returns the keyboard's root body. Angles in the spec must be radians.
    """
    half = yaw / 2
    root = spec.worldbody.add_body(name=name, pos=list(pos), quat=[math.cos(half), 0.0, 0.0, math.sin(half)])
    d = keyboard.dims
    for key in keyboard.keys:
        spring = key_spring(key, keyboard, gravity=-float(spec.option.gravity[2]) or GRAVITY)
        body = root.add_body(name=key_body_name(key.note), pos=list(key.hinge))
        body.add_joint(
            name=key_joint_name(key.note),
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=[1.0, 0.0, 0.0],
            range=[0.0, key.max_angle],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
            stiffness=spring.stiffness,
            springref=spring.springref,
            damping=spring.damping,
            armature=d.armature,
            solref_limit=list(STOP_SOLREF),
        )
        vols = np.array([np.prod(b.half_size) for b in key.boxes])
        for i, box in enumerate(key.boxes):
            body.add_geom(
                name=f"key_{key.note}_{i}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                pos=list(box.center),
                size=list(box.half_size),
                mass=float(key.mass * vols[i] / vols.sum()),
                rgba=list(BLACK_RGBA if key.black else WHITE_RGBA),
                contype=collision.KEY_CONTYPE,
                conaffinity=collision.KEY_CONAFFINITY,
            )
        site = np.subtract(key.site, key.hinge)
        body.add_site(
            name=key_site_name(key.note),
            pos=site.tolist(),
            size=[0.002, 0.002, 0.002],
            rgba=[0.9, 0.2, 0.2, 1.0],
            group=4,
        )
    _add_case(root, keyboard)
    add_pedal(spec, root, keyboard)
    return root


def _add_case(root: mujoco.MjsBody, keyboard: Keyboard) -> None:
    """Key bed under the keys, a back rail behind the hinges and two cheeks."""
    d = keyboard.dims
    w = keyboard.width
    bottom = -d.white_height - d.front_travel - 0.004
    top = d.black_rise + 0.02
    depth = d.white_length + 0.06
    cheek = 0.02
    boxes = {
        "case_bed": ((w / 2, depth / 2, bottom - 0.01), (w / 2 + cheek, depth / 2, 0.01)),
        "case_back": (
            (w / 2, d.white_length + 0.002 + 0.029, (bottom + top) / 2),
            (w / 2 + cheek, 0.029, (top - bottom) / 2),
        ),
        "case_left": ((-cheek / 2 - 0.001, depth / 2, (bottom + top) / 2), (cheek / 2, depth / 2, (top - bottom) / 2)),
        "case_right": (
            (w + cheek / 2 + 0.001, depth / 2, (bottom + top) / 2),
            (cheek / 2, depth / 2, (top - bottom) / 2),
        ),
    }
    for gname, (center, half) in boxes.items():
        root.add_geom(
            name=gname,
            type=mujoco.mjtGeom.mjGEOM_BOX,
            pos=list(center),
            size=list(half),
            rgba=list(CASE_RGBA),
            contype=collision.CASE_CONTYPE,
            conaffinity=collision.CASE_CONAFFINITY,
        )
