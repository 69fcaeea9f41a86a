"""Hand presses: the descent reference's bounds and limits, and chords the fingers cannot
press cleanly played by the hand."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from pianohand.errors import ConfigError
from pianohand.evaluate import evaluate
from pianohand.ik import HandIK
from pianohand.motion.quintic import smoothstep5
from pianohand.plan import Planner
from pianohand.press import hand
from pianohand.press.hand import HandPress, descent, shortest_time, time_for_speed
from pianohand.rehearse import rehearse, rehearse_hand_press
from pianohand.scene import build_scene
from pianohand.score import Note, Score
from pianohand.sim import simulate

DT = 1e-4


@settings(max_examples=60, deadline=None)
@given(hold=st.floats(0.01, 0.04), extra=st.floats(0.001, 0.01), time=st.floats(0.05, 0.5),
       lift=st.floats(0.05, 0.3), start=st.floats(0.0, 0.2), held=st.floats(0.0, 0.5))
def test_descent_stays_between_hover_and_hold_and_returns(hold, extra, time, lift, start, held):
    p = HandPress(hold + extra, hold, time, lift)
    release = start + held
    t = np.arange(0.0, release + lift + 0.1, DT)
    z = descent(t, p, start, release)
    assert np.all(z >= 0.0) and np.all(z <= hold + 1e-12)
    assert np.all(z[t < min(start, release)] == 0.0)
    assert np.all(z[t >= release + lift] == 0.0)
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
    assert np.all(w[t >= release + lift] == 0.0)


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


def test_fixed_joints_hold_in_every_solution(scene):
    ik = HandIK(scene, fixed={"LFJ5": 0.0})
    r = ik.solve({2: 60, 3: 65, 5: 69})
    assert r.success, r.reason
    assert r.q[ik.joint_names.index(f"{scene.hand.prefix}LFJ5")] == 0.0
    with pytest.raises(ConfigError, match="outside its range"):
        HandIK(scene, fixed={"LFJ5": -1.0})


@pytest.fixture(scope="module")
def planner():
    return Planner(build_scene(keyboard="48-72"), rehearse=True)


def test_a_sixth_the_fingers_cannot_press_is_played_by_the_hand(planner):
    """C4-F4-A4 with fingers 2-3-5: the index and little fingers stand at their abduction
    limits and, pressed by the fingers, slide onto D4 and G4 while C4 and A4 stay silent.
    Pressed by the hand, all three sound together at about the velocity asked for."""
    notes = [Note(0.0, 1.0, p, 60, finger=f) for p, f in ((60, 2), (65, 3), (69, 5))]
    pose, _ = planner._pose({n.finger: n.pitch for n in notes}, set(), None, {})
    params = [planner.press.press_params(n.finger, n.velocity) for n in notes]
    by_fingers = rehearse(planner, pose, notes, params, [p.delay for p in params])
    assert not by_fingers.clean and 0 in by_fingers.velocity

    height = planner.ik.spec.height
    hand_pose = planner._hand_pose(notes, None, height)
    assert hand_pose is not None
    press = planner._hand_press(notes, 0.2, height)
    r, release = rehearse_hand_press(planner, hand_pose, notes, params, press)
    assert r.clean, r
    assert max(r.delay) - min(r.delay) < 0.005  # together
    assert all(abs(v - 60) <= 12 for v in r.velocity)
    assert 0.0 < release < 0.15
    # Faster descents play louder.
    louder, _ = rehearse_hand_press(planner, hand_pose, notes, params, planner._hand_press(notes, 0.15, height))
    assert min(louder.velocity) > max(r.velocity) - 2 and np.mean(louder.velocity) > np.mean(r.velocity) + 3


def test_the_planner_plays_unpressable_chords_by_hand(planner):
    """Two sixths and a triad with a black key, which no fingering presses cleanly with
    the fingers, between C major triads."""
    chords = [(60, 64, 67), (60, 65, 69), (62, 67, 71), (62, 66, 69), (60, 64, 67)]
    notes = tuple(Note(1.5 * k, 1.5 * k + 1.2, p, 60) for k, c in enumerate(chords) for p in c)
    score = Score(notes, name="sixths", tempi=(80.0,))
    plan = planner.plan(score)
    by_hand = [a for a in plan.adjustments if "pressed by the hand" in a]
    assert len(by_hand) == 3, plan.adjustments
    report = evaluate(plan, simulate(plan, planner.scene))
    assert report.note_f1_50ms.f1 == 1.0
    assert report.onset_error_ms["max"] < 20.0
    assert report.velocity_mae < 8.0
    # While a hand-pressed chord holds, the mount stands its hold below the hover pose.
    hand_notes = [pn for pn in plan.notes if math.isfinite(pn.params.lift)]
    assert sorted({pn.chord for pn in hand_notes}) == [1, 2, 3]
    z = plan.q[:, planner._mount_z]
    for chord, press in plan.info["hand_presses"].items():
        mine = [pn for pn in hand_notes if pn.chord == chord]
        start, release = mine[0].press_start, mine[0].release_start
        holding = (plan.times > start + press.time) & (plan.times < release)
        before = plan.times[np.searchsorted(plan.times, start) - 1]
        assert holding.any()
        assert np.allclose(z[holding], z[plan.times == before][0] - press.hold, atol=1e-9)


def test_fingertips_that_would_sweep_along_the_keys_go_over_them(planner):
    """From D4-F4-A4 to D#4-F#4-A#4 with fingers 2-3-5 the fingertips move about 60 mm along the
    keys near them: the hand lifts, changes posture up there and comes down. A finger
    stepping to the next key does not lift the hand."""
    from pianohand.plan import OVER_HEIGHT

    def pose(keys):
        q, _ = planner._pose(dict(zip((2, 3, 5), keys)), set(), None, {})
        assert not isinstance(q, str), q
        return q

    a, b = pose((62, 65, 69)), pose((63, 66, 70))
    assert planner._sweeping(a, b)
    move = planner._move(a, b)
    z = move.sample(np.linspace(0.0, move.duration, 400)).positions[:, planner._mount_z]
    assert math.isclose(float(z.max() - max(a[planner._mount_z], b[planner._mount_z])), OVER_HEIGHT, abs_tol=1e-6)
    one, next_one = planner.poses.hover(2, 60), planner.poses.hover(2, 62)
    assert not planner._sweeping(one, next_one)
    assert planner._move(one, next_one).positions[:, planner._mount_z].max() <= max(one[planner._mount_z],
                                                                                    next_one[planner._mount_z]) + 1e-9


def test_pianohand_play_plays_the_chord_study_whole(tmp_path):
    """The bundled chord study (its two sixths pressed by the hand): every note, F1 1.0."""
    import json
    from pathlib import Path

    from typer.testing import CliRunner

    from pianohand.cli import app

    song = Path(__file__).resolve().parents[1] / "assets" / "songs" / "chord_study.mid"
    r = CliRunner().invoke(app, ["play", str(song), "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert "2 chords pressed by the hand" in r.output
    metrics = json.loads((tmp_path / "report.json").read_text())["metrics"]
    assert metrics["note_f1_50ms"]["f1"] == 1.0 and metrics["notes_played"] == 18
    assert sum("pressed by the hand" in a for a in metrics["adjustments"]) == 2
