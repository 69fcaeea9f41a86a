"""Two hands in one timeline: each hand's notes planned by a :class:`~pianohand.plan.Planner`
of its own, their chords paced together, their references merged into one.

Which hand plays which note: the score's hands where it gives them, else
:func:`pianohand.score.hands.split`; a hand plays its innermost note with the thumb where
the other comes near (:func:`~pianohand.score.hands.thumbs_inward`). Both hands' chords are
paced on one timeline (:func:`~pianohand.plan.tempo.paced` over the chords of both in
written order, every requirement of either hand kept): where one hand needs time, the other
waits with it, so the hands stay together. The carriages share one rail: where the merged
reference brings the hands' geometry nearer than HAND_CLEARANCE
(:mod:`pianohand.plan.separation`), the note there is handed to the other hand where it can
hold it, else skipped, and the piece planned again (COLLISION_ROUNDS at most; where handing
over does not part the hands, planned again skipping instead); a plan that still collides
is refused (:class:`~pianohand.plan.separation.HandsCollide`).
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from pianohand.errors import ConfigError
from pianohand.plan.corrections import NONE, Corrections
from pianohand.plan.durations import CONTROL_RATE
from pianohand.plan.joints import ActuatorMap
from pianohand.plan.lazy import Columns, Resampled
from pianohand.plan.planner import Planner, Staged
from pianohand.plan.schedule import lead_in
from pianohand.plan.separation import Handoff, HandsCollide, conflicts, culprits, describe
from pianohand.plan.tempo import Pacing, Timeline, earliest, paced, tempo_factor
from pianohand.plan.types import Adjustment, Plan, TempoError
from pianohand.press.model import PressModel
from pianohand.progress import Progress, labelled
from pianohand.scene import Scene
from pianohand.score.fingering import Spans
from pianohand.score.hands import split, thumbs_inward
from pianohand.score.score import Score, Skip

COLLISION_ROUNDS = 25  # plans made at most, each giving up the notes where the last one collided


class TwoHandPlanner:
    """Plans performances for a scene with a left and a right hand (see the module doc).
    The press model serves both hands: the left hand is the right one's mirror image."""

    def __init__(
        self,
        scene: Scene,
        press_model: PressModel | None = None,
        spans: Spans | None = None,
        control_rate: float = CONTROL_RATE,
        rehearse: bool | None = None,
        dense: bool = False,
    ):
        if sorted(h.side for h in scene.hands) != ["left", "right"]:
            raise ConfigError("a two-hand planner needs a scene with a left and a right hand (side='both')")
        self.scene = scene
        self.planners = {
            side: Planner(scene.focus(side), press_model, spans, control_rate, rehearse, dense)
            for side in ("right", "left")
        }
        self.spans = self.planners["right"].spans
        self.joint_names = tuple(n for p in self.planners.values() for n in p.ik.joint_names)
        self._given_up: dict[tuple, tuple[dict, bool]] = {}
        self.actuators = ActuatorMap.of(scene, self.joint_names)
        self.pedalling = self.planners["right"].pedalling  # one pedal, one scene

    def parts(self, score: Score, given_up: dict | None = None) -> tuple[dict[str, Score], list[Skip]]:
        """Each hand's notes (hands given or split, then as ``given_up`` says where the hands
        would collide: {(onset, pitch): :class:`Handoff`}; the thumbs inward where the hands
        come near), and the notes skipped where they would collide."""
        given_up = given_up or {}
        notes, skipped = [], []
        for n in split(score, self.spans).notes:
            g = given_up.get((n.onset, n.pitch))
            if g is None:
                notes.append(n)
            elif g.to is not None:
                notes.append(replace(n, hand=g.to, finger=None))
            else:
                skipped.append(Skip(n, g.why, "hands collide"))
        score = thumbs_inward(score.with_notes(notes))
        parts = {}
        for side in ("right", "left"):
            mine = [n for n in score.notes if n.hand == side]
            if mine:
                parts[side] = score.with_notes(mine)
        if not parts:
            raise ConfigError(f"{score.name} has no notes left to play: the hands would collide on every one")
        return parts, skipped

    def plan(
        self,
        score: Score,
        tempo: "str | float" = "score",
        strict: bool = False,
        scaling: bool = True,
        uniform: bool = False,
        corrections: Corrections = NONE,
        progress: Progress | None = None,
    ) -> Plan:
        """The plan for both hands (the arguments as :meth:`Planner.plan`'s; each hand's
        builds told on ``progress`` as "planning (right hand)", "planning (left hand)")."""
        t0 = time.perf_counter()
        if not score.notes:
            raise ConfigError(f"{score.name} has no notes to play")
        score = split(score, self.spans)  # once: the rounds below only hand notes over or skip them
        options = (tempo, strict, scaling, uniform, corrections, progress)
        # What became of the notes where the hands collided, kept for the next plan of the
        # same notes (practice plans a piece again with its corrections), and tried first:
        # then handed over to the other hand where it can hold them, or skipped.
        known = self._given_up.get(score.notes)
        failed: HandsCollide | None = None
        for given_up, handoff in ([known] if known else []) + [({}, True), ({}, False)]:
            given_up = dict(given_up)
            try:
                plan = self._apart(score, options, given_up, handoff, t0)
            except HandsCollide as exc:
                failed = exc
                continue
            self._given_up[score.notes] = (given_up, handoff)
            return self.pedalling.apply(plan, score)
        assert failed is not None
        raise failed

    def _apart(self, score: Score, options: tuple, given_up: dict, handoff: bool, t0: float) -> Plan:
        """The plan of ``score`` (``options``: tempo, strict, scaling, uniform,
        corrections, progress) with the hands kept apart: planned again, up to COLLISION_ROUNDS times,
        each time giving up (``handoff``: handing over, where it can) the notes where the
        last plan collided (``given_up`` grows); a HandsCollide error if that does not part
        them."""
        tempo, strict, scaling, uniform, corrections, progress = options
        done: dict = {}  # (side, notes) -> Staged: a hand whose notes a round left alone is not staged again
        for _ in range(COLLISION_ROUNDS):
            parts, other = self.parts(score, given_up)
            for side, part in parts.items():
                if (side, part.notes) not in done:
                    done[(side, part.notes)] = self.planners[side].stage(
                        part, tempo, strict, scaling, uniform, corrections, labelled(progress, f"{side} hand")
                    )
            staged = {side: done[(side, part.notes)] for side, part in parts.items()}
            timelines, slowed, factor = self._timelines(staged)
            origin = max(lead_in(st.built, timelines[side]) for side, st in staged.items())
            plans = {
                side: self.planners[side].finish(st, timelines[side], slowed[side], origin, t0)
                for side, st in staged.items()
            }
            plan = self._merged(plans, staged, factor, other, score, t0)
            found = conflicts(self.scene, plan)
            if not found:
                return plan
            more = {}
            for c in found:
                for k, v in culprits(plan, c, self.spans.widest[(1, 5)] if handoff else -1).items():
                    if k not in given_up:
                        more[k] = v
                    elif given_up[k].to is not None:  # handed over, and colliding still: skipped
                        more[k] = Handoff(why=v.why)
            if not more:
                break
            given_up.update(more)
        raise HandsCollide(describe(found[0], plan))

    def _timelines(self, staged: dict[str, Staged]) -> tuple[dict[str, Timeline], dict[str, list[Adjustment]], float]:
        """Each hand's timeline, the places each slowed down, and the tempo factor of both."""
        order = sorted(
            ((c.onset, side, k) for side, st in staged.items() for k, c in enumerate(st.built.chords)),
            key=lambda x: (x[0], x[1] != "right"),
        )
        index = {(side, k): m for m, (_, side, k) in enumerate(order)}
        onsets = np.array([t for t, _, _ in order])
        required, pairs, owner = [], [], []
        for side, st in staged.items():
            for j, ((a, b), r) in enumerate(zip(st.built.needs.pairs, st.built.needs.required)):
                required.append(r)
                pairs.append((index[(side, a)], index[(side, b)]))
                owner.append((side, j))
        first = next(iter(staged.values()))
        want, strict, scaling, uniform = first.timing
        required_ = np.array(required, dtype=float)
        if not scaling:
            times = earliest(len(order), required_, pairs)
            return self._split(staged, index, times, 1.0, durations=False), {s: [] for s in staged}, 1.0
        if want is None or uniform:
            fastest = max(st.built.fastest for st in staged.values())
            factor = tempo_factor(fastest, want, first.score.tempo, strict)
            return self._split(staged, index, factor * (onsets - onsets[0]), factor), {s: [] for s in staged}, factor
        pacing = paced(onsets, want, required_, pairs)
        timelines = self._split(staged, index, pacing.times, want)
        slowed = {}
        for side, st in staged.items():
            mine = [index[(side, k)] for k in range(len(st.built.chords))]
            cause = np.full(len(mine), -1)
            for k, m in enumerate(mine):
                j = int(pacing.cause[m])
                if j >= 0 and owner[j][0] == side:
                    cause[k] = owner[j][1]
            slowed[side] = self.planners[side].slowed(st.built, Pacing(pacing.times[mine], cause), want)
        if strict and any(slowed.values()):
            first_slow = min((a for a in sum(slowed.values(), [])), key=lambda a: a.chord)
            raise TempoError(
                f"too fast for the hands: {first_slow.message} (drop --strict to slow down there, or use --tempo max)"
            )
        span = float(onsets[-1] - onsets[0])
        factor = float(pacing.times[-1] - pacing.times[0]) / span if span > 1e-9 else want
        return timelines, slowed, factor

    @staticmethod
    def _split(
        staged: dict[str, Staged], index: dict, times: np.ndarray, rate: float, durations: bool = True
    ) -> dict[str, Timeline]:
        """Each hand's timeline: its chords at their times on the shared one."""
        out = {}
        for side, st in staged.items():
            mine = [index[(side, k)] for k in range(len(st.built.chords))]
            onsets = np.array([c.onset for c in st.built.chords])
            out[side] = Timeline(onsets, np.asarray(times)[mine], rate, durations)
        return out

    def _merged(
        self,
        plans: dict[str, Plan],
        staged: dict[str, Staged],
        factor: float,
        other: list[Skip],
        score: Score,
        t0: float,
    ) -> Plan:
        """One plan of both hands: one reference over the union of their sample times
        (each hand's held beyond its own end), their notes (the left hand's chords numbered
        after the right hand's), skips and adjustments together."""
        times = np.unique(np.concatenate([p.times for p in plans.values()]))
        parts, col = [], 0  # made as read, each hand's from its own (pianohand.plan.lazy)
        for side in ("right", "left"):
            names = self.planners[side].ik.joint_names
            p = plans.get(side)
            if p is None:  # a hand that does not play rests at its home
                parts.append((col, self.planners[side].ik.rest))
            else:
                parts.append((col, Resampled(p.q, p.times, times)))
            col += len(names)
        q = Columns(times.size, len(self.joint_names), parts)
        shift = {"right": 0, "left": len(staged["right"].built.chords) if "right" in staged else 0}
        notes, adjustments, presses = [], [], {}
        for side, p in plans.items():
            notes += [replace(n, chord=n.chord + shift[side]) for n in p.notes]
            adjustments += [replace(a, chord=a.chord + shift[side]) for a in p.adjustments]
            presses.update({k + shift[side]: v for k, v in p.hand_presses.items()})
        first = next(iter(plans.values()))
        return Plan(
            joint_names=self.joint_names,
            times=times,
            q=q,
            ctrl=self.actuators.controls(q),
            notes=tuple(sorted(notes, key=lambda n: (n.onset, n.note.pitch))),
            skipped=tuple(s for p in plans.values() for s in p.skipped) + tuple(other),
            tempo_factor=factor,
            written_tempo=score.tempo,
            tempo_mode=first.tempo_mode,
            fastest_factor=max(p.fastest_factor for p in plans.values()),
            planning_seconds=time.perf_counter() - t0,
            adjustments=tuple(adjustments),
            score_name=score.name,
            hand_positions=any(p.hand_positions for p in plans.values()),
            untrained_chords=sum(p.untrained_chords for p in plans.values()),
            rehearsed=any(p.rehearsed for p in plans.values()),
            hand_presses=presses,
            sides=("right", "left"),
        )
