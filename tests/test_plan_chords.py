"""pianohand.plan.chords: chords of a score, hand positions, other fingerings."""

from hypothesis import given, settings
from hypothesis import strategies as st

from pianohand.plan.chords import chords_of, hand_positions, refingerings, single_positions
from pianohand.plan.types import Chord
from pianohand.score import Note, Score
from pianohand.score.fingering import Spans, chord_fingerings


def _chords(fingered: list[list[tuple[int, int]]]) -> list[Chord]:
    """Chords one second apart from [(finger, pitch), ...] lists."""
    return [
        Chord(tuple(Note(float(k), k + 0.5, p, 64, finger=f) for f, p in notes), float(k))
        for k, notes in enumerate(fingered)
    ]


def test_chords_of_groups_coinciding_onsets_in_order():
    score = Score((Note(0.0, 1.0, 60, 64), Note(0.01, 1.0, 64, 64), Note(1.0, 2.0, 62, 64)))
    chords = chords_of(score)
    assert [tuple(n.pitch for n in c.notes) for c in chords] == [(60, 64), (62,)]
    assert [c.onset for c in chords] == [0.0, 1.0]
    assert all(c.pose is None and c.move is None and c.held == () for c in chords)


def test_a_position_lasts_while_every_finger_keeps_its_key():
    chords = _chords([[(1, 60)], [(2, 62)], [(1, 60), (3, 64)], [(2, 63)], [(2, 62)]])
    runs = hand_positions(chords)
    # Finger 2 moves to D#4 and back to D4: a new position each time.
    assert [(r.first, r.end) for r in runs] == [(0, 3), (3, 4), (4, 5)]
    assert runs[0].keys == {1: 60, 2: 62, 3: 64}
    assert runs[1].keys == {2: 63} and runs[2].keys == {2: 62}


def test_a_key_with_two_fingers_starts_a_new_position():
    runs = hand_positions(_chords([[(2, 62)], [(3, 62)]]))
    assert [(r.first, r.end) for r in runs] == [(0, 1), (1, 2)]


@settings(max_examples=200, deadline=None)
@given(st.lists(st.lists(st.tuples(st.integers(1, 5), st.integers(55, 75)), min_size=1, max_size=3), max_size=12))
def test_positions_partition_the_chords_and_never_give_a_finger_two_keys(raw):
    # One key per finger within a chord, as a fingering gives it.
    fingered = [list({f: p for f, p in c}.items()) for c in raw]
    fingered = [[(f, p) for f, p in c if [q for _, q in c].count(p) == 1] or c[:1] for c in fingered]
    chords = _chords(fingered)
    runs = hand_positions(chords)
    if not chords:
        assert [(r.first, r.end) for r in runs] == [(0, 0)]
        return
    assert runs[0].first == 0 and runs[-1].end == len(chords)
    assert all(a.end == b.first for a, b in zip(runs, runs[1:]))
    for r in runs:
        assert r.first < r.end
        assert len(set(r.keys.values())) == len(r.keys)  # no key has two fingers
        for c in chords[r.first : r.end]:
            assert all(r.keys[n.finger] == n.pitch for n in c.notes)
    singles = single_positions(chords)
    assert [(r.first, r.end) for r in singles] == [(j, j + 1) for j in range(len(chords))]


def test_refingerings_are_the_others_cheapest_first():
    spans = Spans.default()
    notes = tuple(Note(0.0, 1.0, p, 64, finger=f) for p, f in ((60, 1), (64, 3), (67, 5)))
    others = refingerings(notes, spans)
    every = chord_fingerings(tuple(Note(0.0, 1.0, p, 64) for p in (60, 64, 67)), spans)
    assert [combo for combo, _ in others] == [c for c in every if c != (1, 3, 5)]
    assert others and all(tuple(n.finger for n in alt) == combo for combo, alt in others)
    assert all(tuple(n.pitch for n in alt) == (60, 64, 67) for _, alt in others)
