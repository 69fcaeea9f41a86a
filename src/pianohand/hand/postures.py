"""Named hand postures (joint angles in radians, names without the hand prefix).

``extended``: flat fingers that reach over the black keys; ``angled``: curved fingers whose
tips come down steeply on the white keys (thesis Fig. 3.18). ``hover`` is the default
start posture: fingers gently curved, thumb beside the index finger. ``curled`` folds a
finger into the palm; ``raised`` straightens it and lifts it 0.2 rad above the palm — both
keep a finger out of the way of the keys. For thumb presses the other fingers are raised
and the thumb angled, which makes the thumb the lowest part of the hand.
"""

from __future__ import annotations

from pianohand.errors import ConfigError
from pianohand.hand.fingers import FINGERS, Finger, parse_finger


def _finger_joints(f: Finger, j3: float, j0: float) -> dict[str, float]:
    """J0 is shared equally by J1 and J2, where the hand's coupling spring puts it."""
    c = f.code.upper()
    return {f"{c}J4": 0.0, f"{c}J3": j3, f"{c}J2": j0 / 2, f"{c}J1": j0 / 2}


# (J3, J0 = J1 + J2) of a long finger; thumb (THJ5, THJ4, THJ3, THJ2, THJ1).
FINGER_POSTURES: dict[str, tuple[float, float]] = {
    "extended": (0.15, 0.20),
    "angled": (0.65, 1.00),
    "hover": (0.45, 0.65),
    "lifted": (0.10, 0.45),
    "curled": (1.45, 2.20),
    "raised": (-0.20, 0.0),
}
THUMB_POSTURES: dict[str, tuple[float, float, float, float, float]] = {
    # THJ5 = -0.25 points THJ4's motion almost straight down (thumb presses use J4 only).
    "extended": (-0.25, 0.15, 0.0, 0.0, 0.10),
    # THJ4 = 0.55 brings the thumb tip 1 cm below the rest of the hand, ready to press.
    "angled": (-0.25, 0.55, 0.0, 0.2, 0.2),
    "hover": (-0.25, 0.25, 0.0, 0.15, 0.25),
    "lifted": (-0.25, 0.10, 0.0, 0.15, 0.25),
    "curled": (0.0, 0.0, 0.0, 0.0, 0.0),
    "raised": (-0.25, 0.10, 0.0, 0.15, 0.25),
}
POSTURES = tuple(FINGER_POSTURES)


def finger_posture(finger: "Finger | int | str", name: str) -> dict[str, float]:
    """Joint angles of one finger in a named posture."""
    f = parse_finger(finger)
    if name not in FINGER_POSTURES:
        raise ConfigError(f"unknown posture {name!r}: choose one of {', '.join(POSTURES)}")
    if f.is_thumb:
        return {f"THJ{i}": v for i, v in zip((5, 4, 3, 2, 1), THUMB_POSTURES[name])}
    joints = _finger_joints(f, *FINGER_POSTURES[name])
    if f.code == "lf":
        joints["LFJ5"] = 0.0
    return joints


def hand_posture(
    name: str = "hover", wrist: tuple[float, float] = (0.0, 0.0), fingers: dict | None = None
) -> dict[str, float]:
    """Every hand joint in a named posture; ``wrist`` gives (WRJ2, WRJ1) and ``fingers``
    puts single fingers in other postures, e.g. ``{"mf": "curled"}``."""
    q = {"WRJ2": wrist[0], "WRJ1": wrist[1]}
    for f in FINGERS:
        q.update(finger_posture(f, name))
    for f, other in (fingers or {}).items():
        q.update(finger_posture(f, other))
    return q
