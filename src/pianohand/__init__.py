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
    if name in ("Simulator", "Recording"):
        from pianohand import sim

        return getattr(sim, name)
    raise AttributeError(f"module 'pianohand' has no attribute {name!r}")


__all__ = [
    "ConfigError", "KeyDimensions", "Keyboard", "KeyboardPose", "ModelNotFoundError", "NoteEvent",
    "PianohandError", "Recording", "Scene", "SimulationError", "Simulator", "VelocityCurve",
    "VelocitySensing", "__version__", "build_scene",
]
