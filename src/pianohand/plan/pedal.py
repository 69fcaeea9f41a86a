"""Playing the score's sustain pedal: its changes at the plan's times, on the pedal's servo.

The score gives the pedal in written time; the plan plays the notes at its own times (the
tempo, and every place slowed for the hand), so each pedal change is moved with the notes
around it: linearly between the written onsets of the planned notes, at the plan's tempo
factor before the first and after the last. The servo is commanded a measured lead before
each change (:meth:`Pedalling.leads`: the time from the command to the switch, simulated
once per scene), on the control grid, so the pedal's CC64 sounds when the plan says. A
pedal lifted and pressed again at once (legato pedalling: CC64 0 and 127 at one instant) is
held up for the shortest lift its switch senses, measured too (:meth:`Pedalling.lift`), and
pressed again that much later: a shorter lift would leave the switch closed, two presses
sounding as one.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from pianohand.keyboard.pedal import pedal_angle
from pianohand.plan.controls import Controls
from pianohand.plan.grid import resample
from pianohand.plan.lazy import Resampled
from pianohand.plan.types import Plan
from pianohand.scene import Scene
from pianohand.score.pedal import Intervals
from pianohand.score.score import Score
from pianohand.sim import Simulator

PUSH = 1.25  # the servo's target when down, in pedal travels (it presses the lever onto its stop)
TAIL = 0.2  # s the plan runs on after the pedal's last release
PROBE = 0.3  # s the pedal is held down, and then up, when its leads are measured
LONGEST_LIFT = 0.05  # s: the longest lift tried when the shortest one sensed is measured
LIFT_MARGIN = 2  # control periods added to the shortest lift sensed, so it is sensed surely


def played(plan: Plan, written: np.ndarray) -> np.ndarray:
    """The plan times of ``written`` times (see the module doc)."""
    w = np.array([n.note.onset for n in plan.notes])
    p = np.array([n.onset for n in plan.notes])
    w, first = np.unique(w, return_index=True)
    p = p[first]
    rate = plan.tempo_factor
    inside = np.interp(written, w, p)
    before = p[0] + rate * (written - w[0])
    after = p[-1] + rate * (written - w[-1])
    return np.where(written < w[0], before, np.where(written > w[-1], after, inside))


class Pedalling:
    """The pedal's part of the plans of one scene."""

    def __init__(self, scene: Scene, rate: float):
        self.scene = scene
        self.rate = rate
        self._leads: tuple[float, float] | None = None
        self._lift: int | None = None

    def leads(self) -> tuple[float, float]:
        """How long after its servo is commanded down (up) the pedal's switch closes (opens), s."""
        if self._leads is None:
            steps = round(PROBE * self.rate)
            (down, up), _ = self._lever(steps)
            self._leads = (down - 10 / self.rate, up - (10 + steps) / self.rate)
        return self._leads

    def lift(self) -> int:
        """Control periods the pedal must be held up between two presses for its switch to
        open and close again (the shortest such lift, simulated, and LIFT_MARGIN more)."""
        if self._lift is None:
            longest = max(1, round(LONGEST_LIFT * self.rate))
            sensed = (k for k in range(1, longest + 1) if len(self._lever(k)) == 2)
            self._lift = next(sensed, longest) + LIFT_MARGIN
        return self._lift

    def _lever(self, up: int) -> Intervals:
        """The presses sensed when the servo is commanded down at the 10th control period for
        PROBE, up for ``up`` periods, then down again for PROBE."""
        steps = round(PROBE * self.rate)
        angle = PUSH * pedal_angle()
        a, b = 10 + steps, 10 + steps + up
        targets = {0: 0.0, 9: 0.0, 10: angle, a - 1: angle, a: 0.0, b - 1: 0.0, b: angle, b + steps: angle}
        k = np.array(sorted(targets))
        sim = Simulator(self.scene, control_rate=self.rate)
        ctrl = np.tile(sim.scene.hold_ctrl(sim.data), (k.size, 1))
        ctrl[:, self.scene.pedal_actuator] = [targets[i] for i in k]
        return sim.track(k / self.rate, ctrl).pedal()

    def apply(self, plan: Plan, score: Score) -> Plan:
        """``plan`` with ``score``'s pedal played (the plan itself when the score has none)."""
        if not score.pedal or not plan.notes:
            return plan
        down_lead, up_lead = self.leads()
        changes = played(plan, np.array(score.pedal, dtype=float).ravel()).reshape(-1, 2)
        dt = 1.0 / self.rate
        first = max(1, int(np.ceil(down_lead / dt)))
        on = np.maximum(np.round((changes[:, 0] - down_lead) / dt).astype(int), first)
        off = np.round((changes[:, 1] - up_lead) / dt).astype(int)
        if on.size > 1:  # each press after the last one's lift
            on[1:] = np.maximum(on[1:], off[:-1] + self.lift())
        keep = off > on
        on, off = on[keep], off[keep]
        if not on.size:
            return plan
        kept = np.round(plan.times / dt).astype(int)
        last = max(int(kept[-1]), int(off.max()) + round(TAIL / dt))
        index = np.unique(np.concatenate([kept, on - 1, on, off - 1, off, [last]]))
        times = index * dt
        q = Resampled(plan.q, plan.times, times)  # made as read (pianohand.plan.lazy)
        starts = np.zeros(index.size + 1, int)  # +1 where a press begins, -1 where it ends
        np.add.at(starts, np.searchsorted(index, on), 1)
        np.add.at(starts, np.searchsorted(index, off), -1)
        down = np.cumsum(starts[:-1]) > 0
        column, value = self.scene.pedal_actuator, PUSH * pedal_angle()
        if isinstance(plan.ctrl, Controls) and plan.ctrl.derived:  # made from q: the same numbers
            ctrl = plan.ctrl.of(q).pedalled(column, value, down)
        else:
            ctrl = resample(plan.times, np.asarray(plan.ctrl), times)
            ctrl[:, column] = np.where(down, value, 0.0)
        pedal: Intervals = tuple((float(a * dt + down_lead), float(b * dt + up_lead)) for a, b in zip(on, off))
        return replace(plan, times=times, q=q, ctrl=ctrl, pedal=pedal)
