"""Blending consecutive motions so the robot does not stop between them (thesis §3.5.2).

Inside a window around each junction the two motions are mixed,
``x = x₁ + α(s)(x₂ − x₁)`` with ``α(s) = 6s⁵ − 15s⁴ + 10s³`` (thesis eq. 3.3-3.4, Lloyd &
Hayward 1993), in joint space. The window starts where the first motion enters the blend
radius around the junction point and ends where the second leaves it (thesis Fig. 3.11);
the two parts overlap in time, and the overlap is the time saved.

Radius: a joint-space distance, ``‖w·(x − x_junction)‖₂`` with per-joint ``weights``
(default 1). A radius larger than a motion allows — more than the part of it not already
used by the previous blend, or more than half of a motion that is blended at both ends —
— or a radius that holds a whole motion — is **clamped** to what is available, with a
:class:`BlendWarning`.

Limits: a candidate blend is checked against the joint limits; if it would exceed them,
the window is retimed — other overlaps are tried (a grid from the largest down, then
bisection next to the best feasible one) — and a junction no overlap makes feasible is
joined stop-and-go.
The result never exceeds the limits the motions themselves respect.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from pianohand.errors import ConfigError
from pianohand.motion.limits import JointLimits
from pianohand.motion.quintic import smoothstep5_derivatives
from pianohand.motion.trajectory import JointTrajectory

#: Times (s) closer than this to a motion's end count as the end.
SNAP = 1e-6
#: Smallest overlap tried, as a fraction of the largest, before joining stop-and-go.
MIN_OVERLAP_FRACTION = 0.02
#: Overlaps scanned (from the largest down to MIN_OVERLAP_FRACTION of it), then bisection
#: steps between the best feasible one and its infeasible neighbour.
OVERLAP_GRID = 12
OVERLAP_BISECTIONS = 6


class BlendWarning(UserWarning):
    """A blend radius was larger than the motions allow and was clamped."""


@dataclass(frozen=True)
class Junction:
    """How one junction (between motions ``index`` and ``index + 1``) was blended."""

    index: int
    tail: float  # time the first motion spends inside the radius (s)
    head: float  # time the second motion spends inside it (s)
    overlap: float  # time saved (s); 0 means stop-and-go
    clamped: bool  # the radius was larger than the motions allow


@dataclass(frozen=True)
class Blended:
    trajectory: JointTrajectory
    junctions: tuple[Junction, ...]
    stop_and_go_duration: float

    @property
    def saved(self) -> float:
        """Seconds saved against stopping at every junction."""
        return self.stop_and_go_duration - self.trajectory.duration


def _time_inside(motion: JointTrajectory, point: np.ndarray, radius: float, weights: np.ndarray, at_end: bool) -> float:
    """How long ``motion`` stays within ``radius`` of ``point`` at its end (or start)."""
    tt = motion.with_knots(np.linspace(motion.start_time, motion.end_time, 129)).times
    dist = np.linalg.norm((motion.sample(tt).positions - point) * weights, axis=1)
    outside = np.flatnonzero(dist > radius)
    if outside.size == 0:
        return motion.duration
    if at_end:
        k = outside[-1]
        lo, hi = tt[k], tt[min(k + 1, tt.size - 1)]
    else:
        k = outside[0]
        lo, hi = tt[max(k - 1, 0)], tt[k]
    for _ in range(32):  # bisect the crossing (to ~1e-11 of the motion)
        mid = 0.5 * (lo + hi)
        d = np.linalg.norm((motion.sample(mid).positions - point) * weights)
        if (d > radius) == at_end:
            lo = mid
        else:
            hi = mid
    cross = 0.5 * (lo + hi)
    return motion.end_time - cross if at_end else cross - motion.start_time


def _snap(t: np.ndarray, knots: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """``t`` with values within ``tol`` of a knot set to that knot exactly, so one-sided
    samples at a knot are taken on the intended side."""
    idx = np.clip(np.searchsorted(knots, t), 1, knots.size - 1) if knots.size > 1 else np.zeros(t.size, int)
    out = t.copy()
    for cand in (knots[idx - 1] if knots.size > 1 else knots[idx], knots[idx]):
        close = np.abs(out - cand) <= tol
        out[close] = cand[close]
    return out


def _nearest_knot(t: float, knots: np.ndarray) -> float:
    """``t``, or the knot within SNAP of it."""
    k = knots[int(np.argmin(np.abs(knots - t)))]
    return float(k) if abs(k - t) <= SNAP else float(t)


def _merge_close(grid: np.ndarray, special: np.ndarray, tol: float) -> np.ndarray:
    """Sorted union of ``grid`` and ``special`` times without grid points closer than
    ``tol`` to a special one (special points win: they are where the motions switch phase)."""
    special = np.unique(special)
    if special.size:
        keep = np.concatenate([[True], np.diff(special) > 1e-12 * max(1.0, float(grid[-1]))])
        special = special[keep]
        near = np.min(np.abs(grid[:, None] - special[None, :]), axis=1) <= tol
        near[[0, -1]] = False  # the window's own ends stay
        grid = grid[~near]
        special = special[(special > grid[0] + tol) & (special < grid[-1] - tol)]
    return np.unique(np.concatenate([grid, special]))


def _window(
    first: JointTrajectory, second: JointTrajectory, tail: float, head: float, overlap: float, samples: int
) -> JointTrajectory:
    """The mixed motion over a window of length tail + head − overlap, on local time [0, Tb]."""
    tb = tail + head - overlap
    t1_0 = first.end_time - tail  # where the window starts on the first motion's clock
    t2_0 = second.start_time + head - tb  # window start on the second motion's clock (≤ its start)
    w = np.linspace(0.0, tb, samples + 1)
    k1 = first.times[(first.times > t1_0) & (first.times < first.end_time)] - t1_0
    k2 = second.times[(second.times > second.start_time) & (second.times < t2_0 + tb)] - t2_0
    ends = [tail, second.start_time - t2_0]  # where the first motion ends, the second starts
    special = np.concatenate([k1, k2, [e for e in ends if 0.0 < e < tb]])
    step = tb / samples
    w = _merge_close(w, special, 0.25 * step)
    s = w / tb
    al, dal, ddal = smoothstep5_derivatives(s)
    al, dal, ddal = al[:, None], dal[:, None] / tb, ddal[:, None] / (tb * tb)

    t1, t2 = _snap(t1_0 + w, first.times), _snap(t2_0 + w, second.times)

    def part(side: str):
        x1 = first.sample(t1, side)
        x2 = second.sample(t2, side)
        # Outside a motion's own time it rests at its end state (motions meet at rest);
        # at the end (start) knot itself, the side after (before) it is that rest.
        past = t1 >= first.end_time if side == "right" else t1 > first.end_time
        before = t2 <= second.start_time if side == "left" else t2 < second.start_time
        for st, mask in ((x1, past), (x2, before)):
            st.velocities[mask] = 0.0
            st.accelerations[mask] = 0.0
        d = x2.positions - x1.positions
        dv = x2.velocities - x1.velocities
        da = x2.accelerations - x1.accelerations
        pos = x1.positions + al * d
        vel = x1.velocities + dal * d + al * dv
        acc = x1.accelerations + ddal * d + 2.0 * dal * dv + al * da
        return pos, vel, acc

    pos, vel, acc = part("right")
    _, _, acc_before = part("left")
    # A phase switch closer than a quarter step to another knot would leave an interval
    # so short that rounding of its knot times and positions dominates its quintic; where
    # the switch barely changes the blend's acceleration (the window's ends, where α is 0
    # or 1), it is dropped.
    short = np.flatnonzero(np.diff(w) < 0.25 * step)
    if short.size:
        drop = np.zeros(w.size, bool)
        jump = np.abs(acc - acc_before).max(axis=1)
        scale = max(1.0, float(np.abs(acc).max()))
        for i in short:
            for k in (i, i + 1):
                if 0 < k < w.size - 1 and not drop[k] and jump[k] <= 1e-9 * scale:
                    drop[k] = True
                    break
        if np.any(drop):
            keep = ~drop
            w, pos, vel, acc, acc_before = w[keep], pos[keep], vel[keep], acc[keep], acc_before[keep]
    return JointTrajectory(first.joint_names, w, pos, vel, acc, acc_before)


def _feasible_window(
    first: JointTrajectory,
    second: JointTrajectory,
    tail: float,
    head: float,
    limits: JointLimits,
    samples: int,
    rtol: float,
) -> tuple[JointTrajectory | None, float]:
    """The window with the largest overlap (time saved) that keeps every joint within its
    limits, found by bisection on coarse windows and confirmed on the final one."""
    largest = min(tail, head)

    def feasible(overlap: float, n: int) -> JointTrajectory | None:
        w = _window(first, second, tail, head, overlap, n)
        return w if w.limit_violation(limits, rtol) is None else None

    coarse = max(16, samples // 4)
    # Feasibility is not monotone in the overlap (joints that keep their direction blend
    # best with large overlaps, reversing ones with small), so scan a grid first and then
    # bisect between the largest feasible overlap and the next larger one.
    grid = np.linspace(1.0, MIN_OVERLAP_FRACTION, OVERLAP_GRID) * largest
    k = next((i for i, o in enumerate(grid) if feasible(o, coarse) is not None), None)  # the largest feasible
    if k is None:
        return None, 0.0
    lo = hi = grid[k]
    if k > 0:
        hi = grid[k - 1]
        for _ in range(OVERLAP_BISECTIONS):
            mid = 0.5 * (lo + hi)
            if feasible(mid, coarse) is not None:
                lo = mid
            else:
                hi = mid
    # Confirm on the fine window; step down if the finer sampling finds an excess.
    for overlap in (lo, 0.95 * lo, 0.9 * lo):
        w = feasible(overlap, samples)
        if w is not None:
            return w, overlap
    return None, 0.0


def blend(
    motions: Sequence[JointTrajectory],
    radius: "float | Sequence[float]",
    limits: JointLimits,
    weights: np.ndarray | None = None,
    samples: int = 256,
    rtol: float = 1e-9,
) -> Blended:
    """Join ``motions`` (each starting where the previous ends) into one trajectory that
    does not stop at junctions where both motions are at rest; see the module doc for the
    radius, clamping and limit rules. ``radius`` may be one value or one per junction."""
    parts = [m for m in motions if m.duration > 0.0] or list(motions[:1])
    if not parts:
        raise ConfigError("blend needs at least one motion")
    names = parts[0].joint_names
    lim = limits.subset(names)
    n_j = len(parts) - 1
    if np.ndim(radius) and np.size(radius) != n_j:
        raise ConfigError(f"{n_j} junctions need {n_j} radii, got {np.size(radius)}")
    radii = np.broadcast_to(np.asarray(radius, dtype=float), (n_j,)) if n_j else np.zeros(0)
    if np.any(radii < 0) or not np.all(np.isfinite(radii)):
        raise ConfigError("blend radius must be a finite number ≥ 0")
    wts = np.ones(len(names)) if weights is None else np.asarray(weights, dtype=float)
    if wts.shape != (len(names),) or np.any(wts < 0):
        raise ConfigError(f"weights need {len(names)} values ≥ 0")
    parts = [m.starting_at(0.0) for m in parts]
    stop_and_go = float(sum(m.duration for m in parts))
    pieces: list[JointTrajectory] = []
    junctions: list[Junction] = []
    used_head = 0.0  # of the current motion, taken by the previous blend
    for k in range(n_j):
        first, second = parts[k], parts[k + 1]
        point = first.positions[-1]
        at_rest = np.allclose(first.velocities[-1], 0.0, atol=1e-12) and np.allclose(
            second.velocities[0], 0.0, atol=1e-12
        )
        tail = head = overlap = 0.0
        clamped = False
        if at_rest and radii[k] > 0:
            tail = _time_inside(first, point, radii[k], wts, at_end=True)
            head = _time_inside(second, point, radii[k], wts, at_end=False)
            tail_max = first.duration - used_head
            head_max = second.duration if k + 1 == n_j else 0.5 * second.duration
            # Within SNAP of the available time counts as all of it: no sliver of motion
            # (whose quintic would amplify rounding) is left between two windows.
            tail = tail_max if abs(tail - tail_max) <= SNAP else tail
            head = head_max if abs(head - head_max) <= SNAP else head
            whole = tail >= first.duration or head >= second.duration  # radius covers a whole motion
            if whole or tail > tail_max or head > head_max:
                clamped = True
                warnings.warn(
                    f"blend radius {radii[k]:.4g} at junction {k} is larger than the motions allow; clamped",
                    BlendWarning,
                    stacklevel=2,
                )
                tail, head = min(tail, tail_max), min(head, head_max)
            # A window border within SNAP of a phase switch moves onto it: no sliver interval.
            tail = first.end_time - _nearest_knot(first.end_time - tail, first.times)
            head = _nearest_knot(head, second.times)
        window = None
        if tail > 0 and head > 0:
            window, overlap = _feasible_window(first, second, tail, head, lim, samples, rtol)
        start = used_head
        if window is None:
            tail = head = overlap = 0.0
            pieces.append(first.segment(start, first.end_time) if start > 0 else first)
            used_head = 0.0
        else:
            if first.end_time - tail > start:
                pieces.append(first.segment(start, first.end_time - tail))
            pieces.append(window)
            used_head = head
        junctions.append(Junction(k, tail, head, overlap, clamped))
    last = parts[-1]
    if used_head < last.duration:
        pieces.append(last.segment(used_head, last.end_time) if used_head > 0 else last)
    trajectory = JointTrajectory.concatenate(pieces, atol=1e-9)
    return Blended(trajectory, tuple(junctions), stop_and_go)
