"""Scores lose nothing without saying so, and the report names the hands that played.

The sustain pedal is the piano's wherever a file sends it (a track of its own, another
channel than the notes); a note whose note-off falls on its note-on's tick, and a note-on
never ended, are played (the shortest note; until the key is struck again or the piece
ends), listed in ``Score.repaired`` and report.json, and counted as written. report.json's
``hands`` and ``by_hand`` are the hands that played, not the score's labels.
"""

import json

import mido
from typer.testing import CliRunner

from pianohand.cli import app
from pianohand.performance import PlayOptions, play
from pianohand.plan.durations import MIN_HOLD
from pianohand.score import load_score

TPB = 96  # ticks per beat; at the default 120 BPM a tick is 1/192 s
TICK = 0.5 / TPB
runner = CliRunner()


def _on(pitch: int, channel: int = 0) -> mido.Message:
    return mido.Message("note_on", note=pitch, velocity=64, channel=channel)


def _off(pitch: int, channel: int = 0) -> mido.Message:
    return mido.Message("note_off", note=pitch, velocity=0, channel=channel)


def _pedal(value: int, channel: int = 0) -> mido.Message:
    return mido.Message("control_change", control=64, value=value, channel=channel)


def _midi(path, *tracks, kind: int = 1, names=()):
    """A MIDI file of ``tracks``, each a list of (tick, message) in order; ``names``: the tracks' names."""
    mf = mido.MidiFile(type=kind, ticks_per_beat=TPB)
    for k, events in enumerate(tracks):
        track = mido.MidiTrack([mido.MetaMessage("track_name", name=names[k])] if k < len(names) else [])
        last = 0
        for tick, msg in events:
            track.append(msg.copy(time=tick - last))
            last = tick
        mf.tracks.append(track)
    mf.save(path)
    return path


def _notes(*notes, channel: int = 0) -> list:
    """(tick, message) of notes (start tick, length in ticks, pitch), in time order."""
    events = [(s, 1, _on(p, channel)) for s, _, p in notes] + [(s + n, 0, _off(p, channel)) for s, n, p in notes]
    return [(t, m) for t, _, m in sorted(events, key=lambda e: (e[0], e[1]))]


def _five(path):
    """Five note-ons: C4, E4 and G4 ended, D4 ended on its own tick, F4 never ended."""
    return _midi(
        path,
        [
            (0, _on(60)),
            (48, _off(60)),
            (96, _on(62)),
            (96, _off(62)),
            (192, _on(64)),
            (240, _off(64)),
            (288, _on(65)),
            (384, _on(67)),
            (432, _off(67)),
        ],
    )


# ------------------------------------------------------------------ the sustain pedal
def test_a_pedal_in_a_track_of_its_own_is_the_pieces(tmp_path):
    song = _midi(tmp_path / "p.mid", _notes((0, 192, 60), (192, 192, 62)), [(48, _pedal(127)), (144, _pedal(0))])
    assert load_score(song).pedal == ((0.25, 0.75),)
    # The track played has no pedal of its own: the pedal track's is the whole piece's.
    assert load_score(song, track=0).pedal == ((0.25, 0.75),)


def test_a_pedal_on_another_channel_than_the_notes_is_the_pianos(tmp_path):
    events = sorted(
        _notes((0, 192, 60), (192, 192, 62)) + [(48, _pedal(127, 1)), (240, _pedal(0, 1))], key=lambda e: e[0]
    )
    song = _midi(tmp_path / "p.mid", events, kind=0)
    assert load_score(song).pedal == ((0.25, 1.25),)
    # Channel 0 sends no pedal; channel 1 plays no notes: its pedal is the piano's.
    assert load_score(song, channel=0).pedal == ((0.25, 1.25),)


def test_a_tracks_pedal_is_its_own_on_any_of_its_channels(tmp_path):
    upper = sorted(_notes((0, 384, 72)) + [(0, _pedal(127)), (96, _pedal(0))], key=lambda e: e[0])
    # The lower track's pedal on channel 2, its notes on channel 1.
    lower = sorted(_notes((0, 384, 48), channel=1) + [(192, _pedal(127, 2)), (288, _pedal(0, 2))], key=lambda e: e[0])
    song = _midi(tmp_path / "p.mid", upper, lower)
    assert load_score(song, track=0).pedal == ((0.0, 0.5),)
    assert load_score(song, track=1).pedal == ((1.0, 1.5),)  # not the other track's
    assert load_score(song).pedal == ((0.0, 0.5), (1.0, 1.5))


# ------------------------------------------------------------------ notes without a length or an end
def test_zero_length_and_unended_notes_are_played_and_listed(tmp_path):
    song = _five(tmp_path / "five.mid")
    for score in (load_score(song), load_score(song, channel=0)):
        notes = {n.pitch: n for n in score.notes}
        assert sorted(notes) == [60, 62, 64, 65, 67]
        # D4 lasts the shortest note the planner plays (whole ticks: a tick more at most).
        assert notes[62].onset == 0.5 and MIN_HOLD <= notes[62].duration < MIN_HOLD + TICK
        assert (notes[65].onset, notes[65].offset) == (1.5, 2.25)  # held to the end of the piece
        assert [(r.note.pitch, r.kind) for r in score.repaired] == [(62, "zero length"), (65, "never ended")]
        assert "ends where it begins" in score.repaired[0].reason and "D4" in score.repaired[0].reason
        assert "never ended" in score.repaired[1].reason and "end of the piece" in score.repaired[1].reason


def test_a_note_never_ended_sounds_until_its_key_is_struck_again(tmp_path):
    song = _midi(tmp_path / "s.mid", [(0, _on(60)), (96, _on(60)), (96, _on(64)), (192, _off(64))])
    score = load_score(song)
    assert [(n.onset, n.offset, n.pitch) for n in score.notes] == [(0.0, 0.5, 60), (0.5, 1.0, 60), (0.5, 1.0, 64)]
    assert [r.kind for r in score.repaired] == ["never ended", "never ended"]
    assert "struck again" in score.repaired[0].reason


def test_a_grace_note_with_its_note_off_first_is_played_short(tmp_path):
    # music21 writes a grace note's note-off just before its note-on, on one tick: no note-off follows it.
    song = _midi(tmp_path / "g.mid", [(96, _off(74)), (96, _on(74)), (96, _on(72)), (288, _off(72))])
    score = load_score(song)
    notes = {n.pitch: n for n in score.notes}
    assert sorted(notes) == [72, 74] and notes[74].onset == 0.5
    assert MIN_HOLD <= notes[74].duration < MIN_HOLD + TICK  # not held to the end of the piece
    assert [(r.note.pitch, r.kind) for r in score.repaired] == [(74, "zero length")]


def test_a_file_of_five_note_ons_reports_five_written(tmp_path):
    perf = play(_five(tmp_path / "five.mid"), tmp_path / "out", PlayOptions(practice=1))
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["metrics"]["notes_written"] == 5 and report["metrics"]["notes_planned"] == 5
    assert report["metrics"]["skipped"] == {}
    assert perf.report.notes_written == 5 and len(perf.score.notes) == 5
    assert [(r["pitch"], r["kind"]) for r in report["repaired"]] == [(62, "zero length"), (65, "never ended")]
    assert all(r["reason"] and r["offset"] > r["onset"] for r in report["repaired"])


# ------------------------------------------------------------------ the hands that played
def _report(song, out, *args) -> dict:
    r = runner.invoke(app, ["play", str(song), *args, "--practice", "1", "--out", str(out)])
    assert r.exit_code == 0, r.output
    return json.loads((out / "report.json").read_text())


def test_hands_left_on_a_one_track_file_is_the_left_hand(tmp_path):
    song = _midi(tmp_path / "m.mid", _notes((0, 96, 60), (96, 96, 62), (192, 96, 64)))
    report = _report(song, tmp_path / "out", "--hands", "left")
    assert report["hands"] == ["left"]
    assert list(report["metrics"]["by_hand"]) == ["left"]
    assert report["metrics"]["by_hand"]["left"]["written"] == 3 == report["metrics"]["notes_written"]


def test_hands_right_on_a_two_track_file_has_no_left_hand(tmp_path):
    upper = _notes((0, 96, 67), (96, 96, 69), (192, 96, 71))
    lower = _notes((0, 96, 60), (96, 96, 62))
    song = _midi(tmp_path / "two.mid", upper, lower, names=("Right hand", "Left hand"))
    assert {n.hand for n in load_score(song).notes} == {"left", "right"}  # the score labels both
    report = _report(song, tmp_path / "out", "--hands", "right")
    assert report["hands"] == ["right"]
    assert list(report["metrics"]["by_hand"]) == ["right"]
    assert report["metrics"]["by_hand"]["right"]["written"] == 5 == report["metrics"]["notes_written"]


def test_every_hand_that_plays_is_in_the_report(tmp_path):
    # The left hand's one note is the right hand's C5 at once: handed over, and skipped there
    # as a duplicate; the left hand plays no note, and is in the report still.
    song = _midi(
        tmp_path / "two.mid", _notes((0, 96, 72), (96, 96, 74)), _notes((0, 96, 72)), names=("Right hand", "Left hand")
    )
    report = _report(song, tmp_path / "out", "--hands", "both")
    assert report["hands"] == ["left", "right"]
    by_hand = report["metrics"]["by_hand"]
    assert set(by_hand) == {"left", "right"}
    assert sum(h["written"] for h in by_hand.values()) == report["metrics"]["notes_written"]
    assert by_hand["right"]["planned"] + by_hand["left"]["planned"] == report["metrics"]["notes_planned"]
