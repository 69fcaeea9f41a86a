"""Per-hand finger table: fingertip sites, press joints and actuators, by finger."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco

from pianohand.hand.fingers import FINGERS, Finger, parse_finger
from pianohand.hand.shadow import FINGER_TIP, FINGER_TIP_RADIUS, THUMB_TIP, THUMB_TIP_RADIUS


@dataclass(frozen=True)
class FingerParts:
    """Names of one finger's parts in a model (prefix included)."""

    finger: Finger
    site: str  # fingertip site
    distal_body: str
    tip_radius: float
    press_joints: tuple[str, ...]  # thumb: (THJ4,); fingers: (J3, J2, J1)
    press_actuators: tuple[str, ...]  # thumb: (A_THJ4,); fingers: (A_J3, A_J0)
    joints: tuple[str, ...]  # every joint of the finger, base to tip


def finger_parts(prefix: str, finger: "Finger | int | str") -> FingerParts:
    f = parse_finger(finger)
    if f.is_thumb:
        return FingerParts(
            finger=f,
            site=f"{prefix}thtip",
            distal_body=f"{prefix}thdistal",
            tip_radius=THUMB_TIP_RADIUS,
            press_joints=(f"{prefix}THJ4",),
            press_actuators=(f"{prefix}A_THJ4",),
            joints=tuple(f"{prefix}THJ{i}" for i in (5, 4, 3, 2, 1)),
        )
    c = f.code.upper()
    joints = tuple(f"{prefix}{c}J{i}" for i in (4, 3, 2, 1))
    if c == "LF":
        joints = (f"{prefix}LFJ5",) + joints
    return FingerParts(
        finger=f,
        site=f"{prefix}{f.code}tip",
        distal_body=f"{prefix}{f.code}distal",
        tip_radius=FINGER_TIP_RADIUS,
        press_joints=(f"{prefix}{c}J3", f"{prefix}{c}J2", f"{prefix}{c}J1"),
        press_actuators=(f"{prefix}A_{c}J3", f"{prefix}A_{c}J0"),
        joints=joints,
    )


def finger_table(prefix: str) -> dict[Finger, FingerParts]:
    return {f: finger_parts(prefix, f) for f in FINGERS}


def add_fingertip_sites(spec: mujoco.MjSpec, prefix: str) -> None:
    """Add a fingertip site to each distal body (same place on every hand model)."""
    for parts in finger_table(prefix).values():
        body = spec.body(parts.distal_body)
        if body is None:
            raise KeyError(parts.distal_body)
        pos = THUMB_TIP if parts.finger.is_thumb else FINGER_TIP
        body.add_site(name=parts.site, pos=list(pos), size=[0.003, 0.003, 0.003], rgba=[0.1, 0.8, 0.3, 1.0], group=4)
