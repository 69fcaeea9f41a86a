"""Two hands: the mirrored left hand, the two-carriage scene, left-hand fingering and the
two-hand planner (one timeline, the hands kept apart)."""

from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np
import pretty_midi
import pytest

from pianohand.errors import ConfigError
from pianohand.evaluation import evaluate
from pianohand.hand.fingers import MIRROR, reference_keys
from pianohand.performance import PlayOptions, play
from pianohand.plan.separation import HandsCollide, check_apart
from pianohand.plan.two_hands import TwoHandPlanner
from pianohand.scene import build_scene
from pianohand.score import Note, Score, assign_fingers
from pianohand.sim import simulate


@pytest.fixture(scope="module")
def both():
    return build_scene(keyboard="36-84", side="both")


def _melody_and_bass(path=None):
    """Four bars: a right-hand melody around C5, a left-hand bass around C3 (two tracks)."""
    melody = [72, 74, 76, 77, 79, 77, 76, 74]
    bass = [48, 43, 48, 43]
    notes = [Note(0.5 * k, 0.5 * k + 0.45, p, 70, hand="right") for k, p in enumerate(melody)]
    notes += [Note(1.0 * k, 1.0 * k + 0.9, p, 60, hand="left") for k, p in enumerate(bass)]
    if path is not None:
        pm = pretty_midi.PrettyMIDI(initial_tempo=120.0)
        for hand in ("right", "left"):
            inst = pretty_midi.Instrument(0, name="Piano")
            inst.notes = [
                pretty_midi.Note(velocity=n.velocity, pitch=n.pitch, start=n.onset, end=n.offset)
                for n in notes
                if n.hand == hand
            ]
            pm.instruments.append(inst)
        pm.write(str(path))
    return Score(tuple(notes), name="melody-and-bass")


def test_the_left_hand_is_the_right_hands_mirror_image(both):
    """At the same joint angles (mounts at home), every fingertip of the left hand stands
    where the right hand's would, reflected across the plane between the two homes."""
    m, d = both.model, mujoco.MjData(both.model)
    right, left = both.hands
    rng = np.random.default_rng(3)
    for _ in range(5):
        for name in (j for j in both.joint_names if j.startswith("rh_") and "mount" not in j):
            lo, hi = m.jnt_range[both.joint_id(name)]
            v = rng.uniform(lo, hi)
            d.qpos[both.qpos_adr(name)] = v
            d.qpos[both.qpos_adr("lh_" + name[3:])] = v
        mujoco.mj_kinematics(m, d)
        for f in range(1, 6):
            r = both.fingertip(d, f, hand=0) - np.array(right.home)
            lft = both.fingertip(d, f, hand=1) - np.array(left.home)
            assert np.allclose(lft, [-r[0], r[1], r[2]], atol=1e-9)


def test_scene_sides_and_focus(both):
    assert [h.side for h in both.hands] == ["right", "left"] and both.hand.side == "right"
    assert both.focus("left").hand.prefix == "lh_" and both.focus("left").model is both.model
    right, left = both.hands
    assert right.home[0] - left.home[0] == pytest.approx(0.7)
    assert build_scene(keyboard="53-72").hands[0].side == "right"
    with pytest.raises(ConfigError, match="no left hand"):
        build_scene(keyboard="53-72").focus("left")
    with pytest.raises(ConfigError, match="unknown hand side 'middle'"):
        build_scene(keyboard="53-72", side="middle")


def test_left_hand_reference_keys_and_fingering_are_the_right_hands_mirrored():
    assert reference_keys("left") == {1: (64, 63), 2: (62, 63), 3: (60, 61), 4: (59, 58), 5: (57, 56)}
    scale = Score(tuple(Note(0.25 * k, 0.25 * k + 0.2, p, 64) for k, p in enumerate([60, 62, 64, 65, 67, 69, 71, 72])))
    right = [n.finger for n in assign_fingers(scale).notes]
    mirrored = scale.with_notes([replace(n, pitch=MIRROR - n.pitch) for n in scale.notes])
    left = {n.pitch: n.finger for n in assign_fingers(mirrored, side="left").notes}
    assert [left[MIRROR - n.pitch] for n in scale.notes] == right
    assert left[MIRROR - 60] == 1  # the left hand starts a descending scale on its thumb


def test_two_hands_play_a_melody_over_a_bass_in_one_timeline(both):
    score = _melody_and_bass()
    planner = TwoHandPlanner(both)
    plan = planner.plan(score)
    assert {p.note.hand for p in plan.notes} == {"right", "left"} and not plan.skipped
    report = evaluate(plan, simulate(plan, both))
    assert report.note_f1_50ms.f1 == 1.0
    assert report.onset_error_ms["median"] <= 10.0
    # One timeline: the bass notes sound with the melody notes written with them.
    on = {(round(p.note.onset, 3), p.note.hand): p.onset for p in plan.notes}
    assert all(abs(on[(t, "left")] - on[(t, "right")]) < 1e-9 for t in (0.0, 1.0, 2.0, 3.0))


def test_a_plan_that_brings_the_hands_together_is_refused_and_simulated_is_a_fault(both):
    plan = TwoHandPlanner(both).plan(_melody_and_bass())
    check_apart(both, plan)  # as planned: apart
    assert evaluate(plan, simulate(plan, both)).hands_touched == []
    q = plan.q.copy()
    right_x, left_x = (plan.joint_names.index(h.prefix + "mount_x") for h in both.hands)
    q[:, left_x] = q[:, right_x] + both.hands[0].home[0] - both.hands[1].home[0] - 0.05  # 5 cm to its left
    crashed = replace(plan, q=q, ctrl=TwoHandPlanner(both).actuators.ctrl(q))
    with pytest.raises(HandsCollide, match=r"the hands would come within \d+ mm of each other at 0\.00 s"):
        check_apart(both, crashed)
    short = replace(crashed, times=crashed.times[crashed.times <= 1.0], q=q[crashed.times <= 1.0])
    short = replace(short, ctrl=crashed.ctrl[crashed.times <= 1.0])
    touched = evaluate(short, simulate(short, both)).hands_touched
    assert touched and touched[0] < 0.01  # the simulation reports the contact, from the start


def test_one_hand_plays_what_it_can_of_a_two_hand_piece(tmp_path):
    """--hands right: the right hand alone plays the melody and the bass where it can; a bass
    note two octaves below the melody note written with it is skipped, with the reason."""
    path = tmp_path / "two.mid"
    _melody_and_bass(path)
    perf = play(path, tmp_path / "out", PlayOptions(hands="right", practice=1))
    assert all(name.startswith("rh_") for name in perf.plan.joint_names)  # a scene of the right hand alone
    assert perf.report.skipped == {"span too wide": 4}
    assert perf.report.note_f1_plan_50ms.f1 == 1.0
    with pytest.raises(ConfigError, match="unknown --hands 'three'"):
        play(path, tmp_path / "out2", PlayOptions(hands="three"))


def test_the_bundled_two_hand_minuet_plays_every_note_with_both_hands(tmp_path):
    song = Path(__file__).resolve().parents[1] / "assets" / "songs" / "two_hands.mid"
    perf = play(song, tmp_path / "out", PlayOptions(practice=1))
    r = perf.report
    assert set(r.by_hand) == {"right", "left"} and r.by_hand["left"]["written"] == 8
    assert r.note_f1_50ms.f1 == 1.0 and r.onset_error_ms["median"] <= 10.0
