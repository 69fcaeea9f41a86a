"""Which hand plays which note: tracks, PIG files and the computed split."""

from dataclasses import replace
from pathlib import Path

import pretty_midi
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pianohand.score import Note, Score, load_score, read_fingering
from pianohand.score.hands import agreement, hands_needed, split, track_hands

REPERTOIRE = Path(__file__).resolve().parents[2] / "shared" / "repertoire" / "two-hand"


def _two_tracks(path, upper, lower, names=("Piano", "Piano")):
    pm = pretty_midi.PrettyMIDI(initial_tempo=120.0)
    for name, notes in zip(names, (upper, lower)):
        inst = pretty_midi.Instrument(0, name=name)
        inst.notes = [pretty_midi.Note(velocity=80, pitch=p, start=a, end=b) for a, b, p in notes]
        pm.instruments.append(inst)
    pm.write(str(path))


def test_track_hands_by_name_then_by_register():
    assert track_hands(["Piano", "Piano"], [70.0, 50.0]) == ["right", "left"]
    assert track_hands(["Piano", "Piano"], [50.0, 70.0]) == ["left", "right"]
    assert track_hands(["Bass", "Treble"], [70.0, 50.0]) == ["left", "right"]  # names win over register
    assert track_hands(["LH", "Piano"], [40.0, 80.0]) == ["left", "right"]
    assert track_hands(["Piano"], [60.0]) == [None]
    assert track_hands(["a", "b", "c"], [40.0, 60.0, 80.0]) == [None, None, None]


def test_a_two_track_file_gives_each_note_its_track_hand(tmp_path):
    path = tmp_path / "two.mid"
    _two_tracks(path, [(0.0, 0.5, 64), (0.5, 1.0, 67)], [(0.0, 1.0, 48)], names=("Left hand", "Right hand"))
    # The tracks are named the other way round from their register: the names decide.
    hands = {n.pitch: n.hand for n in load_score(path).notes}
    assert hands == {64: "left", 67: "left", 48: "right"}
    assert {n.hand for n in load_score(path, track=0).notes} == {"left"}  # its name says so
    _two_tracks(path, [(0.0, 0.5, 64)], [(0.0, 1.0, 48)])
    assert {n.pitch: n.hand for n in load_score(path).notes} == {64: "right", 48: "left"}  # the higher one right
    assert {n.hand for n in load_score(path, track=1).notes} == {None}  # one unnamed track: nothing to say


def test_a_pig_file_gives_hands_by_sign_and_channel(tmp_path):
    score = Score((Note(0.0, 0.5, 48, 64), Note(0.0, 0.5, 64, 64), Note(0.5, 1.0, 50, 64)))
    fing = tmp_path / "f.txt"
    fing.write_text("0 0.0 0.5 C3 64 64 1 -5\n1 0.0 0.5 E4 64 64 0 1\n2 0.5 1.0 D3 64 64 1 4\n")
    got = {n.pitch: (n.finger, n.hand) for n in read_fingering(fing, score).notes}
    assert got == {48: (5, "left"), 64: (1, "right"), 50: (4, "left")}


def test_split_keeps_given_hands_and_follows_two_voices():
    """A melody over a bass, the bass crossing middle C and the melody dipping below it:
    the split follows the voices where a cut at middle C would not."""
    notes = []
    for k in range(16):
        t = 0.5 * k
        notes.append(Note(t, t + 0.5, 72 - (k % 8) * 2 if k < 8 else 58 + k % 8, 80))  # melody down to 58
        notes.append(Note(t, t + 0.5, 48 + k, 80))  # bass up to 63
    reference = Score(tuple(replace(n, hand="right" if n.pitch > 48 + (n.onset / 0.5) else "left") for n in notes))
    merged = replace(reference, notes=tuple(replace(n, hand=None) for n in reference.notes))
    assert agreement(split(merged), reference) == 1.0
    middle_c = replace(merged, notes=tuple(replace(n, hand="right" if n.pitch >= 60 else "left") for n in merged.notes))
    assert agreement(middle_c, reference) < 0.9
    forced = replace(merged, notes=(replace(merged.notes[0], hand="right"),) + merged.notes[1:])
    assert split(forced).notes[0].hand == "right"  # given hands are kept


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.tuples(st.integers(0, 40), st.integers(1, 4), st.integers(21, 108)),
        min_size=1,
        max_size=40,
    )
)
def test_every_note_gets_a_hand_and_chords_are_cut_by_pitch(events):
    notes = tuple(Note(0.25 * t, 0.25 * (t + d), p, 64) for t, d, p in events)
    out = split(Score(notes))
    assert len(out.notes) == len(notes) and all(n.hand in ("left", "right") for n in out.notes)
    for chord in out.chords():
        hands = [n.hand for n in sorted(chord, key=lambda n: n.pitch)]
        assert hands == sorted(hands)  # "left" < "right": every left note below every right one


@pytest.mark.skipif(not REPERTOIRE.is_dir(), reason="the shared repertoire is not beside the project")
def test_the_split_agrees_with_the_repertoires_tracks():
    """Measured by scripts/hand_split.py: 0.952 of the notes pooled (a cut at middle C: 0.807)."""
    agree, total = 0.0, 0
    for path in sorted(REPERTOIRE.glob("*.mid")):
        score = load_score(path)
        merged = replace(score, notes=tuple(replace(n, hand=None) for n in score.notes))
        agree += agreement(split(merged), score) * len(score.notes)
        total += len(score.notes)
    assert agree / total >= 0.95


def test_hands_needed_by_the_score():
    melody = Score(tuple(Note(0.5 * k, 0.5 * k + 0.4, 60 + k, 64) for k in range(8)))
    assert hands_needed(melody) == "right"
    wide = Score((Note(0.0, 1.0, 40, 64), Note(0.0, 1.0, 64, 64)))  # two octaves at once
    assert hands_needed(wide) == "both"
    long = Score(tuple(Note(0.5 * k, 0.5 * k + 0.4, 60 + k % 8, 64) for k in range(16)))
    double_stop = long.with_notes([*long.notes, Note(0.0, 0.4, 36, 64)])  # one chord of 16 beyond one hand
    assert hands_needed(double_stop) == "right"
    assert hands_needed(double_stop.with_notes([*double_stop.notes, Note(2.0, 2.4, 40, 64)])) == "both"  # two
    six = Score(tuple(Note(0.0, 1.0, p, 64) for p in (60, 62, 64, 65, 67, 69)))
    assert hands_needed(six) == "both"
    given = Score((Note(0.0, 1.0, 60, 64, hand="right"), Note(1.0, 2.0, 48, 64, hand="left")))
    assert hands_needed(given) == "both"
    assert hands_needed(Score((Note(0.0, 1.0, 48, 64, hand="left"),))) == "left"
