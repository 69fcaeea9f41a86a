"""pianohand.plan.hand_press: chords the fingers cannot press cleanly, pressed by the hand."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from pianohand.cli import app
from pianohand.evaluation import evaluate
from pianohand.plan import Planner
from pianohand.plan.hand_press import HAND_OFFSETS
from pianohand.plan.types import Chord
from pianohand.scene import build_scene
from pianohand.score import Note, Score
from pianohand.sim import simulate

SONGS = Path(__file__).resolve().parents[1] / "assets" / "songs"


@pytest.fixture(scope="module")
def planner():
    return Planner(build_scene(keyboard="48-72"), rehearse=True)


def test_a_sixth_the_fingers_cannot_press_is_played_by_the_hand(planner):
    """C4-F4-A4 with fingers 2-3-5: the index and little fingers stand at their abduction
    limits and, pressed by the fingers, slide onto D4 and G4 while C4 and A4 stay silent.
    Pressed by the hand, all three sound together at about the velocity asked for."""
    notes = tuple(Note(0.0, 1.0, p, 60, finger=f) for p, f in ((60, 2), (65, 3), (69, 5)))
    pose = planner.chooser.choose({n.finger: n.pitch for n in notes}, set(), None, {}).pose
    params = tuple(planner.press.press_params(n.finger, n.velocity) for n in notes)
    by_fingers = planner.rehearser.chord(pose, notes, params)
    assert not by_fingers.clean and 0 in by_fingers.velocity

    height = planner.ik.spec.height
    hand_pose = planner.presser.pose(notes, None, height)
    assert hand_pose is not None
    press = planner.presser.press(notes, 0.2, height)
    r, release = planner.rehearser.hand_press(hand_pose, notes, params, press)
    assert r.clean, r
    assert max(r.press_delay) - min(r.press_delay) < 0.005  # together
    assert all(abs(v - 60) <= 12 for v in r.velocity)
    assert 0.0 < release < 0.15
    # Faster descents play louder.
    louder, _ = planner.rehearser.hand_press(hand_pose, notes, params, planner.presser.press(notes, 0.15, height))
    assert min(louder.velocity) > max(r.velocity) - 2 and np.mean(louder.velocity) > np.mean(r.velocity) + 3
    # The search finds a descent for the chord's velocity, and says what it played.
    pressed = planner.presser.pressed(Chord(notes, 0.0), None, [], refinger=False)
    assert pressed is not None and pressed.played.startswith("fingers 2-3-5, velocity ")
    assert all(abs(p.expected_velocity - 60) <= 8 for p in pressed.params)


def test_a_hand_press_needs_notes_that_end_together(planner):
    notes = tuple(Note(0.0, 1.0 + k * 2 * HAND_OFFSETS, p, 60, finger=f) for k, (p, f) in enumerate(((60, 2), (65, 3))))
    assert planner.presser.pressed(Chord(notes, 0.0), None, [], refinger=True) is None


def test_the_planner_plays_unpressable_chords_by_hand(planner):
    """Two sixths and a triad with a black key, which no fingering presses cleanly with
    the fingers, between C major triads."""
    chords = [(60, 64, 67), (60, 65, 69), (62, 67, 71), (62, 66, 69), (60, 64, 67)]
    notes = tuple(Note(1.5 * k, 1.5 * k + 1.2, p, 60) for k, c in enumerate(chords) for p in c)
    plan = planner.plan(Score(notes, name="sixths", tempi=(80.0,)))
    by_hand = [a for a in plan.adjustments if a.kind == "hand press"]
    assert len(by_hand) == 3 and all("pressed by the hand" in a.message for a in by_hand), plan.adjustments
    assert sorted(a.chord for a in by_hand) == [1, 2, 3] and plan.hand_pressed == 3
    report = evaluate(plan, simulate(plan, planner.scene))
    assert report.note_f1_50ms.f1 == 1.0
    assert report.onset_error_ms["max"] < 20.0
    assert report.velocity_mae < 8.0
    # While a hand-pressed chord holds, the mount stands its hold below the hover pose.
    hand_notes = [pn for pn in plan.notes if math.isfinite(pn.params.lift_time)]
    assert sorted({pn.chord for pn in hand_notes}) == [1, 2, 3]
    z = plan.q[:, planner.joints.mount_z]
    for chord, press in plan.hand_presses.items():
        mine = [pn for pn in hand_notes if pn.chord == chord]
        start, release = mine[0].press_start, mine[0].lift_start
        holding = (plan.times > start + press.descent_time) & (plan.times < release)
        before = plan.times[np.searchsorted(plan.times, start) - 1]
        assert holding.any()
        assert np.allclose(z[holding], z[plan.times == before][0] - press.hold, atol=1e-9)


def test_pianohand_play_plays_the_chord_study_whole(tmp_path):
    """The bundled chord study (its two sixths pressed by the hand): every note, F1 1.0."""
    r = CliRunner().invoke(app, ["play", "--practice", "1", str(SONGS / "chord_study.mid"), "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert "2 chords pressed by the hand" in r.output
    metrics = json.loads((tmp_path / "report.json").read_text())["metrics"]
    assert metrics["note_f1_50ms"]["f1"] == 1.0 and metrics["notes_played"] == 18
    assert sum("pressed by the hand" in a for a in metrics["adjustments"]) == 2
