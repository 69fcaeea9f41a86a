"""Press-ready positions and straight presses (pianohand.ik.ready, pianohand.press.straight,
.settled, .trial and .phrase): every finger hovers where it should with the hand placed, its
path goes straight down its key, and a press sounds its key alone, louder the faster it
descends."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pianohand.errors import ConfigError
from pianohand.hand.fingers import parse_finger
from pianohand.ik import HandIK
from pianohand.ik.ready import LIFT_TOLERANCE, finger_joints, press_ready
from pianohand.press.phrase import Strike, play_phrase
from pianohand.press.settled import settle
from pianohand.press.straight import PressPath, Stroke, depth_profile, press_path, timing
from pianohand.press.trial import run_press
from pianohand.scene import build_scene

FIVE = {1: 62, 2: 64, 3: 66, 4: 67, 5: 69}  # D4 E4 F#4 G4 A4: one black key


@pytest.fixture(scope="module")
def placed():
    scene = build_scene(keyboard="36-96")
    ik = HandIK(scene)
    position = press_ready(ik, FIVE)
    return scene, ik, position


def _others(ik, finger) -> np.ndarray:
    own = set(finger_joints(ik, finger))
    return np.array([j for j, n in enumerate(ik.joint_names) if n not in own])


def test_each_finger_hovers_over_its_key_with_the_hand_placed_for_all(placed):
    _, ik, position = placed
    for f, note in position.targets.items():
        assert np.linalg.norm(ik.fingertip(position.q, f) - position.hover(ik, f)) <= LIFT_TOLERANCE
    # Only the fingers' own joints moved when they lifted: mount, wrist and arch are the sunk solve's.
    shared = [j for j, n in enumerate(ik.joint_names) if not any(n in finger_joints(ik, f) for f in position.targets)]
    assert np.array_equal(position.q[shared], position.sunk[shared])
    # In the sunk solve every tip stood below the key's top; lifted, each is back above it.
    for f, note in position.targets.items():
        top = ik.target(f, note, height=0.0).point[2]
        assert ik.fingertip(position.sunk, f)[2] < top - 0.005 < top < ik.fingertip(position.q, f)[2]


def test_a_path_goes_straight_down_moving_only_its_finger(placed):
    _, ik, position = placed
    for finger in (2, 3):  # a white key and a black one
        path = press_path(ik, position, finger)
        f = parse_finger(finger)
        # The tip follows the line past the key's bed; beyond ``reach`` (if short of the end) the path is joint space.
        assert np.all(np.diff(path.depth) > 0) and path.touch < path.bed <= path.reach <= path.depth[-1]
        assert np.array_equal(path.q[:, _others(ik, f)], np.tile(position.q[_others(ik, f)], (len(path.depth), 1)))
        hover = position.hover(ik, f)
        for d, q in zip(path.depth[path.depth <= path.reach], path.q):
            tip = ik.fingertip(q, f)
            assert np.linalg.norm(tip - (hover - np.array([0.0, 0.0, d]))) < 1.5e-3
        assert np.allclose(path.at(0.0)[0], path.q[0]) and np.allclose(path.at(1.0)[0], path.q[-1])  # clipped


def test_a_finger_without_a_key_or_an_overshoot_out_of_range_is_refused(placed):
    _, ik, _ = placed
    three = press_ready(ik, {2: 64, 3: 65, 4: 67})
    with pytest.raises(ConfigError, match=r"finger 1 \(th\) has no key"):
        press_path(ik, three, 1)
    with pytest.raises(ConfigError, match="overshoot"):
        press_path(ik, three, 2, overshoot=0.05)
    with pytest.raises(ConfigError, match="speed"):
        Stroke(speed=0.0)


def test_a_value_rounded_past_a_joint_limit_is_clipped_and_one_past_it_refused(placed):
    scene, ik, _ = placed
    lo, hi = ik.model.jnt_range[ik.model.joint(ik.hand.prefix + "FFJ4").id]
    pinned = HandIK(scene, fixed={"FFJ4": lo - 3e-8})
    assert pinned.solve({2: 64}).q[ik.joint_names.index(ik.hand.prefix + "FFJ4")] == lo
    with pytest.raises(ConfigError, match="outside its range"):
        HandIK(scene, fixed={"FFJ4": hi + 0.01})


def _path() -> PressPath:
    depth = np.linspace(0.0, 0.033, 31)
    return PressPath(parse_finger(2), 64, depth, np.zeros((31, 1)), 0.015, 0.023, 0.033)


@settings(max_examples=200, deadline=None)
@given(
    st.floats(0.005, 2.0),
    st.floats(0.01, 0.2),
    st.floats(0.0, 0.5),
    st.floats(0.01, 0.3),
    st.floats(0.0, 0.014),
    st.floats(0.0, 0.02),
)
def test_a_stroke_goes_down_holds_at_the_end_and_rises_where_asked(speed, approach, hold, lift, start, rise):
    path = _path()
    stroke = Stroke(speed=speed, approach=approach, hold=hold, lift=lift, rise_to=rise)
    when = timing(path, stroke)
    t = np.linspace(0.0, when.duration + 0.1, 4001)
    d = depth_profile(path, stroke, t, start=start)
    a, b, c, h, _ = when.edges
    assert d[0] == pytest.approx(start, abs=1e-12)
    assert np.all(np.diff(d[t <= c]) >= -1e-12)  # never back up on the way down
    assert np.all(d <= path.depth[-1] + 1e-12) and np.all(d >= min(start, rise) - 1e-12)
    assert np.allclose(d[(t >= c) & (t <= h)], path.depth[-1])
    assert d[-1] == pytest.approx(rise, abs=1e-12)
    near = depth_profile(
        path, stroke, np.concatenate([np.array(when.edges[:4]) - 1e-9, np.array(when.edges[:4]) + 1e-9])
    )
    assert np.allclose(near[:4], near[4:], atol=1e-8)  # continuous: no jump at a phase's edge
    # Through the key's travel at the stroke's speed exactly: the keyboard senses it there.
    inside = (t > a) & (t < b)
    if inside.sum() > 2:
        assert np.allclose(np.diff(d[inside]) / np.diff(t[inside]), speed)
    assert float(depth_profile(path, stroke, np.array([b]))[0]) == pytest.approx(path.bed)


@pytest.mark.slow
def test_presses_sound_their_key_alone_louder_and_sooner_the_faster_they_go(placed):
    scene, ik, position = placed
    ready = settle(scene, ik, position)
    for finger in (2, 3, 5):
        path = press_path(ik, position, finger)
        trials = [run_press(scene, ik, ready, path, Stroke(speed=v)) for v in (0.01, 0.02, 0.03, 0.05, 0.12, 0.25)]
        assert all(t.clean for t in trials), trials
        velocities = [t.velocity for t in trials]
        assert velocities == sorted(velocities) and velocities[0] <= 25 and velocities[-1] >= 60, velocities
        # A soft note sounds soon: velocity 10-30 within 165 ms, not the half second a press
        # that sets its loudness by its whole duration takes.
        assert all(t.delay < 0.165 for t in trials if 10 <= t.velocity <= 30) and any(
            10 <= t.velocity <= 30 for t in trials
        ), trials
        assert all(a.delay > b.delay for a, b in zip(trials, trials[1:]))
    again = run_press(scene, ik, ready, press_path(ik, position, 2), Stroke(speed=0.1))
    assert again == run_press(scene, ik, ready, press_path(ik, position, 2), Stroke(speed=0.1))


@pytest.mark.slow
def test_the_left_hand_presses_each_finger_alone_its_thumb_shifted_the_other_way():
    scene = build_scene(keyboard="36-84", side="left")
    ik = HandIK(scene)
    position = press_ready(ik, {1: 55, 2: 53, 3: 52, 4: 50, 5: 48})  # G3 F3 E3 D3 C3
    ready = settle(scene, ik, position)
    for finger in position.targets:
        trial = run_press(scene, ik, ready, press_path(ik, position, finger), Stroke(speed=0.05))
        assert trial.clean and 10 <= trial.velocity <= 50, (finger, trial)


@pytest.mark.slow
def test_a_five_finger_melody_plays_in_sixteenths_at_120_bpm_with_the_hand_still():
    scene = build_scene(keyboard="36-96")
    ik = HandIK(scene)
    position = press_ready(ik, {1: 60, 2: 62, 3: 64, 4: 65, 5: 67})  # C4-G4
    ready = settle(scene, ik, position)
    paths = {f: press_path(ik, position, f) for f in position.targets}
    stroke = Stroke(speed=0.12, hold=0.0, lift=0.03)
    delay = {f: run_press(scene, ik, ready, paths[f], stroke).delay for f in paths}
    fingers = [parse_finger(f) for f in (1, 2, 3, 4, 5, 4, 3, 2, 1)]
    strikes = [Strike(f, 0.3 + 0.125 * i - delay[f], stroke) for i, f in enumerate(fingers)]
    ons = [e for e in play_phrase(scene, ik, ready, paths, strikes) if e.on]
    assert [e.note for e in ons] == [position.targets[f] for f in fingers]
    # Each within 20 ms of its sixteenth, its press delay measured from rest.
    assert all(abs(e.time - (0.3 + 0.125 * i)) < 0.02 for i, e in enumerate(ons)), [e.time for e in ons]
    with pytest.raises(ConfigError, match="strikes again"):
        play_phrase(scene, ik, ready, paths, [Strike(fingers[1], 0.0, stroke), Strike(fingers[1], 0.05, stroke)])
