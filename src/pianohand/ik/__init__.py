"""Inverse kinematics: fingertips over keys (mink), press-ready hand positions, and the hand's reach."""

from __future__ import annotations

from pianohand.ik.ready import Position, press_ready
from pianohand.ik.solver import FingerResult, HandIK, IKResult
from pianohand.ik.targets import HoverSpec, KeyTarget, key_target

__all__ = ["FingerResult", "HandIK", "HoverSpec", "IKResult", "KeyTarget", "Position", "key_target", "press_ready"]
