"""Scores: the notes to play (read by :mod:`~pianohand.score.load` from MIDI or PressGoals).

A :class:`Score` holds notes in seconds (onset, offset, pitch, velocity, optional finger),
the tempo map, the notes that were dropped on loading together with the reason, and the
notes played otherwise than the file gives them (a note that ends where it begins, a note
never ended: :class:`Repair`) — nothing is ever dropped or changed silently.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np

from pianohand.keyboard.notes import note_name
from pianohand.score.pedal import Intervals

#: The kinds of reason a note is skipped for.
SKIP_KINDS = (
    "outside the keyboard",
    "more notes than fingers",
    "span too wide",
    "duplicate",
    "unreachable",
    "hands collide",
    "other",
)

#: Notes whose onsets lie closer than this are one chord (s).
CHORD_TOLERANCE = 0.03

#: The shortest note played (s): a note the file ends where it begins sounds this long. It is
#: the least the planner holds any note, so its press has reached the key
#: (:data:`pianohand.plan.durations.MIN_HOLD`).
SHORTEST_NOTE = 0.03


@dataclass(frozen=True)
class Note:
    """One note: ``onset`` and ``offset`` in seconds, MIDI ``pitch`` and ``velocity``;
    ``finger`` (1-5) and ``hand`` ("left" or "right") when the score gives them."""

    onset: float
    offset: float
    pitch: int
    velocity: int
    finger: int | None = None
    angled: bool = False  # press with the finger angled (thesis Fig. 3.18) instead of extended
    hand: str | None = None

    @property
    def duration(self) -> float:
        return self.offset - self.onset


@dataclass(frozen=True)
class Skip:
    """A note that will not be played, why (for a person), and the kind of reason (for
    counting: one of SKIP_KINDS)."""

    note: Note
    reason: str
    kind: str = "other"


@dataclass(frozen=True)
class Repair:
    """A note the file gives no length (``kind`` "zero length": its note-off on its note-on's
    tick) or no end ("never ended"), and how it is played instead: ``note``, the file's note
    with the length it is played with; ``reason``, for a person."""

    note: Note
    reason: str
    kind: str


@dataclass(frozen=True)
class Score:
    """Notes sorted by (onset, pitch), with the tempo map, the sustain pedal, what loading skipped
    and the notes it repaired."""

    notes: tuple[Note, ...]
    name: str = "score"
    tempo_times: tuple[float, ...] = (0.0,)
    tempi: tuple[float, ...] = (120.0,)  # BPM from each of ``tempo_times``
    skipped: tuple[Skip, ...] = ()
    source: str = ""
    refingered: tuple[Note, ...] = ()  # notes as given whose fingers cannot play them: fingered anew
    info: dict = field(default_factory=dict)
    pedal: Intervals = ()  # (down, up) s of the sustain pedal (:mod:`~pianohand.score.pedal`)
    repaired: tuple[Repair, ...] = ()  # notes the file gives no length or no end, as they are played

    def __post_init__(self) -> None:
        notes = tuple(sorted(self.notes, key=lambda n: (n.onset, n.pitch)))
        object.__setattr__(self, "notes", notes)

    @property
    def tempo(self) -> float:
        """The written tempo at the start (BPM)."""
        return float(self.tempi[0])

    @property
    def duration(self) -> float:
        return max((n.offset for n in self.notes), default=0.0)

    def __len__(self) -> int:
        return len(self.notes)

    def chords(self, tolerance: float = CHORD_TOLERANCE) -> list[tuple[Note, ...]]:
        """Notes grouped by onset: a new group starts when an onset is more than
        ``tolerance`` after the group's first onset. Within a group, by pitch."""
        groups: list[list[Note]] = []
        for n in self.notes:
            if groups and n.onset - groups[-1][0].onset <= tolerance:
                groups[-1].append(n)
            else:
                groups.append([n])
        return [tuple(sorted(g, key=lambda n: n.pitch)) for g in groups]

    def with_notes(self, notes: Sequence[Note], skipped: Sequence[Skip] = ()) -> "Score":
        return replace(self, notes=tuple(notes), skipped=self.skipped + tuple(skipped))

    def transposed(self, semitones: int) -> "Score":
        return self.with_notes([replace(n, pitch=n.pitch + semitones) for n in self.notes])


def fit_to_range(score: Score, low: int, high: int, fit: bool = False) -> Score:
    """Skip (with a reason) notes outside ``low..high``; with ``fit``, first shift the whole
    score by the octaves that put the most notes inside."""
    if fit and score.notes:
        pitches = np.array([n.pitch for n in score.notes])
        best = max(
            range(-6, 7), key=lambda k: (int(np.sum((pitches + 12 * k >= low) & (pitches + 12 * k <= high))), -abs(k))
        )
        if best:
            score = score.transposed(12 * best)
    keep, skip = [], []
    for n in score.notes:
        if low <= n.pitch <= high:
            keep.append(n)
        else:
            name = note_name(n.pitch) if 0 <= n.pitch <= 127 else str(n.pitch)
            skip.append(
                Skip(n, f"{name} is outside the keyboard ({note_name(low)}-{note_name(high)})", "outside the keyboard")
            )
    return score.with_notes(keep, skip)
