"""The poses presses start from: one per finger and key colour, slid along the keyboard.

Finger *f* presses a key of one colour from its IK hover pose over its reference key of
that colour (:data:`~pianohand.hand.fingers.REFERENCE_KEYS`; fingers extended, as the
thesis collected its presses, the thumb angled), slid by the mount so that the finger
stands over the key exactly as it stood over the reference. Every joint is then the same
relative to the key, so a press model learned on a few keys holds for all of them.
"""

from __future__ import annotations

import numpy as np

from pianohand.errors import ConfigError
from pianohand.hand.fingers import REFERENCE_KEYS, Finger, parse_finger
from pianohand.ik.solver import HandIK
from pianohand.keyboard.notes import note_name


class PressPoses:
    """Cached press-start poses of one :class:`HandIK`."""

    def __init__(self, ik: HandIK):
        self.ik = ik
        self._refs: dict[tuple[Finger, int], np.ndarray] = {}

    def style(self, finger: "Finger | int | str") -> str:
        return "angled" if parse_finger(finger).is_thumb else "extended"

    def reference(self, finger: "Finger | int | str", black: bool) -> tuple[int, np.ndarray]:
        """The finger's reference key of that colour and its hover pose there."""
        f = parse_finger(finger)
        ref = REFERENCE_KEYS[f.number][int(black)]
        if (f, ref) not in self._refs:
            # From the rest posture slid along the keyboard until the fingertip is level
            # with the key, so that the pose does not depend on where along its axis the
            # keyboard stands (presets of different ranges centre different keys).
            start = self.ik.rest.copy()
            along = self.ik.scene.keyboard_pose.rotation()[:2, 0]
            xy = [self.ik.model.jnt_qposadr[self.ik.model.joint(j).id] for j in self.ik.hand.mount_joints[:2]]
            gap = (self.ik.target(f, ref).point - self.ik.fingertip(start, f))[:2]
            start[xy] += along * float(np.dot(gap, along))
            r = self.ik.solve({f: ref}, styles={f: self.style(f)}, previous=start)
            if not r.success:
                raise ConfigError(f"cannot hover finger {f.number} over {note_name(ref)}: {r.reason}")
            self._refs[(f, ref)] = r.q
        return ref, self._refs[(f, ref)]

    def hover(self, finger: "Finger | int | str", note: int) -> np.ndarray:
        """The kinematic configuration ``finger`` presses ``note`` from."""
        ref, q = self.reference(finger, self.ik.scene.keyboard.key(note).black)
        return self.ik.slid(q, finger, ref, note)
