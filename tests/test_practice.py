"""Practice (pianohand.practice): runs in simulation, each correcting every note by what it played."""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pianohand.errors import ConfigError
from pianohand.evaluation import evaluate
from pianohand.performance import keyboard_for
from pianohand.plan import Planner
from pianohand.plan.corrections import DELAY_LIMIT, VELOCITY_LIMIT, Corrections, key_of
from pianohand.practice import practise
from pianohand.scene import build_scene
from pianohand.score import Note, Score
from pianohand.score.load import load_score
from pianohand.sim import simulate

K80 = Path(__file__).resolve().parents[2] / "shared" / "repertoire" / "one-hand" / "mozart_k80_violin1.mid"
NOTE = Note(1.25, 1.5, 74, 63, finger=2)


@given(
    st.floats(-VELOCITY_LIMIT, VELOCITY_LIMIT),
    st.floats(-DELAY_LIMIT, DELAY_LIMIT),
    st.floats(-200, 200),
    st.floats(-1, 1),
)
def test_corrections_move_against_the_error_and_stay_within_their_limits(v0, d0, v_err, t_err):
    before = Corrections({key_of(NOTE): v0}, {key_of(NOTE): d0})
    v, d = before.updated(NOTE, v_err, t_err)
    assert -VELOCITY_LIMIT <= v <= VELOCITY_LIMIT and -DELAY_LIMIT <= d <= DELAY_LIMIT
    # Too loud: asked softer; too late: pressed earlier (a longer press delay).
    assert (v <= v0) if v_err > 0 else (v >= v0)
    assert (d >= d0) if t_err > 0 else (d <= d0)
    if abs(v0 - v_err) < VELOCITY_LIMIT and abs(d0 + t_err) < DELAY_LIMIT:
        assert v == pytest.approx(v0 - v_err) and d == pytest.approx(d0 + t_err)


def test_corrections_find_their_note_by_its_written_onset_and_pitch():
    c = Corrections({key_of(NOTE): 5.0}, {key_of(NOTE): 0.01})
    again = Note(1.25 + 1e-9, 1.6, 74, 90, finger=3)  # the same written note, refingered
    assert c.velocity_of(again) == 5.0 and c.delay_of(again) == 0.01
    assert c.velocity_of(Note(1.25, 1.5, 75, 63)) == 0.0 and len(c) == 1


@pytest.fixture(scope="module")
def phrase():
    """The first 24 notes (unrehearsed, to keep it short) of Mozart's K. 80 (the first violin): neighbours lift while a
    finger presses, the hand arrives from moves, a black key among white ones."""
    score = load_score(K80)
    return Score(score.notes[:24], name="k80 phrase", tempo_times=score.tempo_times, tempi=score.tempi)


@pytest.fixture(scope="module")
def planner(phrase):
    return Planner(build_scene(keyboard=keyboard_for(phrase)), rehearse=False)


def test_practice_corrects_the_velocities_and_onsets_a_piece_plays(planner, phrase):
    practice = practise(planner, phrase, runs=3)
    first, best = practice.runs[0], practice.runs[practice.chosen]
    assert len(practice.runs) == 3 and first.corrected == 0 and practice.runs[1].corrected >= 20
    assert practice.chosen == min(range(3), key=lambda k: practice.runs[k].rank)
    assert best.played >= first.played >= 20
    assert first.velocity_mae > 5.0 and best.velocity_mae < 0.7 * first.velocity_mae
    assert best.onset_median_ms < first.onset_median_ms
    report = evaluate(practice.plan, practice.recording)
    assert report.velocity_mae == pytest.approx(best.velocity_mae)
    # The performance is its plan played: simulating it again plays the same events.
    again = simulate(practice.plan, planner.scene)
    assert [(e.time, e.note, e.velocity, e.on) for e in again.events] == [
        (e.time, e.note, e.velocity, e.on) for e in practice.recording.events
    ]
    assert practice.planning_seconds > 0 and practice.simulation_seconds > 0


def test_one_run_is_the_plan_played_once(planner, phrase):
    practice = practise(planner, phrase, runs=1)
    plan = planner.plan(phrase)
    assert len(practice.runs) == 1 and practice.runs[0].corrected == 0
    assert np.array_equal(practice.plan.ctrl, plan.ctrl)
    with pytest.raises(ConfigError, match="1 to 20 runs, not 0"):
        practise(planner, phrase, runs=0)
