"""Press models: how to press a key for a chosen MIDI velocity, and when it will sound."""

from __future__ import annotations

from pianohand.press.duration import DurationMLP
from pianohand.press.mdn import MDN, Mixture, most_likely, nll, sample

__all__ = ["DurationMLP", "MDN", "Mixture", "most_likely", "nll", "sample"]
