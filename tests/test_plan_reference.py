"""pianohand.plan.reference: the sampled joint reference (poses, moves, presses)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pianohand.motion.trajectory import JointTrajectory
from pianohand.plan import Planner
from pianohand.plan.durations import SETTLE, TAIL
from pianohand.plan.grid import STILL
from pianohand.plan.reference import poses_and_moves
from pianohand.plan.types import Chord, PlannedNote
from pianohand.press.params import PressParams
from pianohand.scene import build_scene
from pianohand.score import Note, Score
from pianohand.sim import simulate

PARAMS = PressParams("ff", 0.2, 0.3, 0.0, 0.3, 64, False)


def _naive(chords, planned, times):
    """Every move written over the whole timeline in turn, as masks: the reference's meaning."""
    q = np.tile(chords[0].pose, (times.size, 1))
    starts = {}
    for p in planned:
        starts[p.chord] = min(starts.get(p.chord, np.inf), p.press_start)
    for k in range(1, len(chords)):
        c = chords[k]
        if c.move is None:
            continue
        end = starts[k] - SETTLE
        begin = end - c.move.duration
        inside = (times >= begin) & (times < end)
        q[inside] = c.move.sample(times[inside] - begin).positions
        q[times >= end] = c.pose
    return q


@settings(max_examples=150, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(0.05, 1.5), st.floats(0.0, 0.6), st.booleans(), st.floats(-1.0, 1.0)),
        min_size=1,
        max_size=10,
    )
)
def test_poses_and_moves_equal_every_move_written_in_turn(layout):
    """Bit for bit, also where a later move begins before an earlier one has ended."""
    chords, planned, t, previous = [], [], 0.0, np.array([0.0, 0.0])
    for k, (gap, duration, moves, target) in enumerate(layout):
        t += gap
        pose = np.array([target, -target]) if moves or k == 0 else previous
        move = None
        if moves and k > 0 and duration > 0:
            zero = np.zeros((2, 2))
            move = JointTrajectory(("a", "b"), [0.0, duration], np.stack([previous, pose]), zero, zero)
        chords.append(Chord((Note(t, t + 0.3, 60, 64),), t, pose=pose, move=move))
        planned.append(PlannedNote(chords[-1].notes[0], t + 0.1, t + 0.4, t, t + 0.3, PARAMS, k))
        previous = pose
    times = np.arange(0.0, t + 1.0, 0.002)
    assert np.array_equal(poses_and_moves(chords, planned, times), _naive(chords, planned, times))


@pytest.fixture(scope="module")
def planner():
    return Planner(build_scene(keyboard="48-84"))


def test_a_press_moves_only_its_finger_and_only_while_it_plays(planner):
    """A repeated D4 (finger 2, its press pose, the hand still): every other joint holds the
    pose exactly; the finger's press joints leave it only from each press's start to the end
    of its lift, and come back to it exactly."""
    score = Score(tuple(Note(1.0 * k, 1.0 * k + 0.4, 62, 64, finger=2) for k in range(2)))
    plan = planner.plan(score)
    k = np.round(plan.times * planner.control_rate)
    assert plan.times[0] == 0.0 and np.array_equal(plan.times, k * (1.0 / planner.control_rate))
    gaps = np.diff(k)
    assert np.all((gaps == 1) | (gaps >= STILL * planner.control_rate))  # every period, or a still stretch
    assert plan.times[-1] >= max(n.offset for n in plan.notes) + planner.lift_time + TAIL - 1e-9
    pose = plan.q[0]
    press = planner.joints.press[2]
    others = [i for i in range(plan.q.shape[1]) if i not in press]
    assert np.all(plan.q[:, others] == pose[others])
    busy = np.zeros(plan.times.size, bool)
    for n in plan.notes:
        window = (plan.times >= n.press_start) & (plan.times < n.lift_start + planner.lift_time)
        assert np.any(plan.q[window][:, press] != pose[press])
        busy |= window
    assert np.all(plan.q[~busy][:, press] == pose[press])


def test_sparse_reference_is_the_dense_one_and_plays_the_same(planner):
    """Interpolated between its samples, the default reference equals the dense one at
    every control period, bit for bit, and the simulation plays the same MIDI."""
    scene = planner.scene
    dense = Planner(scene, dense=True)
    score = Score(
        tuple(
            Note(0.6 * k, 0.6 * k + (2.0 if k % 3 == 0 else 0.3), 60 + 2 * (k % 5), 40 + 10 * (k % 4)) for k in range(9)
        )
    )
    sparse_plan, dense_plan = planner.plan(score), dense.plan(score)
    assert sparse_plan.times.size < 0.85 * dense_plan.times.size
    assert np.all(np.isin(sparse_plan.times, dense_plan.times))
    q = np.stack([np.interp(dense_plan.times, sparse_plan.times, col) for col in sparse_plan.q.T], axis=1)
    assert np.array_equal(q, dense_plan.q)
    assert simulate(sparse_plan, scene).notes_played() == simulate(dense_plan, scene).notes_played()
