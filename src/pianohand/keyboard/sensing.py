"""Velocity sensing as real keyboards do it: two switches along the key travel.

A key closes switch 1 at ``switch_fractions[0]`` of its front travel and switch 2 at
``switch_fractions[1]``. Note-on is sent when switch 2 closes, with a MIDI velocity from
the front-edge speed between the switches::

    v = distance(switch 1 -> switch 2) / dt
    velocity = lo + (hi - lo) * clamp(ln(v / v_min) / ln(v_max / v_min), 0, 1)   (rounded)

With the defaults (3 mm and 8 mm of a white key's 10 mm) the distance is 5 mm; black keys
have the same switch angles, so their distance scales with their shorter length. Note-off
is sent when the key rises back above switch 1. A key that closes switch 1 and opens it
again without reaching switch 2 sounds nothing. Crossing times are interpolated linearly
between physics steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pianohand.errors import ConfigError
from pianohand.keyboard.layout import Keyboard


@dataclass(frozen=True)
class VelocityCurve:
    """Mapping from key front-edge speed (m/s) to MIDI velocity."""

    v_min: float = 0.05
    v_max: float = 2.0
    lo: int = 1
    hi: int = 127

    def __post_init__(self) -> None:
        if not 0 < self.v_min < self.v_max:
            raise ConfigError(f"velocity curve needs 0 < v_min < v_max, got {self.v_min}, {self.v_max}")
        if not 1 <= self.lo <= self.hi <= 127:
            raise ConfigError(f"velocity curve needs 1 <= lo <= hi <= 127, got {self.lo}, {self.hi}")

    def velocity(self, speed: float | np.ndarray) -> np.ndarray:
        """MIDI velocity (int array) for front-edge speeds; monotone non-decreasing."""
        s = np.maximum(np.asarray(speed, dtype=float), 1e-12)
        frac = np.clip(np.log(s / self.v_min) / math.log(self.v_max / self.v_min), 0.0, 1.0)
        return np.floor(self.lo + (self.hi - self.lo) * frac + 0.5).astype(int)

    def speed(self, velocity: float | np.ndarray) -> np.ndarray:
        """Front-edge speed at the centre of each velocity's bin (inverse of ``velocity``)."""
        v = np.clip(np.asarray(velocity, dtype=float), self.lo, self.hi)
        frac = (v - self.lo) / max(self.hi - self.lo, 1)
        return self.v_min * (self.v_max / self.v_min) ** frac


@dataclass(frozen=True)
class VelocitySensing:
    """Switch positions, velocity curve and release velocity of the keyboard's sensor."""

    switch_fractions: tuple[float, float] = (0.3, 0.8)
    curve: VelocityCurve = field(default_factory=VelocityCurve)
    release_velocity: int = 64

    def __post_init__(self) -> None:
        a, b = self.switch_fractions
        if not 0 < a < b <= 1:
            raise ConfigError(f"switch fractions must satisfy 0 < first < second <= 1 of the key travel, got {a}, {b}")
        if not 0 <= self.release_velocity <= 127:
            raise ConfigError(f"release velocity {self.release_velocity} is outside 0..127")

    def switch_angles(self, keyboard: Keyboard) -> tuple[float, float]:
        """Hinge angles of switch 1 and 2 (the same for every key)."""
        s = math.sin(keyboard.dims.max_angle)
        return tuple(math.asin(f * s) for f in self.switch_fractions)  # type: ignore[return-value]

    def switch_distances(self, keyboard: Keyboard) -> np.ndarray:
        """Front-edge distance between the switches, per key (m)."""
        f1, f2 = self.switch_fractions
        return np.array([(f2 - f1) * k.front_travel for k in keyboard.keys])


@dataclass(frozen=True)
class NoteEvent:
    """A MIDI note event the keyboard emitted."""

    time: float  # seconds from the start of the simulation
    note: int
    velocity: int
    on: bool


class KeySensor:
    """Turns key angle samples into note events; feed it consecutive chunks of samples."""

    # Crossing kinds, in the order they happen during a press.
    _S1_DOWN, _S2_DOWN, _S2_UP, _S1_UP = 0, 1, 2, 3

    def __init__(self, keyboard: Keyboard, sensing: VelocitySensing | None = None):
        self.keyboard = keyboard
        self.sensing = sensing or VelocitySensing()
        self.theta1, self.theta2 = self.sensing.switch_angles(keyboard)
        self.distance = self.sensing.switch_distances(keyboard)
        self.notes = np.array(list(keyboard.notes))
        n = keyboard.n_keys
        self._t1 = np.full(n, np.nan)  # time switch 1 closed, while waiting for switch 2
        self._on = np.zeros(n, dtype=bool)
        self._last_t: float | None = None
        self._last_q: np.ndarray | None = None

    def reset(self, time: float, angles: np.ndarray) -> None:
        """Start from keys at ``angles`` with no note sounding."""
        self._t1[:] = np.nan
        self._on[:] = False
        self._last_t = float(time)
        self._last_q = np.asarray(angles, dtype=float).copy()

    def feed(self, times: np.ndarray, angles: np.ndarray) -> list[NoteEvent]:
        """Process samples ``angles`` (T, n_keys) taken at ``times`` (T,); return new events."""
        times = np.asarray(times, dtype=float)
        angles = np.asarray(angles, dtype=float)
        if angles.ndim != 2 or angles.shape != (times.size, self.notes.size):
            raise ConfigError(f"expected angles of shape ({times.size}, {self.notes.size}), got {angles.shape}")
        if times.size == 0:
            return []
        if self._last_q is None:
            self.reset(times[0], angles[0])
            times, angles = times[1:], angles[1:]
            if times.size == 0:
                return []
        t = np.concatenate([[self._last_t], times])
        q = np.vstack([self._last_q, angles])
        self._last_t, self._last_q = float(t[-1]), q[-1].copy()

        crossings = []
        for theta, down_kind, up_kind in (
            (self.theta1, self._S1_DOWN, self._S1_UP),
            (self.theta2, self._S2_DOWN, self._S2_UP),
        ):
            past = q >= theta
            step, key = np.nonzero(past[1:] != past[:-1])
            if step.size == 0:
                continue
            q0, q1 = q[step, key], q[step + 1, key]
            frac = (theta - q0) / (q1 - q0)
            tc = t[step] + frac * (t[step + 1] - t[step])
            kind = np.where(past[step + 1, key], down_kind, up_kind)
            crossings.append(np.column_stack([tc, kind, key]))
        if not crossings:
            return []
        allc = np.vstack(crossings)
        allc = allc[np.lexsort((allc[:, 1], allc[:, 0]))]
        return self._run(allc)

    def _run(self, crossings: np.ndarray) -> list[NoteEvent]:
        events: list[NoteEvent] = []
        curve = self.sensing.curve
        for tc, kind, key in crossings:
            k = int(key)
            kind = int(kind)
            if kind == self._S1_DOWN:
                if not self._on[k]:
                    self._t1[k] = tc
            elif kind == self._S2_DOWN:
                if not self._on[k] and not np.isnan(self._t1[k]):
                    dt = max(tc - self._t1[k], 1e-9)
                    vel = int(curve.velocity(self.distance[k] / dt))
                    events.append(NoteEvent(float(tc), int(self.notes[k]), vel, True))
                    self._on[k] = True
                    self._t1[k] = np.nan
            elif kind == self._S1_UP:
                if self._on[k]:
                    events.append(NoteEvent(float(tc), int(self.notes[k]), self.sensing.release_velocity, False))
                    self._on[k] = False
                self._t1[k] = np.nan
        return events

    def finish(self, time: float) -> list[NoteEvent]:
        """Note-offs at ``time`` for every key still sounding (end of a recording)."""
        events = [
            NoteEvent(float(time), int(self.notes[k]), self.sensing.release_velocity, False)
            for k in np.flatnonzero(self._on)
        ]
        self._on[:] = False
        return events
