"""pianohand.plan.schedule: when each note's press starts, sounds, lifts and ends (pure numpy)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pianohand.motion.trajectory import JointTrajectory
from pianohand.plan.durations import LEAD_IN, MIN_HOLD, SETTLE
from pianohand.plan.schedule import early_releases, recovery, release_delay, schedule, why_cut
from pianohand.plan.tempo import Timeline
from pianohand.plan.types import Build, Chord, Requirements
from pianohand.press.params import PressParams
from pianohand.press.profile import HOLD_EASE
from pianohand.score import Note

MEASURED = ((0.03, 0.16), (0.15, 0.12), (0.6, 0.09))  # (hold, release delay): longer holds release sooner


def _params(**kw) -> PressParams:
    return PressParams("ff", 0.2, 0.3, 0.0, 0.3, 64, False, **kw)


def test_recovery_is_the_lift_or_the_longest_measured_release():
    params = [_params(), _params(release_delays=MEASURED), _params(lift_time=0.2)]
    back = recovery(params, np.array([0.05, 0.09, 0.1]), lift_time=0.08)
    assert back.tolist() == [0.08, 0.16, 0.2]


@settings(max_examples=100, deadline=None)
@given(st.floats(0.0, 2.0))
def test_the_release_delay_is_consistent_with_the_hold_it_leaves(sounding):
    p = _params(release_delay=0.09, release_delays=MEASURED)
    r = release_delay(p, 0.09, sounding)
    assert 0.09 <= r <= 0.16
    # A fixed point within a few steps: the hold that delay leaves gives the same delay back.
    assert r == pytest.approx(p.release_delay_after(max(sounding - HOLD_EASE - r, 0.0)), abs=2e-3)
    assert release_delay(_params(release_delay=0.09), 0.09, sounding) == 0.09  # nothing measured: as given


def _piece():
    notes = [Note(0.0, 0.9, 60, 64, finger=2), Note(1.0, 1.9, 62, 64, finger=3), Note(2.0, 2.9, 72, 64, finger=2)]
    still = [[0.0], [0.0]]
    move = JointTrajectory(("x",), [0.0, 0.25], [[0.0], [1.0]], still, still)
    chords = [Chord((notes[0],), 0.0), Chord((notes[1],), 1.0), Chord((notes[2],), 2.0, move=move)]
    return notes, chords


def _built(chords, notes, params, delays, release, need_by) -> Build:
    needs = Requirements(np.zeros(0), np.zeros(0), [], need_by, [])
    return Build(chords, notes, [0, 1, 2], params, delays, release, [], [], False, 0, needs, 1.0)


def _timeline(at, factor=1.0) -> Timeline:
    return Timeline(np.array([0.0, 1.0, 2.0]), np.asarray(at, dtype=float), factor)


def test_each_note_sounds_at_its_chord_time_and_its_press_leads_by_its_delay():
    notes, chords = _piece()
    params = [_params(release_delay=0.09)] * 3
    delays, release = np.array([0.1, 0.2, 0.15]), np.full(3, 0.09)
    planned = schedule(_built(chords, notes, params, delays, release, [2, 2, None]), _timeline([0.0, 1.0, 2.0]), 0.08)
    origin = LEAD_IN + 0.2  # the longest press delay starts after the lead-in
    assert [p.onset for p in planned] == pytest.approx([origin, origin + 1.0, origin + 2.0])
    assert [p.onset - p.press_start for p in planned] == pytest.approx([0.1, 0.2, 0.15])
    # C4 ends as written; D4 must be lifted and recovered SETTLE before the move into C5.
    latest = origin + 2.0 - 0.15 - 0.25 - SETTLE - 0.09 + 0.09
    assert planned[0].offset == pytest.approx(origin + 0.9) and planned[0].shortened == 0.0
    assert planned[1].offset == pytest.approx(latest)
    assert planned[1].shortened == pytest.approx(origin + 1.9 - latest)
    assert all(p.lift_start == pytest.approx(p.offset - 0.09) for p in planned)
    assert planned[2].offset == pytest.approx(origin + 2.9)
    (early,) = early_releases(planned)
    assert early.kind == "early release" and early.chord == 1 and early.note == notes[1]
    cut = planned[1].shortened
    assert (
        early.message
        == f"D4 at 1.00 s released {cut * 1e3:.0f} ms early ({cut / 0.9:.0%} of it): the hand moves to play C5 at 2.00 s"
    )


def test_a_cut_names_what_needs_the_finger():
    notes = [Note(0.0, 0.5, 60, 64, finger=2), Note(0.5, 0.5, 60, 64, finger=2), Note(1.0, 0.5, 62, 64, finger=2)]
    chords = [Chord((n,), n.onset) for n in notes]
    assert why_cut(notes[0], chords[1]) == "finger 2 strikes C4 again at 0.50 s"
    assert why_cut(notes[1], chords[2]) == "finger 2 plays D4 at 1.00 s"
    moved = Chord((Note(1.0, 0.5, 64, 64, finger=3),), 1.0, finger_move=(2, 3))
    assert why_cut(notes[1], moved) == "finger 2 moves over its key for E4 at 1.00 s"


@settings(max_examples=100, deadline=None)
@given(st.floats(0.5, 3.0))
def test_scaled_notes_keep_their_order_and_sound_at_least_min_hold(factor):
    notes, chords = _piece()
    params = [_params(release_delay=0.09, release_delays=MEASURED)] * 3
    at = factor * np.array([0.0, 1.0, 2.0])
    built = _built(chords, notes, params, np.full(3, 0.1), np.full(3, 0.09), [2, 2, None])
    planned = schedule(built, _timeline(at, factor), 0.08)

    assert all(a.onset < b.onset for a, b in zip(planned, planned[1:]))
    for p, n in zip(planned, notes):
        assert p.press_start < p.onset < p.offset and p.offset - p.onset >= MIN_HOLD - 1e-12
        assert p.lift_start <= p.offset
        assert p.offset <= p.onset + factor * n.duration + 1e-12  # never longer than written
        assert math.isclose(p.shortened, max(0.0, p.onset + factor * n.duration - p.offset), abs_tol=1e-9) or (
            p.offset == pytest.approx(p.onset + MIN_HOLD)
        )


def test_a_note_held_through_a_slowed_passage_lasts_until_its_written_offset_plays():
    # C4 (0-0.9 s written) is held while D4 is played 0.5 s late: it ends where 0.9 s plays.
    notes, chords = _piece()
    params = [_params(release_delay=0.09)] * 3
    built = _built(chords, notes, params, np.full(3, 0.1), np.full(3, 0.09), [None, None, None])
    planned = schedule(built, _timeline([0.0, 1.5, 2.5]), 0.08)
    origin = LEAD_IN + 0.1
    assert [p.onset for p in planned] == pytest.approx([origin, origin + 1.5, origin + 2.5])
    assert planned[0].offset == pytest.approx(origin + 0.9 * 1.5)  # 0.9 of the stretched first second
    assert planned[1].offset == pytest.approx(origin + 2.4)  # 0.9 s as written after the stretch
    assert planned[2].offset == pytest.approx(origin + 3.4)  # after the last chord: at the rate
