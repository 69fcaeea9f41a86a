"""Pressing a chord with the hand: the fingers keep their shape and the mount descends.

Fingers spread to their abduction limits, or curled beside the thumb, press poorly: a
finger flexing from such a pose sweeps sideways onto its neighbour, or moves its tip back
instead of down. A pianist plays such chords from the arm. A hand press does the same:
the chord's fingertips hover at one height over the front of their keys (each higher by
what its key travels less than the deepest), and the mount's vertical slide descends
along a quintic toward a waypoint below the keys' stops, holds the keys a little beyond
them, and rises back along a quintic at the release. From where the fingertips meet the
keys each finger also flexes its press joint a little, so that its servo, not only the
hand, holds its key down. The descent's speed sets the loudness; the planner's rehearsal
finds the duration that plays the chord's velocity
(:func:`pianohand.rehearse.rehearse_hand_press`). Pure numpy: the planner places the
fingertips and samples these references.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pianohand.errors import ConfigError
from pianohand.motion.quintic import smoothstep5

#: White-key fingertips of a hand-pressed chord hover this far (m) from the key's front
#: edge: a finger held straight reaches about 13 mm beyond its fingertip site, and the
#: black keys begin 55 mm from the front.
DEPTH = 0.02
#: In a chord with black keys, the black-key fingertips hover BLACK_DEPTH from their
#: key's front and the white-key ones BESIDE_BLACK_DEPTH from theirs: the fingers stand
#: closer together along the keys, and each key moves about as fast under the descending
#: hand (keys turn about one hinge line, so a key's speed grows with its fingertip's
#: distance from it). A fingertip hovers higher by as much as its key travels less than
#: the deepest, so that every key reaches its stop at the same descent.
BLACK_DEPTH = 0.02
BESIDE_BLACK_DEPTH = 0.035
#: How much higher than a press pose (m) a hand-pressed chord may hover, tried in turn
#: while the fastest descent the mount allows plays too softly: from higher up the hand
#: meets the keys faster (about velocity 80 from the press poses' 15 mm).
HEIGHTS = (0.0, 0.02, 0.04)
#: Joints a hand press holds against their stops: the key pushes the little finger's
#: metacarpal (LFJ5) back toward 0, where its stop, not its soft servo, bears the load.
FIXED = {"LFJ5": 0.0}
OVERLAP = 0.002  # m neighbouring fingers of a hand pose may overlap (their soft skins touching)
#: From where the fingertips meet the keys, each finger flexes its press joint this far
#: (rad) beyond the hover pose, as a press's hold reference lies beyond the note-on: the
#: finger servos are soft (about 1 N·m/rad) and the wrist gives, so a finger pushed only
#: by the hand yields to its key, which rises and goes silent.
FLEX = 0.1
EASE = 0.03  # s over which the fingers flex
PUSH = 0.003  # m below the keys' stops the hand holds them (the fingers give a little)
OVERSHOOT = 0.004  # m the descent's waypoint lies below the hold
# Peak speed and acceleration of a quintic over distance d and time T.
_PEAK_SPEED = 1.875
_PEAK_ACCELERATION = 10.0 / math.sqrt(3.0)


@dataclass(frozen=True)
class HandPress:
    """One hand press: the mount descends along a quintic toward ``depth`` m below the hover
    pose over ``descent_time`` s, stays at ``hold`` m (PUSH beyond the keys' stops) once
    there, and lifts back over ``lift_time`` s. The fingertips reach their keys ``contact`` m
    down."""

    depth: float
    hold: float
    descent_time: float
    lift_time: float
    contact: float = 0.0

    def __post_init__(self) -> None:
        if not (0 < self.hold < self.depth):
            raise ConfigError(f"a hand press holds above its waypoint: hold {self.hold} m, depth {self.depth} m")
        if not 0 <= self.contact <= self.hold:
            raise ConfigError(f"a hand press reaches the keys above its hold: contact {self.contact} m")
        if self.descent_time <= 0 or self.lift_time <= 0:
            raise ConfigError("a hand press needs positive descent and lift times")


def shortest_time(distance: float, max_velocity: float, max_acceleration: float) -> float:
    """The shortest duration of a quintic over ``distance`` within the limits."""
    return max(_PEAK_SPEED * distance / max_velocity, math.sqrt(_PEAK_ACCELERATION * distance / max_acceleration))


def busy(press: HandPress, start: float, lift_start: float) -> tuple[tuple[float, float], ...]:
    """The spans (s) in which :func:`descent` and :func:`holding` change; between and after
    them both hold."""
    return (start, start + press.descent_time + EASE), (lift_start, lift_start + press.lift_time)


def descent(times: np.ndarray, press: HandPress, start: float, lift_start: float) -> np.ndarray:
    """How far below its hover pose (m, ≥ 0) the hand is held at ``times``: from ``start``
    along the quintic toward the waypoint, never past the hold (the keys' stops), and from
    ``lift_start`` lifted back to 0 along a quintic over ``press.lift_time``."""
    t = np.asarray(times, dtype=float)

    def pressed(u: np.ndarray) -> np.ndarray:
        return np.minimum(press.depth * smoothstep5(np.clip((u - start) / press.descent_time, 0.0, 1.0)), press.hold)

    out = pressed(t)
    up = t >= lift_start
    at_lift = float(pressed(np.array([lift_start]))[0])
    out[up] = at_lift * (1.0 - smoothstep5(np.clip((t[up] - lift_start) / press.lift_time, 0.0, 1.0)))
    return np.maximum(out, 0.0)  # the quintic's rounding at its end


def holding(times: np.ndarray, press: HandPress, start: float, lift_start: float) -> np.ndarray:
    """How much (0 to 1) of FLEX each finger adds to push its key down: from when the
    descent reaches the keys (eased in over EASE) until ``lift_start`` (eased out over the lift)."""
    t = np.asarray(times, dtype=float)
    held = start + press.descent_time * contact_fraction(press.contact, press.depth)
    rise = smoothstep5(np.clip((t - held) / EASE, 0.0, 1.0))
    at_lift = float(smoothstep5(np.array(np.clip((lift_start - held) / EASE, 0.0, 1.0))))
    out = np.where(
        t < lift_start, rise, at_lift * (1.0 - smoothstep5(np.clip((t - lift_start) / press.lift_time, 0.0, 1.0)))
    )
    return np.clip(np.where(t < held, 0.0, out), 0.0, 1.0)  # (the quintic's rounding near 1)


def contact_fraction(gap: float, depth: float) -> float:
    """The quintic phase τ at which a descent of ``depth`` m has covered ``gap`` m."""
    lo, hi = 0.0, 1.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if depth * float(smoothstep5(np.array(mid))) < gap:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def time_for_speed(speed: float, gap: float, depth: float) -> float:
    """The descent time whose quintic moves at ``speed`` (m/s) when it has covered ``gap``."""
    tau = contact_fraction(gap, depth)
    return depth * 30.0 * tau**2 * (1.0 - tau) ** 2 / max(speed, 1e-9)
