"""pianohand.plan.tempo: what the hand needs between chords, and the tempo factor (pure numpy)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pianohand.errors import ConfigError
from pianohand.motion.trajectory import JointTrajectory
from pianohand.plan.durations import AFTER_HIT, FINGER_SETTLE, MIN_HOLD, MIN_IOI, RISE_AFTER, SETTLE
from pianohand.plan.tempo import (
    Timeline,
    chord_press_delays,
    earliest,
    fastest_factor,
    paced,
    requirements,
    tempo_factor,
    tempo_mode,
)
from pianohand.plan.types import Chord, TempoError
from pianohand.score import Note


def _move(seconds: float) -> JointTrajectory:
    still = [[0.0], [0.0]]
    return JointTrajectory(("x",), [0.0, seconds], [[0.0], [1.0]], still, still)


def test_tempo_modes_and_one_line_errors():
    assert tempo_mode("score") == ("score", None) and tempo_mode(" MAX ") == ("max", None)
    assert tempo_mode("90") == ("bpm", 90.0) and tempo_mode(72.5) == ("bpm", 72.5)
    for bad in ("fast", 0, -3.0, math.inf, math.nan):
        with pytest.raises(ConfigError, match="tempo must be"):
            tempo_mode(bad)


def test_a_chord_presses_as_early_as_its_longest_press_delay():
    lead = chord_press_delays([0, 0, 1, 2, 2], np.array([0.1, 0.3, 0.2, 0.05, 0.07]), 4)
    assert lead.tolist() == [0.3, 0.2, 0.07, 0.0]


def test_requirements_of_a_move_and_of_fingers_needed_again():
    """C4 (finger 2), D4 (finger 3, the hand stays), then C5 (finger 2) after a 0.2 s move."""
    notes = [Note(0.0, 0.4, 60, 64, finger=2), Note(0.5, 0.9, 62, 64, finger=3), Note(1.0, 1.4, 72, 64, finger=2)]
    chords = [Chord((notes[0],), 0.0), Chord((notes[1],), 0.5), Chord((notes[2],), 1.0, move=_move(0.2))]
    delays, back = np.array([0.10, 0.12, 0.15]), np.array([0.09, 0.08, 0.07])
    r = requirements(chords, notes, [0, 1, 2], delays, back)
    assert r.pairs == [(0, 1), (1, 2), (0, 2), (1, 2)]
    assert r.need_by == [2, 2, None]  # the move needs both fingers up; nothing after C5
    assert r.required[0] == MIN_IOI  # no move: the fingers press independently
    assert r.required[1] == pytest.approx(AFTER_HIT + 0.2 + SETTLE + 0.15)
    assert r.required[2] == pytest.approx(MIN_HOLD + 0.09 + 0.2 + SETTLE + 0.15)
    assert r.required[3] == pytest.approx(MIN_HOLD + 0.08 + 0.2 + SETTLE + 0.15)
    assert r.written.tolist() == pytest.approx([0.5, 0.5, 1.0, 0.5])


def test_a_finger_coming_down_while_the_hand_stays_moves_as_the_chord_before_presses():
    """C4 (finger 2), then D4 (finger 3 comes down over it, the hand stays), then C4 (finger 2)."""
    notes = [Note(0.0, 0.2, 60, 64, finger=2), Note(0.25, 0.45, 62, 64, finger=3), Note(0.5, 0.7, 60, 64, finger=2)]
    chords = [
        Chord((notes[0],), 0.0),
        Chord((notes[1],), 0.25, move=_move(0.15), finger_move=(3,)),
        Chord((notes[2],), 0.5),
    ]
    delays, back = np.array([0.10, 0.12, 0.15]), np.array([0.09, 0.08, 0.07])
    r = requirements(chords, notes, [0, 1, 2], delays, back)
    # C4 need not be released for finger 3's move: only for its own finger's next press.
    assert r.need_by == [2, None, None]
    assert r.required[0] == pytest.approx(0.15 + FINGER_SETTLE - SETTLE + 0.12 - 0.10)  # no AFTER_HIT, no wait
    assert r.required[1] == MIN_IOI
    assert r.required[2] == pytest.approx(MIN_HOLD + 0.09 + SETTLE + 0.15)
    # Were finger 3 sounding, the move would need it up first: a finger moved counts as needed.
    moved_own = [Chord((notes[0],), 0.0), Chord((notes[1],), 0.25, move=_move(0.15), finger_move=(2, 3)), chords[2]]
    assert requirements(moved_own, notes, [0, 1, 2], delays, back).need_by == [1, None, None]


def test_a_move_over_the_keys_starts_as_the_finger_lifts():
    """C4 (finger 2), then C5 (finger 2) after a 0.3 s move over the keys: the hand rises
    RISE_AFTER into the lift, not after the finger's recovery."""
    notes = [Note(0.0, 0.4, 60, 64, finger=2), Note(1.0, 1.4, 72, 64, finger=2)]
    delays, back = np.array([0.10, 0.15]), np.array([0.09, 0.07])
    over = [Chord((notes[0],), 0.0), Chord((notes[1],), 1.0, move=_move(0.3), rises=True)]
    straight = [over[0], Chord((notes[1],), 1.0, move=_move(0.3))]
    r_over = requirements(over, notes, [0, 1], delays, back)
    r_straight = requirements(straight, notes, [0, 1], delays, back)
    assert r_over.required[1] == pytest.approx(MIN_HOLD + RISE_AFTER + 0.3 + SETTLE + 0.15)
    assert r_straight.required[1] == pytest.approx(MIN_HOLD + 0.09 + 0.3 + SETTLE + 0.15)
    # A recovery longer than the move still bounds it.
    slow = requirements(over, notes, [0, 1], delays, np.array([0.5, 0.07]))
    assert slow.required[1] == pytest.approx(MIN_HOLD + 0.5 + SETTLE + 0.15)


def test_a_note_held_through_a_move_is_needed_by_the_chord_after():
    notes = [Note(0.0, 1.5, 60, 64, finger=1), Note(0.5, 0.9, 64, 64, finger=3), Note(1.0, 1.4, 65, 64, finger=1)]
    chords = [
        Chord((notes[0],), 0.0),
        Chord((notes[1],), 0.5, held=(0,), move=_move(0.1)),
        Chord((notes[2],), 1.0, move=_move(0.1)),
    ]
    r = requirements(chords, notes, [0, 1, 2], np.full(3, 0.1), np.full(3, 0.1))
    assert r.need_by == [2, 2, None]


def _naive_need_by(chords, notes, note_chord):
    """The first later chord not holding the note that uses its finger or moves."""
    out = []
    for i, n in enumerate(notes):
        found = None
        for k in range(note_chord[i] + 1, len(chords)):
            if i in chords[k].held:
                continue
            if n.finger in chords[k].fingers or chords[k].move is not None:
                found = k
                break
        out.append(found)
    return out


@settings(max_examples=150, deadline=None)
@given(
    st.lists(
        st.tuples(st.lists(st.integers(1, 5), min_size=1, max_size=3, unique=True), st.booleans(), st.integers(0, 3)),
        min_size=1,
        max_size=15,
    )
)
def test_need_by_is_the_first_later_chord_that_needs_the_finger_or_moves(layout):
    """Against a plain scan of every later chord, for notes held through the chords right
    after their own (as placement holds them)."""
    chords, notes, note_chord = [], [], []
    for k, (fingers, moves, hold) in enumerate(layout):
        mine = [Note(float(k), k + 0.5, 60 + f, 64, finger=f) for f in fingers]
        chords.append([mine, moves and k > 0, []])
        notes += mine
        note_chord += [k] * len(mine)
    for i, n in enumerate(notes):  # each note held through up to `hold` chords that leave its finger free
        k = note_chord[i] + 1
        for _ in range(layout[note_chord[i]][2]):
            if k >= len(chords) or n.finger in [m.finger for m in chords[k][0]]:
                break
            chords[k][2].append(i)
            k += 1
    placed = [
        Chord(tuple(ns), float(k), held=tuple(h), move=_move(0.1) if mv else None)
        for k, (ns, mv, h) in enumerate(chords)
    ]
    r = requirements(placed, notes, note_chord, np.full(len(notes), 0.1), np.full(len(notes), 0.1))
    assert r.need_by == _naive_need_by(placed, notes, note_chord)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.floats(0.0, 2.0), st.floats(0.01, 3.0)), min_size=1, max_size=20))
def test_the_fastest_factor_fits_every_segment_and_one_tightly(segments):
    required = np.array([r for r, _ in segments])
    written = np.array([w for _, w in segments])
    lam = fastest_factor(required, written)
    assert np.all(lam * written >= required - 1e-12)
    assert lam == 1e-3 or np.any(np.isclose(lam * written, required, rtol=1e-12, atol=0.0))


def test_tempo_factor_slows_down_only_when_it_must_and_strict_refuses():
    assert tempo_factor(0.8, 1.0, 120.0, strict=True) == 1.0  # fast enough: as written
    assert tempo_factor(1.25, 1.0, 120.0, strict=False) == 1.25  # too slow a hand: slowed
    assert tempo_factor(0.8, None, 120.0, strict=False) == 0.8  # as fast as it can
    with pytest.raises(TempoError, match=r"at most at 96\.0 BPM, not 120\.0"):
        tempo_factor(1.25, 1.0, 120.0, strict=True)


@given(st.lists(st.tuples(st.integers(0, 6), st.integers(1, 6), st.floats(0.0, 2.0)), max_size=25))
@settings(max_examples=200, deadline=None)
def test_earliest_times_meet_every_requirement_tightly(edges):
    n = 7
    pairs = [(k - 1, k) for k in range(1, n)] + [(min(a, b - 1), b) for a, b, _ in edges if min(a, b - 1) < b]
    required = np.array([0.05] * (n - 1) + [r for a, b, r in edges if min(a, b - 1) < b])
    t = earliest(n, required, pairs)
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    for (a, b), r in zip(pairs, required):
        assert t[b] - t[a] >= r - 1e-12
    for b in range(1, n):  # each chord as early as its requirements allow: one of them is tight
        assert any(abs(t[b] - t[a] - r) < 1e-12 for (a, bb), r in zip(pairs, required) if bb == b)


@given(
    st.lists(st.floats(0.01, 1.0), min_size=6, max_size=6),
    st.lists(st.tuples(st.integers(0, 6), st.integers(1, 6), st.floats(0.0, 2.0)), max_size=25),
    st.sampled_from([0.5, 1.0, 2.0]),
)
@settings(max_examples=200, deadline=None)
def test_paced_plays_as_written_and_later_only_where_a_requirement_needs_it(intervals, edges, rate):
    n = 7
    onsets = np.concatenate([[0.0], np.cumsum(intervals)])
    pairs = [(k - 1, k) for k in range(1, n)] + [(min(a, b - 1), b) for a, b, _ in edges if min(a, b - 1) < b]
    required = np.array([0.05] * (n - 1) + [r for a, b, r in edges if min(a, b - 1) < b])
    pacing = paced(onsets, rate, required, pairs)
    t = pacing.times
    assert t[0] == 0.0
    for (a, b), r in zip(pairs, required):
        assert t[b] - t[a] >= r - 1e-9
    for b in range(1, n):
        gap, written = t[b] - t[b - 1], rate * (onsets[b] - onsets[b - 1])
        assert gap >= written - 1e-9  # never rushed
        if pacing.cause[b] < 0:
            assert gap == pytest.approx(written, abs=1e-9)  # as written where nothing holds it back
        else:  # held back exactly as much as the requirement that says so needs
            a, b2 = pairs[pacing.cause[b]]
            assert b2 == b and t[b] - t[a] == pytest.approx(required[pacing.cause[b]], abs=1e-9)
    timeline = Timeline(onsets, t, rate)
    assert timeline.factor == pytest.approx(t[-1] / onsets[-1] if onsets[-1] > 1e-9 else rate)
    assert np.allclose(timeline.at(onsets), t)  # each chord at its time
    assert float(timeline.at(onsets[-1] + 1.0)) == pytest.approx(t[-1] + rate)  # after the last, at the rate
