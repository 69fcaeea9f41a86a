import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from pianohand.keyboard import Keyboard, KeySensor, VelocityCurve, VelocitySensing


def test_curve_end_points_and_formula():
    c = VelocityCurve()
    assert c.velocity(0.05) == 1 and c.velocity(2.0) == 127
    assert c.velocity(0.01) == 1 and c.velocity(10.0) == 127
    v = 0.3
    expected = round(1 + 126 * math.log(v / 0.05) / math.log(2.0 / 0.05))
    assert c.velocity(v) == expected


@given(st.floats(1e-4, 50.0), st.floats(1e-4, 50.0))
def test_curve_is_monotone(a, b):
    c = VelocityCurve()
    lo, hi = sorted((a, b))
    assert c.velocity(lo) <= c.velocity(hi)
    assert 1 <= c.velocity(lo) <= 127


def _stroke(sensor: KeySensor, key_index: int, speed: float, dt: float, t0: float = 0.0):
    """Drive one key down at constant front speed to 1.5x its stop angle (the sensor does not
    know the stop; staying linear through the switches makes interpolation exact), then
    release it; return the events."""
    kb = sensor.keyboard
    key = kb.keys[key_index]
    n = kb.n_keys
    angle_rate = speed / key.length
    bottom = max(1.5 * key.max_angle, sensor.theta2 + 3 * angle_rate * dt)
    t_down = bottom / angle_rate
    t = np.arange(t0, t0 + t_down + 0.05, dt)
    q = np.zeros((t.size, n))
    q[:, key_index] = np.minimum((t - t0) * angle_rate, bottom)
    up = np.arange(t[-1] + dt, t[-1] + bottom / 2.0 + 0.02, dt)
    qu = np.zeros((up.size, n))
    qu[:, key_index] = np.maximum(bottom - (up - t[-1]) * 2.0, 0.0)
    return sensor.feed(np.concatenate([t, up]), np.vstack([q, qu]))


@given(speed=st.floats(0.03, 3.0), dt=st.sampled_from([0.0005, 0.001, 0.002]), black=st.booleans())
@settings(max_examples=80, deadline=None)
def test_one_note_on_and_off_with_interpolated_times(speed, dt, black):
    kb = Keyboard.preset("pc-200")
    sensing = VelocitySensing()
    sensor = KeySensor(kb, sensing)
    idx = kb.key(61 if black else 60).index
    sensor.reset(0.0, np.zeros(kb.n_keys))
    events = _stroke(sensor, idx, speed, dt)
    assert [e.on for e in events] == [True, False]
    on = events[0]
    key = kb.keys[idx]
    th1, th2 = sensing.switch_angles(kb)
    # Crossing time of switch 2 for a constant-speed stroke: linear interpolation is exact.
    assert math.isclose(on.time, th2 * key.length / speed, rel_tol=1e-9, abs_tol=1e-12)
    dist = (0.8 - 0.3) * key.front_travel
    switch_dt = (th2 - th1) * key.length / speed  # angle grows linearly at speed / length
    assert on.velocity == int(VelocityCurve().velocity(dist / switch_dt))


def test_partial_press_is_silent_and_rearms():
    kb = Keyboard.preset("pc-200")
    sensor = KeySensor(kb)
    th1, th2 = sensor.theta1, sensor.theta2
    i = kb.key(60).index
    t = np.arange(0, 0.3, 0.001)
    q = np.zeros((t.size, kb.n_keys))
    profile = np.interp(t, [0, 0.05, 0.1, 0.15, 0.2, 0.25], [0, (th1 + th2) / 2, 0, th2 * 1.1, th2 * 1.1, 0])
    q[:, i] = profile
    sensor.reset(-0.001, np.zeros(kb.n_keys))
    ev = sensor.feed(t, q)
    assert [(e.note, e.on) for e in ev] == [(60, True), (60, False)]
    assert ev[0].time > 0.1


def test_velocity_spans_and_is_monotone_over_speeds():
    kb = Keyboard.preset("pc-200")
    speeds = np.geomspace(0.02, 4.0, 60)
    vels = []
    for s in speeds:
        sensor = KeySensor(kb)
        sensor.reset(0.0, np.zeros(kb.n_keys))
        vels.append(_stroke(sensor, kb.key(60).index, s, 0.001)[0].velocity)
    assert vels[0] == 1 and vels[-1] == 127
    assert all(a <= b for a, b in zip(vels, vels[1:]))
