"""Sampling the joint reference: poses, moves and presses at the control rate.

The hand holds each chord's pose and moves into the next one so that the move ends SETTLE
(FINGER_SETTLE where only fingers move) before that chord's first press. Presses go on
top, as offsets from the pose: a hand press lowers the mount and flexes the fingers a
little (:mod:`pianohand.press.hand`); a finger
press follows its press profile (:mod:`pianohand.press.profile`), moving its joints as it
did from its own press pose, and a loud one strokes with the arm too
(:mod:`pianohand.press.arm`). A finger spread sideways in another pose sweeps its tip along
the keyboard as it flexes; its abduction (J4) then follows the press, so that the tip moves
along the keyboard as far as from its own press pose. Every sample is touched a bounded
number of times, so the cost grows with the piece's length.
"""

from __future__ import annotations

import math

import numpy as np

from pianohand.ik import HandIK
from pianohand.ik.poses import PressPoses
from pianohand.plan.durations import TAIL
from pianohand.plan.grid import sample_times
from pianohand.plan.joints import JointMap, joints_of
from pianohand.plan.lazy import Made
from pianohand.plan.poses import PoseChooser
from pianohand.plan.types import Chord, PlannedNote
from pianohand.press import hand
from pianohand.press.arm import Stroke, fastest
from pianohand.press.params import PressParams
from pianohand.press.profile import PressTimes
from pianohand.scene import Scene
from pianohand.score.score import Note


def moves(chords: list[Chord], planned: list[PlannedNote]) -> list[tuple[int, float, float]]:
    """(chord, begin, end) of each move: it ends SETTLE (FINGER_SETTLE for a finger move)
    before its chord's first press."""
    starts: dict[int, float] = {}
    for p in planned:
        starts[p.chord] = min(starts.get(p.chord, math.inf), p.press_start)
    out = []
    for k in range(1, len(chords)):
        if chords[k].move is not None:
            end = starts[k] - chords[k].settle
            out.append((k, end - chords[k].move.duration, end))
    return out


def poses_and_moves(chords: list[Chord], planned: list[PlannedNote], times: np.ndarray) -> np.ndarray:
    """Each pose held, and the move into it (:func:`moves`); where a later move begins
    before an earlier one is done, the later one."""
    return _Moves(chords, planned, times).rows(0, times.size)


class _Moves:
    """:func:`poses_and_moves` at ``times``, row ``lo`` to ``hi`` at a time."""

    def __init__(self, chords: list[Chord], planned: list[PlannedNote], times: np.ndarray):
        self.chords, self.times = chords, times
        spans = moves(chords, planned)
        self.moving = [k for k, _, _ in spans]
        self.begins = np.array([b for _, b, _ in spans], dtype=float)
        self.first = np.searchsorted(times, self.begins)
        self.arrive = np.searchsorted(times, np.array([e for _, _, e in spans], dtype=float))
        # Each sample follows the last move begun by then: a move's samples run until a later one begins.
        self.until = np.minimum.accumulate(np.append(self.first, times.size)[::-1])[::-1][1:]

    def rows(self, lo: int, hi: int) -> np.ndarray:
        q = np.tile(self.chords[0].pose, (hi - lo, 1))
        for j in np.flatnonzero((self.first < hi) & (self.until > lo) & (self.first < self.until)):
            k, a, b, begin = self.moving[j], int(self.first[j]), int(self.until[j]), self.begins[j]
            cut = min(int(self.arrive[j]), b)
            if cut > max(a, lo):
                r0, r1 = max(a, lo), min(cut, hi)
                q[r0 - lo : r1 - lo] = self.chords[k].move.sample(self.times[r0:r1] - begin).positions
            q[max(cut, lo) - lo : max(min(b, hi) - lo, 0)] = self.chords[k].pose
        return q


def _hand_times(mine: list[PlannedNote]) -> tuple[float, float]:
    """When a hand press of these notes starts, and when it lifts: with its first note."""
    return min(p.press_start for p in mine), min(p.lift_start for p in mine)


class Reference:
    """Samples the joint reference of planned chords for one hand."""

    def __init__(
        self,
        scene: Scene,
        ik: HandIK,
        chooser: PoseChooser,
        lift_time: float,
        control_rate: float,
        dense: bool = False,
    ):
        self.scene = scene
        self.ik = ik
        self.chooser = chooser
        self.poses: PressPoses = chooser.poses
        self.joints: JointMap = chooser.joints
        self.lift_time = lift_time
        self.control_rate = control_rate
        self.dense = dense  # sample every control period, still stretches too
        self.peak = scene.hand.mount.axis("z").peak

    def stroke(self, params: PressParams) -> Stroke | None:
        """The arm stroke of a press (None: the finger alone)."""
        return Stroke.quickest(params.arm, *self.peak) if params.arm > 0 else None

    def sample(self, chords: list[Chord], planned: list[PlannedNote]) -> tuple[np.ndarray, np.ndarray]:
        """Sample times (from 0 to TAIL after the last lift; see :mod:`~pianohand.plan.grid`)
        and joint references (T, nq)."""
        times, q = self.lazy(chords, planned)
        return times, np.asarray(q)

    def lazy(self, chords: list[Chord], planned: list[PlannedNote]) -> tuple[np.ndarray, Made]:
        """:meth:`sample`'s times, and its joint references made as they are read
        (:mod:`~pianohand.plan.lazy`): each press prepared once, and added to each block
        of rows it reaches, in the order :meth:`sample` adds them, after the poses and
        moves — hand presses first, by chord, then finger presses, by note."""
        end = max(p.offset for p in planned) + self.lift_time + TAIL
        by_chord: dict[int, list[PlannedNote]] = {}
        for p in planned:
            by_chord.setdefault(p.chord, []).append(p)
        times = sample_times(self._busy(chords, planned, by_chord), end, self.control_rate, self.dense)
        presses = [  # the mount presses: every note of the chord at once
            self._hand_press(c.hand_press, by_chord[k], times) for k, c in enumerate(chords) if c.hand_press is not None
        ]
        presses += [
            self._finger_press(p, chords[p.chord].pose, times) for p in planned if chords[p.chord].hand_press is None
        ]
        base = _Moves(chords, planned, times)
        first = np.array([a for a, _, _ in presses], dtype=int)
        last = np.array([b for _, b, _ in presses], dtype=int)

        def rows(lo: int, hi: int) -> np.ndarray:
            q, t = base.rows(lo, hi), times[lo:hi]
            for j in np.flatnonzero((first < hi) & (last > lo)):
                presses[j][2](t, q)
            return q

        return times, Made((times.size, len(self.joints.names)), rows)

    def _busy(
        self, chords: list[Chord], planned: list[PlannedNote], by_chord: dict[int, list[PlannedNote]]
    ) -> list[tuple[float, float]]:
        """The spans in which the reference changes: moves, presses and lifts."""
        spans = [(begin, end) for _, begin, end in moves(chords, planned)]
        for k, c in enumerate(chords):
            if c.hand_press is not None:
                spans += hand.busy(c.hand_press, *_hand_times(by_chord[k]))
        for p in planned:
            if chords[p.chord].hand_press is None:
                spans += self._press_times(p).busy()
                stroke = self.stroke(p.params)
                if stroke is not None:
                    spans.append(stroke.busy(fastest(p.press_start, p.params)))
        return spans

    def _press_times(self, p: PlannedNote) -> PressTimes:
        return PressTimes.for_note(p.press_start, p.params.time_from_start, p.onset, p.lift_start, self.lift_time)

    def _hand_press(self, press: hand.HandPress, mine: list[PlannedNote], times: np.ndarray) -> tuple:
        """The mount's descent, hold and lift, and each finger holding its key down,
        flexing as its own press does (zero outside the press, so only its samples change):
        (first row, end row, add(t, q) to the rows of q at times t)."""
        start, lift_start = _hand_times(mine)
        fingers = []
        for p in mine:
            idx = self.joints.press[p.note.finger]
            own = self.poses.find(p.note.finger, p.note.pitch).q
            if own is not None:
                fingers.append((idx[0], np.sign(self.joints.press_goal(p.note.finger, p.params)[0] - own[idx[0]])))

        def window(t: np.ndarray) -> slice:
            return slice(
                int(np.searchsorted(t, min(start, lift_start))),
                int(np.searchsorted(t, lift_start + press.lift_time, side="right")) + 1,
            )

        def add(t: np.ndarray, q: np.ndarray) -> None:
            rows = window(t)
            t = t[rows]
            q[rows, self.joints.mount_z] -= hand.descent(t, press, start, lift_start)
            hold = hand.FLEX * hand.holding(t, press, start, lift_start)
            for col, sign in fingers:
                q[rows, col] += sign * hold

        whole = window(times)
        return whole.start, whole.stop, add

    def _finger_press(self, p: PlannedNote, pose: np.ndarray, times: np.ndarray) -> tuple:
        """One finger's press on top of ``pose``, moving its joints as from its own press pose:
        (first row, end row, add(t, q) to the rows of q at times t)."""
        f = p.note.finger
        press = self.chooser.press(pose, p.note, p.params)
        idx, base, own, goal = press.joints, press.hover, press.own, press.goal
        timing = self._press_times(p)
        reached = timing.reached
        frozen = base + reached * (goal - base)
        held = base + joints_of(p.params.hold) - own if p.params.hold else frozen
        if press.has_own and f != 1 and not self.chooser.in_press_pose(pose, p.note):
            sweep = self.sweep(pose, p.note, idx, frozen, own + reached * (self.joints.press_goal(f, p.params) - own))
            j4 = pose[self.joints.abduction[f]]
            idx = idx + [self.joints.abduction[f]]
            base, goal = np.append(base, j4), np.append(goal, j4 + sweep / max(reached, 1e-6))
            frozen, held = np.append(frozen, j4 + sweep), np.append(held, j4 + sweep)
        stroke = self.stroke(p.params)
        peak = fastest(p.press_start, p.params) if stroke is not None else 0.0

        def add(t: np.ndarray, q: np.ndarray) -> None:
            for rows, offsets in timing.segments(t, base, goal, frozen, held):
                q[rows, idx] += offsets
            if stroke is not None:
                lo, hi = np.searchsorted(t, stroke.busy(peak), side="right")
                q[lo:hi, self.joints.mount_z] += stroke.offsets(t[lo:hi], peak)

        ends = list(timing.busy()[0] + timing.busy()[1])
        rows = [
            *np.searchsorted(times, ends),
            *(np.searchsorted(times, stroke.busy(peak), side="right") if stroke else ()),
        ]
        return min(rows), max(rows) + 1, add

    def sweep(self, pose: np.ndarray, note: Note, idx: list[int], frozen: np.ndarray, own_frozen: np.ndarray) -> float:
        """The change of ``note``'s finger abduction (J4) that makes its tip, pressed from
        ``pose`` to its note-on (press joints at ``frozen``), as far along the keyboard
        from where it hovered as the same press moves it from its own press pose (press
        joints at ``own_frozen``); within the joint's range."""
        along = self.scene.keyboard_pose.rotation()[:, 0]
        f, j = note.finger, self.joints.abduction[note.finger]

        def side(q: np.ndarray) -> float:
            return float(self.ik.fingertip(q, f) @ along)

        own_pose = self.poses.find(f, note.pitch).q
        pressed_own = own_pose.copy()
        pressed_own[idx] = own_frozen
        want = side(pressed_own) - side(own_pose)
        q = pose.copy()
        q[idx] = frozen
        start = side(pose)
        lo, hi = self.joints.abduction_range[note.finger]
        for _ in range(3):  # Newton steps on the tip's sideways offset
            off = side(q) - start - want
            dq = q.copy()
            dq[j] += 1e-4
            slope = (side(dq) - start - want - off) / 1e-4
            if abs(slope) < 1e-6:
                break
            q[j] = min(max(q[j] - off / slope, lo), hi)
        return float(q[j] - pose[j])
