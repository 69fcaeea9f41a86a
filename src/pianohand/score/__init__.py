"""Scores and fingering (no MuJoCo): MIDI or PressGoals in, fingered notes out."""

from pianohand.score.fingering import Spans, assign_fingers
from pianohand.score.score import (
    CHORD_TOLERANCE,
    Note,
    PressGoal,
    Score,
    Skip,
    fit_to_range,
    load_midi,
    load_press_goals,
    load_score,
    read_fingering,
)

__all__ = [
    "CHORD_TOLERANCE",
    "Note",
    "PressGoal",
    "Score",
    "Skip",
    "Spans",
    "assign_fingers",
    "fit_to_range",
    "load_midi",
    "load_press_goals",
    "load_score",
    "read_fingering",
]
