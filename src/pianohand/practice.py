"""Practice: play the piece in simulation, correct every note by what it played, play again.

The press model was calibrated on presses made alone, from rest. In a piece a press has
company: a neighbour lifting off its key or coming down beside it, the hand arriving from
a move, a key held next to it. These change what a press plays (in the melodies of
``../shared/repertoire`` by up to ±25 velocity steps and ±25 ms), and no model of single
presses can know them. So, as a pianist does and as iterative learning control does, the piece is
practised: each run is simulated, every note it played is compared with the score, and
the next run's plan presses each note louder or softer by the velocity it missed and
earlier or later by the time it missed (:class:`~pianohand.plan.corrections.Corrections`,
within their limits; a note a run missed goes back to its uncorrected press). The run
that played best — most notes in time, then the smallest velocity error, then the
smallest onset error — is the performance: in a deterministic simulation, playing its
plan again plays exactly the same.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np

from pianohand.errors import ConfigError
from pianohand.evaluation import matched
from pianohand.plan.controls import Controls
from pianohand.plan.corrections import NONE, Corrections, key_of
from pianohand.plan.lazy import Rows
from pianohand.plan.planner import Planner
from pianohand.plan.types import Plan
from pianohand.progress import Progress, labelled
from pianohand.recording import Recording
from pianohand.score.score import Score
from pianohand.sim import simulate

RUNS = 3  # runs of a practice by default: the first, then two corrected ones
MAX_RUNS = 20
TOLERANCE = 0.05  # s: a note played this close to its planned onset counts as played (the F1's)
#: A practice ends early once every note played within these of the score.
VELOCITY_CLOSE = 2.0
ONSET_CLOSE = 0.003


@dataclass(frozen=True)
class Run:
    """One run of a practice: how many planned notes it played in time and how many other
    notes it played, the mean velocity error and median onset error (ms) of those in time,
    how many notes it pressed corrected, and its wall times."""

    played: int
    planned: int
    extra: int  # notes played that match no planned one
    velocity_mae: float
    onset_median_ms: float
    corrected: int
    planning_seconds: float = 0.0
    simulation_seconds: float = 0.0

    @property
    def rank(self) -> tuple[float, float, float]:
        """Smaller is better: notes missed or played in excess, then velocity error, then onset error."""
        return (self.planned - self.played + self.extra, self.velocity_mae, self.onset_median_ms)


@dataclass(frozen=True, eq=False)
class Practice:
    """The run chosen as the performance (its plan and recording, and its index among
    ``runs``), and every run made."""

    plan: Plan
    recording: Recording
    chosen: int
    runs: tuple[Run, ...]

    @property
    def planning_seconds(self) -> float:
        """Wall time all runs spent planning."""
        return sum(r.planning_seconds for r in self.runs)

    @property
    def simulation_seconds(self) -> float:
        """Wall time all runs spent simulating."""
        return sum(r.simulation_seconds for r in self.runs)


def practise(
    planner: Planner,
    score: Score,
    runs: int = RUNS,
    frame_rate: float | None = None,
    progress: Progress | None = None,
    **plan_options,
) -> Practice:
    """Plan ``score`` and simulate it up to ``runs`` times, each run with the corrections
    the runs before it measured; the best run (see the module doc). ``plan_options`` go to
    :meth:`Planner.plan`; ``frame_rate`` records the chosen run's frames for video;
    ``progress`` is told of each run's planning and simulating (:mod:`pianohand.progress`).

    The recordings keep no key angles (:func:`~pianohand.sim.simulate`: the runs are judged
    by their notes), and one plan at a time is kept: the best run's is dropped when the
    next is planned and, if a later run is not better, planned again with its corrections
    (the planner plans the same for the same corrections), so a practice takes the memory
    of one run, whatever its number of runs."""
    if not 1 <= runs <= MAX_RUNS:
        raise ConfigError(f"a practice has 1 to {MAX_RUNS} runs, not {runs}: pass --practice from 1 to {MAX_RUNS}")
    corrections, made, best, plan = NONE, [], None, None
    for k in range(runs):
        told = labelled(progress, f"run {k + 1} of {runs}") if runs > 1 else progress
        plan = None  # the run before's plan goes before this one is made
        plan = planner.plan(score, corrections=corrections, progress=told, **plan_options)
        recording = simulate(plan, planner.scene, angles=False, progress=told)
        run, after, close = _assess(plan, recording, corrections)
        made.append(run)
        if best is None or run.rank < made[best[0]].rank:
            best = (k, corrections, recording, _digest(plan) if k + 1 < runs else None)
        corrections = after
        if close:
            break
    k, corrections, recording, digest = best
    if k != len(made) - 1:  # the best run's plan again
        plan = None
        told = labelled(progress, f"run {k + 1}, the best, again") if runs > 1 else progress
        plan = planner.plan(score, corrections=corrections, progress=told, **plan_options)
        if _digest(plan) != digest:  # not what that run played (a planner that learnt since): replay it
            recording = simulate(plan, planner.scene, angles=False, progress=told)
    if frame_rate is not None:
        recording = simulate(plan, planner.scene, frame_rate=frame_rate, angles=False, progress=progress)
    return Practice(plan, recording, k, tuple(made))


def _digest(plan: Plan) -> bytes:
    """A fingerprint of what ``plan`` plays: its sample times, joint and actuator references
    (read a block at a time, never made whole), notes."""
    h = hashlib.blake2b(digest_size=16)
    h.update(np.ascontiguousarray(plan.times))
    for _, block in plan.q.blocks() if isinstance(plan.q, Rows) else [(0, plan.q)]:  # never the whole array
        h.update(np.ascontiguousarray(block))
    if not isinstance(plan.ctrl, Controls):
        for _, block in plan.ctrl.blocks() if isinstance(plan.ctrl, Rows) else [(0, plan.ctrl)]:
            h.update(np.ascontiguousarray(block))
    elif plan.ctrl.pedal is not None:  # the rest of them follows from q
        h.update(np.ascontiguousarray(plan.ctrl.pedal[2]))
    h.update(repr([(n.onset, n.offset, n.note.pitch, n.note.velocity) for n in plan.notes]).encode())
    return h.digest()


def _assess(plan: Plan, recording: Recording, before: Corrections) -> tuple[Run, Corrections, bool]:
    """What one run played, the corrections for the next, and whether every note played
    close enough to the score that no next run is needed."""
    played = recording.notes_played()
    pairs = dict(matched(plan.expected(), played, TOLERANCE))
    velocity, delay = dict(before.velocity), dict(before.delay)
    dv, dt = [], []
    for i, pn in enumerate(plan.notes):
        key = key_of(pn.note)
        if i not in pairs:
            # Missed: back to the press the model chose (a correction may have made it too soft).
            velocity.pop(key, None)
            delay.pop(key, None)
            continue
        j = pairs[i]
        v_err = played[j][3] - pn.note.velocity
        t_err = played[j][0] - pn.onset
        dv.append(v_err)
        dt.append(t_err)
        if pn.chord in plan.hand_presses:
            continue  # the hand presses its chord as one: rehearsal sets its descent
        v, d = before.updated(pn.note, v_err, t_err)
        # A velocity outside the finger's range is played at the range's end whatever is asked.
        velocity[key], delay[key] = (before.velocity_of(pn.note) if pn.params.clamped else v), d
    dv, dt = np.abs(np.asarray(dv, float)), np.abs(np.asarray(dt, float))
    run = Run(
        played=len(pairs),
        planned=len(plan.notes),
        extra=len(played) - len(pairs),
        velocity_mae=float(dv.mean()) if dv.size else float("nan"),
        onset_median_ms=float(np.median(dt) * 1e3) if dt.size else float("nan"),
        corrected=len(before),
        planning_seconds=plan.planning_seconds,
        simulation_seconds=float(recording.info.get("wall", 0.0)),
    )
    close = len(pairs) == len(plan.notes) and bool((dv <= VELOCITY_CLOSE).all() and (dt <= ONSET_CLOSE).all())
    return run, Corrections(velocity, delay), close
