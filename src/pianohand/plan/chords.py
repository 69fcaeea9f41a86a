"""Chords and hand positions: a fingered score cut into the units the hand plays.

A chord is the notes whose onsets coincide. A hand position is a run of consecutive chords
that one hover pose serves: every finger keeps one key and no key has two fingers, so the
hand stays while the fingers press.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from pianohand.plan.types import Chord
from pianohand.score.fingering import Spans, chord_fingerings
from pianohand.score.score import Note, Score


@dataclass(frozen=True)
class HandPosition:
    """Chords ``first`` to ``end`` (exclusive) played from one pose, each finger over its key."""

    first: int
    end: int
    keys: dict[int, int]  # finger -> MIDI note


def chords_of(score: Score) -> list[Chord]:
    """The score's chords, in order (not yet placed)."""
    return [Chord(tuple(c), c[0].onset) for c in score.chords()]


def hand_positions(chords: list[Chord]) -> list[HandPosition]:
    """The longest runs of consecutive chords that one hand position serves."""
    runs, start, mapping = [], 0, {}
    for j, c in enumerate(chords):
        m = dict(mapping)
        ok = True
        for n in c.notes:
            if m.get(n.finger, n.pitch) != n.pitch or any(f != n.finger and k == n.pitch for f, k in m.items()):
                ok = False
                break
            m[n.finger] = n.pitch
        if ok:
            mapping = m
        else:
            runs.append(HandPosition(start, j, mapping))
            start, mapping = j, {n.finger: n.pitch for n in c.notes}
    runs.append(HandPosition(start, len(chords), mapping))
    return runs


def single_positions(chords: list[Chord]) -> list[HandPosition]:
    """Every chord in a position of its own (its own fingers over its keys)."""
    return [HandPosition(j, j + 1, {n.finger: n.pitch for n in c.notes}) for j, c in enumerate(chords)]


def refingerings(
    notes: tuple[Note, ...], spans: Spans, side: str = "right"
) -> list[tuple[tuple[int, ...], tuple[Note, ...]]]:
    """The chord's other fingerings for the ``side`` hand, cheapest first, as (fingers, its
    notes so fingered)."""
    was = tuple(n.finger for n in notes)
    return [
        (combo, tuple(replace(n, finger=f) for n, f in zip(notes, combo)))
        for combo in chord_fingerings(tuple(replace(n, finger=None) for n in notes), spans, side)
        if combo != was
    ]
