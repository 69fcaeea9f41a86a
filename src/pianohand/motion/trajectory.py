"""Joint trajectories as knots (time, position, velocity, acceleration) joined by quintics."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from pianohand.errors import LimitViolation, TrajectoryError
from pianohand.motion.limits import JointLimits
from pianohand.motion.quintic import quintic_coefficients, quintic_evaluate

STACK_MERGE = 1e-6  # s: knots of stacked parts closer than this are merged


@dataclass(frozen=True)
class JointState:
    """Positions, velocities and accelerations: (J,) for one time or (M, J) for many."""

    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray


def _as_matrix(name: str, value, n: int, j: int) -> np.ndarray:
    arr = np.array(value, dtype=float)
    if arr.ndim == 1 and j == 1 and arr.shape[0] == n:
        arr = arr[:, None]
    if arr.shape != (n, j):
        raise TrajectoryError(f"{name} must have shape ({n}, {j}) for {n} times and {j} joints, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        row = int(np.flatnonzero(~np.all(np.isfinite(arr), axis=1))[0])
        raise TrajectoryError(f"{name} has a NaN or infinite value at knot {row}")
    arr.setflags(write=False)
    return arr


def _quadratic_roots01(c0: np.ndarray, c1: np.ndarray, c2: np.ndarray) -> np.ndarray:
    """Real roots in (0, 1) of c0 + c1·s + c2·s² (vectorised); (M, 2), NaN where none."""
    scale = np.maximum(np.maximum(np.abs(c0), np.abs(c1)), np.abs(c2))
    scale[scale == 0] = 1.0
    c0, c1, c2 = c0 / scale, c1 / scale, c2 / scale
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = c1 * c1 - 4.0 * c2 * c0
        sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
        q = -0.5 * (c1 + np.copysign(sq, c1))  # the stable form: roots q/c2 and c0/q
        quad = np.abs(c2) > 1e-13
        r1 = np.where(quad, q / c2, np.where(np.abs(c1) > 1e-13, -c0 / c1, np.nan))
        r2 = np.where(quad, c0 / q, np.nan)
    out = np.stack([r1, r2], axis=1)
    out[~((out > 0.0) & (out < 1.0))] = np.nan
    return out


def _cubic_roots01(poly: np.ndarray, iterations: int = 52) -> np.ndarray:
    """Real roots in (0, 1) of cubics (rows c0..c3, lowest first); (M, 3), NaN where none.
    The derivative's roots split [0, 1] into monotone pieces; each piece with a sign
    change holds one root, found by bisection to machine precision."""
    m = poly.shape[0]
    crit = _quadratic_roots01(poly[:, 1], 2.0 * poly[:, 2], 3.0 * poly[:, 3])
    crit = np.sort(np.where(np.isnan(crit), 1.0, crit), axis=1)
    edges = np.concatenate([np.zeros((m, 1)), crit, np.ones((m, 1))], axis=1)  # (M, 4)
    f = lambda s: poly[:, :1] + s * (poly[:, 1:2] + s * (poly[:, 2:3] + s * poly[:, 3:4]))  # noqa: E731

    lo, hi = edges[:, [0, 1, 2]], edges[:, [1, 2, 3]]
    flo, fhi = f(lo), f(hi)
    has = (np.sign(flo) * np.sign(fhi) < 0) & (hi > lo)
    out = np.full((m, 3), np.nan)
    rows, cols = np.nonzero(has)
    if rows.size == 0:
        return out
    c = poly[rows]
    g = lambda s: c[:, 0] + s * (c[:, 1] + s * (c[:, 2] + s * c[:, 3]))  # noqa: E731
    a, b, fa = lo[rows, cols], hi[rows, cols], flo[rows, cols]
    for _ in range(iterations):  # bisection on the bracketed pieces only
        mid = 0.5 * (a + b)
        fm = g(mid)
        left = np.sign(fm) == np.sign(fa)
        a, fa = np.where(left, mid, a), np.where(left, fm, fa)
        b = np.where(left, b, mid)
    out[rows, cols] = 0.5 * (a + b)
    return out


@dataclass(frozen=True)
class JointTrajectory:
    """A trajectory of named joints through knots, each interval the quintic (thesis eq.
    2.10) that meets the knots' positions, velocities and accelerations.

    ``accelerations`` hold at and after each knot; ``accelerations_before`` (default: the
    same) hold just before it, so a knot may carry an acceleration jump, as the phase
    switches of a trapezoidal profile do. Position and velocity are always continuous.
    """

    joint_names: tuple[str, ...]
    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    accelerations_before: np.ndarray | None = None

    def __post_init__(self) -> None:
        names = tuple(self.joint_names)
        if not names or len(set(names)) != len(names):
            raise TrajectoryError("a trajectory needs one or more distinct joint names")
        object.__setattr__(self, "joint_names", names)
        t = np.array(self.times, dtype=float).reshape(-1)
        if t.size == 0:
            raise TrajectoryError("a trajectory needs at least one knot")
        if not np.all(np.isfinite(t)):
            raise TrajectoryError("trajectory times must be finite numbers")
        steps = np.diff(t)
        if np.any(steps <= 0):
            k = int(np.flatnonzero(steps <= 0)[0])
            raise TrajectoryError(
                f"trajectory times must be strictly increasing: t[{k + 1}]={t[k + 1]!r} follows t[{k}]={t[k]!r}"
            )
        t.setflags(write=False)
        object.__setattr__(self, "times", t)
        n, j = t.size, len(names)
        for field in ("positions", "velocities", "accelerations"):
            object.__setattr__(self, field, _as_matrix(field, getattr(self, field), n, j))
        before = self.accelerations if self.accelerations_before is None else self.accelerations_before
        object.__setattr__(self, "accelerations_before", _as_matrix("accelerations_before", before, n, j))

    @classmethod
    def _trusted(
        cls,
        joint_names: tuple[str, ...],
        times: np.ndarray,
        positions: np.ndarray,
        velocities: np.ndarray,
        accelerations: np.ndarray,
        accelerations_before: np.ndarray,
    ) -> "JointTrajectory":
        """Construct from arrays this package produced and already knows to be valid
        (float, right shapes, finite, strictly increasing times), skipping the checks."""
        obj = object.__new__(cls)
        for name, value in (
            ("joint_names", joint_names),
            ("times", times),
            ("positions", positions),
            ("velocities", velocities),
            ("accelerations", accelerations),
            ("accelerations_before", accelerations_before),
        ):
            if isinstance(value, np.ndarray):
                value.setflags(write=False)
            object.__setattr__(obj, name, value)
        return obj

    # -- basic facts ------------------------------------------------------------------
    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    @property
    def start_time(self) -> float:
        return float(self.times[0])

    @property
    def end_time(self) -> float:
        return float(self.times[-1])

    @property
    def duration(self) -> float:
        return float(self.times[-1] - self.times[0])

    def state_at_start(self) -> JointState:
        return JointState(self.positions[0].copy(), self.velocities[0].copy(), self.accelerations[0].copy())

    def state_at_end(self) -> JointState:
        return JointState(self.positions[-1].copy(), self.velocities[-1].copy(), self.accelerations_before[-1].copy())

    # -- sampling ---------------------------------------------------------------------
    def sample(self, t: "float | np.ndarray", side: str = "right") -> JointState:
        """States at times ``t`` (scalar or array): (J,) or (M, J) arrays.

        Times outside the trajectory give its first or last state. At a knot, ``side``
        chooses the acceleration after it (``"right"``) or before it (``"left"``)."""
        if side not in ("right", "left"):
            raise TrajectoryError(f"side must be 'right' or 'left', got {side!r}")
        scalar = np.ndim(t) == 0
        tq = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), self.times[0], self.times[-1])
        if self.times.size == 1:
            m = tq.size
            st = JointState(
                np.tile(self.positions[0], (m, 1)),
                np.tile(self.velocities[0], (m, 1)),
                np.tile(self.accelerations[0], (m, 1)),
            )
        else:
            idx = np.searchsorted(self.times, tq, side=side) - 1
            idx = np.clip(idx, 0, self.times.size - 2)
            t0 = self.times[idx]
            h = (self.times[idx + 1] - t0)[:, None]
            s = ((tq - t0)[:, None]) / h
            coeffs = quintic_coefficients(
                self.positions[idx],
                self.velocities[idx],
                self.accelerations[idx],
                self.positions[idx + 1],
                self.velocities[idx + 1],
                self.accelerations_before[idx + 1],
                h,
            )
            p, v, a = quintic_evaluate(coeffs, s, h)
            st = JointState(p, v, a)
        if scalar:
            return JointState(st.positions[0], st.velocities[0], st.accelerations[0])
        return st

    def _coefficients(self) -> tuple[np.ndarray, np.ndarray]:
        """Per-interval quintic coefficients (N-1, J, 6) and interval lengths (N-1,)."""
        h = np.diff(self.times)
        c = quintic_coefficients(
            self.positions[:-1],
            self.velocities[:-1],
            self.accelerations[:-1],
            self.positions[1:],
            self.velocities[1:],
            self.accelerations_before[1:],
            h[:, None],
        )
        return c, h

    def extrema(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Exact largest |velocity| and |acceleration| per joint and the times they occur:
        (v_max, t_v, a_max, t_a). Inside each interval the velocity is a quartic and the
        acceleration a cubic in time, so their extremes are at the interval ends or at
        real roots of their derivatives, which are solved for."""
        n_j = self.n_joints
        if self.times.size == 1:
            t = np.full(n_j, self.start_time)
            return np.abs(self.velocities[0]), t, np.abs(self.accelerations[0]), t
        c, h = self._coefficients()
        m = c.shape[0]
        b = c.reshape(m * n_j, 6)
        hh = np.repeat(h, n_j)
        vel_poly = b[:, 1:] * np.array([1.0, 2.0, 3.0, 4.0, 5.0])  # dx/ds
        acc_poly = vel_poly[:, 1:] * np.array([1.0, 2.0, 3.0, 4.0])  # d²x/ds²
        jerk_poly = acc_poly[:, 1:] * np.array([1.0, 2.0, 3.0])
        out = []
        roots = (_cubic_roots01(acc_poly), _quadratic_roots01(jerk_poly[:, 0], jerk_poly[:, 1], jerk_poly[:, 2]))
        for poly, cand, scale_pow in ((vel_poly, roots[0], 1), (acc_poly, roots[1], 2)):
            s = np.concatenate([np.zeros((m * n_j, 1)), np.ones((m * n_j, 1)), cand], axis=1)
            vals = np.abs(np.polynomial.polynomial.polyval(np.nan_to_num(s).T, poly.T, tensor=False).T)
            vals = np.where(np.isnan(s), -np.inf, vals) / hh[:, None] ** scale_pow
            best = np.argmax(vals, axis=1)
            v = vals[np.arange(vals.shape[0]), best].reshape(m, n_j)
            t = self.times[:-1, None] + np.nan_to_num(s[np.arange(s.shape[0]), best]).reshape(m, n_j) * h[:, None]
            k = np.argmax(v, axis=0)
            out += [v[k, np.arange(n_j)], t[k, np.arange(n_j)]]
        return out[0], out[1], out[2], out[3]

    def max_abs_velocity(self) -> np.ndarray:
        """Largest |velocity| per joint (exact, see :meth:`extrema`)."""
        return self.extrema()[0]

    def max_abs_acceleration(self) -> np.ndarray:
        """Largest |acceleration| per joint, either side of every knot (exact)."""
        return self.extrema()[2]

    def limit_violation(self, limits: JointLimits, rtol: float = 1e-9, per_interval: int = 16) -> str | None:
        """A one-line description of the worst limit this trajectory exceeds, or None.

        Velocity and |acceleration| are checked at their exact extremes. Where a joint's
        deceleration limit differs from its acceleration limit, the acceleration while
        speeding up (a·v > 0) must stay within the acceleration limit and while slowing
        down within the deceleration limit; that finer test samples ``per_interval``
        points inside each interval besides the extremes."""
        lim = limits.subset(self.joint_names)
        vmax, tv, amax, ta = self.extrema()
        for label, value, when, bound, unit in (
            ("velocity", vmax, tv, lim.velocity, "/s"),
            ("acceleration", amax, ta, np.maximum(lim.acceleration, lim.deceleration), "/s²"),
        ):
            ratio = value / bound
            jj = int(np.argmax(ratio))
            if ratio[jj] > 1.0 + rtol:
                return (
                    f"joint {self.joint_names[jj]} exceeds its {label} limit {bound[jj]:.6g}{unit} "
                    f"at t={when[jj]:.6f} s ({value[jj]:.6g}{unit})"
                )
        asym = lim.acceleration != lim.deceleration
        if np.any(asym) and self.times.size > 1:
            u = np.linspace(0.0, 1.0, per_interval + 1)
            tt = np.unique(
                np.concatenate([(self.times[:-1, None] + np.diff(self.times)[:, None] * u).reshape(-1), ta, tv])
            )
            for side in ("right", "left"):
                st = self.sample(tt, side)
                # At rest, the velocity an instant after (before) tells: from rest any
                # acceleration speeds up; into rest it slows down.
                at_rest = np.abs(st.velocities) <= 1e-9 * lim.velocity
                v = np.where(at_rest, st.accelerations * (1.0 if side == "right" else -1.0), st.velocities)
                speeding = st.accelerations * v > 0
                bound = np.where(speeding, lim.acceleration, lim.deceleration)
                ratio = np.where(asym, np.abs(st.accelerations) / bound, 0.0)
                ratio[tt <= self.times[0] if side == "left" else tt >= self.times[-1]] = 0.0  # outside
                k, jj = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
                if ratio[k, jj] > 1.0 + rtol:
                    what = "acceleration" if speeding[k, jj] else "deceleration"
                    return (
                        f"joint {self.joint_names[jj]} exceeds its {what} limit {bound[k, jj]:.6g}/s² "
                        f"at t={tt[k]:.6f} s ({abs(st.accelerations[k, jj]):.6g}/s²)"
                    )
        return None

    def check_limits(self, limits: JointLimits, rtol: float = 1e-9) -> None:
        """Raise :class:`LimitViolation` naming the joint and time of the worst excess, if any."""
        problem = self.limit_violation(limits, rtol)
        if problem is not None:
            raise LimitViolation(problem)

    # -- editing ----------------------------------------------------------------------
    def shifted(self, dt: float) -> "JointTrajectory":
        """The same trajectory ``dt`` seconds later."""
        return JointTrajectory(
            self.joint_names,
            self.times + dt,
            self.positions,
            self.velocities,
            self.accelerations,
            self.accelerations_before,
        )

    def starting_at(self, t0: float) -> "JointTrajectory":
        return self.shifted(t0 - self.start_time)

    def segment(self, t_from: float, t_to: float) -> "JointTrajectory":
        """The part between ``t_from`` and ``t_to`` (inside the trajectory, t_from < t_to),
        with knots at both ends: the acceleration after ``t_from`` and before ``t_to``."""
        t_from, t_to = max(float(t_from), self.start_time), min(float(t_to), self.end_time)
        # An end within a nanosecond of a knot is that knot, so its one-sided accelerations
        # are taken on the intended side of a phase switch.
        for_knot = lambda t: float(self.times[np.argmin(np.abs(self.times - t))])  # noqa: E731
        t_from = for_knot(t_from) if abs(for_knot(t_from) - t_from) <= 1e-9 else t_from
        t_to = for_knot(t_to) if abs(for_knot(t_to) - t_to) <= 1e-9 else t_to
        if not t_from < t_to:
            raise TrajectoryError(
                f"empty segment [{t_from}, {t_to}] of a trajectory on [{self.start_time}, {self.end_time}]"
            )
        tol = 1e-12 * max(1.0, abs(t_from), abs(t_to))  # knots closer than this to an end merge into it
        inside = (self.times > t_from + tol) & (self.times < t_to - tol)
        a, b = self.sample(t_from, "right"), self.sample(t_to, "left")
        after_a = self.sample(t_from, "left").accelerations  # before t_from (unused, kept continuous)
        return JointTrajectory(
            self.joint_names,
            np.concatenate([[t_from], self.times[inside], [t_to]]),
            np.vstack([a.positions, self.positions[inside], b.positions]),
            np.vstack([a.velocities, self.velocities[inside], b.velocities]),
            np.vstack([a.accelerations, self.accelerations[inside], b.accelerations]),
            np.vstack([after_a, self.accelerations_before[inside], b.accelerations]),
        )

    def with_knots(self, times: np.ndarray) -> "JointTrajectory":
        """The same curve with knots at ``times`` (sorted, inside the trajectory) added: the
        quintic through sampled states of a quintic is that quintic, so nothing moves."""
        extra = np.asarray(times, dtype=float)
        extra = extra[(extra > self.times[0]) & (extra < self.times[-1])]
        keep = extra[~np.isin(extra, self.times)]
        if keep.size == 0:
            return self
        st = self.sample(keep)
        tt = np.concatenate([self.times, keep])
        order = np.argsort(tt, kind="stable")
        stack = lambda a, b: np.vstack([a, b])[order]  # noqa: E731
        return JointTrajectory(
            self.joint_names,
            tt[order],
            stack(self.positions, st.positions),
            stack(self.velocities, st.velocities),
            stack(self.accelerations, st.accelerations),
            stack(self.accelerations_before, st.accelerations),
        )

    @staticmethod
    def stack(parts: Sequence[tuple["JointTrajectory", float]], joint_names: Sequence[str]) -> "JointTrajectory":
        """One trajectory of ``joint_names`` from ``parts`` — (trajectory, start time) over
        disjoint sets of those joints, each at rest before it starts and after it ends.
        Exact up to STACK_MERGE in time (so a part's accelerations may move by a few parts
        in 10⁵): the knots are the union of every part's, and a part's quintic between two
        of its knots is reproduced by the quintics between the extra knots placed in it."""
        names = tuple(joint_names)
        index = {n: i for i, n in enumerate(names)}
        seen: set[str] = set()
        for traj, _ in parts:
            if seen & set(traj.joint_names):
                raise TrajectoryError("stacked trajectories must move disjoint joints")
            seen |= set(traj.joint_names)
        if seen != set(names):
            raise TrajectoryError(f"stacked trajectories must cover every joint: missing {sorted(set(names) - seen)}")
        knots = np.unique(np.concatenate([traj.times - traj.times[0] + t0 for traj, t0 in parts]))
        # Knots closer than STACK_MERGE become one (a near-empty interval would be
        # ill-conditioned); each part's knots are snapped to it.
        keep = np.concatenate([[True], np.diff(knots) > STACK_MERGE])
        knots = knots[keep]
        n = knots.size
        pos, vel, acc, before = (np.zeros((n, len(names))) for _ in range(4))
        for traj, t0 in parts:
            cols = [index[nm] for nm in traj.joint_names]
            local = knots - t0 + traj.times[0]
            # Snap to the part's own knots (the shift rounds), so each side is its own segment.
            k = np.clip(np.searchsorted(traj.times, local), 1, traj.times.size - 1) if traj.times.size > 1 else None
            if k is not None:
                for cand in (traj.times[k - 1], traj.times[k]):
                    local = np.where(np.abs(local - cand) <= STACK_MERGE, cand, local)
            right, left = traj.sample(local, side="right"), traj.sample(local, side="left")
            inside = (local >= traj.times[0]) & (local <= traj.times[-1])
            pos[:, cols] = right.positions
            vel[:, cols] = np.where(inside[:, None], right.velocities, 0.0)
            acc[:, cols] = np.where(inside[:, None] & (local < traj.times[-1])[:, None], right.accelerations, 0.0)
            before[:, cols] = np.where(inside[:, None] & (local > traj.times[0])[:, None], left.accelerations, 0.0)
        return JointTrajectory(names, knots, pos, vel, acc, before)

    @staticmethod
    def concatenate(parts: Sequence["JointTrajectory"], atol: float = 1e-9) -> "JointTrajectory":
        """Join trajectories end to start: each part is shifted to begin where the previous
        ends; positions and velocities must meet (within ``atol``); the junction becomes one
        knot, which may carry an acceleration jump."""
        parts = list(parts)
        if not parts:
            raise TrajectoryError("nothing to concatenate")
        first = parts[0]
        times, pos, vel, acc, before = (
            [first.times],
            [first.positions],
            [first.velocities],
            [first.accelerations],
            [first.accelerations_before],
        )
        end = first.end_time
        for i, part in enumerate(parts[1:], start=1):
            if part.joint_names != first.joint_names:
                raise TrajectoryError(f"part {i} has joints {part.joint_names[:3]}..., not those of part 0")
            gap_p = np.abs(part.positions[0] - pos[-1][-1])
            gap_v = np.abs(part.velocities[0] - vel[-1][-1])
            if np.any(gap_p > atol) or np.any(gap_v > atol):
                jj = int(np.argmax(np.maximum(gap_p, gap_v)))
                raise TrajectoryError(
                    f"part {i} does not start where part {i - 1} ends (joint {first.joint_names[jj]} "
                    f"jumps by {gap_p[jj]:.3g} in position, {gap_v[jj]:.3g} in velocity)"
                )
            if part.times.size == 1:  # a zero-length part: it continues, and adds nothing
                continue
            shifted = part.starting_at(end)
            # Merge the junction knot: keep the earlier part's "before", take the new "after".
            acc[-1] = np.vstack([acc[-1][:-1], shifted.accelerations[:1]])
            times.append(shifted.times[1:])
            pos.append(shifted.positions[1:])
            vel.append(shifted.velocities[1:])
            acc.append(shifted.accelerations[1:])
            before.append(shifted.accelerations_before[1:])
            end = shifted.end_time
        return JointTrajectory(
            first.joint_names, np.concatenate(times), np.vstack(pos), np.vstack(vel), np.vstack(acc), np.vstack(before)
        )
