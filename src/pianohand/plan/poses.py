"""Choosing a chord's hover pose.

Where the hand already stands right for the chord's fingers in their press poses (a finger
of the same hand position), it stays: the fingers' joints from their press poses on the
previous pose. Else, one finger with nothing held: its press pose (the pose its press model
learned from).
Several fingers: their press poses combined when they stand in one hand position; with the
thumb, the fingers combined and the thumb brought to its key by IK; else an IK solve with
every finger over its key, from the first finger's press pose. Fingers holding keys down
(legato): the previous pose with the new fingers in their press poses when the hand stands
right for them, else an IK solve that keeps the held fingertips where they are, or — if none
exists — the pose without them (they are then released before the move).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pianohand.ik import HandIK
from pianohand.ik.poses import PressPoses
from pianohand.plan.joints import JointMap
from pianohand.plan.memo import Memo
from pianohand.press.params import PressParams
from pianohand.score.score import Note

COMPOSITE_TOLERANCE = 0.001  # m a fingertip of a composite hand pose may miss its hover point


@dataclass(frozen=True, eq=False)
class PoseChoice:
    """A hover pose, or None and the reason there is none; and the held notes it keeps
    ({finger: note index}: empty when the pose could not keep them)."""

    pose: np.ndarray | None
    reason: str = ""
    held: dict[int, int] = field(default_factory=dict)

    @property
    def found(self) -> bool:
        return self.pose is not None


@dataclass(frozen=True, eq=False)
class Press:
    """A finger's press from a pose, moving its press joints (``joints``) from where they are
    (``hover``) as the same press moves them from the finger's press pose (``own``; the pose's
    own values where it has none): toward ``goal``."""

    joints: list[int]
    hover: np.ndarray
    own: np.ndarray
    goal: np.ndarray
    has_own: bool


class PoseChooser:
    """Hover poses for chords of one hand (the poses of unheld chords kept by their targets)."""

    def __init__(self, ik: HandIK, poses: PressPoses, joints: JointMap):
        self.ik = ik
        self.poses = poses
        self.joints = joints
        self._unheld: Memo[PoseChoice] = Memo()

    def choose(
        self, targets: dict[int, int], angled: set[int], previous: np.ndarray | None, held: dict[int, int]
    ) -> PoseChoice:
        """A pose with each finger of ``targets`` ({finger: key}) over its key, from
        ``previous``, keeping the ``held`` notes ({finger: note index}) down if it can (not
        those whose finger ``targets`` gives a new key: they are released before the move)."""
        held = {f: i for f, i in held.items() if f not in targets}
        if not held and previous is not None and not angled:
            # Where the hand already stands right for the new fingers in their press poses, it stays.
            stay = self.composite(previous, targets)
            if stay is not None and all(self.in_press_pose(stay, _at(f, k)) for f, k in targets.items()):
                return PoseChoice(stay)
        if not (held and previous is not None):
            key = (tuple(sorted(targets.items())), tuple(sorted(angled)))
            return self._unheld.get(key, lambda: self.unheld(targets, angled, previous))
        postures = {f: ("angled" if f in angled else self.poses.posture(f)) for f in targets}
        # Where the hand already stands right for the new fingers, they join the held ones.
        kept = self.composite(previous, targets) if not angled else None
        if kept is not None:
            return PoseChoice(kept, held=held)
        holds = {f: self.ik.fingertip(previous, f) for f in held}
        r = self.ik.solve(targets, holds=holds, previous=previous, postures=postures)
        if r.success:
            return PoseChoice(r.q, held=held)
        return self.unheld(targets, angled, previous)

    def unheld(self, targets: dict[int, int], angled: set[int], previous: np.ndarray | None) -> PoseChoice:
        """The pose for ``targets`` with nothing held (see the module doc), or the reason there is none."""
        postures = {f: ("angled" if f in angled else self.poses.posture(f)) for f in targets}
        first = next(iter(targets))
        own = self.poses.find(first, targets[first])
        if len(targets) == 1 and not angled:  # a pose of the chord's own (the press poses stay read-only)
            return PoseChoice(None if own.q is None else own.q.copy(), own.reason)
        start = own.q if own.q is not None else previous
        if not angled:
            composite = self.composite(start, targets)
            if composite is not None:
                return PoseChoice(composite)
            fingers = {f: k for f, k in targets.items() if f != 1}
            if 1 in targets and fingers:
                # The fingers in their shared press pose, the thumb brought to its key.
                f0 = next(iter(fingers))
                base_pose = self.poses.find(f0, fingers[f0]).q
                base = self.composite(base_pose, fingers) if base_pose is not None else None
                if base is not None:
                    r = self.ik.solve(
                        {1: targets[1]},
                        holds={f: self.ik.fingertip(base, f) for f in fingers},
                        previous=base,
                        postures={1: postures[1]},
                    )
                    if r.success:
                        return PoseChoice(r.q)
        r = self.ik.solve(targets, postures=postures, previous=start)
        return PoseChoice(r.q) if r.success else PoseChoice(None, r.reason)

    def composite(self, base: np.ndarray | None, targets: dict[int, int]) -> np.ndarray | None:
        """``base`` with every target finger's joints from its own press pose — so each
        presses as its press model learned — when that puts every fingertip within
        COMPOSITE_TOLERANCE of its hover point (the fingers stand in one hand position);
        otherwise None."""
        if base is None:
            return None
        q = base.copy()
        for f, key in targets.items():
            own = self.poses.find(f, key).q
            if own is None:
                return None
            q[self.joints.fingers[f]] = own[self.joints.fingers[f]]
        for f, key in targets.items():
            if np.linalg.norm(self.ik.fingertip(q, f) - self.ik.target(f, key).point) > COMPOSITE_TOLERANCE:
                return None
        return q

    def press(self, pose: np.ndarray, note: Note, params: PressParams) -> Press:
        """``note``'s press with ``params`` from ``pose``."""
        idx = list(self.joints.press[note.finger])
        hover = pose[idx]
        found = self.poses.find(note.finger, note.pitch).q
        own, has_own = (found[idx], True) if found is not None else (hover, False)
        return Press(idx, hover, own, hover + self.joints.press_goal(note.finger, params) - own, has_own)

    def in_press_pose(self, pose: np.ndarray, note: Note) -> bool:
        """Whether ``note``'s finger stands in ``pose`` as in its press pose (every joint but
        the mount's slides and the other fingers' the same, the fingertip within
        COMPOSITE_TOLERANCE): its press then plays as its press model learned."""
        own = self.poses.find(note.finger, note.pitch).q
        if own is None:
            return False
        same = np.ones(len(pose), bool)
        same[self.joints.mount_xy] = False
        others = [i for f, idx in self.joints.fingers.items() if f != note.finger for i in idx]
        same[others] = False
        return (
            float(np.max(np.abs(pose[same] - own[same]))) < 1e-9
            and float(np.linalg.norm(self.ik.fingertip(pose, note.finger) - self.ik.fingertip(own, note.finger)))
            < COMPOSITE_TOLERANCE
        )


def _at(finger: int, pitch: int) -> Note:
    """A note of ``pitch`` for ``finger`` (only the two matter to a pose)."""
    return Note(0.0, 1.0, pitch, 64, finger=finger)
