"""Inverse kinematics: fingertips over keys, chords, holds, minimal motion, clear failures."""

import math

import mujoco
import numpy as np
import pytest

from pianohand.errors import ConfigError
from pianohand.ik import HandIK, HoverSpec
from pianohand.ik.poses import PressPoses
from pianohand.ik.reach import crossing_reach, pair_reach
from pianohand.scene import KeyboardPose, build_scene


@pytest.fixture(scope="module")
def ik(scene):
    return HandIK(scene)


def test_every_finger_alone_over_two_octaves_around_middle_c(ik):
    worst = 0.0
    for finger in ("th", "ff", "mf", "rf", "lf"):
        for note in range(48, 73):
            r = ik.solve({finger: note})
            assert r.success, r.reason
            res = r.fingers[0]
            worst = max(worst, res.residual)
            # Over its key, within the heading limit, idle fingers clear of the keys.
            assert res.heading <= 2.5 * ik.spec.heading_tolerance
            assert min(r.clearance.values()) > 0.0
    assert worst <= 1e-7  # metres: far inside the 1 mm success tolerance


def test_hover_target_sits_over_the_key_in_the_full_scene(ik, scene):
    r = ik.solve({"ff": 61})
    data = scene.make_data()
    ik.to_scene_qpos(r.q, data)
    mujoco.mj_kinematics(scene.model, data)
    tip = scene.fingertip(data, "ff")
    key = scene.keyboard.key(61)
    site = scene.key_site(data, 61)
    assert np.linalg.norm(tip - r.fingers[0].target) < 1e-6
    # Over the black key's top surface, at the spec's depth and height above its skin.
    assert abs(tip[0] - site[0]) < 1e-6 and key.black
    assert tip[1] - site[1] == pytest.approx(ik.spec.black_depth, abs=1e-9)
    assert tip[2] - site[2] == pytest.approx(ik.spec.height + ik.hand.finger("ff").tip_radius, abs=1e-9)


@pytest.mark.parametrize(
    "chord",
    [
        {1: 60, 3: 64, 5: 67},  # C-E-G 1-3-5
        {1: 60, 2: 64, 3: 67, 5: 72},  # C-E-G-C 1-2-3-5
        {1: 66, 3: 70, 5: 73},  # F#-A#-C#, a black-key triad
        {2: 66, 3: 70, 4: 73},
    ],
)
def test_chords(ik, chord):
    r = ik.solve(chord)
    assert r.success, r.reason
    assert max(f.residual for f in r.fingers) <= 1e-4  # metres
    assert min(r.clearance.values()) > 0.005  # idle fingers well clear of the keys


def test_a_held_finger_stays_while_another_moves(ik):
    first = ik.solve({1: 60, 3: 64}, height=0.0)  # thumb down on C4
    held = first.fingers[0].position
    moved = ik.solve({3: 67}, holds={1: held}, previous=first.q)
    assert moved.success, moved.reason
    thumb = next(f for f in moved.fingers if f.finger.is_thumb)
    assert np.linalg.norm(thumb.position - held) <= 1e-3
    assert np.linalg.norm(ik.fingertip(moved.q, "mf") - moved.fingers[0].target) <= 1e-3


def test_minimal_motion_cuts_joint_travel_on_a_scale(ik):
    notes = [60, 62, 64, 65, 67, 69, 71, 72]
    fingers = [1, 2, 3, 1, 2, 3, 4, 5]
    travel = {}
    for minimal in (True, False):
        q, total = None, 0.0
        for f, n in zip(fingers, notes):
            r = ik.solve({f: n}, previous=q, minimal_motion=minimal)
            assert r.success, r.reason
            if q is not None:
                total += float(np.linalg.norm(r.q - q))
            q = r.q
        travel[minimal] = total / (len(notes) - 1)
    assert travel[True] < 0.8 * travel[False]


def test_unreachable_requests_name_finger_key_and_reason(ik, scene):
    wide = ik.solve({1: 60, 5: 84})
    assert not wide.success
    assert "C6" in wide.reason or "C4" in wide.reason
    assert "span too wide (24 semitones)" in wide.reason
    far = HandIK(build_scene(keyboard_pose=KeyboardPose(0.0, 0.25, 0.0, 0.0))).solve({2: 60})
    assert not far.success and "finger 2 (ff)" in far.reason and "C4" in far.reason
    assert "out of mount range" in far.reason
    with pytest.raises(ConfigError, match="two fingers on one key"):
        ik.solve({1: 60, 2: 60})
    with pytest.raises(ConfigError, match="not on this keyboard"):
        ik.solve({2: 10})
    with pytest.raises(ConfigError, match="unknown finger"):
        ik.solve({"toe": 60})
    with pytest.raises(ConfigError, match="given twice"):
        ik.solve({2: 60, "ff": 62})


def test_hover_spec_is_validated():
    with pytest.raises(ConfigError, match="hover height"):
        HoverSpec(height=0.2)
    with pytest.raises(ConfigError, match="heading_tolerance"):
        HoverSpec(heading_tolerance=math.pi)


def test_reach_table_spans_and_chords(ik):
    thumb_little = pair_reach(ik, 1, 5, 60, max_interval=12)
    # The thesis' hand reached C3-A3 (9 semitones) with thumb and little finger; this one
    # reaches at least that far.
    assert thumb_little.widest_white >= 9
    ring_little = pair_reach(ik, 4, 5, 60, max_interval=12)
    assert 0 < ring_little.widest_white < thumb_little.widest_white
    # Unlike the thesis' hand, this model lets the index cross over the thumb (see
    # docs/kinematics.md): the thumb swings under the palm without touching it.
    assert crossing_reach(ik, 2, 64, max_interval=2) == 2


def test_sliding_a_pose_keeps_the_finger_over_the_new_key():
    scene = build_scene(keyboard="48-84", keyboard_pose=KeyboardPose(x=0.01, y=-0.02, yaw=math.radians(4)))
    ik = HandIK(scene)
    r = ik.solve({2: 62})
    assert r.success
    for note in (50, 60, 74, 83):
        q = ik.slid(r.q, 2, 62, note)
        assert np.allclose(q[2:], r.q[2:])  # only the mount's x/y slides moved
        assert np.linalg.norm(ik.fingertip(q, 2) - ik.target(2, note).point) < 1e-9
    with pytest.raises(ConfigError, match="differ in colour"):
        ik.slid(r.q, 2, 62, 61)


def test_press_poses_do_not_depend_on_the_keyboard_preset():
    poses = [PressPoses(HandIK(build_scene(keyboard=kb))).reference(3, False)[1] for kb in ("53-72", "full")]
    assert np.allclose(poses[0][4:], poses[1][4:], atol=1e-8)  # joints beyond the mount


def test_fixed_joints_hold_in_every_solution(scene):
    ik = HandIK(scene, fixed={"LFJ5": 0.0})
    r = ik.solve({2: 60, 3: 65, 5: 69})
    assert r.success, r.reason
    assert r.q[ik.joint_names.index(f"{scene.hand.prefix}LFJ5")] == 0.0
    with pytest.raises(ConfigError, match="outside its range"):
        HandIK(scene, fixed={"LFJ5": -1.0})
