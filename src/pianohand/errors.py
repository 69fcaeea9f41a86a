"""Errors that carry a message fit for a user: one line naming the problem and the fix."""

from __future__ import annotations


class PianohandError(Exception):
    """Base class of every error pianohand raises on bad input or an impossible request.

    The CLI prints ``str(error)`` as one line and exits with status 2; library callers
    may catch it like any exception.
    """


class ConfigError(PianohandError, ValueError):
    """A setting, name or range given by the caller is invalid."""


class ModelNotFoundError(PianohandError, FileNotFoundError):
    """A model file or package the request needs is not available."""


class SimulationError(PianohandError, RuntimeError):
    """The physics became unstable or a simulation could not run."""


class TrajectoryError(PianohandError, ValueError):
    """A trajectory is malformed (times not increasing, NaNs, mismatched shapes)."""


class LimitViolation(PianohandError, ValueError):
    """A trajectory exceeds a joint's velocity or acceleration limit; the message names
    the joint, the limit and the time."""
