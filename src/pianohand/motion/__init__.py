"""Motion generation in joint space: pure numpy/scipy, never imports MuJoCo.

- :class:`JointTrajectory` — knots joined by quintics (thesis eq. 2.10).
- :func:`ptp` — synchronized point-to-point motion (thesis §3.5.1).
- :class:`Bump` — a smooth rest-to-rest excursion added to one joint of a move.
- :func:`blend` — joint-space blending of consecutive motions (thesis eq. 3.3-3.4).
- :mod:`~pianohand.motion.timing` — scaling to note lengths and onsets (eq. 3.5-3.6),
  re-densifying and resampling.
"""

from __future__ import annotations

from pianohand.motion.blend import Blended, BlendWarning, Junction, blend
from pianohand.motion.bump import Bump
from pianohand.motion.limits import JointLimits
from pianohand.motion.ptp import PTPProfile, ptp, ptp_profile, single_joint_duration
from pianohand.motion.quintic import quintic_coefficients, quintic_evaluate, smoothstep5, smoothstep5_derivatives
from pianohand.motion.timing import (
    MAX_GAP,
    TempoFit,
    densify,
    fit_to_onsets,
    resample,
    scale,
    scale_factors,
    scale_to_duration,
    scale_to_notes,
    whole_note_length,
)
from pianohand.motion.trajectory import JointState, JointTrajectory

__all__ = [
    "MAX_GAP",
    "BlendWarning",
    "Blended",
    "Bump",
    "JointLimits",
    "JointState",
    "JointTrajectory",
    "Junction",
    "PTPProfile",
    "TempoFit",
    "blend",
    "densify",
    "fit_to_onsets",
    "ptp",
    "ptp_profile",
    "quintic_coefficients",
    "quintic_evaluate",
    "resample",
    "scale",
    "scale_factors",
    "scale_to_duration",
    "scale_to_notes",
    "single_joint_duration",
    "smoothstep5",
    "smoothstep5_derivatives",
    "whole_note_length",
]
