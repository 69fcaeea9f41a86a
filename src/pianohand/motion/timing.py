"""Time scaling so notes land on time (thesis §3.6, eq. 3.5-3.6), and re-densifying.

Scaling a trajectory by a factor ``f`` keeps its path and divides its time from start by
``f``; velocities are multiplied by ``f`` and accelerations by ``f²`` (eq. 3.6). ``f < 1``
slows it down. The planner plans every segment as fast as the hand can; scaling only ever
slows segments down to fit the music.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from pianohand.errors import ConfigError
from pianohand.motion.trajectory import JointTrajectory

#: The thesis re-densifies so that no two waypoints are more than 0.1 s apart.
MAX_GAP = 0.1


def scale(trajectory: JointTrajectory, factor: float) -> JointTrajectory:
    """Eq. 3.6: time from start divided by ``factor``, velocities times ``factor``,
    accelerations times ``factor²``; the start time is kept."""
    if not (np.isfinite(factor) and factor > 0):
        raise ConfigError(f"scale factor must be a positive number, got {factor}")
    t0 = trajectory.start_time
    return JointTrajectory(
        trajectory.joint_names,
        t0 + (trajectory.times - t0) / factor,
        trajectory.positions,
        trajectory.velocities * factor,
        trajectory.accelerations * factor**2,
        trajectory.accelerations_before * factor**2,
    )


def scale_to_duration(trajectory: JointTrajectory, duration: float) -> JointTrajectory:
    """The trajectory scaled (eq. 3.6) to last exactly ``duration`` seconds."""
    if not (np.isfinite(duration) and duration > 0):
        raise ConfigError(f"target duration must be a positive number, got {duration}")
    if trajectory.duration == 0.0:
        raise ConfigError("a zero-length trajectory cannot be scaled to a duration")
    out = scale(trajectory, trajectory.duration / duration)
    # Land the last knot exactly on the target (the division may be off by one ulp).
    times = out.times.copy()
    times[-1] = trajectory.start_time + duration
    return JointTrajectory(
        out.joint_names, times, out.positions, out.velocities, out.accelerations, out.accelerations_before
    )


def whole_note_length(durations: Sequence[float], note_divisors: Sequence[float]) -> float:
    """Eq. 3.5: the shortest whole note every segment fits into, ``max(duration · divisor)``
    (divisor 1 = whole note, 2 = half, 4 = quarter, ...)."""
    d, n = np.asarray(durations, dtype=float), np.asarray(note_divisors, dtype=float)
    if d.shape != n.shape or d.size == 0:
        raise ConfigError("need one note divisor per segment, and at least one segment")
    if np.any(d < 0) or np.any(n <= 0):
        raise ConfigError("durations must be ≥ 0 and note divisors > 0")
    return float(np.max(d * n))


def scale_factors(durations: Sequence[float], note_divisors: Sequence[float]) -> tuple[float, np.ndarray]:
    """Eq. 3.6: the whole-note length and each segment's factor
    ``duration / (whole_note / divisor)`` (≤ 1: segments only slow down)."""
    whole = whole_note_length(durations, note_divisors)
    if whole == 0.0:
        raise ConfigError("every segment has zero duration: nothing to scale")
    return whole, np.asarray(durations, dtype=float) / (whole / np.asarray(note_divisors, dtype=float))


def scale_to_notes(
    segments: Sequence[JointTrajectory], note_divisors: Sequence[float]
) -> tuple[float, list[JointTrajectory]]:
    """The thesis' scaling: every segment scaled to its note's length at the fastest
    whole note they all allow (eq. 3.5-3.6); returns that whole-note length and the segments."""
    whole, _ = scale_factors([s.duration for s in segments], note_divisors)
    return whole, [scale_to_duration(s, whole / float(n)) for s, n in zip(segments, note_divisors)]


@dataclass(frozen=True)
class TempoFit:
    """Segments fitted to a score's onsets, played ``slowdown`` times slower than written."""

    slowdown: float  # ≥ 1; 1 means the written tempo is feasible
    bottleneck: int  # index of the segment that needs most of its written time (sets any slowdown)
    segments: tuple[JointTrajectory, ...]  # scaled, each starting at its (slowed) onset
    onsets: np.ndarray  # slowed onset times


def fit_to_onsets(
    segments: Sequence[JointTrajectory], onsets: Sequence[float], allow_slowdown: bool = True
) -> TempoFit:
    """Scale segment i (as fast as it can go: its duration is the minimum) to span from
    onset i to onset i+1, after slowing the whole score by the smallest uniform factor that
    makes every segment feasible (the general form of eq. 3.5 for any rhythm)."""
    t = np.asarray(onsets, dtype=float)
    if t.shape != (len(segments) + 1,):
        raise ConfigError(f"{len(segments)} segments need {len(segments) + 1} onsets, got {t.size}")
    gaps = np.diff(t)
    if np.any(gaps <= 0):
        k = int(np.flatnonzero(gaps <= 0)[0])
        raise ConfigError(f"onsets must be strictly increasing: onset {k + 1} ({t[k + 1]}) follows {t[k]}")
    need = np.array([s.duration for s in segments]) / gaps
    k = int(np.argmax(need))
    slowdown = max(1.0, float(need[k]))
    if slowdown > 1.0 and not allow_slowdown:
        raise ConfigError(f"segment {k} needs {need[k]:.3f}x its written time: the score is too fast to play in tempo")
    slowed = t[0] + (t - t[0]) * slowdown
    out = []
    for seg, a, b in zip(segments, slowed[:-1], slowed[1:]):
        out.append(scale_to_duration(seg, b - a).starting_at(a) if seg.duration > 0 else seg.starting_at(a))
    return TempoFit(slowdown, k, tuple(out), slowed)


def densify(trajectory: JointTrajectory, max_gap: float = MAX_GAP) -> JointTrajectory:
    """The same curve with knots added so no two are more than ``max_gap`` apart (thesis:
    0.1 s); added knots are sampled from the quintics, so nothing moves."""
    if not (np.isfinite(max_gap) and max_gap > 0):
        raise ConfigError(f"max_gap must be a positive number, got {max_gap}")
    extra = []
    for a, b in zip(trajectory.times[:-1], trajectory.times[1:]):
        n = int(np.ceil((b - a) / max_gap - 1e-12))
        if n > 1:
            extra.append(a + (b - a) * np.arange(1, n) / n)
    return trajectory.with_knots(np.concatenate(extra)) if extra else trajectory


def resample(trajectory: JointTrajectory, rate: float) -> JointTrajectory:
    """Knots at ``rate`` Hz from the start, plus the end (for control at a fixed rate)."""
    if not (np.isfinite(rate) and rate > 0):
        raise ConfigError(f"rate must be a positive number, got {rate}")
    n = int(np.floor(trajectory.duration * rate + 1e-9))
    times = trajectory.start_time + np.arange(n + 1) / rate
    if trajectory.end_time - times[-1] > 1e-12:
        times = np.append(times, trajectory.end_time)
    else:
        times[-1] = trajectory.end_time
    st_r = trajectory.sample(times, "right")
    st_l = trajectory.sample(times, "left")
    return JointTrajectory(
        trajectory.joint_names, times, st_r.positions, st_r.velocities, st_r.accelerations, st_l.accelerations
    )
