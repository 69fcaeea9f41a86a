"""One build of a piece: chords placed, moves between them, and what the hand needs in time."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from pianohand.errors import ConfigError
from pianohand.plan.chords import chords_of, hand_positions, single_positions
from pianohand.plan.corrections import NONE, Corrections
from pianohand.plan.moves import Mover
from pianohand.plan.placement import Placer
from pianohand.plan.schedule import recovery, release_delays
from pianohand.plan.tempo import fastest_factor, requirements
from pianohand.plan.types import Build, Chord
from pianohand.press.model import PressModel
from pianohand.progress import Advance, Progress, advance, nothing
from pianohand.score.score import Score


def hops_over(before: Chord, chord: Chord) -> bool:
    """Whether the move from ``before`` into ``chord`` hops over the keys whatever its
    distance: into or out of a hand press."""
    return chord.hand_press is not None or before.hand_press is not None


class Builder:
    """Builds pieces for one hand."""

    def __init__(self, placer: Placer, mover: Mover, model: PressModel, lift_time: float):
        self.placer = placer
        self.mover = mover
        self.model = model
        self.lift_time = lift_time
        fingers = mover.joints.fingers
        self._hand = np.ones(len(mover.joints.names), bool)  # the joints that are no finger's
        self._hand[[i for idx in fingers.values() for i in idx]] = False

    def build(
        self,
        score: Score,
        by_position: bool,
        given: frozenset,
        rehearse: bool,
        corrections: Corrections = NONE,
        loud: frozenset = frozenset(),
        progress: Progress | None = None,
    ) -> Build:
        """Every chord of the fingered ``score`` in its own pose, or — ``by_position`` — one
        pose per hand position; ``given``: the notes whose finger the score gives; each
        press with its note's practice ``corrections``; the ``loud`` notes (onset, pitch)
        stroked with the arm where a stroke plays cleanly. ``progress``: a stage
        "planning" of two steps a chord (placed, then moved into)."""
        chords = chords_of(score)
        runs = hand_positions(chords) if by_position else single_positions(chords)
        tick = advance(progress, "planning", 2 * len(chords))
        placed = self.placer.place(chords, runs, given, rehearse, score.skipped, corrections, loud, tick)
        if not placed.chords:
            skipped = placed.skipped
            raise ConfigError(f"{score.name}: no note can be played ({skipped[0].reason if skipped else 'no notes'})")
        kept = self.moves(placed.chords, tick)
        for _ in range(len(chords) - len(kept)):  # the chords skipped are not moved into
            tick()
        params = placed.params
        delays = np.array([self.model.expected_delay(p) for p in params])
        delays += [corrections.delay_of(n) for n in placed.notes]
        releases = release_delays(params)
        needs = requirements(kept, placed.notes, placed.note_chord, delays, recovery(params, releases, self.lift_time))
        return Build(
            kept,
            placed.notes,
            placed.note_chord,
            params,
            delays,
            releases,
            placed.skipped,
            placed.adjustments,
            by_position,
            placed.untrained,
            needs,
            fastest_factor(needs.required, needs.written),
        )

    def moves(self, chords: list[Chord], tick: Advance | None = None) -> list[Chord]:
        """``chords`` with the move into each pose from the one before (none where the
        pose is the same), and the fingers it moves where the hand stays; into and out of
        a hand press the hand goes over the keys. ``tick``: called at each chord."""
        out = chords[:1]
        tick = tick or nothing
        if chords:
            tick()
        for before, chord in zip(chords, chords[1:]):
            tick()
            if before.pose is chord.pose:
                out.append(chord)
                continue
            over = hops_over(before, chord)
            fingers = None if over else self.finger_move(before.pose, chord.pose)
            # An arc moves the hand: not while it stays, nor under notes held through the move.
            arcs = fingers is None and not chord.held
            move = self.mover.move(before.pose, chord.pose, over, arcs)
            rises = self.mover.rises(before.pose, chord.pose, over, arcs)
            arced = self.mover.bends(before.pose, chord.pose, over, arcs)
            out.append(replace(chord, move=move, finger_move=fingers, rises=rises, arced=arced))
        return out

    def finger_move(self, a: np.ndarray, b: np.ndarray) -> tuple[int, ...] | None:
        """The fingers whose joints differ from pose ``a`` to ``b`` when nothing else does
        (the hand stays), else None."""
        changed = np.abs(b - a) > 1e-9
        if changed[self._hand].any():
            return None
        return tuple(f for f, idx in self.mover.joints.fingers.items() if changed[idx].any())
