"""Arm strokes: loud notes played with the mount's fall added to the finger's stroke.

A stroke needs the hand to itself, and time: the planner first plays the piece by the
fingers alone and names the notes (:meth:`Strokes.loud`) written at least LOUDER louder
than their finger's loudest press, alone in their chords with nothing held through them,
around which a stroke would find the hand free (below, with the highest stroke, its press
EARLIER and the move into it ending STROKE_SETTLE before the press); it then places those
notes again with strokes
(:mod:`pianohand.plan.placement`). The stroke's height is found in rehearsal, the note
pressed alone from its pose with the stroke: the highest of HEIGHTS that plays cleanly
when even that plays no louder than asked (the written velocity and the practice's
correction), else the height interpolated between the finger alone and it for the velocity
asked. Its fall is fastest CONTACT before the finger alone would sound the note, and never
so early that the rise would start before the press. A stroke plays cleanly when its
rehearsal sounded the note once and no other key, the key stayed down (a key struck too
hard bounces off its stop and the finger lets it go), it played at least GAIN louder than
the finger alone, and — rehearsed once more, held and lifted — its key came up within
RELEASE_SLACK of the finger alone's release delay. The stroke's press delay is the note's.

Once the notes have their times, a stroke is kept only where it has the hand to itself
(:meth:`Strokes.keep`): within MARGIN of it no other note of the hand presses, sounds or
lifts, the hand does not move from STROKE_SETTLE before it (rehearsed, it stood still; its
chord's move into it ends that early), and the note is held until the stroke is over; its finger presses again no sooner than
STROKE_CLEAR after its note-off. Elsewhere the finger plays alone, its press
starting as late as the finger alone needs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from pianohand.keyboard.notes import is_black, note_name
from pianohand.plan.durations import MIN_HOLD, STROKE_SETTLE
from pianohand.plan.reference import moves
from pianohand.plan.rehearsal import HAND_HOLD, Rehearser
from pianohand.plan.schedule import recovery, release_delays
from pianohand.plan.types import Adjustment, Chord, PlannedNote
from pianohand.press.arm import BACK, CONTACT, HEIGHTS, Stroke, fastest
from pianohand.press.params import PressParams
from pianohand.score.score import Note

MARGIN = 0.01  # s a stroke keeps free of the hand's other presses and moves, on either side
RELEASE_SLACK = 0.02  # s a stroked key may come up later after its lift than the finger alone's
GAIN = 3  # velocity steps a stroke must add over the finger alone to be used
#: Velocity steps above its finger's loudest press a note must be written to be stroked:
#: nearer, a stroke wins little and its rehearsals cost planning time (on the 500-note
#: benchmark, velocities 30-90, 3 steps rehearsed strokes for 3.6 ms per note and kept one).
LOUDER = 10
EARLIER = 0.03  # s a stroke's press may start before the finger alone's (measured 15-25 ms)
#: s from a stroked note's note-off to its finger's next press: in a performance a stroked
#: D4 (velocity 110) came up 154 ms late, the finger's next press 209 ms after the note-off
#: found it still on its key, slid off the key's front and jammed there, holding the key
#: down for 6.5 s.
STROKE_CLEAR = 0.3


@dataclass(frozen=True)
class Stroked:
    """A note's press with its arm stroke, as rehearsed (``arm`` set, the velocity and press
    delay it played), and the press of the finger alone."""

    params: PressParams
    alone: PressParams


class Strokes:
    """Arm strokes for the loud notes of one hand (rehearsals kept: a piece repeats its notes)."""

    def __init__(self, rehearser: Rehearser, lift_time: float):
        self.rehearser = rehearser
        self.lift_time = lift_time
        self._alone: dict[PressParams, PressParams] = {}  # stroked press -> the finger's alone

    def press(self, pose: np.ndarray, note: Note, params: PressParams, asked: float) -> PressParams:
        """``note``'s press from ``pose``: with the stroke that plays nearest ``asked`` when
        one adds GAIN cleanly, else ``params`` (the finger alone)."""
        stroked = self.stroked(pose, note, params, asked)
        if stroked is None:
            return params
        self._alone[stroked.params] = params
        return stroked.params

    def stroked(self, pose: np.ndarray, note: Note, params: PressParams, asked: float) -> Stroked | None:
        """``note``'s press (``params``: the finger alone) with the stroke that plays nearest
        ``asked`` (see the module doc), or None when no stroke adds GAIN cleanly."""
        alone = params.expected_velocity or params.velocity
        for height in reversed(HEIGHTS):  # the highest that plays cleanly
            top = self._rehearsed(pose, note, params, height, alone)
            if top is not None and self._released(pose, note, top):
                break
        else:
            return None
        if top.params.expected_velocity <= asked or height == HEIGHTS[0]:
            return top
        guess = height * (asked - alone) / max(top.params.expected_velocity - alone, 1)
        mid = self._rehearsed(pose, note, params, float(np.clip(guess, HEIGHTS[0], height)), alone)
        if mid is None or abs(top.params.expected_velocity - asked) <= abs(mid.params.expected_velocity - asked):
            return top
        return mid if self._released(pose, note, mid) else top

    def _released(self, pose: np.ndarray, note: Note, stroked: Stroked) -> bool:
        """Whether the stroked key, held HAND_HOLD and lifted, comes up within RELEASE_SLACK
        of the finger alone's release delay after such a hold (a finger a stroke wedged
        against its key holds it down)."""
        alone = stroked.alone.release_delay_after(HAND_HOLD)
        alone = alone if math.isfinite(alone) else float(release_delays([stroked.alone])[0])
        return self.rehearser.release(pose, note, stroked.params) <= alone + RELEASE_SLACK  # False for NaN

    def _rehearsed(
        self, pose: np.ndarray, note: Note, params: PressParams, height: float, alone: int
    ) -> Stroked | None:
        stroke = Stroke.quickest(height, *self.rehearser.reference.peak)
        at = max(self.rehearser.model.expected_delay(params) - CONTACT, stroke.before)
        timed = replace(params, arm=height, arm_at=at)
        r = self.rehearser.chord(pose, [note], [timed])
        if r.strays or r.doubled or r.released or r.velocity[0] < alone + GAIN:
            return None
        return Stroked(replace(timed, expected_velocity=r.velocity[0], press_delay=r.press_delay[0]), params)

    def loud(self, chords: list[Chord], planned: list[PlannedNote]) -> frozenset:
        """(onset, pitch) of the notes of ``planned`` (played by the fingers alone) worth a
        stroke: written LOUDER louder than their finger's loudest press, alone in their
        chords with nothing held, and the hand free around them for the highest stroke."""
        free = _Free(planned, chords, self.lift_time)
        stroke = Stroke.quickest(HEIGHTS[-1], *self.rehearser.reference.peak)
        sizes = np.bincount([p.chord for p in planned], minlength=len(chords))
        out = set()
        for i, p in enumerate(planned):
            c, n = chords[p.chord], p.note
            if sizes[p.chord] > 1 or c.held or c.hand_press is not None:
                continue
            top = self.rehearser.model.velocity_range(n.finger, black=is_black(n.pitch))[1]
            start = p.press_start - EARLIER
            peak = max(p.onset - CONTACT, start + stroke.before)
            landed = peak + 0.5 * stroke.fall
            if n.velocity >= top + LOUDER and p.lift_start >= landed + BACK and free.earlier(i, p.chord, start, landed):
                out.add((n.onset, n.pitch))
        return frozenset(out)

    def keep(
        self, chords: list[Chord], planned: list[PlannedNote], adjustments: Sequence[Adjustment] = ()
    ) -> tuple[list[PlannedNote], list[Adjustment]]:
        """``planned`` with the strokes that have the hand to themselves (see the module
        doc), the others played by the finger alone; and ``adjustments`` with an ``arm``
        one for each stroke kept instead of its note's clamped ``velocity``."""
        free = _Free(planned, chords, self.lift_time)
        out, done = list(planned), []
        for i, p in enumerate(planned):
            if p.params.arm <= 0:
                continue
            stroke = self.rehearser.reference.stroke(p.params)
            peak = fastest(p.press_start, p.params)
            end, landed = stroke.busy(peak)[1], peak + 0.5 * stroke.fall
            alone = self._alone[p.params]
            if p.lift_start >= end and free.around(i, p.press_start, landed) and free.clear(i, p.offset):
                done.append(_adjustment(p, alone))
            else:
                out[i] = replace(p, params=alone, press_start=p.onset - self.rehearser.model.expected_delay(alone))
        loud = {(a.note.onset, a.note.pitch) for a in done}
        kept = [a for a in adjustments if not (a.kind == "velocity" and (a.note.onset, a.note.pitch) in loud)]
        return out, kept + done


class _Free:
    """Whether a span of time has the hand to itself: no other note's press, hold or lift
    and no move in it."""

    def __init__(self, planned: list[PlannedNote], chords: list[Chord], lift_time: float):
        self.notes = _Spans([(p.press_start, p.lift_start + lift_time) for p in planned])
        self.planned = planned
        starts: dict[int, list[float]] = {}
        for p in planned:
            starts.setdefault(p.note.finger, []).append(p.press_start)
        self.presses = {f: np.sort(s) for f, s in starts.items()}  # finger -> its presses' starts
        # The least each note holds the hand: it sounds MIN_HOLD, lifts and recovers (a
        # later chord's move may release it that early).
        params = [p.params for p in planned]
        back = recovery(params, release_delays(params), lift_time)
        self.least = _Spans([(p.press_start, p.onset + MIN_HOLD + r) for p, r in zip(planned, back)])
        spans = moves(chords, planned)
        self.moves = _Spans([(begin, end) for _, begin, end in spans])
        self.into = {k: (j, end - begin) for j, (k, begin, end) in enumerate(spans)}  # chord -> move, its duration

    def around(self, i: int, start: float, end: float) -> bool:
        """Whether no note but the ``i``-th lies within MARGIN of ``start``-``end``, and no
        move from STROKE_SETTLE before ``start`` to MARGIN after ``end``."""
        hi = end + MARGIN
        return not self.notes.overlaps(start - MARGIN, hi, skip=i) and not self.moves.overlaps(
            start - STROKE_SETTLE, hi
        )

    def clear(self, i: int, offset: float) -> bool:
        """Whether the ``i``-th note's finger presses again no sooner than STROKE_CLEAR
        after its ``offset``."""
        starts = self.presses[self.planned[i].note.finger]
        later = starts[starts > self.planned[i].press_start + 1e-9]
        return not (later.size and later[0] < offset + STROKE_CLEAR)

    def earlier(self, i: int, chord: int, start: float, end: float) -> bool:
        """:meth:`around`, with the move into ``chord`` (if any) made to end STROKE_SETTLE
        before ``start`` and the notes before released as early as they may be: no other
        note within MARGIN of it then, nor any other move."""
        j, duration = self.into.get(chord, (-1, 0.0))
        begin = start - STROKE_SETTLE - duration
        hi = end + MARGIN
        return not self.least.overlaps(min(begin, start) - MARGIN, hi, skip=i) and not self.moves.overlaps(
            begin, hi, skip=j
        )


class _Spans:
    """Spans sorted by their starts, with the running latest end."""

    def __init__(self, spans: list[tuple[float, float]]):
        self.order = np.argsort([a for a, _ in spans], kind="stable")
        self.starts = np.array([spans[k][0] for k in self.order], dtype=float)
        self.ends = np.array([spans[k][1] for k in self.order], dtype=float)
        self.latest = np.maximum.accumulate(self.ends) if spans else self.ends

    def overlaps(self, lo: float, hi: float, skip: int = -1) -> bool:
        """Whether a span other than the ``skip``-th (in the given order) meets ``lo``-``hi``
        (the first span whose running end passes ``lo`` meets it, so the look stops there
        unless that one is skipped)."""
        n = int(np.searchsorted(self.starts, hi))  # spans starting before hi
        first = int(np.searchsorted(self.latest[:n], lo, side="right"))
        return any(self.order[k] != skip and self.ends[k] > lo + 1e-9 for k in range(first, n))


def _adjustment(p: PlannedNote, alone: PressParams) -> Adjustment:
    params = p.params
    return Adjustment(
        "arm",
        p.chord,
        f"{note_name(p.note.pitch)} at {p.note.onset:.2f} s: velocity {p.note.velocity} played with the arm "
        f"(the mount rising {params.arm * 1e3:.0f} mm and falling with the finger): {params.expected_velocity} "
        f"when rehearsed, finger {p.note.finger} alone {alone.expected_velocity or alone.velocity}",
        p.note,
    )
