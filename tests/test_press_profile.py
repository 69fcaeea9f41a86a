"""pianohand.press.profile: one press's shape in time, shared by collection and planning."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pianohand.plan import Planner
from pianohand.press.profile import (
    HOLD_EASE,
    HOLD_PUSH,
    PressTimes,
    ease_phase,
    hold_reference,
    lift_phase,
    press_phase,
)
from pianohand.scene import build_scene
from pianohand.score import Note, Score

HOVER, GOAL = np.array([0.1, 0.4]), np.array([0.9, 1.6])


def test_each_phase_starts_and_ends_where_the_next_takes_over():
    stopped, held = np.array([0.5, 1.0]), np.array([0.55, 1.1])
    ends = np.array([0.0, 1.0])
    assert np.array_equal(press_phase(ends * 0.3, 0.3, HOVER, GOAL), [[0.0, 0.0], GOAL - HOVER])
    assert np.allclose(ease_phase(ends * HOLD_EASE, HOVER, stopped, held), [stopped - HOVER, held - HOVER])
    assert np.allclose(lift_phase(ends * 0.08, 0.08, HOVER, held), [held - HOVER, [0.0, 0.0]])


def test_the_hold_lies_hold_push_along_the_press_beyond_the_note_on():
    at = np.array([0.5, 1.0])
    held = hold_reference(at, HOVER, GOAL)
    assert np.linalg.norm(held - at) == pytest.approx(HOLD_PUSH)
    direction = (GOAL - HOVER) / np.linalg.norm(GOAL - HOVER)
    assert np.allclose(held - at, HOLD_PUSH * direction)  # along the press, forward
    assert np.array_equal(hold_reference(at, HOVER, HOVER), at)  # no direction: no push


@settings(max_examples=200, deadline=None)
@given(st.floats(0.05, 1.5), st.floats(0.01, 1.0), st.floats(0.0, 1.5), st.floats(0.03, 0.2))
def test_a_press_is_continuous_and_ends_at_the_hover_pose(duration, delay, held_for, lift_time):
    """Sampled at 500 Hz from before its start to past its lift: zero before and after, and
    no step larger than its fastest phase allows."""
    start = 1.0
    t = PressTimes.for_note(start, duration, start + delay, start + delay + held_for, lift_time)
    times = np.arange(0.0, start + delay + held_for + lift_time + 0.5, 0.002)
    stopped = HOVER + t.reached * (GOAL - HOVER)
    held = hold_reference(stopped, HOVER, GOAL)
    q = np.zeros((times.size, 2))
    segments = t.segments(times, HOVER, GOAL, stopped, held)
    for rows, offsets in segments:
        q[rows] += offsets
    assert np.all(q[times < start] == 0.0) and np.all(q[times >= t.lift_start + lift_time] == 0.0)
    if t.lift_start >= start + t.stop + HOLD_EASE:  # held before the lift: one continuous reference
        speed = 1.875 * max(np.max(np.abs(GOAL - HOVER)) / duration, 1.0 / HOLD_EASE, 1.0 / lift_time) * 2.0
        assert np.max(np.abs(np.diff(q, axis=0))) <= speed * 0.002 + 1e-12


def test_the_planner_presses_along_the_profile():
    """A note from its press pose: the press joints are the pose plus the profile's
    offsets, bit for bit, the same functions the collection presses with."""
    planner = Planner(build_scene(keyboard="48-72"))
    plan = planner.plan(Score((Note(0.0, 0.5, 64, 70, finger=3),)))
    (n,) = plan.notes
    idx = planner.joints.press[3]
    pose = plan.q[0]
    own = planner.poses.pose(3, 64)[idx]
    goal = pose[idx] + planner.joints.press_goal(3, n.params) - own
    t = PressTimes.for_note(n.press_start, n.params.time_from_start, n.onset, n.lift_start, planner.lift_time)
    rows, offsets = t.segments(plan.times, pose[idx], goal, pose[idx], pose[idx])[0]
    assert rows.stop > rows.start
    assert np.array_equal(plan.q[rows, idx], pose[idx] + offsets)
