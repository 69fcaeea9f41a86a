"""The shape of one finger press in time, shared by collection, calibration and planning.

A press moves its joints from the hover pose toward its waypoint along the quintic
α(s) = 6s⁵ − 15s⁴ + 10s³ over ``time_from_start`` (thesis eq. 3.4). Played as a note, the
reference stops FREEZE_AFTER after the note-on (running on would slide the fingertip off
the key's front), eases over HOLD_EASE to a gentle hold reference (where the joints were at
the note-on, HOLD_PUSH further along the press), holds, and lifts back to the hover pose
along the quintic over the lift time (LIFT_TIME unless calibrated otherwise). Each phase is
given as an offset from the hover pose, so that a press adds onto whatever pose it starts
from. Pure numpy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pianohand.motion.quintic import smoothstep5

FREEZE_AFTER = 0.0  # s after the note-on that a played press's reference stops (later: it slides off)
HOLD_EASE = 0.03  # s from the stopped press reference to the hold reference
HOLD_PUSH = 0.1  # rad the hold reference lies beyond the press joints' position at the note-on
#: The pushes a calibration tries, in order, until the key stays down through its holds:
#: the thumb lets a black key rise within 0.15 s at 0.1 rad, and holds it at 0.2.
HOLD_PUSHES = (HOLD_PUSH, 0.2)
LIFT_TIME = 0.08  # s from the held reference back to the hover pose


def hold_reference(at_note_on: np.ndarray, hover: np.ndarray, goal: np.ndarray, push: float = HOLD_PUSH) -> np.ndarray:
    """Press-actuator reference that holds a key down gently: where the joints were at the
    note-on, ``push`` rad further along the press direction (hover → goal)."""
    direction = np.asarray(goal, dtype=float) - np.asarray(hover, dtype=float)
    norm = float(np.linalg.norm(direction))
    return np.asarray(at_note_on, dtype=float) + (push * direction / norm if norm > 0 else 0.0)


def press_phase(since_start: np.ndarray, duration: float, hover: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """Offsets (len(since_start), k) from ``hover`` of the press ``since_start`` s after it began."""
    return smoothstep5(since_start / duration)[:, None] * (goal - hover)


def ease_phase(since_stop: np.ndarray, hover: np.ndarray, stopped: np.ndarray, held: np.ndarray) -> np.ndarray:
    """Offsets from ``hover`` while the reference eases from where it stopped to the hold."""
    return (stopped - hover) + smoothstep5(since_stop / HOLD_EASE)[:, None] * (held - stopped)


def lift_phase(since_lift: np.ndarray, lift_time: float, hover: np.ndarray, held: np.ndarray) -> np.ndarray:
    """Offsets from ``hover`` while the finger lifts from the hold back to the hover pose."""
    return (1.0 - smoothstep5(since_lift / lift_time))[:, None] * (held - hover)


@dataclass(frozen=True)
class PressTimes:
    """When one press's phases happen (absolute seconds): it starts at ``start``, runs along
    the quintic of ``duration`` (its ``time_from_start``), stops ``stop`` s after ``start``
    (at most ``duration``), and lifts from ``lift_start`` over ``lift_time``."""

    start: float
    duration: float
    stop: float
    lift_start: float
    lift_time: float

    @classmethod
    def for_note(cls, start: float, duration: float, onset: float, lift_start: float, lift_time: float) -> PressTimes:
        """The times of a press that sounds at ``onset`` (it stops FREEZE_AFTER later)."""
        return cls(start, duration, min(duration, onset - start + FREEZE_AFTER), lift_start, lift_time)

    @property
    def reached(self) -> np.ndarray:
        """How far along the press (0-1) the reference has come when it stops."""
        return smoothstep5(self.stop / self.duration)

    def busy(self) -> tuple[tuple[float, float], ...]:
        """The spans (s) in which the press's offsets change; between and after them they
        hold (the hold reference, and zero once lifted)."""
        return (self.start, self.start + self.stop + HOLD_EASE), (self.lift_start, self.lift_start + self.lift_time)

    def segments(
        self, times: np.ndarray, hover: np.ndarray, goal: np.ndarray, stopped: np.ndarray, held: np.ndarray
    ) -> list[tuple[slice, np.ndarray]]:
        """The press's offsets from ``hover`` at the sorted ``times``, phase by phase, as
        (index range, offsets) to be added in order; a lift that begins before the hold
        overlaps the phases before it. ``stopped``: the reference where it stops."""
        a, b, h, r, e = np.searchsorted(
            times,
            [
                self.start,
                self.start + self.stop,
                self.start + self.stop + HOLD_EASE,
                self.lift_start,
                self.lift_start + self.lift_time,
            ],
        )
        h = min(h, r)
        return [
            (slice(a, b), press_phase(times[a:b] - self.start, self.duration, hover, goal)),
            (slice(b, h), ease_phase(times[b:h] - self.start - self.stop, hover, stopped, held)),
            (slice(h, r), np.broadcast_to(held - hover, (max(r - h, 0), len(hover)))),
            (slice(r, e), lift_phase(times[r:e] - self.lift_start, self.lift_time, hover, held)),
        ]
