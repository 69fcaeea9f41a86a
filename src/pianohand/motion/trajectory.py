"""Joint trajectories as knots (time, position, velocity, acceleration) joined by quintics."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from pianohand.errors import LimitViolation, TrajectoryError
from pianohand.motion.limits import JointLimits
from pianohand.motion.quintic import quintic_coefficients, quintic_evaluate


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


def _roots_in_unit_interval(poly: np.ndarray) -> np.ndarray:
    """Real roots in (0, 1) of many polynomials (rows of lowest-first coefficients, degree
    ≤ 3); (M, 3) with NaN where there are fewer roots."""
    m, deg1 = poly.shape
    out = np.full((m, 3), np.nan)
    scale = np.abs(poly).max(axis=1)
    scale[scale == 0] = 1.0
    p = poly / scale[:, None]
    lead = np.zeros(m, dtype=int)
    for d in range(deg1 - 1, 0, -1):
        lead[(lead == 0) & (np.abs(p[:, d]) > 1e-13)] = d
    for d in range(1, deg1):
        rows = np.flatnonzero(lead == d)
        if rows.size == 0:
            continue
        mon = p[rows, :d] / p[rows, d : d + 1]  # monic: s^d + ... ; companion matrix
        comp = np.zeros((rows.size, d, d))
        comp[:, 0, :] = -mon[:, ::-1]
        if d > 1:
            comp[:, np.arange(1, d), np.arange(d - 1)] = 1.0
        r = np.linalg.eigvals(comp)
        ok = (np.abs(r.imag) <= 1e-9) & (r.real > 0.0) & (r.real < 1.0)
        vals = np.where(ok, r.real, np.nan)
        out[rows, :d] = vals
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
            raise TrajectoryError(f"trajectory times must be strictly increasing: t[{k + 1}]={t[k + 1]!r} follows t[{k}]={t[k]!r}")
        t.setflags(write=False)
        object.__setattr__(self, "times", t)
        n, j = t.size, len(names)
        for field in ("positions", "velocities", "accelerations"):
            object.__setattr__(self, field, _as_matrix(field, getattr(self, field), n, j))
        before = self.accelerations if self.accelerations_before is None else self.accelerations_before
        object.__setattr__(self, "accelerations_before", _as_matrix("accelerations_before", before, n, j))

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
            st = JointState(np.tile(self.positions[0], (m, 1)), np.tile(self.velocities[0], (m, 1)),
                            np.tile(self.accelerations[0], (m, 1)))
        else:
            idx = np.searchsorted(self.times, tq, side=side) - 1
            idx = np.clip(idx, 0, self.times.size - 2)
            t0 = self.times[idx]
            h = (self.times[idx + 1] - t0)[:, None]
            s = ((tq - t0)[:, None]) / h
            coeffs = quintic_coefficients(
                self.positions[idx], self.velocities[idx], self.accelerations[idx],
                self.positions[idx + 1], self.velocities[idx + 1], self.accelerations_before[idx + 1], h,
            )
            p, v, a = quintic_evaluate(coeffs, s, h)
            st = JointState(p, v, a)
        if scalar:
            return JointState(st.positions[0], st.velocities[0], st.accelerations[0])
        return st

    def _coefficients(self) -> tuple[np.ndarray, np.ndarray]:
        """Per-interval quintic coefficients (N-1, J, 6) and interval lengths (N-1,)."""
        h = np.diff(self.times)
        c = quintic_coefficients(self.positions[:-1], self.velocities[:-1], self.accelerations[:-1],
                                 self.positions[1:], self.velocities[1:], self.accelerations_before[1:], h[:, None])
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
        for poly, root_poly, scale_pow in ((vel_poly, acc_poly, 1), (acc_poly, jerk_poly, 2)):
            cand = _roots_in_unit_interval(root_poly)  # (M, k) with NaN for no root
            s = np.concatenate([np.zeros((m * n_j, 1)), np.ones((m * n_j, 1)), cand], axis=1)
            vals = np.abs(np.polynomial.polynomial.polyval(np.nan_to_num(s).T, poly.T, tensor=False).T)
            vals = np.where(np.isnan(s), -np.inf, vals) / hh[:, None] ** scale_pow
            best = np.argmax(vals, axis=1)
            v = vals[np.arange(vals.shape[0]), best].reshape(m, n_j)
            t = (self.times[:-1, None] + np.nan_to_num(s[np.arange(s.shape[0]), best]).reshape(m, n_j) * h[:, None])
            k = np.argmax(v, axis=0)
            out += [v[k, np.arange(n_j)], t[k, np.arange(n_j)]]
        return out[0], out[1], out[2], out[3]

    def max_abs_velocity(self) -> np.ndarray:
        """Largest |velocity| per joint (exact, see :meth:`extrema`)."""
        return self.extrema()[0]

    def max_abs_acceleration(self) -> np.ndarray:
        """Largest |acceleration| per joint, either side of every knot (exact)."""
        return self.extrema()[2]

    def limit_violation(self, limits: JointLimits, rtol: float = 1e-9) -> str | None:
        """A one-line description of the worst limit this trajectory exceeds, or None."""
        lim = limits.subset(self.joint_names)
        vmax, tv, amax, ta = self.extrema()
        for label, value, when, bound, unit in (
            ("velocity", vmax, tv, lim.velocity, "/s"),
            ("acceleration", amax, ta, np.maximum(lim.acceleration, lim.deceleration), "/s²"),
        ):
            ratio = value / bound
            jj = int(np.argmax(ratio))
            if ratio[jj] > 1.0 + rtol:
                return (f"joint {self.joint_names[jj]} exceeds its {label} limit {bound[jj]:.6g}{unit} "
                        f"at t={when[jj]:.6f} s ({value[jj]:.6g}{unit})")
        return None

    def check_limits(self, limits: JointLimits, rtol: float = 1e-9) -> None:
        """Raise :class:`LimitViolation` naming the joint and time of the worst excess, if any."""
        problem = self.limit_violation(limits, rtol)
        if problem is not None:
            raise LimitViolation(problem)

    # -- editing ----------------------------------------------------------------------
    def shifted(self, dt: float) -> "JointTrajectory":
        """The same trajectory ``dt`` seconds later."""
        return JointTrajectory(self.joint_names, self.times + dt, self.positions, self.velocities,
                               self.accelerations, self.accelerations_before)

    def starting_at(self, t0: float) -> "JointTrajectory":
        return self.shifted(t0 - self.start_time)

    def segment(self, t_from: float, t_to: float) -> "JointTrajectory":
        """The part between ``t_from`` and ``t_to`` (inside the trajectory, t_from < t_to),
        with knots at both ends: the acceleration after ``t_from`` and before ``t_to``."""
        t_from, t_to = max(float(t_from), self.start_time), min(float(t_to), self.end_time)
        if not t_from < t_to:
            raise TrajectoryError(f"empty segment [{t_from}, {t_to}] of a trajectory on [{self.start_time}, {self.end_time}]")
        inside = (self.times > t_from) & (self.times < t_to)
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
        return JointTrajectory(self.joint_names, tt[order], stack(self.positions, st.positions),
                               stack(self.velocities, st.velocities), stack(self.accelerations, st.accelerations),
                               stack(self.accelerations_before, st.accelerations))

    @staticmethod
    def concatenate(parts: Sequence["JointTrajectory"], atol: float = 1e-9) -> "JointTrajectory":
        """Join trajectories end to start: each part is shifted to begin where the previous
        ends; positions and velocities must meet (within ``atol``); the junction becomes one
        knot, which may carry an acceleration jump."""
        parts = list(parts)
        if not parts:
            raise TrajectoryError("nothing to concatenate")
        first = parts[0]
        times, pos, vel, acc, before = [first.times], [first.positions], [first.velocities], [first.accelerations], [first.accelerations_before]
        end = first.end_time
        for i, part in enumerate(parts[1:], start=1):
            if part.joint_names != first.joint_names:
                raise TrajectoryError(f"part {i} has joints {part.joint_names[:3]}..., not those of part 0")
            gap_p = np.abs(part.positions[0] - pos[-1][-1])
            gap_v = np.abs(part.velocities[0] - vel[-1][-1])
            if np.any(gap_p > atol) or np.any(gap_v > atol):
                jj = int(np.argmax(np.maximum(gap_p, gap_v)))
                raise TrajectoryError(f"part {i} does not start where part {i - 1} ends (joint {first.joint_names[jj]} "
                                      f"jumps by {gap_p[jj]:.3g} in position, {gap_v[jj]:.3g} in velocity)")
            shifted = part.starting_at(end)
            # Merge the junction knot: keep the earlier part's "before", take the new "after".
            acc[-1] = np.vstack([acc[-1][:-1], shifted.accelerations[:1]])
            times.append(shifted.times[1:])
            pos.append(shifted.positions[1:])
            vel.append(shifted.velocities[1:])
            acc.append(shifted.accelerations[1:])
            before.append(shifted.accelerations_before[1:])
            end = shifted.end_time
        return JointTrajectory(first.joint_names, np.concatenate(times), np.vstack(pos), np.vstack(vel),
                               np.vstack(acc), np.vstack(before))
