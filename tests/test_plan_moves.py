"""pianohand.plan.moves: moves between hover poses, arcing or hopping over the keys where needed."""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from pianohand.plan import ARC_HEIGHTS, CLEARANCE, OVER_HEIGHT, Planner
from pianohand.plan.clearance import INSIDE, KeyBed
from pianohand.scene import build_scene
from pianohand.score import Note, Score
from pianohand.sim import simulate


@pytest.fixture(scope="module")
def planner():
    return Planner(build_scene(keyboard="48-84"))


def _z(planner, move):
    return move.sample(np.linspace(0.0, move.duration, 400)).positions[:, planner.joints.mount_z]


def _pose(planner, keys: dict[int, int]) -> np.ndarray:
    choice = planner.chooser.choose(keys, set(), None, {})
    assert choice.found, choice.reason
    return choice.pose


def test_a_step_to_the_next_key_stays_low_within_the_limits(planner):
    """C4 to D4 with finger 2, past C#4: at most the lowest arc above the straight move."""
    a, b = planner.poses.pose(2, 60), planner.poses.pose(2, 62)
    move = planner.mover.move(a, b)
    assert not planner.mover.sweeping(a, b) and not planner.mover.rises(a, b)
    assert np.array_equal(move.positions[0], a) and np.array_equal(move.positions[-1], b)
    z = planner.joints.mount_z
    assert _z(planner, move).max() <= max(a[z], b[z]) + ARC_HEIGHTS[0] + 1e-9
    assert move.limit_violation(planner.limits) is None
    assert planner.mover.move(a, b) is move  # kept: pieces return to the same poses


def test_a_leap_along_the_keyboard_arcs_in_less_time_than_the_hop(planner):
    """C4 to C5 with finger 2: the fingertip would sweep an octave along the keys. It arcs,
    the hand raised on the way, in well under the hop's time; with arcs ruled out (notes held
    through the move) it hops, OVER_HEIGHT up."""
    a, b = planner.poses.pose(2, 60), planner.poses.pose(2, 72)
    assert planner.mover.sweeping(a, b)
    arc, hop = planner.mover.move(a, b), planner.mover.move(a, b, arcs=False)
    assert not planner.mover.rises(a, b) and planner.mover.bends(a, b)
    assert planner.mover.rises(a, b, arcs=False) and not planner.mover.bends(a, b, arcs=False)
    assert arc.duration < 0.7 * hop.duration, (arc.duration, hop.duration)
    z = planner.joints.mount_z
    assert math.isclose(float(_z(planner, hop).max() - max(a[z], b[z])), OVER_HEIGHT, abs_tol=1e-6)
    for move in (arc, hop):
        assert np.allclose(move.positions[0], a, atol=1e-12) and np.allclose(move.positions[-1], b, atol=1e-12)
        assert move.limit_violation(planner.limits) is None
        assert np.abs(move.sample(move.duration).velocities).max() < 1e-9  # at rest


@pytest.mark.parametrize(
    "a, b",
    [
        ({3: 67}, {3: 66}),  # white to black with one finger: the fingertip sweeps back over F#4's front
        ({2: 71}, {1: 69}),  # the index finger leaves B4 as the hand goes back for the thumb on A4, past A#4
        ({5: 76}, {1: 64}),  # the little finger leaves E5, past D#5
        ({2: 62, 3: 65, 5: 69}, {2: 63, 3: 66, 5: 70}),  # a chord up a semitone, to black keys
    ],
)
def test_planned_fingertips_keep_clear_of_the_black_keys(planner, a, b):
    """Along every move (arc or hop), as planned, no fingertip comes nearer a black key than
    CLEARANCE, or than it stands at either end when nearer."""
    pa, pb = _pose(planner, a), _pose(planner, b)
    move = planner.mover.move(pa, pb)
    bed = planner.mover.bed
    gaps = bed.gaps(bed.tips(move.sample(np.linspace(0.0, move.duration, 200)).positions))
    need = np.minimum(CLEARANCE, np.minimum(gaps[0], gaps[-1]))
    assert np.all(gaps >= need - 5e-4), float((gaps - need).min())


def test_the_key_bed_measures_a_fingertip_from_the_nearest_black_key(planner):
    bed = KeyBed(planner.ik)
    kb = planner.scene.keyboard
    d = kb.dims
    black = kb.key(61)  # C#4
    x, front, top = black.site
    tips = np.zeros((1, 5, 3))
    tips[0, :, 0] = x
    tips[0, 0] = (x, front + 0.03, top + 0.02)  # above its top: 20 mm less the tip's radius
    tips[0, 1] = (x, front - 0.01, top - 0.005)  # in front of its front face, below its top: 10 mm
    tips[0, 2] = (x, front + 0.03, top - 0.005)  # inside its box
    tips[0, 3] = (x, front - 0.003, top + 0.004)  # 5 mm from its top front edge
    # Between E4 and F4, where no black key stands: as far as the nearer of D#4 and F#4.
    gap_x = (kb.key(64).site[0] + kb.key(65).site[0]) / 2
    tips[0, 4] = (gap_x, front + 0.03, top - 0.005)
    gaps = bed.gaps(tips)[0]
    radii = np.array([planner.scene.hands[0].finger(f).tip_radius for f in range(1, 6)])
    beside = min(gap_x - kb.key(63).site[0], kb.key(66).site[0] - gap_x) - d.black_width / 2
    expected = np.array([0.02, 0.01, INSIDE, 0.005, beside]) - radii
    assert np.allclose(gaps, expected, atol=1e-9), (gaps, expected)


def test_fast_moves_near_black_keys_sound_only_the_written_notes():
    """Each pair of notes a quarter of a second apart, every move fast enough to catch a black
    key were it planned as a straight move of the fingers' reference (the servos lag it):
    only the written notes sound, and the first pair — which a straight move played with an
    A#4 between them — in its written time."""
    scene = build_scene(keyboard="57-83")
    planner = Planner(scene)
    for pair in ([(71, 2), (69, 1)], [(76, 5), (64, 1)], [(71, 4), (70, 3), (71, 4)]):
        notes = [Note(0.25 * i, 0.25 * i + 0.2, p, 80, finger=f) for i, (p, f) in enumerate(pair)]
        plan = planner.plan(Score(notes, name="pair"))
        played = [e.note for e in simulate(plan, scene).events if e.on]
        assert played == [p for p, _ in pair], (pair, played)
    notes = [Note(0.5 * i, 0.5 * i + 0.45, p, 80, finger=f) for i, (p, f) in enumerate([(71, 2), (69, 1)])]
    assert planner.plan(Score(notes, name="pair")).tempo_factor < 1.05


@settings(max_examples=20, deadline=None)
@given(st.integers(1, 5), st.integers(55, 77), st.integers(1, 5), st.integers(55, 77))
def test_every_move_between_press_poses_keeps_the_limits_and_lands_exactly(planner, f1, k1, f2, k2):
    """Between any two press poses: the move (straight, arc or hop) starts and ends exactly at
    them, at rest, its knots strictly increasing, within every joint's limits."""
    a, b = planner.poses.find(f1, k1).q, planner.poses.find(f2, k2).q
    assume(a is not None and b is not None)
    move = planner.mover.move(a, b)
    assert np.array_equal(move.positions[0], a) and np.allclose(move.positions[-1], b, atol=1e-12)
    assert np.all(np.diff(move.times) > 0)
    assert move.limit_violation(planner.limits) is None
    assert np.abs(move.velocities[[0, -1]]).max() < 1e-9
