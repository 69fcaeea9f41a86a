"""pianohand: a simulated Shadow Dexterous Hand that plays the piano in MuJoCo."""

from importlib import import_module

from pianohand.errors import ConfigError, ModelNotFoundError, PianohandError, SimulationError
from pianohand.keyboard import Keyboard, KeyDimensions, NoteEvent, VelocityCurve, VelocitySensing
from pianohand.version import __version__

#: Where each name that imports MuJoCo or torch lives: loaded on first use, so that
#: ``import pianohand`` and its pure packages (pianohand.motion, pianohand.score) stay light.
LAZY = {
    **dict.fromkeys(("Scene", "KeyboardPose", "build_scene"), "pianohand.scene"),
    **dict.fromkeys(("Simulator", "Recording", "simulate"), "pianohand.sim"),
    **dict.fromkeys(("Plan", "Planner", "TwoHandPlanner", "plan_performance"), "pianohand.plan"),
    **dict.fromkeys(("evaluate", "Report"), "pianohand.evaluation"),
    **dict.fromkeys(("PressModel",), "pianohand.press.model"),
    **dict.fromkeys(("play", "PlayOptions"), "pianohand.performance"),
    **dict.fromkeys(("practise", "Practice"), "pianohand.practice"),
    **dict.fromkeys(("load_score", "Score", "Note", "assign_fingers"), "pianohand.score"),
}


def __getattr__(name: str):
    if name in LAZY:
        return getattr(import_module(LAZY[name]), name)
    raise AttributeError(f"module 'pianohand' has no attribute {name!r}")


__all__ = [
    "ConfigError",
    "KeyDimensions",
    "Keyboard",
    "KeyboardPose",
    "ModelNotFoundError",
    "Note",
    "NoteEvent",
    "PianohandError",
    "Plan",
    "Planner",
    "PlayOptions",
    "Practice",
    "PressModel",
    "Recording",
    "Report",
    "Scene",
    "Score",
    "SimulationError",
    "Simulator",
    "TwoHandPlanner",
    "VelocityCurve",
    "VelocitySensing",
    "__version__",
    "assign_fingers",
    "build_scene",
    "evaluate",
    "load_score",
    "plan_performance",
    "play",
    "practise",
    "simulate",
]
