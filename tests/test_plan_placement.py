"""pianohand.plan.placement (through one build): legato holds, hand positions, skips."""

from pathlib import Path

import pytest

from pianohand.evaluation import evaluate
from pianohand.plan import Planner
from pianohand.scene import build_scene
from pianohand.score import Note, Score, load_score
from pianohand.score.fingering import assign_fingers
from pianohand.sim import simulate

SONGS = Path(__file__).resolve().parents[1] / "assets" / "songs"


@pytest.fixture(scope="module")
def planner():
    return Planner(build_scene(keyboard="48-84"))


def test_notes_still_sounding_stay_down_through_the_next_chord(planner):
    """D4 (finger 2) held under E4 and F4 (fingers 3, 4) in one position: both later chords
    hold it, and its finger is needed by none of them."""
    notes = (Note(0.0, 1.4, 62, 64, finger=2), Note(0.5, 0.9, 64, 64, finger=3), Note(1.0, 1.4, 65, 64, finger=4))
    built = planner.builder.build(Score(notes), True, frozenset((n.onset, n.pitch) for n in notes), False)
    assert [c.held for c in built.chords] == [(), (0,), (0,)]
    assert built.need_by[0] is None and built.skipped == []


def test_a_chord_with_given_fingers_and_no_pose_is_skipped_with_the_reason(planner):
    """C4-C5 with fingers 2 and 3, as the score gives them: never refingered, so skipped."""
    notes = (Note(0.0, 1.0, 60, 64, finger=2), Note(0.0, 1.0, 72, 64, finger=3), Note(1.0, 2.0, 64, 64, finger=3))
    built = planner.builder.build(Score(notes), False, frozenset((n.onset, n.pitch) for n in notes), True)
    assert [n.pitch for n in built.notes] == [64]
    assert [s.kind for s in built.skipped] == ["unreachable", "unreachable"]
    assert built.skipped[0].reason.startswith("C4 with finger 2: unreachable (finger ")
    assert built.adjustments == []  # the score's fingers stand
    free = planner.builder.build(Score(notes), False, frozenset(), False)  # not given: another fingering
    assert [n.pitch for n in free.notes] == [60, 72, 64] and [a.kind for a in free.adjustments] == ["refingered"]


def test_legato_overlaps_and_staccato_releases_on_time(planner):
    """Fingers 2-5 in one hand position: legato notes (written 40 ms into the next) stay
    down until the next has sounded; staccato notes are released within 10 ms of their
    written offset."""
    beat = 0.6
    legato = [
        Note(k * beat, (k + 1) * beat + 0.04, p, 60, finger=f) for k, (p, f) in enumerate(((62, 2), (64, 3), (65, 4)))
    ]
    t0 = 4 * beat
    staccato = [
        Note(t0 + k * beat, t0 + k * beat + 0.2, p, 60, finger=f)
        for k, (p, f) in enumerate(((67, 5), (65, 4), (64, 3)))
    ]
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
    score = load_score(SONGS / "alle_meine_entchen.mid")
    built = planner.builder.build(assign_fingers(score, planner.spans), True, frozenset(), False)
    assert built.hand_positions and built.untrained == 0
    assert all(planner.chooser.in_press_pose(c.pose, n) for c in built.chords for n in c.notes)
    assert len({c.pose.tobytes() for c in built.chords}) < len(built.chords)  # the hand stays for some notes
    assert (
        built.chords[0].move is None
        and all(  # a move exactly where the pose changes
            (c.move is None) == (b.pose is c.pose) for b, c in zip(built.chords, built.chords[1:])
        )
    )
    # Within 8 % of written, uniformly: the move from D4 to the thumb's C4 waits for the index
    # finger to rise clear of C#4 and D#4 (1.071; it was 0.99 when moves did not wait).
    assert built.fastest < 1.08
    # The fastest plan (in positions, or note by note with the fingers of a position
    # coming down while others play, whichever is faster) misses no note either.
    plan = planner.plan(score, tempo="max")
    assert plan.tempo_factor <= built.fastest + 1e-9
    assert evaluate(plan, simulate(plan, planner.scene)).note_f1_50ms.f1 == 1.0
