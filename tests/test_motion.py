"""Motion layer: quintics, trajectories, synchronized PTP, blending and time scaling."""

import math
import subprocess
import sys
import warnings

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from pianohand.errors import ConfigError, LimitViolation, TrajectoryError
from pianohand.motion import (
    BlendWarning,
    Bump,
    JointLimits,
    JointTrajectory,
    blend,
    densify,
    fit_to_onsets,
    ptp,
    ptp_profile,
    quintic_coefficients,
    quintic_evaluate,
    resample,
    scale,
    scale_factors,
    scale_to_duration,
    scale_to_notes,
    single_joint_duration,
    smoothstep5,
    whole_note_length,
)

RTOL = 1e-9
finite = st.floats(-2.0, 2.0, allow_nan=False, allow_subnormal=False)


def names(n):
    return tuple(f"j{i}" for i in range(n))


@st.composite
def problems(draw, max_joints=8, proportional=False):
    """Random start, goal and limits; ``proportional`` gives every joint the same limits."""
    n = draw(st.integers(1, max_joints))
    start = draw(arrays(float, n, elements=finite))
    goal = draw(arrays(float, n, elements=finite))
    # Some joints do not move at all.
    still = draw(arrays(bool, n))
    goal = np.where(still, start, goal)
    pos = st.floats(0.05, 20.0)
    if proportional:
        v, a, d = draw(pos), draw(pos), draw(pos)
        lim = JointLimits(names(n), np.full(n, v), np.full(n, a), np.full(n, d))
    else:
        lim = JointLimits(
            names(n),
            draw(arrays(float, n, elements=pos)),
            draw(arrays(float, n, elements=pos)),
            draw(arrays(float, n, elements=pos)),
        )
    return start, goal, lim


def dense_max(traj, n=64):
    """Largest |v| and |a| sampled at n points per interval, both sides of every knot
    (an independent check of :meth:`JointTrajectory.extrema`)."""
    if traj.times.size == 1:
        return np.abs(traj.velocities[0]), np.abs(traj.accelerations[0])
    u = np.linspace(0.0, 1.0, n + 1)
    t = (traj.times[:-1, None] + np.diff(traj.times)[:, None] * u).reshape(-1)
    r, left = traj.sample(t, "right"), traj.sample(t, "left")
    return (
        np.maximum(np.abs(r.velocities).max(0), np.abs(left.velocities).max(0)),
        np.maximum(np.abs(r.accelerations).max(0), np.abs(left.accelerations).max(0)),
    )


def float_floor(traj):
    """Sampling resolution: eq. 2.10 over an interval of length h turns the rounding of its
    two knot positions (ε·|p| each) into up to (6·10 + 12·15 + 20·6)·2·ε·|p|/h² of
    acceleration, and (3·10 + 4·15 + 5·6)·2·ε·|p|/h of velocity."""
    if traj.times.size < 2:
        return 0.0, 0.0
    h = np.diff(traj.times).min()
    # Rounding of the knot times (ulp of |t|) shifts positions by up to |v|·ε·|t|.
    e = np.finfo(float).eps * (
        max(1.0, np.abs(traj.positions).max()) + np.abs(traj.velocities).max() * np.abs(traj.times).max()
    )
    return 240 * e / h, 720 * e / (h * h)


# -- quintic ---------------------------------------------------------------------------


@settings(max_examples=300)
@given(arrays(float, 6, elements=st.floats(-10, 10)), st.floats(0.01, 5.0))
def test_quintic_meets_six_boundary_conditions_and_eq_2_10(state, duration):
    p0, v0, a0, p1, v1, a1 = state
    b = quintic_coefficients(p0, v0, a0, p1, v1, a1, duration)
    for s, want in ((0.0, (p0, v0, a0)), (1.0, (p1, v1, a1))):
        got = quintic_evaluate(b, s, duration)
        for g, w in zip(got, want):
            assert (
                abs(g - w)
                <= 1e-9
                * max(
                    1.0,
                    abs(w),
                    abs(p0),
                    abs(p1),
                    abs(v0) * duration,
                    abs(a0) * duration**2,
                    abs(v1) * duration,
                    abs(a1) * duration**2,
                )
                / min(1.0, duration) ** 2
            )
    # Eq. 2.10 is the inverse of the matrix of eq. 2.7 applied to the boundary states.
    A = np.array(
        [
            [1, 0, 0, 0, 0, 0],
            [0, 1, 0, 0, 0, 0],
            [0, 0, 2, 0, 0, 0],
            [1, 1, 1, 1, 1, 1],
            [0, 1, 2, 3, 4, 5],
            [0, 0, 2, 6, 12, 20],
        ],
        float,
    )
    rhs = np.array([p0, v0 * duration, a0 * duration**2, p1, v1 * duration, a1 * duration**2])
    assert np.allclose(b, np.linalg.solve(A, rhs), rtol=1e-9, atol=1e-9 * max(1.0, np.abs(rhs).max()))


@given(st.floats(-1.0, 2.0))
def test_smoothstep5_bounds_and_ends(s):
    v = float(smoothstep5(s))
    assert 0.0 <= v <= 1.0
    assert smoothstep5(0.0) == 0.0 and smoothstep5(1.0) == 1.0
    if s <= 0.0:
        assert v == 0.0
    if s >= 1.0:
        assert v == 1.0


# -- JointTrajectory -------------------------------------------------------------------


def test_trajectory_rejects_bad_input_clearly():
    with pytest.raises(TrajectoryError, match="strictly increasing"):
        JointTrajectory(("a",), [0.0, 1.0, 1.0], [0, 1, 2], [0, 0, 0], [0, 0, 0])
    with pytest.raises(TrajectoryError, match="NaN"):
        JointTrajectory(("a",), [0.0, 1.0], [0, float("nan")], [0, 0], [0, 0])
    with pytest.raises(TrajectoryError, match="shape"):
        JointTrajectory(("a", "b"), [0.0, 1.0], [[0, 1, 2], [1, 2, 3]], [[0, 0], [0, 0]], [[0, 0], [0, 0]])
    with pytest.raises(TrajectoryError, match="distinct"):
        JointTrajectory(("a", "a"), [0.0], [[0, 0]], [[0, 0]], [[0, 0]])


def test_limit_check_names_joint_and_time():
    lim = JointLimits(("slow", "fast"), [0.5, 10.0], [1.0, 10.0])
    traj = ptp([0.0, 0.0], [1.0, 1.0], JointLimits(("slow", "fast"), [1.0, 10.0], [1.0, 10.0]))
    with pytest.raises(LimitViolation, match=r"joint slow exceeds its velocity limit 0\.5/s at t=\d"):
        traj.check_limits(lim)
    traj.check_limits(JointLimits(("slow", "fast"), [1.0, 10.0], [1.0, 10.0]))


@settings(max_examples=200)
@given(problems(max_joints=4), st.floats(-3.0, 3.0))
def test_shift_and_concatenate_keep_the_curve(problem, dt):
    start, goal, lim = problem
    there = ptp(start, goal, lim)
    back = ptp(goal, start, lim)
    both = JointTrajectory.concatenate([there.shifted(dt), back])
    assert both.start_time == pytest.approx(dt) and both.duration == pytest.approx(there.duration + back.duration)
    assert np.all(np.diff(both.times) > 0)
    t = np.linspace(0, there.duration, 7)
    assert np.allclose(both.sample(dt + t).positions, there.sample(t).positions, atol=1e-12)
    assert np.allclose(
        both.sample(dt + there.duration + t * back.duration / max(there.duration, 1e-12)).positions,
        back.sample(t * back.duration / max(there.duration, 1e-12)).positions,
        atol=1e-9,
    )


# -- PTP -------------------------------------------------------------------------------


@settings(max_examples=300)
@given(problems(), st.floats(0.05, 1.0), st.floats(0.05, 1.0))
def test_ptp_respects_every_joints_own_limits_and_boundaries(problem, vs, acs):
    start, goal, lim = problem
    traj = ptp(start, goal, lim, vs, acs)
    # Boundary positions exact; start and end at rest.
    assert np.all(np.abs(traj.sample(traj.start_time).positions - start) <= 1e-12)
    assert np.all(np.abs(traj.sample(traj.end_time).positions - goal) <= 1e-12)
    assert np.all(traj.velocities[0] == 0) and np.all(traj.velocities[-1] == 0)
    assert np.all(traj.accelerations_before[0] == 0) and np.all(traj.accelerations[-1] == 0)
    # The knots carry the exact profile: within 1e-9 relative.
    assert np.all(np.abs(traj.velocities) <= lim.velocity * vs * (1 + RTOL))
    for acc in (traj.accelerations, traj.accelerations_before):
        assert np.all(np.abs(acc) <= np.maximum(lim.acceleration, lim.deceleration) * acs * (1 + RTOL))
    # Sampled between knots: the same, up to the float resolution of the knot positions.
    vmax, amax = dense_max(traj)
    fv, fa = float_floor(traj)
    assert np.all(vmax <= lim.velocity * vs * (1 + RTOL) + fv)
    assert np.all(amax <= np.maximum(lim.acceleration, lim.deceleration) * acs * (1 + RTOL) + fa)
    # Acceleration and deceleration phases each respect their own limit.
    prof = ptp_profile(start, goal, lim.scaled(vs, acs))
    assert np.all(np.abs(prof.acceleration) <= lim.acceleration * acs * (1 + RTOL))
    assert np.all(np.abs(prof.deceleration) <= lim.deceleration * acs * (1 + RTOL))
    # All joints start and end together: every moving joint is still moving just after
    # the start and just before the end, and still joints never move.
    moving = np.abs(goal - start) > 1e-12
    if traj.duration > 0:
        inner = traj.sample(traj.duration * np.array([1e-6, 0.01, 0.5, 0.99, 1 - 1e-6])).velocities
        assert np.all(np.abs(inner[:, moving]) > 0)
        assert np.all(inner[:, ~moving] == 0)
        # Joints on the leader's phases switch when it does.
        sync = prof.synchronized & moving
        assert np.all(prof.t_accel[sync] == prof.t_accel[prof.leader])
        assert np.all(prof.t_cruise[sync] == prof.t_cruise[prof.leader])
    # Exactly the leader's own time-optimal duration; never slower than the strictest-limit
    # (Pilz) plan.
    alone = single_joint_duration(goal - start, lim.velocity * vs, lim.acceleration * acs, lim.deceleration * acs)
    assert traj.duration == pytest.approx(np.max(alone), rel=1e-12, abs=1e-15)
    strict = JointLimits.uniform(lim.names, lim.velocity.min(), lim.acceleration.min(), lim.deceleration.min())
    assert traj.duration <= ptp(start, goal, strict, vs, acs).duration * (1 + 1e-12)


@settings(max_examples=300)
@given(problems(proportional=True))
def test_ptp_leader_duration_matches_closed_form(problem):
    start, goal, lim = problem
    traj = ptp(start, goal, lim)
    d = np.abs(goal - start).max()
    v, a, dd = lim.velocity[0], lim.acceleration[0], lim.deceleration[0]
    if v * v * (0.5 / a + 0.5 / dd) <= d:
        closed = v / a + v / dd + (d - v * v * (0.5 / a + 0.5 / dd)) / v  # trapezoid
    else:
        closed = math.sqrt(2 * d * (a + dd) / (a * dd))  # triangle
    assert traj.duration == pytest.approx(closed if d > 1e-12 else 0.0, rel=1e-12, abs=1e-15)
    prof = ptp_profile(start, goal, lim)
    assert prof.duration == pytest.approx(prof.leader_duration, rel=1e-12, abs=1e-15)


def test_ptp_uses_each_joints_own_limits_not_the_strictest():
    # Joint b is slow but moves little: it must not slow the leader down (Pilz would).
    lim = JointLimits(("a", "b"), [2.0, 0.2], [8.0, 0.8])
    traj = ptp([0.0, 0.0], [1.0, 0.05], lim)
    assert traj.duration == pytest.approx(single_joint_duration(1.0, 2.0, 8.0, 8.0), rel=1e-12)
    pilz = ptp([0.0, 0.0], [1.0, 0.05], JointLimits.uniform(("a", "b"), 0.2, 0.8))
    assert pilz.duration > 4 * traj.duration


def test_a_joint_that_cannot_follow_the_leaders_phases_uses_its_own():
    # b leads (1.41 s); on b's long phases a would need 1.41 rad/s > its 1 rad/s limit.
    lim = JointLimits(("a", "b"), [1.0, 10.0], [100.0, 1.0])
    prof = ptp_profile(np.zeros(2), np.array([1.0, 0.5]), lim)
    assert prof.leader == 1 and prof.duration == pytest.approx(math.sqrt(2.0), rel=1e-12)
    assert list(prof.synchronized) == [False, True]
    assert abs(prof.peak_velocity[0]) <= 1.0 and abs(prof.acceleration[0]) <= 100.0
    traj = ptp(np.zeros(2), np.array([1.0, 0.5]), lim)
    traj.check_limits(lim)
    assert np.allclose(traj.positions[-1], [1.0, 0.5], atol=0) and traj.duration == prof.duration


def test_ptp_zero_motion_and_still_joints():
    lim = JointLimits.uniform(names(3), 1.0, 2.0)
    still = ptp([0.3, 0.1, -0.2], [0.3, 0.1, -0.2], lim)
    assert still.duration == 0.0 and still.times.size == 1
    moving = ptp([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], lim)
    tight = JointLimits(names(3), [1.0, 1e-3, 1e-3], [2.0, 1e-3, 1e-3])
    assert ptp([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], tight).duration == moving.duration
    with pytest.raises(ConfigError, match="scaling must be in"):
        ptp([0.0] * 3, [1.0] * 3, lim, velocity_scaling=0.0)


# -- blending --------------------------------------------------------------------------


@st.composite
def sequences(draw):
    n = draw(st.integers(1, 5))
    k = draw(st.integers(2, 4))
    pts = draw(arrays(float, (k + 1, n), elements=finite))
    pos = st.floats(0.2, 10.0)
    lim = JointLimits(names(n), draw(arrays(float, n, elements=pos)), draw(arrays(float, n, elements=pos)))
    scaling = draw(st.floats(0.2, 1.0))
    radius = draw(st.floats(0.0, 1.5))
    return pts, lim, scaling, radius


@settings(max_examples=200, deadline=None)
@given(sequences())
def test_blend_is_continuous_within_limits_and_never_slower(seq):
    pts, lim, scaling, radius = seq
    motions = [ptp(pts[i], pts[i + 1], lim, scaling, scaling) for i in range(len(pts) - 1)]
    assume(all(m.duration > 0 for m in motions))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", BlendWarning)
        out = blend(motions, radius, lim)
    traj = out.trajectory
    assert np.all(np.diff(traj.times) > 0)
    fv, fa = float_floor(traj)
    vmax, _, amax, _ = traj.extrema()
    assert np.all(vmax <= lim.velocity * (1 + RTOL) + fv) and np.all(amax <= lim.acceleration * (1 + RTOL) + fa)
    vmax, amax = dense_max(traj)
    assert np.all(vmax <= lim.velocity * (1 + RTOL) + fv) and np.all(amax <= lim.acceleration * (1 + RTOL) + fa)
    assert traj.duration <= out.stop_and_go_duration + 1e-12
    assert out.saved == pytest.approx(sum(j.overlap for j in out.junctions), abs=1e-9)
    assert np.allclose(traj.positions[0], pts[0], atol=1e-12) and np.allclose(traj.positions[-1], pts[-1], atol=1e-12)
    # At both borders of every window the blend takes over the motions' own states: the
    # knot where a window starts holds the first motion's state on both sides, the knot
    # where it ends the second motion's.
    clock = 0.0
    for j, m, nxt in zip(out.junctions, motions, motions[1:]):
        if j.overlap > 0:
            t_in = clock + m.duration - j.tail
            t_out = t_in + j.tail + j.head - j.overlap
            for t, motion, local in ((t_in, m, m.duration - j.tail), (t_out, nxt, j.head)):
                k = int(np.argmin(np.abs(traj.times - t)))
                assert abs(traj.times[k] - t) <= 1e-9
                right, left = motion.sample(local, "right"), motion.sample(local, "left")
                assert np.all(np.abs(traj.positions[k] - right.positions) <= 1e-9)
                assert np.all(np.abs(traj.velocities[k] - right.velocities) <= 1e-9)
                # (At a motion's very start or end the other side belongs to its neighbour.)
                if local < motion.duration:
                    assert np.all(np.abs(traj.accelerations[k] - right.accelerations) <= 1e-9)
                if local > 0:
                    assert np.all(np.abs(traj.accelerations_before[k] - left.accelerations) <= 1e-9)
        clock += m.duration - j.overlap


def test_blend_saves_time_on_a_random_30_joint_20_segment_sequence():
    rng = np.random.default_rng(7)
    n = 30
    lim = JointLimits(names(n), rng.uniform(0.5, 3.0, n), rng.uniform(2.0, 20.0, n))
    pts = rng.uniform(-1.0, 1.0, (21, n))
    motions = [ptp(pts[i], pts[i + 1], lim, 0.5, 0.5) for i in range(20)]
    out = blend(motions, 1.0, lim)
    out.trajectory.check_limits(lim)
    assert out.saved > 0.1 * out.stop_and_go_duration
    assert sum(j.overlap > 0 for j in out.junctions) >= 15


@settings(max_examples=60, deadline=None)
@given(sequences(), st.floats(1.0, 3.0))
def test_blend_respects_a_deceleration_limit_apart_from_the_acceleration_limit(seq, ratio):
    pts, lim, scaling, radius = seq
    lim = JointLimits(lim.names, lim.velocity, lim.acceleration, lim.acceleration * ratio)
    motions = [ptp(pts[i], pts[i + 1], lim, scaling, scaling) for i in range(len(pts) - 1)]
    assume(all(m.duration > 0 for m in motions))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", BlendWarning)
        out = blend(motions, radius, lim)
    fv, fa = float_floor(out.trajectory)
    assert out.trajectory.limit_violation(lim, rtol=RTOL + fa / lim.acceleration.min()) is None


def test_blend_finds_large_overlaps_when_small_ones_fail():
    # One joint going on in the same direction at full speed: only overlaps of about 80-96 %
    # of the window keep within the limits.
    lim = JointLimits.uniform(names(1), 1.0, 1.0)
    out = blend([ptp([0.0], [1.0], lim), ptp([1.0], [2.0], lim)], 0.5, lim)
    assert out.saved > 0.7
    out.trajectory.check_limits(lim, rtol=1e-9)


def test_zero_length_parts_concatenate():
    lim = JointLimits.uniform(names(1), 1.0, 1.0)
    a, still, b = ptp([0.0], [1.0], lim), ptp([1.0], [1.0], lim), ptp([1.0], [0.0], lim)
    both = JointTrajectory.concatenate([a, still, b])
    assert both.duration == pytest.approx(a.duration + b.duration)
    with pytest.raises(ConfigError, match="radii"):
        blend([a, b], [0.1, 0.2, 0.3], lim)


def test_blend_radius_too_large_is_clamped_with_a_warning():
    lim = JointLimits.uniform(names(2), 1.0, 1.0)
    a = ptp([0.0, 0.0], [0.2, 0.1], lim, 0.5, 0.5)
    b = ptp([0.2, 0.1], [0.5, 0.3], lim, 0.5, 0.5)
    with pytest.warns(BlendWarning, match="clamped"):
        out = blend([a, b], 10.0, lim)
    assert out.junctions[0].clamped and out.trajectory.duration < a.duration + b.duration
    out.trajectory.check_limits(lim)


def test_a_reversing_joint_at_full_speed_is_joined_stop_and_go_rather_than_exceed_limits():
    # A joint at its acceleration limit that reverses at the junction cannot be blended:
    # mixing the two motions would need up to 4.75x its acceleration.
    lim = JointLimits.uniform(names(1), 1.0, 1.0)
    out = blend([ptp([0.0], [1.0], lim), ptp([1.0], [0.0], lim)], 0.3, lim)
    assert out.saved == 0.0 and out.junctions[0].overlap == 0.0
    out.trajectory.check_limits(lim)


# -- time scaling ----------------------------------------------------------------------


@settings(max_examples=200)
@given(problems(max_joints=4), st.floats(0.05, 30.0))
def test_scaling_to_a_duration_is_exact_and_keeps_the_path(problem, target):
    start, goal, lim = problem
    traj = ptp(start, goal, lim)
    assume(traj.duration > 1e-3)
    out = scale_to_duration(traj, target)
    assert abs(out.duration - target) <= 1e-9
    f = traj.duration / target
    assert np.allclose(out.velocities, traj.velocities * f, rtol=1e-12, atol=0)
    assert np.allclose(out.accelerations, traj.accelerations * f * f, rtol=1e-12, atol=0)
    t = np.linspace(0.0, traj.duration, 11)
    assert np.allclose(out.sample(t / f).positions, traj.sample(t).positions, atol=1e-12)
    dense = densify(out)
    assert np.diff(dense.times).max() <= 0.1 + 1e-12
    assert np.allclose(dense.sample(t / f).positions, traj.sample(t).positions, atol=1e-9)
    if f <= 1:  # slowed down: still within limits
        assert dense.limit_violation(lim, rtol=RTOL) is None
    at_rate = resample(out, 500.0)
    assert np.diff(at_rate.times).max() <= 1 / 500 + 1e-12 and at_rate.end_time == out.end_time


def test_thesis_whole_note_scaling_eq_3_5_and_3_6():
    lim = JointLimits.uniform(names(1), 1.0, 2.0)
    segs = [ptp([0.0], [0.5], lim), ptp([0.5], [0.0], lim), ptp([0.0], [1.0], lim)]
    # v = 1, a = 2: half a radian takes 1.0 s (ramps just meet), one radian 1.5 s.
    assert [s.duration for s in segs] == pytest.approx([1.0, 1.0, 1.5], abs=1e-12)
    divisors = [4, 4, 2]  # quarter, quarter, half
    whole = whole_note_length([s.duration for s in segs], divisors)
    assert whole == pytest.approx(4.0, abs=1e-12)  # the quarters need a 4 s whole note, the half only 3 s
    _, factors = scale_factors([s.duration for s in segs], divisors)
    assert np.all(factors <= 1 + 1e-12) and np.isclose(factors.max(), 1.0)
    whole2, scaled = scale_to_notes(segs, divisors)
    assert whole2 == whole
    for s, d in zip(scaled, divisors):
        assert s.duration == pytest.approx(whole / d, abs=1e-12)


def test_fit_to_onsets_slows_the_score_just_enough():
    lim = JointLimits.uniform(names(1), 1.0, 2.0)
    segs = [ptp([0.0], [1.0], lim), ptp([1.0], [0.9], lim)]
    onsets = [0.0, 1.0, 2.0]  # the first segment needs more than 1 s
    fit = fit_to_onsets(segs, onsets)
    assert fit.slowdown == pytest.approx(segs[0].duration / 1.0) and fit.bottleneck == 0
    assert fit.segments[0].duration == pytest.approx(segs[0].duration, abs=1e-12)
    assert fit.segments[1].start_time == pytest.approx(fit.onsets[1]) and fit.segments[1].end_time == pytest.approx(
        fit.onsets[2]
    )
    easy = fit_to_onsets(segs, [0.0, 10.0, 20.0])
    assert easy.slowdown == 1.0
    with pytest.raises(ConfigError, match="too fast"):
        fit_to_onsets(segs, onsets, allow_slowdown=False)
    with pytest.raises(ConfigError, match="strictly increasing"):
        fit_to_onsets(segs, [0.0, 1.0, 1.0])


def test_scale_follows_eq_3_6():
    lim = JointLimits.uniform(names(2), 1.0, 2.0)
    traj = ptp([0.0, 0.0], [1.0, -0.5], lim)
    out = scale(traj, 0.5)
    assert np.allclose(out.times, traj.times / 0.5)
    assert np.allclose(out.velocities, traj.velocities * 0.5) and np.allclose(
        out.accelerations, traj.accelerations * 0.25
    )


def test_motion_never_imports_mujoco():
    code = "import sys, pianohand.motion; sys.exit('mujoco' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


_move = st.one_of(st.just(0.0), st.floats(0.01, 1.0), st.floats(-1.0, -0.01))


@settings(max_examples=40, deadline=None)
@given(st.lists(_move, min_size=4, max_size=4), st.one_of(st.just(0.0), st.floats(1e-3, 0.5)))
def test_stack_reproduces_its_parts_exactly(deltas, shift):
    """Two PTPs on disjoint joints, one started later, stacked: every joint follows its
    own part (at rest outside it), and the limits the parts keep still hold. (Knots
    closer than STACK_MERGE are merged, which distorts an interval of that order; the
    moves and shifts here keep knots at least a millisecond apart or together.)"""
    lim = JointLimits.uniform(("a", "b", "c", "d"), 2.0, 10.0)
    first = ptp(np.zeros(2), np.array(deltas[:2]), lim.subset(("a", "b")), joint_names=("a", "b"))
    second = ptp(np.zeros(2), np.array(deltas[2:]), lim.subset(("c", "d")), joint_names=("c", "d"))
    both = JointTrajectory.stack([(first, 0.0), (second, shift)], ("a", "b", "c", "d"))
    t = np.linspace(0.0, both.end_time, 97)
    got = both.sample(t).positions
    assert np.allclose(got[:, :2], first.sample(t).positions, atol=1e-9)
    # Knots closer than STACK_MERGE are merged: a part may move by up to that in time.
    assert np.allclose(got[:, 2:], second.sample(np.clip(t - shift, 0.0, None)).positions, atol=5e-6)
    assert both.limit_violation(lim, rtol=1e-2) is None  # merged knots may distort a tiny interval


# -- bumps ----------------------------------------------------------------------------
@given(st.integers(3, 8), st.integers(3, 8))
def test_a_bump_rests_at_both_ends_and_peaks_at_one(rise, fall):
    bump = Bump(rise, fall)
    b, db, d2b = bump(np.array([0.0, 1.0]))
    assert np.array_equal(b, [0.0, 0.0]) and np.array_equal(db, [0.0, 0.0]) and np.array_equal(d2b, [0.0, 0.0])
    top = rise / (rise + fall)
    peak, slope, _ = bump(np.array([top]))
    assert math.isclose(float(peak[0]), 1.0, rel_tol=1e-12) and abs(float(slope[0])) < 1e-9
    s = np.linspace(0.0, 1.0, 2001)
    values = bump(s)[0]
    assert values.min() >= 0.0 and values.max() <= 1.0 + 1e-12
    assert int(np.argmax(values)) == int(round(top * 2000))


@given(st.integers(3, 6), st.integers(3, 6), st.floats(0.02, 0.98))
def test_a_bumps_derivatives_are_its_slope_and_curvature(rise, fall, s):
    bump, h = Bump(rise, fall), 1e-6
    (b0, v0, _), (b1, v1, _) = bump(np.array([s - h])), bump(np.array([s + h]))
    _, v, a = bump(np.array([s]))
    assert math.isclose(float((b1 - b0)[0] / (2 * h)), float(v[0]), rel_tol=1e-5, abs_tol=1e-5)
    assert math.isclose(float((v1 - v0)[0] / (2 * h)), float(a[0]), rel_tol=1e-4, abs_tol=1e-3)


@given(st.floats(0.001, 0.05), st.floats(0.2, 5.0), st.floats(2.0, 60.0), st.integers(3, 6), st.integers(3, 6))
def test_a_bump_over_its_shortest_duration_stays_within_the_limits(height, velocity, acceleration, rise, fall):
    bump = Bump(rise, fall)
    T = bump.shortest(height, velocity, acceleration)
    _, db, d2b = bump(np.linspace(0.0, 1.0, 4001))
    assert np.max(np.abs(height * db / T)) <= velocity * (1 + 1e-9)
    assert np.max(np.abs(height * d2b / T**2)) <= acceleration * (1 + 1e-9)
    # And one limit is reached: it is the shortest.
    assert max(np.max(np.abs(height * db / T)) / velocity, np.max(np.abs(height * d2b / T**2)) / acceleration) > 0.999


def test_a_bump_needs_exponents_of_three():
    with pytest.raises(ValueError, match="at least 3"):
        Bump(2, 3)
