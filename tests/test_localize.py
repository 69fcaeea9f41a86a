"""Keyboard localization: the geometry exactly, and the simulated probing procedure."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pianohand.errors import ConfigError
from pianohand.keyboard.layout import Keyboard
from pianohand.keyboard.localize import LineObservation, PlanarPose, fit_pose, two_key_origin
from pianohand.keyboard.notes import is_black
from pianohand.probe import ProbeCalibration, calibrate_probe, localize_hidden_keyboard

KB = Keyboard.parse("full")
WHITES = [n for n in KB.notes if not is_black(n)]

poses = st.builds(
    PlanarPose,
    st.floats(-0.8, 0.8),
    st.floats(-0.3, 0.3),
    st.floats(-math.pi / 4, math.pi / 4),
)


def _pose_error(a: PlanarPose, b: PlanarPose) -> tuple[float, float]:
    return math.hypot(a.x - b.x, a.y - b.y), abs(math.remainder(a.yaw - b.yaw, 2 * math.pi))


@given(pose=poses, pair=st.lists(st.sampled_from(WHITES), min_size=2, max_size=2, unique=True))
def test_two_key_recovers_the_pose_exactly(pose, pair):
    low, high = sorted(pair)
    m1, m2 = (np.array(KB.key(n).site[:2]) for n in (low, high))
    est = two_key_origin(pose.to_world(m1), pose.to_world(m2), m1, m2)
    pos, yaw = _pose_error(est, pose)
    assert pos < 1e-9 and yaw < 1e-12


@settings(max_examples=50)
@given(pose=poses, seed=st.integers(0, 2**16))
def test_two_key_is_well_conditioned_when_keys_and_origin_are_collinear(pose, seed):
    # The key frames and the keyboard origin all lie on the front edge. A 0.05 mm error in
    # the measured key positions must stay a sub-millimetre error in the origin; solving the
    # triangle's height from its side lengths (sqrt(b^2 - Cx^2)) turned it into ~5 mm.
    rng = np.random.default_rng(seed)
    m1, m2 = (np.array(KB.key(n).site[:2]) for n in (48, 84))
    k1, k2 = (pose.to_world(m) + rng.normal(0, 5e-5, 2) for m in (m1, m2))
    pos, yaw = _pose_error(two_key_origin(k1, k2, m1, m2), pose)
    assert pos < 1e-3 and yaw < math.radians(0.05)


def test_two_key_refuses_one_place():
    m = np.array(KB.key(60).site[:2])
    with pytest.raises(ConfigError, match="same place"):
        two_key_origin(m, m, m, m + [0.1, 0.0])


@given(pose=poses)
def test_least_squares_fit_recovers_the_pose_from_key_lines(pose):
    obs = []
    for n in (48, 60, 72, 84):
        x = KB.key(n).site[0]
        for depth in (0.01, 0.04):
            obs.append(LineObservation(tuple(pose.to_world(np.array([x, depth]))), 0, x))
        obs.append(LineObservation(tuple(pose.to_world(np.array([x + 0.004, 0.0]))), 1, 0.0))
    est = fit_pose(obs, PlanarPose(pose.x + 0.03, pose.y - 0.03, pose.yaw + 0.1))
    pos, yaw = _pose_error(est, pose)
    assert pos < 1e-9 and yaw < 1e-10


def test_fit_needs_both_kinds_of_line():
    obs = [
        LineObservation((0.0, 0.0), 0, 0.1),
        LineObservation((0.1, 0.0), 0, 0.2),
        LineObservation((0.2, 0.0), 0, 0.3),
    ]
    with pytest.raises(ConfigError, match="front-edge point"):
        fit_pose(obs, PlanarPose(0, 0, 0))


def test_hidden_keyboard_is_found_by_pressing_keys():
    cal = calibrate_probe("ff")
    # The fingertip (8 mm skin) stops sounding a key a little less than its radius in front
    # of the edge, and leans a fraction of a millimetre sideways.
    assert 0.006 < cal.edge_offset < 0.009 and abs(cal.lateral_offset) < 0.001
    r = localize_hidden_keyboard(seed=4, finger="ff", calibration=cal)
    # Seed 4 hides it 4.4 cm away at 9.5° yaw: a search, not a lucky first press.
    assert math.hypot(r.true_pose.x, r.true_pose.y) > 0.03 and abs(r.true_pose.yaw) > math.radians(8)
    assert r.position_error(r.two_key) <= 2e-3 and r.yaw_error(r.two_key) <= math.radians(0.2)
    assert r.position_error(r.n_key) <= 1e-3 and r.yaw_error(r.n_key) <= math.radians(0.1)


def test_without_the_probes_calibration_the_front_edge_is_off_by_the_fingertips_radius():
    # Two keys suffice to show it (the full test probes four).
    naive = localize_hidden_keyboard(seed=4, notes=[48, 72], finger="ff", calibration=ProbeCalibration(0.0))
    assert naive.position_error(naive.n_key) > 5e-3
