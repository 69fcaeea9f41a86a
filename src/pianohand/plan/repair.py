"""Repairs of chords that do not play as planned: another fingering, a rehearsal's measured
timing, or a hand press.

A chord whose fingers the score does not give, with no pose at all in its fingering (a span the fingering's
estimate allowed and the IK does not) takes the cheapest other fingering that has one, or —
when rehearsing — a hand press. A chord rehearsed off its press poses takes the press delays
it showed and hold references made as calibration makes them; when it did not sound
cleanly, its other fingerings are rehearsed, cheapest first, and the first clean one is
taken; when none is, and the chord stands alone in its own pose, the hand presses it. Each
repair is a new value with the adjustments that say what was done.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from pianohand.keyboard.notes import is_black, note_name
from pianohand.plan.chords import refingerings
from pianohand.plan.hand_press import HandPresser
from pianohand.plan.joints import actuators_of
from pianohand.plan.poses import PoseChooser
from pianohand.plan.rehearsal import Rehearsal, Rehearser
from pianohand.plan.types import Adjustment, Chord
from pianohand.press.hand import HandPress
from pianohand.press.model import PressModel
from pianohand.press.params import PressParams
from pianohand.press.profile import hold_reference
from pianohand.score.fingering import Spans
from pianohand.score.score import Note


@dataclass(frozen=True, eq=False)
class Repair:
    """How a chord is played after its repair: its notes (maybe refingered), pose and press
    parameters (None: the model's for these notes), the hand press if the mount presses it,
    and what was done."""

    notes: tuple[Note, ...]
    pose: np.ndarray
    params: tuple[PressParams, ...] | None
    hand_press: HandPress | None = None
    adjustments: tuple[Adjustment, ...] = ()


def _names(chord: Chord) -> str:
    return "-".join(note_name(n.pitch) for n in chord.notes)


def _fingers(notes: tuple[Note, ...]) -> str:
    return "-".join(str(n.finger) for n in notes)


class Repairs:
    """The repairs for chords of one hand."""

    def __init__(
        self, chooser: PoseChooser, rehearser: Rehearser, presser: HandPresser, model: PressModel, spans: Spans
    ):
        self.chooser = chooser
        self.rehearser = rehearser
        self.presser = presser
        self.model = model
        self.spans = spans

    def unreachable(
        self, chord: Chord, index: int, reason: str, angled: set[int], previous: np.ndarray | None, rehearse: bool
    ) -> Repair | None:
        """For a chord whose fingers the score does not give, with no pose (``reason``): its pose in the cheapest
        other fingering that has one, or else — when rehearsing and no finger is angled —
        pressed by the hand; None if neither."""
        for combo, alt in refingerings(chord.notes, self.spans, self.chooser.ik.hand.side):
            choice = self.chooser.choose({n.finger: n.pitch for n in alt}, angled, previous, {})
            if choice.found:
                text = f"{_names(chord)} at {chord.onset:.2f} s fingered {_fingers(alt)} instead of {_fingers(chord.notes)}"
                return Repair(
                    alt, choice.pose, None, adjustments=(Adjustment("refingered", index, f"{text}: {reason}"),)
                )
        if rehearse and not angled:
            pressed = self.presser.pressed(chord, previous, [], True)
            if pressed is not None:
                text = f"{_names(chord)} at {chord.onset:.2f} s pressed by the hand ({pressed.played}): {reason}"
                return Repair(
                    pressed.notes, pressed.pose, pressed.params, pressed.press, (Adjustment("hand press", index, text),)
                )
        return None

    def rehearsed(
        self,
        chord: Chord,
        index: int,
        pose: np.ndarray,
        params: list[PressParams],
        angled: set[int],
        previous: np.ndarray | None,
        ignore: list[int],
        refinger: bool,
        alone: bool,
    ) -> Repair:
        """The chord (in ``pose`` with ``params``) after rehearsing it: the press delays its
        notes showed replace the model's. When it does not sound cleanly and ``refinger``,
        its other fingerings are rehearsed, cheapest first, and the first clean one is
        taken. When none is and the chord is ``alone`` (nothing held, its own pose) and
        asks for no angled finger, the hand presses it (in another fingering only when
        ``refinger``)."""
        notes, params = chord.notes, tuple(params)
        r = self.rehearser.chord(pose, notes, params, ignore)
        done: list[Adjustment] = []
        if not r.clean and refinger and len(notes) > 1:
            for _, alt in refingerings(notes, self.spans, self.chooser.ik.hand.side):
                choice = self.chooser.choose({n.finger: n.pitch for n in alt}, angled, previous, {})
                if not choice.found:
                    continue
                alt_params = tuple(self.model.press_params(n.finger, n.velocity, black=is_black(n.pitch)) for n in alt)
                alt_r = self.rehearser.chord(choice.pose, alt, alt_params, ignore)
                if alt_r.clean:
                    done.append(
                        Adjustment(
                            "refingered",
                            index,
                            f"{_names(chord)} at {chord.onset:.2f} s fingered "
                            f"{_fingers(alt)} instead of {_fingers(notes)}: {r.faults(notes)} when "
                            "rehearsed",
                        )
                    )
                    notes, pose, params, r = alt, choice.pose, alt_params, alt_r
                    break
        if not r.clean and alone and not angled and len(notes) > 1:
            pressed = self.presser.pressed(replace(chord, notes=notes), previous, ignore, refinger)
            if pressed is not None:
                by_fingers = f"pressed by fingers {_fingers(notes)}, {r.faults(notes)}"
                text = f"{_names(chord)} at {chord.onset:.2f} s pressed by the hand ({pressed.played}): {by_fingers}"
                done.append(Adjustment("hand press", index, f"{text} when rehearsed"))
                return Repair(pressed.notes, pressed.pose, pressed.params, pressed.press, tuple(done))
        if not r.clean:
            done.append(
                Adjustment(
                    "rehearsal",
                    index,
                    f"{_names(chord)} at {chord.onset:.2f} s with fingers "
                    f"{_fingers(notes)}: {r.faults(notes)} when rehearsed alone",
                )
            )
        return Repair(notes, pose, self._measured(pose, notes, params, r), adjustments=tuple(done))

    def _measured(
        self, pose: np.ndarray, notes: tuple[Note, ...], params: tuple[PressParams, ...], r: Rehearsal
    ) -> tuple[PressParams, ...]:
        """``params`` with the press delays, velocities and hold references ``r`` measured
        (a silent note keeps its own)."""
        return tuple(
            replace(p, press_delay=d, expected_velocity=v, hold=self._hold_in(pose, n, p, at)) if v > 0 else p
            for n, p, d, v, at in zip(notes, params, r.press_delay, r.velocity, r.at_note_on)
        )

    def _hold_in(
        self, pose: np.ndarray, note: Note, params: PressParams, at_note_on: tuple[float, ...]
    ) -> tuple[float, ...]:
        """The hold reference for ``note`` pressed from ``pose``, as calibration makes it
        (where the press actuators were at the note-on, the press's hold push further along
        the press), in the convention of :class:`PressParams` (relative to the finger's own
        press pose, which the reference shifts back onto ``pose``)."""
        press = self.chooser.press(pose, note, params)
        base, own = actuators_of(press.hover), actuators_of(press.own)
        held = hold_reference(np.asarray(at_note_on), base, actuators_of(press.goal), params.hold_push)
        return tuple(float(x) for x in held - base + own)
