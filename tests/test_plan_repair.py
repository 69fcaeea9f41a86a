"""pianohand.plan.repair: another fingering, a rehearsal's measured timing, or a hand press."""

import math

import pytest

from pianohand.plan import Planner
from pianohand.plan.types import Chord
from pianohand.scene import build_scene
from pianohand.score import Note


@pytest.fixture(scope="module")
def planner():
    return Planner(build_scene(keyboard="48-84"), rehearse=True)


def test_a_chord_with_no_pose_in_its_fingering_takes_the_cheapest_that_has_one(planner):
    """C4-C5 with fingers 2 and 3 (an octave between neighbours): no pose; another fingering."""
    chord = Chord(tuple(Note(0.0, 1.0, p, 64, finger=f) for p, f in ((60, 2), (72, 3))), 0.0)
    reason = planner.chooser.choose({2: 60, 3: 72}, set(), None, {}).reason
    assert reason
    repair = planner.repairs.unreachable(chord, 4, reason, set(), None, rehearse=False)
    assert repair is not None and repair.params is None and repair.hand_press is None
    fingers = tuple(n.finger for n in repair.notes)
    assert fingers != (2, 3) and [n.pitch for n in repair.notes] == [60, 72]
    assert planner.chooser.choose(dict(zip(fingers, (60, 72))), set(), None, {}).pose is repair.pose
    (adjustment,) = repair.adjustments
    assert adjustment.kind == "refingered" and adjustment.chord == 4
    assert adjustment.message == f"C4-C5 at 0.00 s fingered {'-'.join(map(str, fingers))} instead of 2-3: {reason}"
    assert tuple(n.finger for n in chord.notes) == (2, 3)  # the chord itself is left as it was


def test_a_rehearsed_chord_takes_the_press_delays_it_showed(planner):
    notes = tuple(Note(0.0, 1.0, p, 64, finger=f) for p, f in ((62, 2), (65, 3), (69, 4)))
    pose = planner.chooser.choose({n.finger: n.pitch for n in notes}, set(), None, {}).pose
    params = [planner.press.press_params(n.finger, n.velocity) for n in notes]
    repair = planner.repairs.rehearsed(Chord(notes, 0.0), 0, pose, params, set(), None, [], False, False)
    heard = planner.rehearser.chord(pose, notes, tuple(params))
    assert repair.notes == notes and repair.pose is pose and repair.hand_press is None
    assert [a.kind for a in repair.adjustments] == ([] if heard.clean else ["rehearsal"])
    for p, before, d, v in zip(repair.params, params, heard.press_delay, heard.velocity):
        assert p.press_delay == d and p.expected_velocity == v and math.isfinite(d)
        assert len(p.hold) == 2 and p.hold != before.hold  # the hold as calibration makes it, in this pose
        assert (p.j2, p.j3, p.time_from_start) == (before.j2, before.j3, before.time_from_start)
