"""pianohand.plan.rehearsal: chords simulated alone before the performance."""

import pytest

from pianohand.plan import Planner, Rehearsal
from pianohand.plan.reference import Reference
from pianohand.scene import build_scene
from pianohand.score import Note


@pytest.fixture(scope="module")
def rehearsing():
    return Planner(build_scene(keyboard="48-84"), rehearse=True)


def _params(planner, notes):
    return tuple(planner.press.press_params(n.finger, n.velocity) for n in notes)


def test_what_a_rehearsal_heard_for_a_person():
    notes = [Note(0.0, 1.0, p, 64, finger=f) for p, f in ((60, 2), (64, 3), (67, 5))]
    assert Rehearsal((60, 61, 59), (0.1, 0.1, 0.1), ()).faults(notes) == "clean"
    r = Rehearsal((60, 0, 59), (0.1, float("nan"), 0.1), (62,), touched=(65,), doubled=(67,))
    assert not r.clean
    assert r.faults(notes) == "E4 did not sound; D4 sounded too; a finger touched F4; G4 sounded twice"


def test_rehearsal_measures_each_note_of_a_chord(rehearsing):
    notes = [Note(0.0, 1.0, p, 64, finger=f) for p, f in ((62, 2), (65, 3), (69, 4))]
    choice = rehearsing.chooser.choose({n.finger: n.pitch for n in notes}, set(), None, {})
    assert choice.found
    assert not all(rehearsing.chooser.in_press_pose(choice.pose, n) for n in notes)  # a spread chord: an IK pose
    params = _params(rehearsing, notes)
    r = rehearsing.rehearser.chord(choice.pose, notes, params)
    assert all(v > 0 for v in r.velocity)
    assert all(abs(v - 64) <= 20 for v in r.velocity)
    assert all(0.02 < d < 0.5 for d in r.press_delay)
    assert [len(a) for a in r.at_note_on] == [2, 2, 2]
    assert rehearsing.rehearser.chord(choice.pose, notes, params) is r  # kept: pieces repeat their chords


def test_spread_fingers_press_without_sweeping_onto_their_neighbours(rehearsing, monkeypatch):
    """C4-E4-G4 with fingers 2-3-5 stands in an IK pose with the fingers spread: each
    abduction follows its press, so no tip sweeps onto the next key; without that the
    spread fingers catch their neighbours."""
    notes = [Note(0.0, 1.0, p, 60, finger=f) for p, f in ((60, 2), (64, 3), (67, 5))]
    pose = rehearsing.chooser.choose({n.finger: n.pitch for n in notes}, set(), None, {}).pose
    assert not any(rehearsing.chooser.in_press_pose(pose, n) for n in notes)
    for n in notes:  # not pressed: nothing to follow
        idx = rehearsing.joints.press[n.finger]
        own = rehearsing.poses.pose(n.finger, n.pitch)
        assert rehearsing.reference.sweep(pose, n, idx, pose[idx], own[idx]) == 0.0
    params = _params(rehearsing, notes)
    r = rehearsing.rehearser.chord(pose, notes, params)
    assert r.clean, r
    monkeypatch.setattr(Reference, "sweep", lambda self, *a: 0.0)
    unswept = Planner(rehearsing.scene, rehearse=True)  # nothing kept from the rehearsal above
    assert not unswept.rehearser.chord(pose, notes, params).clean
