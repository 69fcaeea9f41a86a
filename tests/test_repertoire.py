"""Real music and awkward input never reach a traceback (pianohand.performance.play).

Every file of ``../shared/repertoire`` (real pieces from the music21 corpus, one- and
two-hand) is played as `pianohand play` chooses its hands (the melodies by one hand, the
piano music by two), unrehearsed and the two-hand pieces cut to their first TWO_HAND_SECONDS
to keep the suite short: each plays, one test a piece. Edge cases of MIDI input play
cleanly.
"""

from pathlib import Path

import mido
import pretty_midi
import pytest

from pianohand.performance import PlayOptions, keyboard_for, play
from pianohand.plan import Planner
from pianohand.scene import build_scene
from pianohand.score import Score
from pianohand.score.load import load_score
from pianohand.sim import simulate

REPERTOIRE = Path(__file__).resolve().parents[2] / "shared" / "repertoire"
PIECES = sorted(REPERTOIRE.glob("*/*.mid"))
TWO_HAND_SECONDS = 4.0


def _opening(piece: Path, folder: Path) -> Path:
    """``piece``'s notes that begin in its first TWO_HAND_SECONDS, each track kept."""
    pm = pretty_midi.PrettyMIDI(str(piece))
    for inst in pm.instruments:
        inst.notes = [n for n in inst.notes if n.start < TWO_HAND_SECONDS]
        inst.control_changes = [c for c in inst.control_changes if c.time < TWO_HAND_SECONDS]
    pm.instruments = [i for i in pm.instruments if i.notes]
    path = folder / piece.name
    pm.write(str(path))
    return path


def _write(path: Path, events: list[tuple[int, mido.Message]], ticks_per_beat: int = 480) -> Path:
    """A one-track MIDI file at 120 BPM from (tick, message) events."""
    mid = mido.MidiFile(ticks_per_beat=ticks_per_beat)
    track = mido.MidiTrack()
    mid.tracks.append(track)
    track.append(mido.MetaMessage("set_tempo", tempo=500000, time=0))
    now = 0
    for tick, msg in sorted(events, key=lambda e: e[0]):
        track.append(msg.copy(time=tick - now))
        now = tick
    mid.save(path)
    return path


def _on(pitch: int, velocity: int = 64) -> mido.Message:
    return mido.Message("note_on", note=pitch, velocity=velocity)


def _off(pitch: int) -> mido.Message:
    return mido.Message("note_off", note=pitch, velocity=0)


EDGE_CASES = {
    # C4 struck again while it still sounds, then D4: three notes, each struck.
    "same pitch overlapping": (
        [(0, _on(60)), (240, _on(60)), (480, _off(60)), (720, _off(60)), (960, _on(62)), (1200, _off(62))],
        3,
    ),
    # A D4 grace note 10 ticks (10 ms) before E4, then F4.
    "grace note": ([(0, _on(62)), (10, _off(62)), (10, _on(64)), (480, _off(64)), (480, _on(65)), (960, _off(65))], 3),
    # Note-ons with velocity 0 end the notes.
    "note-on velocity 0 as note-off": ([(0, _on(60)), (240, _on(60, 0)), (240, _on(62)), (480, _on(62, 0))], 2),
}


@pytest.mark.slow
@pytest.mark.parametrize("case", list(EDGE_CASES))
def test_edge_cases_play_every_note(tmp_path, case):
    events, written = EDGE_CASES[case]
    perf = play(_write(tmp_path / "case.mid", events), tmp_path / "out", PlayOptions(practice=1))
    r = perf.report
    assert r.notes_written == written and r.notes_played == written
    assert r.note_f1_50ms.f1 == 1.0


@pytest.mark.slow
def test_notes_shorter_than_a_key_repeats_are_one_strike_each_chord(tmp_path):
    # Eight E4s 12.5 ms apart: within one chord's 30 ms they are one note written twice.
    events = [(i * 12, _on(64)) for i in range(8)] + [(i * 12 + 6, _off(64)) for i in range(8)]
    perf = play(_write(tmp_path / "case.mid", events), tmp_path / "out", PlayOptions(practice=1))
    r = perf.report
    assert r.skipped == {"duplicate": 5} and r.notes_written == r.notes_played == 3
    assert r.note_f1_50ms.f1 == 1.0


@pytest.mark.slow
@pytest.mark.skipif(not PIECES, reason="../shared/repertoire is not beside the project")
@pytest.mark.parametrize("piece", PIECES, ids=[f"{p.parent.name}/{p.stem}" for p in PIECES])
def test_every_piece_of_the_repertoire_plays(tmp_path, piece):
    # A melody plays by one hand, a piano piece by two; neither stops on an error.
    one_hand = piece.parent.name == "one-hand"
    song = piece if one_hand else _opening(piece, tmp_path)
    r = play(song, tmp_path / "out", PlayOptions(rehearse=False, practice=1)).report
    assert r.notes_written == r.notes_planned + sum(v for k, v in r.skipped.items() if k != "duplicate")
    assert 0.0 < r.note_f1_50ms.f1 <= r.note_f1_plan_50ms.f1 + 1e-12
    assert r.tempo_factor >= 1.0 - 1e-9  # never faster than written
    if one_hand:
        assert r.note_f1_50ms.f1 >= 0.9
    else:
        assert set(r.by_hand) == {"left", "right"}


def test_a_note_silent_under_a_held_voice_is_played_with_the_voice_released():
    """K. 80, bars 3-4: D5 (finger 3) is held from 4.5 s to 7.0 s while the melody moves on with
    fingers 2, 1, 5, 2 and 4 around it. Rehearsed with D5 held, B4 (finger 1, at 5.0 s)
    does not sound and touches A#4 and C5; it is played from its own press pose and D5 is
    released before it. Before, the hand stayed bent over D5 and C6, C5 and E5 after it never
    sounded (C6 sounded D#5 and F#5 instead)."""
    score = load_score(REPERTOIRE / "one-hand" / "mozart_k80_violin1.mid")
    phrase = Score(score.notes[:24], name="k80 phrase", tempo_times=score.tempo_times, tempi=score.tempi)
    planner = Planner(build_scene(keyboard=keyboard_for(phrase)), rehearse=True)
    plan = planner.plan(phrase)
    released = [a for a in plan.adjustments if a.kind == "rehearsal" and "held through it released" in a.message]
    assert "B4 at 5.00 s" in " ".join(a.message for a in released)
    d5 = next(pn for pn in plan.notes if pn.note.pitch == 74 and pn.note.finger == 3 and pn.note.onset == 4.5)
    b4 = next(pn for pn in plan.notes if pn.note.pitch == 71 and pn.note.onset == 5.0)
    assert d5.offset <= b4.press_start  # released before B4's press
    played = simulate(plan, planner.scene).notes_played()
    bars = [pn for pn in plan.notes if 5.0 <= pn.note.onset <= 7.0]  # B4 C6 C5 E5 D5 F#5
    assert [pn.note.pitch for pn in bars] == [71, 84, 72, 76, 74, 78]
    for pn in bars:
        assert any(p == pn.note.pitch and abs(on - pn.onset) < 0.05 for on, _, p, _ in played), pn.note
