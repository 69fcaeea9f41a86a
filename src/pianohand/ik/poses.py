"""Press poses: the hover pose each finger presses a key from, as its press model learned.

One pose per finger and key colour, slid along the keyboard.

Finger *f* presses a key of one colour from its IK hover pose over its reference key of
that colour (the four fingers' white poses solved together, so they share the hand's
pose) (:func:`~pianohand.hand.fingers.reference_keys`; fingers extended, as the
thesis collected its presses, the thumb angled), slid by the mount so that the finger
stands over the key exactly as it stood over the reference. Every joint is then the same
relative to the key, so a press model learned on a few keys holds for all of them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pianohand.errors import ConfigError
from pianohand.hand.fingers import FINGERS, Finger, parse_finger, reference_keys
from pianohand.hand.postures import finger_posture
from pianohand.ik.solver import HandIK
from pianohand.keyboard.notes import note_name


@dataclass(frozen=True)
class PressPose:
    """A finger's press pose over a key (read-only), or None and the reason there is none."""

    q: np.ndarray | None
    reason: str = ""


class PressPoses:
    """The press poses of one :class:`HandIK`, each solved once."""

    def __init__(self, ik: HandIK):
        self.ik = ik
        self._refs: dict[tuple[Finger, int], np.ndarray] = {}
        self._found: dict[tuple[Finger, int], PressPose] = {}
        self._raised = {f: np.array(list(finger_posture(f, "raised").values())) for f in FINGERS}

    def posture(self, finger: "Finger | int | str") -> str:
        """The posture a finger presses in: the thumb angled, the fingers extended."""
        return "angled" if parse_finger(finger).is_thumb else "extended"

    def _solve(self, targets: dict[Finger, int]) -> np.ndarray:
        """IK with ``targets`` over their keys, from the rest posture slid along the
        keyboard until the fingertips are level with their keys on average — so that the
        pose does not depend on where along its axis the keyboard stands (presets of
        different ranges centre different keys)."""
        start = self.ik.rest.copy()
        along = self.ik.scene.keyboard_pose.rotation()[:2, 0]
        xy = [self.ik.model.jnt_qposadr[self.ik.model.joint(j).id] for j in self.ik.hand.mount_joints[:2]]
        gap = np.mean(
            [(self.ik.target(f, k).point - self.ik.fingertip(start, f))[:2] for f, k in targets.items()], axis=0
        )
        start[xy] += along * float(np.dot(gap, along))
        r = self.ik.solve(targets, postures={f: self.posture(f) for f in targets}, previous=start)
        if not r.success:
            keys = ", ".join(f"{f.number} on {note_name(k)}" for f, k in targets.items())
            raise ConfigError(f"cannot hover fingers {keys}: {r.reason}")
        return r.q

    def reference(self, finger: "Finger | int | str", black: bool) -> tuple[int, np.ndarray]:
        """The finger's reference key of that colour and its hover pose there.

        The four fingers share one pose over their white reference keys (solved together,
        the others then raised), so that any of them over keys of one hand position stand
        exactly as they pressed in the data; the thumb, and every black reference, is
        solved alone."""
        f = parse_finger(finger)
        refs = reference_keys(self.ik.hand.side)
        ref = refs[f.number][int(black)]
        if (f, ref) not in self._refs:
            if black or f.is_thumb:
                self._refs[(f, ref)] = self._solve({f: ref})
            else:
                fingers = [g for g in FINGERS if not g.is_thumb]
                shared = self._solve({g: refs[g.number][0] for g in fingers})
                for g in fingers:
                    q = shared.copy()
                    for other in fingers:
                        if other != g:
                            q[self._joints(other)] = self._raised[other]
                    self._refs[(g, refs[g.number][0])] = q
        return ref, self._refs[(f, ref)]

    def _joints(self, f: Finger) -> list[int]:
        return [
            self.ik.model.jnt_qposadr[self.ik.model.joint(self.ik.hand.prefix + j).id]
            for j in finger_posture(f, "raised")
        ]

    def pose(self, finger: "Finger | int | str", note: int) -> np.ndarray:
        """The kinematic configuration ``finger`` presses ``note`` from (a ConfigError if the
        mount cannot put it there)."""
        ref, q = self.reference(finger, self.ik.scene.keyboard.key(note).black)
        return self.ik.slid(q, finger, ref, note)

    def find(self, finger: "Finger | int | str", note: int) -> PressPose:
        """:meth:`pose` as a result (read-only, solved once), or the reason there is none."""
        key = (parse_finger(finger), int(note))
        if key not in self._found:
            try:
                q = self.pose(finger, note)
            except ConfigError as exc:
                self._found[key] = PressPose(None, str(exc))
            else:
                q.setflags(write=False)
                self._found[key] = PressPose(q)
        return self._found[key]
