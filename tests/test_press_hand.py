"""pianohand.press.hand: a hand press's descent and finger flex references, their bounds and limits."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pianohand.errors import ConfigError
from pianohand.motion.quintic import smoothstep5
from pianohand.press import hand
from pianohand.press.hand import HandPress, descent, shortest_time, time_for_speed

DT = 1e-4


@settings(max_examples=60, deadline=None)
@given(
    hold=st.floats(0.01, 0.04),
    extra=st.floats(0.001, 0.01),
    time=st.floats(0.05, 0.5),
    lift=st.floats(0.05, 0.3),
    start=st.floats(0.0, 0.2),
    held=st.floats(0.0, 0.5),
)
def test_descent_stays_between_hover_and_hold_and_returns(hold, extra, time, lift, start, held):
    p = HandPress(hold + extra, hold, time, lift)
    release = start + held
    t = np.arange(0.0, release + lift + 0.1, DT)
    z = descent(t, p, start, release)
    assert np.all(z >= 0.0) and np.all(z <= hold + 1e-12)
    assert np.all(z[t < min(start, release)] == 0.0)
    assert np.all(z[t >= release + lift] <= 1e-15)  # back at the hover pose (but for the quintic's rounding)
    # Continuous: no step larger than the quintic's peak speed allows.
    peak = 1.875 * max(p.depth / time, hold / lift)
    assert np.max(np.abs(np.diff(z))) <= peak * DT * 1.01 + 1e-12
    # The fingers' flex: within [0, 1], none before the keys are reached or after the lift.
    contact = 0.5 * hold
    w = hand.holding(t, HandPress(hold + extra, hold, time, lift, contact=contact), start, release)
    assert np.all((w >= 0.0) & (w <= 1.0))
    reached = start + time * hand.contact_fraction(contact, hold + extra)
    assert np.all(w[t < reached] == 0.0)
    full = reached + hand.EASE + DT  # eased in: the whole flex until the release
    if full < release:
        assert np.all(w[(t >= full) & (t < release)] == 1.0)
    assert np.all(w[t >= release + lift] <= 1e-15)


@settings(max_examples=60, deadline=None)
@given(distance=st.floats(0.005, 0.05), vmax=st.floats(0.1, 2.0), amax=st.floats(1.0, 30.0))
def test_shortest_time_meets_the_tighter_limit_exactly(distance, vmax, amax):
    T = shortest_time(distance, vmax, amax)
    tau = np.linspace(0.0, 1.0, 20001)
    s = smoothstep5(tau) * distance
    v = np.gradient(s, tau * T)
    a = np.gradient(v, tau * T)
    peak_v, peak_a = float(np.max(np.abs(v))), float(np.max(np.abs(a)))
    assert peak_v <= vmax * 1.001 and peak_a <= amax * 1.001
    assert math.isclose(peak_v, vmax, rel_tol=2e-3) or math.isclose(peak_a, amax, rel_tol=2e-3)


@settings(max_examples=60, deadline=None)
@given(speed=st.floats(0.05, 1.0), gap=st.floats(0.005, 0.02), extra=st.floats(0.005, 0.02))
def test_time_for_speed_moves_at_that_speed_where_the_keys_are(speed, gap, extra):
    depth = gap + extra
    T = time_for_speed(speed, gap, depth)
    t = np.linspace(0.0, T, 200001)
    z = depth * smoothstep5(t / T)
    i = int(np.searchsorted(z, gap))
    assert math.isclose(float((z[i + 1] - z[i - 1]) / (t[i + 1] - t[i - 1])), speed, rel_tol=1e-3)


def test_a_hand_press_refuses_a_hold_past_its_waypoint():
    with pytest.raises(ConfigError, match="holds above its waypoint"):
        HandPress(0.02, 0.025, 0.1, 0.1)
    with pytest.raises(ConfigError, match="positive"):
        HandPress(0.03, 0.02, 0.0, 0.1)
