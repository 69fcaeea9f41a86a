"""The sustain pedal: read from the score, planned at the plan's times, played by the pedal's
servo, sensed as CC64, written to played.mid, and notes under it evaluated as MIDI sounds them."""

import mido
import numpy as np
import pretty_midi
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pianohand.evaluation import pedal_scores
from pianohand.keyboard.pedal import pedal_angle
from pianohand.performance import PlayOptions, play
from pianohand.plan.pedal import PUSH, played
from pianohand.plan.planner import Planner
from pianohand.scene import build_scene
from pianohand.score import Note, Score, load_score
from pianohand.score.pedal import pedal_intervals, sustained
from pianohand.sim import Simulator


def test_intervals_from_cc64_values():
    # 64 and above hold the pedal down; a second "down" changes nothing; still down at the end: up there.
    changes = [(1.0, 127), (1.5, 100), (2.0, 0), (2.5, 63), (3.0, 64), (3.2, 10), (4.0, 90)]
    assert pedal_intervals(changes, end=5.0) == ((1.0, 2.0), (3.0, 3.2), (4.0, 5.0))
    assert pedal_intervals([(1.0, 0)], end=5.0) == ()


notes_strategy = st.lists(
    st.tuples(st.floats(0, 10), st.floats(0.01, 2), st.integers(60, 63), st.integers(1, 127)), max_size=30
).map(lambda xs: [(a, a + d, p, v) for a, d, p, v in xs])
pedal_strategy = st.lists(st.floats(0, 12), max_size=8, unique=True).map(
    lambda ts: tuple(zip(sorted(ts)[::2], sorted(ts)[1::2]))
)


@settings(max_examples=200, deadline=None)
@given(notes_strategy, pedal_strategy)
def test_sustained_holds_a_note_released_under_the_pedal_until_it_rises_or_the_key_sounds_again(notes, pedal):
    out = sustained(notes, pedal)
    assert len(out) == len(notes)
    for (on, off, p, v), (on2, off2, p2, v2) in zip(notes, out):
        assert (on, p, v) == (on2, p2, v2)
        assert off2 >= off
        under = [b for a, b in pedal if a <= off < b]
        if not under:
            assert off2 == off
            continue
        later = [n[0] for n in notes if n[2] == p and n[0] > on]
        assert off2 == max(off, min([under[0]] + later))


def test_scores_match_pedal_changes_by_direction_within_the_tolerance():
    planned = ((1.0, 2.0), (3.0, 4.0))
    got = ((1.004, 2.01), (3.2, 4.0))
    s = pedal_scores(planned, got)
    assert (s["planned"], s["played"], s["matched"]) == (4, 4, 3)
    assert s["error_ms"]["max"] == pytest.approx(10.0)


def _arpeggio(path, tempo=120.0, legato=False):
    """Two bars of broken C major chords, the pedal down through each bar (changed between;
    ``legato``: lifted and pressed again at the same instant, on the bar line)."""
    pm = pretty_midi.PrettyMIDI(initial_tempo=tempo)
    inst = pretty_midi.Instrument(0, name="Piano")
    for bar in range(2):
        t = 2.0 * bar
        for k, p in enumerate((60, 62, 64, 62)):
            inst.notes.append(pretty_midi.Note(velocity=70, pitch=p, start=t + 0.5 * k, end=t + 0.5 * k + 0.3))
        down, up = (0.1 if bar == 0 else 0.0, 2.0) if legato else (0.1, 1.9)
        inst.control_changes += [pretty_midi.ControlChange(64, 127, t + down), pretty_midi.ControlChange(64, 0, t + up)]
    pm.instruments.append(inst)
    pm.write(str(path))
    return path


def test_midi_pedal_is_read_with_the_notes(tmp_path):
    score = load_score(_arpeggio(tmp_path / "a.mid"))
    assert np.allclose(np.array(score.pedal), [[0.1, 1.9], [2.1, 3.9]], atol=2e-3)
    assert np.allclose(load_score(_arpeggio(tmp_path / "b.mid"), channel=0).pedal, score.pedal, atol=1e-9)


def test_the_pedal_servo_is_sensed_as_cc64(tmp_path):
    scene = build_scene(keyboard="48-72")
    sim = Simulator(scene)
    ctrl = np.tile(scene.hold_ctrl(sim.data), (6, 1))
    ctrl[2:4, scene.pedal_actuator] = PUSH * pedal_angle()  # down from 0.102 s to 0.3 s
    rec = sim.track(np.array([0.0, 0.1, 0.102, 0.3, 0.302, 0.6]), ctrl)
    [(down, up)] = rec.pedal()
    assert 0.102 < down < 0.12 and 0.302 < up < 0.32  # the lever lags its servo a little
    rec.save_midi(tmp_path / "p.mid")
    values = [m.value for m in mido.MidiFile(tmp_path / "p.mid").tracks[0] if m.type == "control_change"]
    assert values == [127, 0]


@pytest.fixture(scope="module")
def pedalled(tmp_path_factory):
    path = _arpeggio(tmp_path_factory.mktemp("pedal") / "arpeggio.mid")
    return play(path, tmp_path_factory.mktemp("out"), PlayOptions(practice=1))


def test_the_pedal_plays_when_the_plan_says(pedalled):
    plan, rec, r = pedalled.plan, pedalled.recording, pedalled.report
    assert len(plan.pedal) == 2
    # The pedal's changes move with the notes: between two written onsets as the plan plays them.
    written = np.array(pedalled.score.pedal).ravel()
    assert np.allclose(np.array(plan.pedal).ravel(), played(plan, written), atol=1.5e-3)
    assert r.pedal["matched"] == r.pedal["planned"] == r.pedal["played"] == 4
    assert r.pedal["error_ms"]["max"] < 2.0
    mid = mido.MidiFile(pedalled.files["midi"])
    t, changes = 0.0, []
    for m in mido.merge_tracks(mid.tracks):
        t += mido.tick2second(m.time, mid.ticks_per_beat, 500_000)
        if m.type == "control_change" and m.control == 64:
            changes.append(t)
    assert np.allclose(changes, np.array(rec.pedal()).ravel(), atol=1e-3)


def test_a_pedal_lifted_and_pressed_again_at_once_is_sensed_as_two_presses(tmp_path):
    perf = play(_arpeggio(tmp_path / "legato.mid", legato=True), tmp_path / "out", PlayOptions(practice=1))
    (_, written_up), (written_down, _) = perf.score.pedal
    assert written_down == pytest.approx(written_up, abs=1e-6)
    r = perf.report
    assert r.pedal["matched"] == r.pedal["planned"] == r.pedal["played"] == 4
    assert r.pedal["error_ms"]["max"] < 2.0
    # Held up for the shortest lift its switch senses (a few ms), then pressed again.
    (_, up), (down, _) = perf.plan.pedal
    assert 0.004 < down - up < 0.03


def test_notes_under_the_pedal_are_evaluated_as_they_sound(pedalled):
    rec, r = pedalled.recording, pedalled.report
    # Each bar's notes are released under the pedal: they sound on to its release or their next strike.
    sounding = rec.sounding()
    assert all(b >= p[1] for (_, b, _, _), p in zip(sounding, rec.notes_played()))
    assert sum(b > p[1] + 0.1 for (_, b, _, _), p in zip(sounding, rec.notes_played())) >= 4
    assert r.offset_error_plan_ms["median"] < 20.0  # against the plan's notes sustained the same way
    assert r.offset_error_ms["median"] < 20.0  # and the written ones: released early, they sound on to the pedal
    assert r.note_f1_50ms.f1 == 1.0


def test_a_score_without_pedal_leaves_the_pedal_up(scene):
    planner = Planner(scene)
    plan = planner.plan(Score((Note(0.0, 0.4, 60, 64), Note(0.5, 0.9, 62, 64))))
    assert plan.pedal == () and np.all(plan.ctrl[:, scene.pedal_actuator] == 0.0)
