"""pianohand.plan.arm: loud notes stroked with the arm where the hand has the time, and how
loud they sound."""

import numpy as np
import pytest

from pianohand.evaluation import evaluate
from pianohand.keyboard.notes import is_black
from pianohand.plan import Planner
from pianohand.plan.arm import GAIN, MARGIN, STROKE_CLEAR
from pianohand.press.arm import fastest
from pianohand.scene import build_scene
from pianohand.score import Note, Score
from pianohand.sim import simulate

LINE = [(60, 1), (62, 2), (64, 3), (65, 4), (67, 5), (61, 2), (63, 3), (66, 3), (68, 4), (70, 4)]


@pytest.fixture(scope="module")
def scene():
    return build_scene(keyboard="53-72")


def _line(gap: float, length: float, velocity: int = 127) -> Score:
    return Score(tuple(Note(1.0 + gap * i, 1.0 + gap * i + length, p, velocity, f) for i, (p, f) in enumerate(LINE)))


def _played(scene, planner: Planner, score: Score):
    plan = planner.plan(score)
    rec = simulate(plan, scene)
    return plan, rec, evaluate(plan, rec)


def test_forte_notes_with_time_are_stroked_and_sound_louder_than_a_finger_can(scene):
    score = _line(0.8, 0.3)  # the hand moves into every note: there is time to stand still first
    planner = Planner(scene)
    plan, rec, report = _played(scene, planner, score)
    stroked = [p for p in plan.notes if p.params.arm > 0]
    arms = [a for a in plan.adjustments if a.kind == "arm"]
    assert len(stroked) >= 6 and len(arms) == len(stroked)
    assert not any(a.kind == "velocity" and p.note == a.note for a in plan.adjustments for p in stroked)
    assert report.note_f1_50ms.f1 == 1.0 and report.onset_error_ms["p95"] <= 10.0
    heard = {(round(e.time, 1), e.note): e.velocity for e in rec.events if e.on}
    for p in stroked:
        top = planner.press.velocity_range(p.note.finger, black=is_black(p.note.pitch))[1]
        played = next(v for (t, k), v in heard.items() if k == p.note.pitch and abs(t - p.onset) < 0.06)
        assert played >= top + GAIN  # louder than the finger's loudest press
        assert abs(played - p.params.expected_velocity) <= 4  # as the rehearsal played it
    alone = _played(scene, Planner(scene, rehearse=False), score)
    assert not any(p.params.arm > 0 for p in alone[0].notes)  # without rehearsal no strokes
    assert report.velocity_mae <= alone[2].velocity_mae - 6.0
    assert plan.tempo_factor <= alone[0].tempo_factor + 1e-9  # strokes never slow the piece


def test_no_stroke_where_the_notes_around_take_the_hand(scene):
    # Five fingers over C4-G4, each note held into the next, eight notes a second.
    position = [(60, 1), (62, 2), (64, 3), (65, 4), (67, 5), (65, 4), (64, 3), (62, 2), (60, 1)]
    legato = Score(tuple(Note(1.0 + 0.125 * i, 1.2 + 0.125 * i, p, 127, f) for i, (p, f) in enumerate(position)))
    planner = Planner(scene)
    plan, _, report = _played(scene, planner, legato)
    assert not any(p.params.arm > 0 for p in plan.notes[:-1])  # the last has the hand to itself
    assert report.note_f1_50ms.f1 == 1.0
    for plan in (plan, planner.plan(_line(0.5, 0.3)), planner.plan(_line(0.25, 0.3))):
        for i, p in enumerate(plan.notes):
            if p.params.arm <= 0:
                continue
            stroke = planner.reference.stroke(p.params)
            landed = fastest(p.press_start, p.params) + 0.5 * stroke.fall
            assert p.lift_start >= stroke.busy(fastest(p.press_start, p.params))[1]
            others = [q for j, q in enumerate(plan.notes) if j != i]
            assert all(q.lift_start <= p.press_start - MARGIN or q.press_start >= landed + MARGIN for q in others)
            # Its finger presses again only once the stroked key has had time to rise.
            again = [q.press_start for q in others if q.note.finger == p.note.finger and q.press_start > p.press_start]
            assert not again or min(again) >= p.offset + STROKE_CLEAR - 1e-9
    soft = _line(0.5, 0.3, velocity=70)  # within every finger's range
    plan, _, _ = _played(scene, Planner(scene), soft)
    assert not any(p.params.arm > 0 for p in plan.notes)
    assert np.isfinite([p.press_start for p in plan.notes]).all()
