"""Inverse kinematics: fingertips over keys (mink), and the hand's reach."""

from __future__ import annotations

from pianohand.ik.solver import FingerResult, HandIK, IKResult
from pianohand.ik.targets import HoverSpec, KeyTarget, key_target

__all__ = ["FingerResult", "HandIK", "HoverSpec", "IKResult", "KeyTarget", "key_target"]
