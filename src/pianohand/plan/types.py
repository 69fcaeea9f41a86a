"""The records planning passes between its stages, and the plan it returns."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, Mapping

import numpy as np

from pianohand.errors import PianohandError
from pianohand.measures import lead_in
from pianohand.motion.trajectory import JointTrajectory
from pianohand.plan.durations import ARC_SETTLE, FINGER_SETTLE, SETTLE, STROKE_SETTLE
from pianohand.plan.lazy import Rows
from pianohand.press.hand import HandPress
from pianohand.press.params import PressParams
from pianohand.score.score import Note, Skip

#: What an adjustment changed: another fingering, a hand press, a fault a rehearsal heard,
#: a velocity outside the finger's range, an arm stroke, a note released before its
#: written offset, a chord played later than written because the hand needs the time.
AdjustmentKind = Literal["refingered", "hand press", "rehearsal", "velocity", "arm", "early release", "slowed"]


class TempoError(PianohandError):
    """The passage is too fast for the hand and ``strict`` forbids slowing down."""


@dataclass(frozen=True)
class Adjustment:
    """Something the plan plays otherwise than written, and why (``message``, for a person)."""

    kind: AdjustmentKind
    chord: int  # index of the chord among the plan's chords
    message: str
    note: Note | None = None  # the note, where it concerns one

    def __str__(self) -> str:
        return self.message


@dataclass(frozen=True, eq=False)
class Chord:
    """Notes whose onsets coincide, and — once placed — how the hand plays them: its hover
    ``pose``, the earlier notes (indices) ``held`` down through it, the ``move`` into the
    pose from the chord before, and the ``hand_press`` when the mount presses every note
    at once instead of the fingers. A ``finger_move`` changes only those fingers' joints
    while the hand stays (a finger coming down over its key): it runs while other fingers
    play. A move that ``rises`` goes over the keys, lifting the fingers off their keys
    itself: it may start RISE_AFTER into their lift; one that is ``arced`` goes fast where a
    straight move would catch the keys, as the fingers' servos lag it."""

    notes: tuple[Note, ...]
    onset: float  # written, s
    pose: np.ndarray | None = None
    held: tuple[int, ...] = ()
    move: JointTrajectory | None = None
    hand_press: HandPress | None = None
    finger_move: tuple[int, ...] | None = None  # the fingers the move changes when the hand stays (None: it moves)
    rises: bool = False  # the move goes over the keys, its first leg lifting the hand straight up
    arced: bool = False  # arcs where a straight move would catch the keys: the fingers arrive ARC_SETTLE late
    stroked: bool = False  # its note strokes with the arm: the hand arrives STROKE_SETTLE before the press

    @property
    def fingers(self) -> list[int]:
        return [n.finger for n in self.notes]

    @property
    def settle(self) -> float:
        """Seconds between arriving in this chord's pose and its first press."""
        if self.finger_move is not None:
            base = FINGER_SETTLE
        else:
            base = ARC_SETTLE if self.arced else SETTLE
        return max(base, STROKE_SETTLE) if self.stroked else base

    @property
    def move_time(self) -> float:
        """Seconds the move into this chord's pose takes (0: the hand stays)."""
        return self.move.duration if self.move is not None else 0.0


@dataclass(frozen=True, eq=False)
class Requirements:
    """``t[b] - t[a] ≥ required[j]`` for the segment ``pairs[j] = (a, b)``, written
    ``written[j]`` s long; ``notes[j]``: the note whose finger the segment frees (None: the
    chord before ``b`` and the move into it); per note, the first later chord that needs its
    finger or moves the hand (None: none does), before which it must be released."""

    required: np.ndarray
    written: np.ndarray
    pairs: list[tuple[int, int]]
    need_by: list[int | None]
    notes: list[int | None]


@dataclass(frozen=True, eq=False)
class Build:
    """A piece built in one way: the chords kept (placed, with their moves), their notes
    with each note's chord index, press parameters, press delays and release delays, the
    notes skipped and the adjustments, whether chords share hand positions, how many stand
    off their press poses, each note's next chord that needs its finger (it must be
    released before), what the hand needs in time, and the fastest tempo factor."""

    chords: list[Chord]
    notes: list[Note]
    note_chord: list[int]
    params: list[PressParams]
    press_delays: np.ndarray
    release_delays: np.ndarray
    skipped: list[Skip]
    adjustments: list[Adjustment]
    hand_positions: bool
    untrained: int
    needs: Requirements
    fastest: float

    @property
    def need_by(self) -> list[int | None]:
        """Per note, the first later chord that needs its finger or moves the hand (None: none does)."""
        return self.needs.need_by


@dataclass(frozen=True)
class PlannedNote:
    """A note as it is to be played (plan time, seconds): its press starts at
    ``press_start``, it sounds at ``onset``, its finger starts lifting at ``lift_start`` and
    it ends at ``offset``."""

    note: Note  # as written (with its finger)
    onset: float
    offset: float
    press_start: float
    lift_start: float
    params: PressParams
    chord: int
    shortened: float = 0.0  # s cut from the written (scaled) duration to free the finger
    written_offset: float = float("nan")  # plan time of the written offset (NaN: a rehearsal's press)
    cut_by: str = ""  # why it was shortened: what of the chord after needs its finger or hand


@dataclass(frozen=True, eq=False)
class Plan:
    """Joint and actuator references at the control rate, and the notes they should play."""

    joint_names: tuple[str, ...]
    times: np.ndarray  # (T,)
    q: np.ndarray | Rows  # (T, nq) kinematic-model joint references (a planner's: made as read)
    ctrl: np.ndarray | Rows  # (T, nu) actuator references for the scene (a planner's: made from q as read)
    notes: tuple[PlannedNote, ...]
    skipped: tuple[Skip, ...]
    tempo_factor: float  # played length / written length (first chord to last)
    written_tempo: float  # BPM
    tempo_mode: str
    fastest_factor: float  # the smallest λ the hand allows
    planning_seconds: float = 0.0
    adjustments: tuple[Adjustment, ...] = ()
    score_name: str = ""
    hand_positions: bool = False  # chords share poses (hand positions) rather than each its own
    untrained_chords: int = 0  # chords whose fingers do not all stand in their press poses
    rehearsed: bool = False  # those chords were rehearsed
    hand_presses: Mapping[int, HandPress] = field(default_factory=dict)  # chord index -> its hand press
    pedal: tuple[tuple[float, float], ...] = ()  # (down, up) plan times of the sustain pedal
    sides: tuple[str, ...] = ("right",)  # the hands that play it: the scene's

    def side_of(self, note: Note) -> str:
        """The hand that plays ``note`` (or would have, for a note skipped): the plan's one
        hand, whatever the score labels it; of two, the hand the note was given to."""
        return self.sides[0] if len(self.sides) == 1 else (note.hand or "right")

    @property
    def played_tempo(self) -> float:
        return self.written_tempo / self.tempo_factor

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    @property
    def hand_pressed(self) -> int:
        """How many chords the hand presses."""
        return len(self.hand_presses)

    def expected(self) -> list[tuple[float, float, int, int]]:
        """(onset, offset, pitch, velocity) of every planned note."""
        return [(n.onset, n.offset, n.note.pitch, n.note.velocity) for n in self.notes]

    def written(self) -> list[tuple[float, float, int, int]]:
        """(onset, offset, pitch, velocity) of every planned note as written, in plan time:
        held to its written offset, as the plan's timeline places it."""
        return [(n.onset, n.written_offset, n.note.pitch, n.note.velocity) for n in self.notes]

    def lead_in(self) -> float:
        """How much later than written the plan plays its earliest written note (s): the one
        constant shift between the plan and the written times."""
        return lead_in([(n.note.onset, n.onset) for n in self.notes])
