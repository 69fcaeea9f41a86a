"""Planning and playing: the plan's timing and limits, the simulated performance, the report."""

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from pianohand.errors import ConfigError
from pianohand.evaluate import evaluate, frame_scores, note_scores
from pianohand.plan import Planner, TempoError
from pianohand.scene import build_scene
from pianohand.score import Note, Score
from pianohand.sim import simulate


@pytest.fixture(scope="module")
def planner():
    return Planner(build_scene(keyboard="48-84"))


def _melody(pitches, step=0.5, hold=0.9, velocity=64):
    return Score(tuple(Note(i * step, i * step + hold * step, p, velocity) for i, p in enumerate(pitches)), name="t")


def test_five_notes_play_on_time_at_their_velocities(planner):
    score = _melody([60, 62, 64, 65, 67], velocity=50)
    plan = planner.plan(score)
    assert plan.tempo_factor == 1.0
    rec = simulate(plan, planner.scene)
    report = evaluate(plan, rec)
    assert report.note_f1_50ms.f1 == 1.0
    assert report.onset_error_ms["max"] < 20.0
    assert report.velocity_mae <= 5.0
    # Onsets land where the score puts them (plus the lead-in).
    onsets = [n.onset for n in plan.notes]
    assert np.allclose(np.diff(onsets), 0.5)


def test_plan_respects_limits_and_time_increases(planner):
    plan = planner.plan(_melody([60, 64, 72, 60]))
    assert np.all(np.diff(plan.times) > 0)
    lim = planner.limits
    # Base motion only moves within the joint limits (presses add finger offsets on top).
    v = np.abs(np.diff(plan.q, axis=0) / np.diff(plan.times)[:, None])
    mount = [plan.joint_names.index(j) for j in planner.scene.hand.mount_joints]
    assert np.all(v[:, mount] <= lim.velocity[mount] * 1.01)
    lo, hi = planner.ik.model.jnt_range[:, 0], planner.ik.model.jnt_range[:, 1]
    assert np.all(plan.q >= lo - 1e-6) and np.all(plan.q <= hi + 1e-6)


def test_too_fast_slows_down_or_fails_under_strict(planner):
    fast = _melody([60, 67, 60, 67, 60], step=0.05)
    plan = planner.plan(fast)
    assert plan.tempo_factor > 1.0 and plan.tempo_factor == pytest.approx(plan.fastest_factor)
    with pytest.raises(TempoError, match="too fast for the hand"):
        planner.plan(fast, strict=True)
    assert planner.plan(fast, tempo="max").tempo_factor == pytest.approx(plan.fastest_factor)


@settings(max_examples=15, deadline=None)
@given(st.lists(st.sampled_from([55, 57, 59, 60, 62, 64, 65, 67, 69, 71, 72]), min_size=2, max_size=8),
       st.sampled_from([0.2, 0.4, 0.8]))
def test_plan_timing_properties(planner, pitches, step):
    """Press starts precede onsets by the press delay, onsets keep the score's order and
    ratios, and each note ends after it starts."""
    plan = planner.plan(_melody(pitches, step))
    on = np.array([n.onset for n in plan.notes])
    assert np.all(np.diff(on) > 0)
    assert np.allclose(np.diff(on), step * plan.tempo_factor)
    for n in plan.notes:
        assert n.press_start < n.onset < n.offset
        assert n.release_start <= n.offset
    assert plan.times[0] == 0.0 and plan.times[-1] > max(n.offset for n in plan.notes)


def test_unplayable_notes_are_listed_not_dropped(planner):
    score = Score((Note(0.0, 0.4, 20, 64), Note(0.5, 0.9, 60, 64)) + tuple(
        Note(1.0, 1.4, p, 64) for p in (60, 62, 64, 65, 67, 69, 71)), name="t")
    plan = planner.plan(score)
    reasons = [s.reason for s in plan.skipped]
    assert any("outside the keyboard" in r for r in reasons)
    assert sum("more notes than fingers" in r for r in reasons) == 2
    assert len(plan.notes) + len(plan.skipped) == len(score.notes)


def test_no_notes_is_a_clear_error(planner):
    with pytest.raises(ConfigError, match="no notes"):
        planner.plan(Score((), name="empty"))


def test_same_input_same_midi_bytes(planner, tmp_path):
    score = _melody([60, 62, 64])
    for k in range(2):
        plan = planner.plan(score)
        simulate(plan, planner.scene).save_midi(tmp_path / f"{k}.mid")
    assert (tmp_path / "0.mid").read_bytes() == (tmp_path / "1.mid").read_bytes()


def test_metrics_on_hand_made_notes():
    ref = [(0.0, 0.5, 60, 64), (1.0, 1.5, 62, 64)]
    est = [(0.02, 0.5, 60, 70), (1.2, 1.5, 62, 64)]
    s = note_scores(ref, est, 0.05)
    assert s.precision == 0.5 and s.recall == 0.5 and s.f1 == 0.5
    assert note_scores(ref, est, 0.25).f1 == 1.0
    f = frame_scores(ref, ref)
    assert f.f1 == 1.0
    assert frame_scores(ref, [(0.0, 0.25, 60, 64)]).recall == pytest.approx(0.25, abs=0.02)


def test_play_cli_writes_outputs_and_refuses_to_overwrite(tmp_path):
    from typer.testing import CliRunner

    from pianohand.cli import app

    runner = CliRunner()
    song = tmp_path / "s.mid"
    import pretty_midi

    pm = pretty_midi.PrettyMIDI(initial_tempo=120)
    inst = pretty_midi.Instrument(0)
    inst.notes = [pretty_midi.Note(velocity=60, pitch=p, start=i * 0.5, end=i * 0.5 + 0.4)
                  for i, p in enumerate((60, 62, 64))]
    pm.instruments.append(inst)
    pm.write(str(song))
    before = song.read_bytes()
    out = tmp_path / "out"
    r = runner.invoke(app, ["play", str(song), "--out", str(out), "--audio", str(out / "a.wav"),
                            "--plot", str(out / "roll.png")])
    assert r.exit_code == 0, r.output
    report = json.loads((out / "report.json").read_text())
    assert report["metrics"]["note_f1_50ms"]["f1"] == 1.0
    assert (out / "played.mid").stat().st_size > 0 and (out / "a.wav").stat().st_size > 44
    assert song.read_bytes() == before
    r = runner.invoke(app, ["play", str(song), "--out", str(out)])
    assert r.exit_code == 2 and "--force" in r.output and "Traceback" not in r.output


@pytest.mark.parametrize("make, words", [
    (lambda p: p.write_bytes(b""), "is empty"),
    (lambda p: p.write_bytes(b"not midi at all"), "not a MIDI file"),
    (lambda p: p.write_bytes(b"MThd\x00\x00\x00\x06\x00\x01\x00\x01\x01\xe0MTrk\x00\x00\x00\x40\x00\x90\x3c"),
     "damaged or truncated"),
])
def test_play_cli_bad_files_one_line(tmp_path, make, words):
    from typer.testing import CliRunner

    from pianohand.cli import app

    song = tmp_path / "bad.mid"
    make(song)
    r = CliRunner().invoke(app, ["play", str(song), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and words in r.output and "Traceback" not in r.output
    assert len(r.output.strip().splitlines()) <= 2  # one message (rich may wrap it)


def test_legato_overlaps_and_staccato_releases_on_time(planner):
    """Fingers 2-5 in one hand position: legato notes (written 40 ms into the next) stay
    down until the next has sounded; staccato notes are released within 10 ms of their
    written offset."""
    beat = 0.6
    legato = [Note(k * beat, (k + 1) * beat + 0.04, p, 60, finger=f) for k, (p, f) in enumerate(((62, 2), (64, 3), (65, 4)))]
    t0 = 4 * beat
    staccato = [Note(t0 + k * beat, t0 + k * beat + 0.2, p, 60, finger=f) for k, (p, f) in enumerate(((67, 5), (65, 4), (64, 3)))]
    plan = planner.plan(Score(tuple(legato + staccato), name="t"))
    assert plan.tempo_factor == 1.0
    rec = simulate(plan, planner.scene)
    report = evaluate(plan, rec)
    assert report.note_f1_50ms.f1 == 1.0
    played = rec.notes_played()
    match = {ri: ei for ri, ei, _, _ in report.matches}
    for k in range(2):
        assert played[match[k]][1] >= played[match[k + 1]][0]  # still down when the next sounds
    for k in range(3, 6):
        assert abs(played[match[k]][1] - plan.notes[k].offset) <= 0.010


def test_hand_positions_play_every_note_from_a_trained_pose(planner):
    """In hand positions, a note whose finger the position does not stand in its press
    pose (the thumb beside the extended fingers) is played from its own pose: the fastest
    Alle meine Entchen, in positions, misses no note."""
    from pianohand.score import load_score
    from pianohand.score.fingering import assign_fingers

    score = load_score(Path(__file__).resolve().parents[1] / "assets" / "songs" / "alle_meine_entchen.mid")
    built = planner._build(assign_fingers(score, planner.spans), True, frozenset(), False)
    kept, (positions, untrained) = built[0], built[8]
    assert positions and untrained == 0
    assert all(planner._trained(c.pose, n) for c in kept for n in c.notes)
    assert len({c.pose.tobytes() for c in kept}) < len(kept)  # the hand stays for some notes
    plan = planner.plan(score, tempo="max")
    assert plan.info["hand_positions"] and plan.tempo_factor < 1.0
    assert evaluate(plan, simulate(plan, planner.scene)).note_f1_50ms.f1 == 1.0


@given(st.lists(st.integers(21, 108), min_size=1, max_size=20), st.integers(0, 12))
@settings(max_examples=200, deadline=None)
def test_keyboard_for_spans_the_notes_and_ends_on_white_keys(pitches, margin):
    from pianohand.keyboard.notes import is_black
    from pianohand.performance import keyboard_for

    score = Score(tuple(Note(0.0, 1.0, p, 64) for p in pitches))
    low, high = (int(x) for x in keyboard_for(score, margin).split("-"))
    assert not is_black(low) and not is_black(high)
    assert 21 <= low <= min(pitches) and max(pitches) <= high <= 108
    assert min(pitches) - low <= margin + 1 and high - max(pitches) <= margin + 1
