"""One press's parameters: plain data, shared by the press models and the planner."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pianohand.press.profile import HOLD_PUSH


@dataclass(frozen=True)
class PressParams:
    """One press: joint targets (rad) reached ``time_from_start`` seconds after the command."""

    finger: str
    j2: float
    j3: float
    j4: float
    time_from_start: float
    velocity: int  # the velocity asked for, after clamping to the finger's range
    clamped: bool
    # From the model's calibration (NaN/0 without one): the press delay (s from the press's
    # start to its note-on), the release delay (s from the lift start to the note-off) and
    # the velocity this press played.
    press_delay: float = math.nan
    release_delay: float = math.nan
    expected_velocity: int = 0
    hold: tuple[float, ...] = ()  # press-actuator reference that holds the key down (J3, J0 or J4)
    release_delays: tuple[tuple[float, float], ...] = ()  # (hold s, release delay s) measured, by rising hold
    lift_time: float = math.nan  # s the lift takes when not the calibration's (a hand press's)
    # An arm stroke with this press (:mod:`pianohand.press.arm`): m the mount rises (0: none),
    # and s from the press's start to the fall's fastest moment.
    arm: float = 0.0
    arm_at: float = 0.0
    black: bool = False  # made for a black key (its networks, where the model has them)
    hold_push: float = HOLD_PUSH  # rad the hold reference lies beyond the note-on's joints (the calibration's)

    def release_delay_after(self, hold: float) -> float:
        """The release delay after the key was held ``hold`` s: the calibration's release
        delays interpolated (held longer or shorter than it measured: the nearest);
        ``release_delay`` without them."""
        if not self.release_delays:
            return self.release_delay
        h, r = zip(*self.release_delays)
        return float(np.interp(hold, h, r))
