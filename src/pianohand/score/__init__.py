"""Scores and fingering (no MuJoCo): MIDI or PressGoals in, fingered notes out."""

from pianohand.score.fingering import Spans, assign_fingers
from pianohand.score.goals import PressGoal, load_press_goals
from pianohand.score.load import load_score
from pianohand.score.midi import load_midi
from pianohand.score.pig import read_fingering
from pianohand.score.score import CHORD_TOLERANCE, Note, Score, Skip, fit_to_range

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
