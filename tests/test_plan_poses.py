"""pianohand.plan.poses: choosing a chord's hover pose."""

import numpy as np
import pytest

from pianohand.plan import Planner
from pianohand.plan.poses import COMPOSITE_TOLERANCE
from pianohand.scene import build_scene
from pianohand.score import Note


@pytest.fixture(scope="module")
def planner():
    return Planner(build_scene(keyboard="48-84"))


def _note(finger: int, pitch: int) -> Note:
    return Note(0.0, 1.0, pitch, 64, finger=finger)


def test_one_finger_presses_from_its_press_pose(planner):
    chooser = planner.chooser
    choice = chooser.choose({2: 62}, set(), None, {})
    assert choice.found and choice.reason == "" and choice.held == {}
    assert np.array_equal(choice.pose, planner.poses.pose(2, 62))
    assert chooser.choose({2: 62}, set(), None, {}) is choice  # kept: the same pose for the same targets
    assert chooser.in_press_pose(choice.pose, _note(2, 62))
    assert not chooser.in_press_pose(choice.pose, _note(3, 64))  # finger 3 is raised there
    # Slid along the keyboard, the same finger stands as in its press pose over another white key.
    assert chooser.in_press_pose(planner.poses.pose(2, 72), _note(2, 72))


def test_press_poses_are_read_only_and_a_chosen_pose_is_its_own(planner):
    found = planner.poses.find(3, 64)
    with pytest.raises(ValueError):
        found.q[0] = 1.0
    pose = planner.chooser.unheld({3: 64}, set(), None).pose
    assert pose is not found.q and np.array_equal(pose, found.q)
    pose[0] += 0.0  # writable


def test_fingers_of_one_hand_position_combine_their_press_poses(planner):
    keys = {2: 62, 3: 64, 4: 65, 5: 67}  # each finger's white reference key: one shared position
    choice = planner.chooser.choose(keys, set(), None, {})
    assert choice.found
    assert all(planner.chooser.in_press_pose(choice.pose, _note(f, k)) for f, k in keys.items())
    for f, k in keys.items():
        tip = planner.ik.fingertip(choice.pose, f)
        assert np.linalg.norm(tip - planner.ik.target(f, k).point) <= COMPOSITE_TOLERANCE


def test_a_spread_chord_takes_an_ik_pose_off_its_press_poses(planner):
    keys = {2: 60, 3: 64, 5: 67}
    choice = planner.chooser.choose(keys, set(), None, {})
    assert choice.found
    assert not any(planner.chooser.in_press_pose(choice.pose, _note(f, k)) for f, k in keys.items())
    for f, k in keys.items():  # but over every key
        assert np.linalg.norm(planner.ik.fingertip(choice.pose, f) - planner.ik.target(f, k).point) < 1e-3


def test_held_fingers_keep_their_keys_under_a_new_chord(planner):
    """Legato: finger 2 holds D4 down while finger 4 takes A4 — a pose that keeps the held
    fingertip where it was, and says it keeps the held note."""
    before = planner.chooser.choose({2: 62}, set(), None, {}).pose
    choice = planner.chooser.choose({4: 69}, set(), before, {2: 0})
    assert choice.found and choice.held == {2: 0}
    assert np.linalg.norm(planner.ik.fingertip(choice.pose, 2) - planner.ik.fingertip(before, 2)) < 1e-3
    assert np.linalg.norm(planner.ik.fingertip(choice.pose, 4) - planner.ik.target(4, 69).point) < 1e-3


def test_a_held_finger_given_a_new_key_is_released_not_refused(planner):
    """Polyphony within one hand: finger 2 holds D4 and finger 3 holds E4; the next hand
    position gives finger 2 F4. E4 stays down; D4 is let go (its finger moves on)."""
    before = planner.chooser.choose({2: 62, 3: 64}, set(), None, {}).pose
    choice = planner.chooser.choose({2: 65, 4: 67}, set(), before, {2: 0, 3: 1})
    assert choice.found and choice.held == {3: 1}
    assert np.linalg.norm(planner.ik.fingertip(choice.pose, 3) - planner.ik.fingertip(before, 3)) < 1e-3
    assert np.linalg.norm(planner.ik.fingertip(choice.pose, 2) - planner.ik.target(2, 65).point) < 1e-3


def test_no_pose_comes_with_its_reason(planner):
    choice = planner.chooser.choose({1: 48, 5: 84}, set(), None, {})  # three octaves in one hand
    assert not choice.found and choice.pose is None
    assert "finger" in choice.reason and choice.held == {}
