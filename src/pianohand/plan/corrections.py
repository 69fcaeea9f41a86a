"""Corrections a practice run makes: per note, how much louder and how much earlier to press.

A performance in simulation shows, note by note, what the plan's presses really played in
their context — a neighbour lifting, the hand arriving, a key beside one held — where the
press model, calibrated on presses alone, cannot see it. :mod:`pianohand.practice` turns
those differences into corrections, and the planner applies them: a note's press asks the
model for its velocity plus the velocity correction, and starts its press delay plus the
delay correction before its onset. Plain data, keyed by the note as written (onset in
seconds of the score, pitch), so a correction finds its note in every build of the piece.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

from pianohand.score.score import Note

#: A note's velocity correction stays within ±VELOCITY_LIMIT MIDI steps and its delay
#: correction within ±DELAY_LIMIT s: beyond them a difference is not the press's context
#: but a press that cannot play the note (its finger's range, a key it slips off).
VELOCITY_LIMIT = 40.0
DELAY_LIMIT = 0.05


def key_of(note: Note) -> tuple[float, int]:
    """The key a note's corrections are kept under: its written onset (rounded to 1 µs) and pitch."""
    return (round(note.onset, 6), note.pitch)


@dataclass(frozen=True)
class Corrections:
    """Per note (:func:`key_of`): MIDI velocity steps added to the velocity its press asks
    the model for, and seconds added to its press delay (its press starts that much earlier)."""

    velocity: Mapping[tuple[float, int], float] = field(default_factory=dict)
    delay: Mapping[tuple[float, int], float] = field(default_factory=dict)

    def velocity_of(self, note: Note) -> float:
        return float(self.velocity.get(key_of(note), 0.0))

    def delay_of(self, note: Note) -> float:
        return float(self.delay.get(key_of(note), 0.0))

    def updated(self, note: Note, velocity_error: float, onset_error: float) -> tuple[float, float]:
        """The note's corrections after a run in which it sounded ``velocity_error`` MIDI
        steps too loud and ``onset_error`` s too late, within the limits."""
        v = min(max(self.velocity_of(note) - velocity_error, -VELOCITY_LIMIT), VELOCITY_LIMIT)
        d = min(max(self.delay_of(note) + onset_error, -DELAY_LIMIT), DELAY_LIMIT)
        return v, d

    def __len__(self) -> int:
        return len(set(self.velocity) | set(self.delay))


NONE = Corrections()
