"""pianohand.plan.moves: moves between hover poses, over the keys where needed."""

import math

import numpy as np
import pytest

from pianohand.plan import OVER_HEIGHT, Planner
from pianohand.scene import build_scene


@pytest.fixture(scope="module")
def planner():
    return Planner(build_scene(keyboard="48-84"))


def _z(planner, move):
    return move.sample(np.linspace(0.0, move.duration, 400)).positions[:, planner.joints.mount_z]


def test_a_step_to_the_next_key_moves_straight_within_the_limits(planner):
    a, b = planner.poses.pose(2, 60), planner.poses.pose(2, 62)
    move = planner.mover.move(a, b)
    assert not planner.mover.sweeping(a, b)
    assert np.array_equal(move.positions[0], a) and np.array_equal(move.positions[-1], b)
    assert _z(planner, move).max() <= max(a[planner.joints.mount_z], b[planner.joints.mount_z]) + 1e-9
    assert move.limit_violation(planner.limits) is None
    assert planner.mover.move(a, b) is move  # kept: pieces return to the same poses


def test_a_leap_along_the_keyboard_goes_over_the_keys(planner):
    """C4 to C5 with finger 2: the fingertip would sweep an octave along the keys."""
    a, b = planner.poses.pose(2, 60), planner.poses.pose(2, 72)
    assert planner.mover.sweeping(a, b)
    move = planner.mover.move(a, b)
    z = planner.joints.mount_z
    assert math.isclose(float(_z(planner, move).max() - max(a[z], b[z])), OVER_HEIGHT, abs_tol=1e-6)
    assert np.allclose(move.positions[-1], b, atol=1e-12)
    assert move.limit_violation(planner.limits) is None


def test_fingertips_that_would_sweep_along_the_keys_go_over_them(planner):
    """From D4-F4-A4 to D#4-F#4-A#4 with fingers 2-3-5 the fingertips move about 60 mm along
    the keys near them: the hand lifts, changes posture up there and comes down."""

    def pose(keys):
        choice = planner.chooser.choose(dict(zip((2, 3, 5), keys)), set(), None, {})
        assert choice.found, choice.reason
        return choice.pose

    a, b = pose((62, 65, 69)), pose((63, 66, 70))
    assert planner.mover.sweeping(a, b)
    z = planner.joints.mount_z
    move = planner.mover.move(a, b)
    assert math.isclose(float(_z(planner, move).max() - max(a[z], b[z])), OVER_HEIGHT, abs_tol=1e-6)
    # Asked to (into or out of a hand press), a move that would stay goes over the keys too.
    one = planner.poses.pose(2, 60)
    over = planner.mover.move(one, planner.poses.pose(2, 62), over=True)
    assert math.isclose(float(_z(planner, over).max() - one[z]), OVER_HEIGHT, abs_tol=1e-6)
