"""Placing chords: each chord's hover pose, held notes and press parameters, in order.

Each chord of a hand position plays from the position's pose while the hand stands there,
unless a finger the position does not hold as in its press pose can play from the chord's
own pose in its press pose instead. Notes still sounding whose finger the chord does not
use stay down (legato). The loud notes the planner names, each alone in its chord with
nothing held through it, stroke with the arm (:mod:`pianohand.plan.arm`). A chord with no
pose is repaired or skipped with the reason; a chord off its press poses is rehearsed when
asked (:mod:`pianohand.plan.repair`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from pianohand.keyboard.notes import is_black, note_name
from pianohand.plan.arm import Strokes
from pianohand.plan.chords import HandPosition
from pianohand.plan.corrections import NONE, Corrections
from pianohand.plan.poses import PoseChoice, PoseChooser
from pianohand.plan.repair import Repair, Repairs
from pianohand.plan.types import Adjustment, Chord
from pianohand.press.model import PressModel
from pianohand.press.params import PressParams
from pianohand.score.score import Note, Skip


@dataclass(eq=False)
class Placement:
    """The chords kept (placed: pose, held notes, hand press; no moves yet), their notes
    in order with each note's chord index and press parameters, the notes skipped, the
    adjustments made, and how many chords stand off their press poses."""

    chords: list[Chord] = field(default_factory=list)
    notes: list[Note] = field(default_factory=list)
    note_chord: list[int] = field(default_factory=list)
    params: list[PressParams] = field(default_factory=list)
    skipped: list[Skip] = field(default_factory=list)
    adjustments: list[Adjustment] = field(default_factory=list)
    untrained: int = 0
    down: set[int] = field(default_factory=set)  # notes of the last chord, or held through it

    @property
    def previous(self) -> np.ndarray | None:
        """The pose of the last chord kept."""
        return self.chords[-1].pose if self.chords else None


class Placer:
    """Places the chords of one hand."""

    def __init__(self, chooser: PoseChooser, repairs: Repairs, model: PressModel, strokes: Strokes | None = None):
        self.chooser = chooser
        self.repairs = repairs
        self.model = model
        self.strokes = strokes  # loud notes alone in their chords stroke with the arm (None: never)

    def place(
        self,
        chords: list[Chord],
        runs: list[HandPosition],
        given: frozenset,
        rehearse: bool,
        skipped: tuple[Skip, ...],
        corrections: Corrections = NONE,
        loud: frozenset = frozenset(),
        tick: Callable[[], None] | None = None,
    ) -> Placement:
        """Every chord placed in ``runs`` of hand positions; ``given``: (onset, pitch) of the
        notes whose finger the score gives (never refingered); each finger's press asks for
        its note's velocity plus its practice correction; ``loud``: (onset, pitch) of the
        notes to stroke with the arm where a stroke plays cleanly; ``tick`` called as each
        chord is placed."""
        out = Placement(skipped=list(skipped))
        run_pose: dict[int, np.ndarray | None] = {}
        for run in runs:
            for j in range(run.first, run.end):
                self._place(j, chords[j], run, run_pose, given, rehearse, corrections, out, loud)
                if tick is not None:
                    tick()
        return out

    def params(self, note: Note, corrections: Corrections = NONE) -> PressParams:
        """The press for ``note``: the model's for its velocity plus its correction, on its
        key's colour; ``clamped`` when the written velocity lies outside the finger's range."""
        black = is_black(note.pitch)
        dv = corrections.velocity_of(note)
        p = self.model.press_params(note.finger, note.velocity + dv, black=black)
        if not dv:
            return p
        lo, hi = self.model.velocity_range(note.finger, black=black)
        return replace(p, clamped=not lo <= note.velocity <= hi)

    def _place(
        self,
        j: int,
        chord: Chord,
        run: HandPosition,
        run_pose: dict[int, np.ndarray | None],
        given: frozenset,
        rehearse: bool,
        corrections: Corrections,
        out: Placement,
        loud: frozenset = frozenset(),
    ) -> None:
        # Notes still sounding at this onset whose finger this chord does not use stay down (legato).
        held = {
            out.notes[i].finger: i
            for i in sorted(out.down)
            if out.notes[i].offset > chord.onset + 1e-9 and out.notes[i].finger not in chord.fingers
        }
        angled = {n.finger for n in chord.notes if n.angled}
        choice = self._choose(j, chord, run, run_pose, angled, out.previous, held)
        refingerable = not any((n.onset, n.pitch) in given for n in chord.notes)
        repair = None
        if not choice.found and not choice.held and len(chord.notes) > 1 and refingerable:
            repair = self.repairs.unreachable(chord, len(out.chords), choice.reason, angled, out.previous, rehearse)
        if not choice.found and repair is None:
            out.skipped += [
                Skip(n, f"{note_name(n.pitch)} with finger {n.finger}: unreachable ({choice.reason})", "unreachable")
                for n in chord.notes
            ]
            return
        held = choice.held
        if repair is None:
            repair = Repair(chord.notes, choice.pose, None)
        untrained = not all(self.chooser.in_press_pose(repair.pose, n) for n in repair.notes)
        out.untrained += untrained
        out.adjustments += repair.adjustments
        if repair.params is None:
            params = [self.params(n, corrections) for n in repair.notes]
            repair = replace(repair, params=tuple(params))
            if rehearse and untrained:
                # The chord's own pose (not a hand position's) and nothing held: the hand
                # may press it; and with no finger given, another fingering may be tried.
                alone = not held and (run_pose[run.first] is not repair.pose or run.end == run.first + 1)
                repair = self.repairs.rehearsed(
                    replace(chord, notes=repair.notes),
                    len(out.chords),
                    repair.pose,
                    params,
                    angled,
                    out.previous,
                    [out.notes[i].pitch for i in held.values()],
                    alone and refingerable,
                    alone,
                )
                out.adjustments += repair.adjustments
                repair, held = self._unheld(chord, repair, held, angled, out, corrections)
        self._keep(chord, self._stroked(repair, held, loud, corrections), held, out)

    def _stroked(self, repair: Repair, held: dict[int, int], loud: frozenset, corrections: Corrections) -> Repair:
        """``repair`` with an arm stroke when it is one of the ``loud`` notes alone, with
        nothing held through it (:mod:`pianohand.plan.arm`)."""
        if self.strokes is None or len(repair.notes) > 1 or held or repair.hand_press is not None:
            return repair
        n = repair.notes[0]
        if (n.onset, n.pitch) not in loud:
            return repair
        asked = n.velocity + corrections.velocity_of(n)
        return replace(repair, params=(self.strokes.press(repair.pose, n, repair.params[0], asked),))

    def _unheld(
        self,
        chord: Chord,
        repair: Repair,
        held: dict[int, int],
        angled: set[int],
        out: Placement,
        corrections: Corrections,
    ) -> tuple[Repair, dict[int, int]]:
        """A chord that did not sound cleanly when rehearsed with notes held through it,
        played from its fingers' own press poses and holding nothing (the held notes end
        before it), when it has such poses; else ``repair`` and ``held`` as they are."""
        if not held or not any(a.kind == "rehearsal" for a in repair.adjustments):
            return repair, held
        choice = self._own_press_pose(chord, angled, out.previous, {})
        if choice is None:
            return repair, held
        names = ", ".join(note_name(n.pitch) for n in chord.notes)
        text = (
            f"{names} at {chord.onset:.2f} s played from its press pose, the notes held through it released: "
            "it did not sound cleanly while they were held"
        )
        params = tuple(self.params(n, corrections) for n in chord.notes)
        out.untrained -= 1
        out.adjustments.append(Adjustment("rehearsal", len(out.chords), text))
        return Repair(chord.notes, choice.pose, params), {}

    def _choose(
        self,
        j: int,
        chord: Chord,
        run: HandPosition,
        run_pose: dict[int, np.ndarray | None],
        angled: set[int],
        previous: np.ndarray | None,
        held: dict[int, int],
    ) -> PoseChoice:
        """The chord's pose: its hand position's while the hand stands there, else its own."""
        own = {n.finger: n.pitch for n in chord.notes}
        if run.first not in run_pose:
            # One pose for the whole run: the hand stays, the fingers press.
            first = self.chooser.choose(run.keys, angled, previous, held)
            held = first.held
            run_pose[run.first] = first.pose
        shared = run_pose[run.first]
        if shared is not None and (previous is None or j == run.first or previous is shared):
            if not all(self.chooser.in_press_pose(shared, n) for n in chord.notes):
                # A finger the position does not stand in its press pose: the chord's own
                # pose instead, when that one does.
                mine = self._own_press_pose(chord, angled, previous, held)
                if mine is not None:
                    return mine
            return PoseChoice(shared, held=held)
        return self.chooser.choose(own, angled, previous, held)

    def _own_press_pose(
        self, chord: Chord, angled: set[int], previous: np.ndarray | None, held: dict[int, int]
    ) -> PoseChoice | None:
        """The chord's own pose when every one of its fingers stands there in its press pose,
        else None."""
        choice = self.chooser.choose({n.finger: n.pitch for n in chord.notes}, angled, previous, held)
        if choice.found and all(self.chooser.in_press_pose(choice.pose, n) for n in chord.notes):
            return choice
        return None

    def _keep(self, chord: Chord, repair: Repair, held: dict[int, int], out: Placement) -> None:
        index = len(out.chords)
        for n, p in zip(repair.notes, repair.params):
            if p.clamped:
                out.adjustments.append(
                    Adjustment(
                        "velocity",
                        index,
                        f"{note_name(n.pitch)} at {n.onset:.2f} s: velocity {n.velocity} is outside "
                        f"finger {n.finger}'s range, played at {p.velocity}",
                        n,
                    )
                )
            out.notes.append(n)
            out.note_chord.append(index)
            out.params.append(p)
        placed = replace(
            chord,
            notes=repair.notes,
            pose=repair.pose,
            held=tuple(sorted(held.values())),
            hand_press=repair.hand_press,
            stroked=any(p.arm > 0 for p in repair.params),
        )
        out.down = set(placed.held) | set(range(len(out.notes) - len(placed.notes), len(out.notes)))
        out.chords.append(placed)
