"""Press-ready hand positions: every finger of a position can drive its tip straight down
through its key's bed while mount, wrist and the other fingers stay.

From :meth:`HandIK.solve`'s hover pose the tips reach only 3-18 mm straight down, short of
the ~21 mm a key needs (``shared/prototypes/task-space-press``). A press-ready position is
solved in two steps: the whole hand with every skin SINK into its key (the thumb's target
THUMB_SHIFT toward the fingers, as its tip swings away from them when it presses) fixes
mount, wrist and the palm's arch; then each finger alone, every other joint held, is lifted
back to its hover point in LIFT_STEPS steps, so each keeps the room below it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pianohand.errors import ConfigError
from pianohand.hand.fingers import Finger, parse_finger
from pianohand.ik.solver import HandIK
from pianohand.keyboard.notes import note_name

SINK = 0.008  # m: every skin this far into its key in the first solve
THUMB_SHIFT = 0.004  # m: the thumb's target this far toward the fingers (the right hand's higher keys)
LIFT_STEPS = 10
LIFT_TOLERANCE = 1.5e-3  # m: a lifted tip this far from its hover point fails the position
FIXED_ARCH = ("LFJ5",)  # the little finger's palm joint stays with the palm, as in a real hand


@dataclass(frozen=True)
class Position:
    """A press-ready hand position: ``q`` (kinematic-model qpos, ``joint_names``) holds every
    finger of ``targets`` ({finger: note}) at its hover point; ``sunk`` is the first solve's
    configuration, every skin SINK into its key; ``lift_error`` (m) how far each lifted
    tip ended from its hover point."""

    targets: dict[Finger, int]
    q: np.ndarray
    sunk: np.ndarray
    joint_names: tuple[str, ...]
    lift_error: dict[Finger, float]
    offsets: dict[Finger, np.ndarray]  # m: each finger's hover point off the IK's (the thumb's THUMB_SHIFT)

    def hover(self, ik: HandIK, finger: Finger) -> np.ndarray:
        """Where ``finger``'s tip hovers in this position (world, m)."""
        return ik.target(finger, self.targets[finger]).point + self.offsets.get(finger, 0.0)

    def describe(self) -> str:
        return ", ".join(f"{f.code} {note_name(n)}" for f, n in sorted(self.targets.items(), key=lambda x: x[0].number))


def finger_joints(ik: HandIK, finger: "Finger | int | str") -> list[str]:
    """The (prefixed) joints a finger presses with: its own, the palm's arch excepted."""
    f = parse_finger(finger)
    own = set(ik.hand.finger(f).joints)
    arch = {ik.hand.prefix + j for j in FIXED_ARCH}
    return [n for n in ik.joint_names if n in own and n not in arch]


def pinned(ik: HandIK, q: np.ndarray, finger: "Finger | int | str") -> HandIK:
    """An IK of ``ik``'s hand with every joint but ``finger``'s press joints held at ``q``."""
    free = set(finger_joints(ik, finger))
    pre = len(ik.hand.prefix)
    fixed = {n[pre:]: float(v) for n, v in zip(ik.joint_names, q) if n not in free}
    return HandIK(ik.scene, ik.spec, hand=ik.scene.hands.index(ik.hand), fixed=fixed)


def press_ready(ik: HandIK, targets: dict, previous: np.ndarray | None = None) -> Position:
    """The press-ready position of ``targets`` ({finger: note}, 1-5 fingers, white or black
    keys); a ConfigError says in one line why none can be made. Compact positions are made;
    spread ones (C4 E4 G4 C5) and crossings (the thumb under) are refused as yet."""
    goals = {parse_finger(f): int(n) for f, n in targets.items()}
    toward = 1.0 if ik.hand.side == "right" else -1.0  # toward the fingers: higher keys for the right hand
    shift = {f: toward * THUMB_SHIFT * ik.target(f, n).across for f, n in goals.items() if f.is_thumb}
    sunk = ik.solve(goals, previous=previous, height=-SINK, offsets=shift or None)  # the thumb presses shifted
    if not sunk.success:
        raise ConfigError(f"no press-ready position for {_names(goals)}: {sunk.reason}")
    q = sunk.q.copy()
    errors = {}
    for f, note in goals.items():
        hover = ik.target(f, note).point + shift.get(f, 0.0)
        lifted = _lift(ik, sunk.q, f, note, hover)
        errors[f] = float(np.linalg.norm(ik.fingertip(lifted, f) - hover))
        if errors[f] > LIFT_TOLERANCE:
            raise ConfigError(
                f"no press-ready position for {_names(goals)}: finger {f.number} ({f.code}) cannot lift back to "
                f"hover over {note_name(note)} with the hand placed (it ends {errors[f] * 1e3:.1f} mm off)"
            )
        adr = [ik.joint_names.index(j) for j in finger_joints(ik, f)]
        q[adr] = lifted[adr]
    return Position(goals, q, sunk.q, ik.joint_names, errors, shift)


def _lift(ik: HandIK, q: np.ndarray, finger: Finger, note: int, hover: np.ndarray) -> np.ndarray:
    """``finger`` alone lifted from its tip in ``q`` to ``hover`` over ``note``."""
    alone = pinned(ik, q, finger)
    nominal = ik.target(finger, note).point
    start = ik.fingertip(q, finger)
    prev = q.copy()
    for a in np.linspace(0.0, 1.0, LIFT_STEPS + 1)[1:]:
        point = start + a * (hover - start)
        prev = alone.solve({finger: note}, previous=prev, offsets={finger: point - nominal}, max_iterations=200).q
    return prev


def _names(goals: dict[Finger, int]) -> str:
    return " ".join(note_name(n) for n in sorted(goals.values()))
