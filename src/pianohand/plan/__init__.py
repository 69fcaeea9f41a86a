"""Planning a performance: a fingered score → one joint reference for every actuator.

A package of stages, each a module, data flowing one way (:mod:`~pianohand.plan.planner`
connects them): chords and hand positions → hover poses (repaired, rehearsed or pressed by
the hand where needed) → moves → what the hand needs in time and the tempo factor → the
schedule of every note → the sampled joint reference → :class:`Plan`. The words it uses
are those of ``docs/play.md``'s glossary.
"""

from pianohand.plan.durations import CONTROL_RATE
from pianohand.plan.moves import ARC_HEIGHTS, CLEARANCE, HOP, HOP_HEIGHT, OVER_HEIGHT
from pianohand.plan.planner import AUTO_REHEARSE, Planner, plan_performance
from pianohand.plan.rehearsal import Rehearsal, Rehearser
from pianohand.plan.separation import HandsCollide
from pianohand.plan.two_hands import TwoHandPlanner
from pianohand.plan.types import Adjustment, Chord, Plan, PlannedNote, TempoError

__all__ = [
    "ARC_HEIGHTS",
    "AUTO_REHEARSE",
    "Adjustment",
    "CLEARANCE",
    "CONTROL_RATE",
    "Chord",
    "HOP",
    "HandsCollide",
    "HOP_HEIGHT",
    "OVER_HEIGHT",
    "Plan",
    "PlannedNote",
    "Planner",
    "Rehearsal",
    "Rehearser",
    "TempoError",
    "TwoHandPlanner",
    "plan_performance",
]
