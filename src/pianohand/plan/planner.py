"""The planner: a fingered score through every stage to one joint reference.

Stages, in order: chords and hand positions (:mod:`~pianohand.plan.chords`), their poses (:mod:`~pianohand.plan.poses`,
repaired or rehearsed where needed: :mod:`~pianohand.plan.placement`), the moves between them
(:mod:`~pianohand.plan.moves`), what the hand needs in time and the tempo factor (:mod:`~pianohand.plan.tempo`), the
notes' times (:mod:`~pianohand.plan.schedule`), the sampled reference (:mod:`~pianohand.plan.reference`) and the
sustain pedal (:mod:`~pianohand.plan.pedal`).

Tempo: ``tempo="score"`` plays the written times; where the hand cannot meet one, that chord comes later by as much
as the hand needs, and the plan's adjustments say where, why and by how much (``strict`` fails at the first such place
instead). A number plays at that many BPM the same way. ``uniform`` slows the whole piece by one factor instead, just
enough for every segment (the thesis' trajectory scaling); ``"max"`` plays uniformly as fast as the hand can. Without
``scaling`` (the thesis' execution without trajectory scaling, Fig. 4.8 and 4.15), each chord is played as soon as the
hand can after the one before, whatever the score's rhythm. ``Plan.tempo_factor`` is the played length over the
written length.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from pianohand.errors import ConfigError
from pianohand.hand.limits import hand_joint_limits
from pianohand.ik import HandIK, HoverSpec
from pianohand.ik.poses import PressPoses
from pianohand.plan.arm import Strokes
from pianohand.plan.build import Builder, hops_over
from pianohand.plan.checks import check_keyboard, check_length
from pianohand.plan.corrections import NONE, Corrections
from pianohand.plan.durations import CONTROL_RATE
from pianohand.plan.hand_press import HandPresser
from pianohand.plan.joints import ActuatorMap, JointMap
from pianohand.plan.moves import Mover
from pianohand.plan.pedal import Pedalling
from pianohand.plan.placement import Placer
from pianohand.plan.poses import PoseChooser
from pianohand.plan.reference import Reference
from pianohand.plan.rehearsal import Rehearser
from pianohand.plan.repair import Repairs
from pianohand.plan.schedule import early_releases, refingered, schedule
from pianohand.plan.tempo import Pacing, Timeline, earliest, paced, slowdowns, tempo_factor, tempo_mode
from pianohand.plan.types import Adjustment, Build, Plan, TempoError
from pianohand.press.collect import hover_settings
from pianohand.press.model import PressModel
from pianohand.press.profile import LIFT_TIME
from pianohand.progress import Progress
from pianohand.scene import Scene
from pianohand.score.fingering import Spans, assign_fingers
from pianohand.score.score import Score, fit_to_range

AUTO_REHEARSE = 32  # chords off their press poses up to which a piece is rehearsed by default


@dataclass(frozen=True, eq=False)
class Staged:
    """A piece staged for one hand (:meth:`Planner.stage`): fitted, fingered and built, with its
    own timeline and the places it slowed (a second hand paces both anew:
    :mod:`~pianohand.plan.two_hands`); ``timing``: (want, strict, scaling, uniform)."""

    score: Score
    built: Build
    rehearsed: bool
    mode: str
    bpm: float | None
    timing: tuple
    timeline: Timeline
    slowed: list[Adjustment]


class Planner:
    """Plans performances for one scene and press model (poses, moves and rehearsals kept
    across calls: plan many scores with one planner).

    ``rehearse``: rehearse chords whose fingers do not all stand in their press poses —
    True, False, or None: when a piece has at most AUTO_REHEARSE of them. ``dense``:
    sample the reference every control period, also where nothing moves (by default a
    still stretch keeps only its ends: :mod:`~pianohand.plan.grid`)."""

    def __init__(
        self,
        scene: Scene,
        press_model: PressModel | None = None,
        spans: Spans | None = None,
        control_rate: float = CONTROL_RATE,
        rehearse: bool | None = None,
        dense: bool = False,
    ):
        if control_rate <= 0:
            raise ConfigError(f"control rate must be positive, got {control_rate}")
        check_keyboard(scene)
        self.scene = scene
        self.press = press_model or PressModel.default(scene.hand.model)
        self.ik = HandIK(scene, HoverSpec(**hover_settings(self.press.contents.get("data_header", {}))))
        self.poses = PressPoses(self.ik)
        self.spans = spans or Spans.default(scene.hand.model)
        self.control_rate = float(control_rate)
        self.rehearse = rehearse
        names = self.ik.joint_names
        self.limits = hand_joint_limits(scene.hand.prefix, scene.hand.mount, names)
        self.joints = JointMap.of(scene, names, self.ik.model.jnt_range)
        self.actuators = ActuatorMap.of(scene, names)
        self.lift_time = float((self.press.calibration or {}).get("lift", LIFT_TIME))
        self.chooser = PoseChooser(self.ik, self.poses, self.joints)
        self.mover = Mover(scene, self.ik, self.joints, self.limits)
        self.reference = Reference(scene, self.ik, self.chooser, self.lift_time, self.control_rate, dense)
        self.rehearser = Rehearser(scene, self.reference, self.joints, self.actuators, self.press)
        self.presser = HandPresser(
            scene, self.ik, self.poses, self.rehearser, self.press, self.limits, self.joints, self.lift_time, self.spans
        )
        self.repairs = Repairs(self.chooser, self.rehearser, self.presser, self.press, self.spans)
        self.strokes = Strokes(self.rehearser, self.lift_time)
        placer = Placer(self.chooser, self.repairs, self.press, self.strokes)
        self.builder = Builder(placer, self.mover, self.press, self.lift_time)
        self.pedalling = Pedalling(scene, self.control_rate)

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
        """The plan for ``score`` (see the module doc for ``tempo``, ``strict``, ``scaling`` and ``uniform``), each
        note's press with its practice ``corrections`` (:mod:`pianohand.practice`), each build told on ``progress``
        (:mod:`pianohand.progress`).

        Every note is first planned from its finger's own press pose — the pose its press model was learned and
        calibrated from, so velocities and note times are the model's. When that is too slow for the tempo asked for
        (or for ``"max"``), the piece is planned again in hand positions — one pose for each run of notes whose
        fingers keep their keys, so the hand does not move between them — and that plan is taken if it is faster.
        When rehearsal is automatic and the piece has few chords off their press poses, both are built again,
        rehearsed: up to four builds."""
        t0 = time.perf_counter()
        staged = self.stage(score, tempo, strict, scaling, uniform, corrections, progress)
        return self.pedalling.apply(self.finish(staged, staged.timeline, staged.slowed, t0=t0), score)

    def stage(
        self,
        score: Score,
        tempo: "str | float" = "score",
        strict: bool = False,
        scaling: bool = True,
        uniform: bool = False,
        corrections: Corrections = NONE,
        progress: Progress | None = None,
    ) -> Staged:
        """Everything :meth:`plan` does before the notes are scheduled: ``score`` fitted to the keyboard, fingered
        for this hand and built (with the arm strokes its loud notes are worth), and this hand's own timeline; a
        TempoError when ``strict`` and the hand cannot keep the tempo."""
        kb = self.scene.keyboard
        if not score.notes:
            raise ConfigError(f"{score.name} has no notes to play")
        mode, bpm = tempo_mode(tempo)
        score = fit_to_range(score, kb.lowest, kb.highest)
        given = frozenset((n.onset, n.pitch) for n in score.notes if n.finger is not None)
        score = assign_fingers(score, self.spans, side=self.scene.hand.side)
        want = None if mode == "max" else (1.0 if mode == "score" else score.tempo / bpm)
        timing = (want, strict, scaling, uniform)
        rehearsed = bool(self.rehearse)
        built = self._fastest(score, want, given, rehearsed, uniform, corrections, progress)
        if self.rehearse is None and 0 < built.untrained <= AUTO_REHEARSE:
            built, rehearsed = self._fastest(score, want, given, True, uniform, corrections, progress), True
        built, timeline, slowed = self._stroked(built, score, given, rehearsed, corrections, timing, progress)
        return Staged(score, built, rehearsed, mode if scaling else "unscaled", bpm, timing, timeline, slowed)

    def finish(
        self,
        staged: Staged,
        timeline: Timeline,
        slowed: list[Adjustment],
        origin: float | None = None,
        t0: float | None = None,
    ) -> Plan:
        """The plan of a staged piece played at ``timeline`` (``origin``: the plan time of written
        time 0, when another hand shares the timeline; ``t0``: when planning began; no pedal)."""
        t0 = time.perf_counter() if t0 is None else t0
        built, score = staged.built, staged.score
        planned = schedule(built, timeline, self.lift_time, origin)
        check_length(planned, staged.bpm)
        planned, adjusted = self.strokes.keep(built.chords, planned, built.adjustments)
        times, q = self.reference.lazy(built.chords, planned)
        return Plan(
            joint_names=self.ik.joint_names,
            times=times,
            q=q,
            ctrl=self.actuators.controls(q),
            notes=tuple(planned),
            skipped=tuple(built.skipped),
            tempo_factor=timeline.factor,
            written_tempo=score.tempo,
            tempo_mode=staged.mode,
            fastest_factor=built.fastest,
            planning_seconds=time.perf_counter() - t0,
            adjustments=(*refingered(score, planned), *adjusted, *slowed, *early_releases(planned)),
            score_name=score.name,
            hand_positions=built.hand_positions,
            untrained_chords=built.untrained,
            rehearsed=staged.rehearsed,
            hand_presses={k: c.hand_press for k, c in enumerate(built.chords) if c.hand_press is not None},
            sides=(self.scene.hand.side,),
        )

    def _stroked(
        self, built: Build, score: Score, given: frozenset, rehearse: bool, corrections: Corrections, timing, progress
    ) -> tuple[Build, Timeline, list[Adjustment]]:
        """``built`` with its timeline and the places slowed — or placed again with arm strokes on the notes worth one
        (:meth:`~pianohand.plan.arm.Strokes.loud`, ``timing``: want, strict, scaling, uniform), unless rehearsal is
        off or that plays longer or is slowed in more places."""
        want, strict, scaling, uniform = timing
        timeline, slowed = self._timeline(built, score, want, strict, scaling, uniform)
        planned = schedule(built, timeline, self.lift_time)
        loud = self.strokes.loud(built.chords, planned) if self.rehearse is not False else frozenset()
        if not loud:
            return built, timeline, slowed
        again = self.builder.build(score, built.hand_positions, given, rehearse, corrections, loud, progress)
        then, more = self._timeline(again, score, want, False, scaling, uniform)
        if then.times[-1] > timeline.times[-1] + 1e-9 or len(more) > len(slowed):
            return built, timeline, slowed
        return again, then, more

    def _timeline(
        self, built: Build, score: Score, want: float | None, strict: bool, scaling: bool, uniform: bool
    ) -> tuple[Timeline, list[Adjustment]]:
        """When the chords play, and the places slowed down for the hand: at ``want`` times the written intervals,
        later only where the hand needs it; with ``uniform`` (or ``want`` None: as fast as it can) all of them by one
        factor; without ``scaling`` each as soon as it can."""
        kept, needs = built.chords, built.needs
        onsets = np.array([c.onset for c in kept])
        if not scaling:
            return Timeline(onsets, earliest(len(kept), needs.required, needs.pairs), 1.0, durations=False), []
        if want is None or uniform:
            factor = tempo_factor(built.fastest, want, score.tempo, strict)
            return Timeline(onsets, factor * (onsets - onsets[0]), factor), []
        pacing = paced(onsets, want, needs.required, needs.pairs)
        slowed = self.slowed(built, pacing, want)
        if strict and slowed:
            raise TempoError(
                f"too fast for the hand: {slowed[0].message} (drop --strict to slow down there, or use --tempo max)"
            )
        return Timeline(onsets, pacing.times, want), slowed

    def slowed(self, built: Build, pacing: Pacing, rate: float) -> list[Adjustment]:
        """The places ``pacing`` plays ``built``'s chords later than written at ``rate``
        because this hand needs it, by how much and why (its moves' leading joints)."""
        kept = built.chords
        leaders = {
            b: self.mover.leader(kept[b - 1].pose, kept[b].pose, hops_over(kept[b - 1], kept[b]), not kept[b].held)
            for b in np.flatnonzero(pacing.cause >= 0).tolist()
            if b > 0 and kept[b].move is not None
        }
        return slowdowns(kept, built.notes, built.needs, pacing, rate, leaders)

    def _fastest(
        self, score: Score, want: float | None, given: frozenset, rehearse: bool, uniform: bool, corrections, progress
    ) -> Build:
        """The build of every note from its own press pose, or — when that is slower than
        ``want`` — in hand positions if those play the piece in less time."""
        built = self.builder.build(score, False, given, rehearse, corrections, progress=progress)
        if want is None or built.fastest > want * (1 + 1e-9):
            fast = self.builder.build(score, True, given, rehearse, corrections, progress=progress)
            if self._length(fast, want, uniform) < self._length(built, want, uniform):
                built = fast
        return built

    @staticmethod
    def _length(built: Build, want: float | None, uniform: bool) -> float:
        """How long ``built`` plays: in tempo factors (uniform or as fast as it can), or in s."""
        if want is None or uniform:
            return built.fastest
        onsets = np.array([c.onset for c in built.chords])
        return float(paced(onsets, want, built.needs.required, built.needs.pairs).times[-1])


def plan_performance(
    score: Score,
    scene: Scene,
    press_model: PressModel | None = None,
    tempo: "str | float" = "score",
    strict: bool = False,
    scaling: bool = True,
    rehearse: bool | None = None,
    uniform: bool = False,
) -> Plan:
    """Plan ``score`` on ``scene`` (see :class:`Planner`)."""
    planner = Planner(scene, press_model, rehearse=rehearse)
    return planner.plan(score, tempo=tempo, strict=strict, scaling=scaling, uniform=uniform)
