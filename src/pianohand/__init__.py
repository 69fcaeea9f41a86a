"""pianohand: a simulated Shadow Dexterous Hand that plays the piano in MuJoCo."""

from importlib import metadata as _metadata

try:
    __version__ = _metadata.version("pianohand")
except _metadata.PackageNotFoundError:  # running from a source tree
    __version__ = "0.0.0"

from pianohand.errors import ConfigError, ModelNotFoundError, PianohandError, SimulationError
from pianohand.keyboard import Keyboard, KeyDimensions, NoteEvent, VelocityCurve, VelocitySensing


def __getattr__(name: str):
    # Scene and simulator import MuJoCo; load them on first use so `import pianohand` stays light.
    if name in ("Scene", "KeyboardPose", "build_scene"):
        from pianohand import scene

        return getattr(scene, name)
    if name in ("Simulator", "Recording", "simulate"):
        from pianohand import sim

        return getattr(sim, name)
    if name in ("Plan", "Planner", "plan_performance"):
        from pianohand import plan

        return getattr(plan, name)
    if name in ("evaluate", "Report"):
        from pianohand import evaluate

        return getattr(evaluate, name)
    if name in ("PressModel",):
        from pianohand.press import model

        return getattr(model, name)
    if name in ("play", "PlayOptions"):
        from pianohand import performance

        return getattr(performance, name)
    if name in ("load_score", "Score", "Note", "assign_fingers"):
        from pianohand import score

        return getattr(score, name)
    raise AttributeError(f"module 'pianohand' has no attribute {name!r}")


__all__ = [
    "ConfigError", "KeyDimensions", "Keyboard", "KeyboardPose", "ModelNotFoundError", "Note", "NoteEvent",
    "PianohandError", "Plan", "Planner", "PlayOptions", "PressModel", "Recording", "Report", "Scene", "Score",
    "SimulationError", "Simulator", "VelocityCurve", "VelocitySensing", "__version__", "assign_fingers",
    "build_scene", "evaluate", "load_score", "plan_performance", "play", "simulate",
]
