"""Scores: MIDI and PressGoal loading, range fitting, fingering files and the fingering DP."""

import json
import subprocess
import sys
from dataclasses import replace

import pretty_midi
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pianohand.errors import ConfigError
from pianohand.keyboard.notes import is_black
from pianohand.score import (
    Note,
    Score,
    Spans,
    assign_fingers,
    fit_to_range,
    load_midi,
    load_press_goals,
    load_score,
    read_fingering,
)
from pianohand.score.fingering import chord_fingerings


def _write_midi(path, notes, drums=(), bpm=120.0):
    pm = pretty_midi.PrettyMIDI(initial_tempo=bpm)
    inst = pretty_midi.Instrument(0, name="piano")
    inst.notes = [pretty_midi.Note(velocity=v, pitch=p, start=a, end=b) for a, b, p, v in notes]
    pm.instruments.append(inst)
    if drums:
        d = pretty_midi.Instrument(0, is_drum=True, name="drums")
        d.notes = [pretty_midi.Note(velocity=100, pitch=p, start=a, end=b) for a, b, p in drums]
        pm.instruments.append(d)
    pm.write(str(path))


def test_midi_notes_tempo_and_drums(tmp_path):
    path = tmp_path / "s.mid"
    _write_midi(path, [(0.0, 0.5, 60, 80), (0.5, 1.0, 64, 40)], drums=[(0.0, 0.1, 36)], bpm=90.0)
    s = load_midi(path)
    assert [(n.pitch, n.velocity) for n in s.notes] == [(60, 80), (64, 40)]
    assert s.notes[1].onset == pytest.approx(0.5, abs=2e-3) and s.tempo == pytest.approx(90.0, abs=0.01)


@pytest.mark.parametrize(
    "content, words",
    [
        (b"", "is empty"),
        (b"hello, not a midi file", "not a MIDI file"),
        (b"MThd\x00\x00\x00\x06\x00\x01\x00\x02\x01\xe0MTrk\x00\x00\x01\x00\x00\x90", "damaged or truncated"),
    ],
)
def test_bad_midi_is_one_clear_line(tmp_path, content, words):
    path = tmp_path / "bad.mid"
    path.write_bytes(content)
    with pytest.raises(ConfigError, match=words) as e:
        load_midi(path)
    assert "\n" not in str(e.value)
    assert path.read_bytes() == content  # never modified


def test_midi_without_notes(tmp_path):
    path = tmp_path / "empty.mid"
    _write_midi(path, [], drums=[(0.0, 0.1, 36)])
    with pytest.raises(ConfigError, match="no notes"):
        load_midi(path)


def test_track_choice(tmp_path):
    path = tmp_path / "s.mid"
    _write_midi(path, [(0.0, 0.5, 60, 80)])
    assert len(load_midi(path, track=0)) == 1 and len(load_midi(path, track="piano")) == 1
    with pytest.raises(ConfigError, match="track 3 does not exist"):
        load_midi(path, track=3)
    with pytest.raises(ConfigError, match="no track named"):
        load_midi(path, track="violin")


def test_fit_skips_with_reasons_and_shifts_by_octaves():
    s = Score(tuple(Note(i * 0.5, i * 0.5 + 0.4, p, 64) for i, p in enumerate([10, 60, 120])))
    kept = fit_to_range(s, 21, 108)
    assert [n.pitch for n in kept.notes] == [60]
    assert len(kept.skipped) == 2 and all("outside the keyboard" in k.reason for k in kept.skipped)
    high = Score(tuple(Note(i * 0.5, i * 0.5 + 0.4, p, 64) for i, p in enumerate([110, 112, 115])))
    assert [n.pitch for n in fit_to_range(high, 21, 108, fit=True).notes] == [98, 100, 103]


def test_press_goals_json(tmp_path):
    path = tmp_path / "goals.json"
    path.write_text(
        json.dumps(
            [
                {
                    "target_keys": ["D4"],
                    "fingers": ["2"],
                    "target_velocities": [50],
                    "press_time": [0.4],
                    "angled_fingers": ["ff"],
                    "note_divisor": 4,
                },
                {
                    "target_keys": ["E4", "G4"],
                    "fingers": ["mf", "5"],
                    "target_velocities": [60, 70],
                    "press_time": [0.9, 0.9],
                    "note_divisor": 2,
                },
            ]
        )
    )
    goals, s = load_press_goals(path, tempo=60.0)
    assert len(goals) == 2 and goals[1].fingers == (3, 5)
    assert [(n.onset, n.pitch, n.finger, n.angled) for n in s.notes] == [
        (0.0, 62, 2, True),
        (1.0, 64, 3, False),
        (1.0, 67, 5, False),
    ]
    path.write_text(json.dumps([{"target_keys": ["D4"], "fingers": [2, 3], "press_time": [0.4]}]))
    with pytest.raises(ConfigError, match="one value per target key"):
        load_press_goals(path)


def test_pig_fingering_beside_the_midi(tmp_path):
    path = tmp_path / "t.mid"
    _write_midi(path, [(0.0, 0.4, 62, 64), (0.5, 0.9, 64, 64)])
    (tmp_path / "t.txt").write_text(
        "//Version: PianoFingering_v170101\n0\t0.0\t0.4\tD4\t64\t80\t0\t2\n1\t0.5\t0.9\tE4\t64\t80\t0\t-3_1\n"
    )
    assert [n.finger for n in load_score(path).notes] == [2, 3]
    (tmp_path / "t.txt").write_text("0 0.0 0.4 D4 64\n")
    with pytest.raises(ConfigError, match="needs 8 fields"):
        read_fingering(tmp_path / "t.txt", load_midi(path))


def _melody(pitches, step=0.5):
    return Score(tuple(Note(i * step, i * step + 0.9 * step, p, 64) for i, p in enumerate(pitches)))


def test_five_finger_position_needs_no_hand_travel():
    s = assign_fingers(_melody([60, 62, 64, 65, 67, 65, 64, 62, 60]))
    assert [n.finger for n in s.notes] == [1, 2, 3, 4, 5, 4, 3, 2, 1]


def test_given_fingers_are_kept():
    s = _melody([60, 62, 64])
    s = s.with_notes([s.notes[0], Note(0.5, 0.95, 62, 64, finger=4), s.notes[2]])
    assert assign_fingers(s).notes[1].finger == 4


def test_chords_of_seven_are_cut_to_five_with_reasons():
    chord = Score(tuple(Note(0.0, 1.0, p, 64) for p in (60, 62, 64, 65, 67, 69, 71)))
    s = assign_fingers(chord)
    assert len(s.notes) == 5 and len(s.skipped) == 2
    assert all("more notes than fingers" in k.reason for k in s.skipped)
    assert [n.finger for n in s.notes] == [1, 2, 3, 4, 5]


def test_span_beyond_reach_is_skipped():
    s = assign_fingers(Score((Note(0.0, 1.0, 48, 64), Note(0.0, 1.0, 84, 64))))
    assert len(s.notes) == 1 and "wider than this hand reaches" in s.skipped[0].reason


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(48, 84), min_size=1, max_size=40), st.sampled_from([0.15, 0.3, 0.6]))
def test_fingering_properties(pitches, step):
    """Every note gets a finger 1-5, deterministically, and no finger ever passes over
    the thumb (a finger on a lower key right after the thumb)."""
    s = _melody(pitches, step)
    a, b = assign_fingers(s), assign_fingers(s)
    assert [n.finger for n in a.notes] == [n.finger for n in b.notes]
    assert len(a.notes) == len(pitches) and all(1 <= n.finger <= 5 for n in a.notes)
    for x, y in zip(a.notes, a.notes[1:]):
        if x.finger == 1 and y.finger != 1:
            assert y.pitch >= x.pitch


def test_thumb_avoids_black_keys():
    s = assign_fingers(_melody([61, 63, 66, 68, 70, 68, 66, 63, 61]))
    assert not any(n.finger == 1 and is_black(n.pitch) for n in s.notes)


def test_spans_from_the_reach_table():
    sp = Spans.default()
    assert sp.widest[(1, 5)] >= 12 and sp.widest[(2, 3)] < sp.widest[(1, 5)]


def test_channel_choice(tmp_path):
    pm = pretty_midi.PrettyMIDI(initial_tempo=120)
    for k, pitch in enumerate((60, 72)):
        inst = pretty_midi.Instrument(0, name=f"part{k}")
        inst.notes = [pretty_midi.Note(velocity=70, pitch=pitch, start=0.5 * k, end=0.5 * k + 0.4)]
        pm.instruments.append(inst)
    path = tmp_path / "two.mid"
    pm.write(str(path))  # pretty_midi puts instrument k on channel k
    assert [n.pitch for n in load_midi(path).notes] == [60, 72]
    second = load_midi(path, channel=1).notes
    assert [n.pitch for n in second] == [72] and second[0].onset == pytest.approx(0.5, abs=1e-3)
    with pytest.raises(ConfigError, match="no notes"):
        load_midi(path, channel=5)


def test_chord_fingerings_are_cheapest_first_and_match_the_viterbi():
    chord = tuple(Note(0.0, 1.0, p, 64) for p in (60, 64, 67))
    combos = chord_fingerings(chord)
    assert len(combos) == len(set(combos)) > 3
    assert all(len(c) == 3 and list(c) == sorted(c) for c in combos)
    alone = assign_fingers(Score(chord))
    assert tuple(n.finger for n in alone.notes) == combos[0]
    given = chord_fingerings((replace_finger(chord[0], 2),) + chord[1:])
    assert given and all(c[0] == 2 for c in given)


def replace_finger(note, finger):
    return replace(note, finger=finger)


def test_scores_never_import_mujoco():
    code = "import sys, pianohand.score; sys.exit('mujoco' in sys.modules or 'torch' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
