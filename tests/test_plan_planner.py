"""pianohand.plan.planner: the whole plan — timing, limits, tempo, skips, adjustments, typed fields."""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pianohand.errors import ConfigError
from pianohand.evaluation import evaluate
from pianohand.plan import Planner, TempoError, plan_performance
from pianohand.scene import build_scene
from pianohand.score import Note, Score, load_score
from pianohand.sim import simulate

SONGS = Path(__file__).resolve().parents[1] / "assets" / "songs"


@pytest.fixture(scope="module")
def planner():
    return Planner(build_scene(keyboard="48-84"))


def _melody(pitches, step=0.5, hold=0.9, velocity=64):
    return Score(tuple(Note(i * step, i * step + hold * step, p, velocity) for i, p in enumerate(pitches)), name="t")


def test_the_thumb_plays_a_black_key_at_the_velocities_asked():
    # Its own black-key press model, held with the firmer push its calibration found (the
    # white-key model's presses played C#4 at 1-38, one of them silent).
    scene = build_scene(keyboard="53-72")
    velocities = (20, 40, 60, 40, 20)
    score = Score(tuple(Note(1.0 + 0.6 * i, 1.3 + 0.6 * i, 61, v, 1) for i, v in enumerate(velocities)))
    plan = Planner(scene).plan(score)
    report = evaluate(plan, simulate(plan, scene))
    assert report.note_f1_50ms.f1 == 1.0 and report.velocity_mae <= 6.0
    assert all(p.params.black and p.params.hold_push > 0.1 for p in plan.notes)


def test_five_notes_play_on_time_at_their_velocities(planner):
    score = _melody([60, 62, 64, 65, 67], velocity=50)
    plan = planner.plan(score)
    assert plan.tempo_factor == 1.0
    rec = simulate(plan, planner.scene)
    report = evaluate(plan, rec)
    assert report.note_f1_50ms.f1 == 1.0
    assert report.onset_error_ms["max"] < 20.0
    assert report.velocity_mae <= 5.0
    # Onsets land where the score puts them (plus the lead-in).
    onsets = [n.onset for n in plan.notes]
    assert np.allclose(np.diff(onsets), 0.5)


def test_plan_respects_limits_and_time_increases(planner):
    plan = planner.plan(_melody([60, 64, 72, 60]))
    assert np.all(np.diff(plan.times) > 0)
    lim = planner.limits
    # Base motion only moves within the joint limits (presses add finger offsets on top).
    v = np.abs(np.diff(plan.q, axis=0) / np.diff(plan.times)[:, None])
    mount = [plan.joint_names.index(j) for j in planner.scene.hand.mount_joints]
    assert np.all(v[:, mount] <= lim.velocity[mount] * 1.01)
    lo, hi = planner.ik.model.jnt_range[:, 0], planner.ik.model.jnt_range[:, 1]
    assert np.all(plan.q >= lo - 1e-6) and np.all(plan.q <= hi + 1e-6)


def test_too_fast_slows_down_where_it_must_or_fails_under_strict(planner):
    fast = _melody([60, 67, 60, 67, 60], step=0.05)
    plan = planner.plan(fast)
    slowed = [a for a in plan.adjustments if a.kind == "slowed"]
    onsets = [n.onset for n in plan.notes]
    # Every chord after the first waits for the hand; each says by how much and why.
    assert [a.chord for a in slowed] == [1, 2, 3, 4]
    late = [float(a.message.split(" played ")[1].split(" ms")[0]) for a in slowed]
    assert np.diff(onsets) * 1e3 == pytest.approx(np.array(late) + 50.0, abs=0.06)
    assert all("move into it takes" in a.message for a in slowed)
    # The tempo factor is the played length over the written one.
    assert plan.tempo_factor == pytest.approx((onsets[-1] - onsets[0]) / 0.2)
    assert 1.0 < plan.tempo_factor <= plan.fastest_factor
    with pytest.raises(TempoError, match=r"too fast for the hand: G4 at 0\.05 s played [\d.]+ ms late"):
        planner.plan(fast, strict=True)
    uniform = planner.plan(fast, uniform=True)
    assert uniform.tempo_factor == pytest.approx(plan.fastest_factor)
    assert not any(a.kind == "slowed" for a in uniform.adjustments)
    assert planner.plan(fast, tempo="max").tempo_factor == pytest.approx(plan.fastest_factor)


def test_fingers_of_one_hand_position_play_without_the_hand_moving(planner):
    """D4 E4 F4 G4 E4 with fingers 2 3 4 5 3, eighths at 120 BPM: the fingers stand over
    their keys as they come, the mount stays, and nothing is slowed down."""
    pitches, fingers = [62, 64, 65, 67, 64], [2, 3, 4, 5, 3]
    notes = [Note(i * 0.25, i * 0.25 + 0.2, p, 64, finger=f) for i, (p, f) in enumerate(zip(pitches, fingers))]
    plan = planner.plan(Score(tuple(notes), name="t", tempi=(120.0,)))
    mount = [plan.joint_names.index(j) for j in planner.scene.hand.mount_joints]
    assert np.ptp(plan.q[:, mount], axis=0).max() < 1e-9  # the hand never moves
    assert not [a for a in plan.adjustments if a.kind == "slowed"] and plan.tempo_factor == pytest.approx(1.0)
    rec = simulate(plan, planner.scene)
    report = evaluate(plan, rec)
    assert report.note_f1_50ms.f1 == 1.0 and report.onset_error_ms["p95"] < 10.0


def test_a_slow_passage_is_slowed_there_only(planner):
    # Quarter notes in one hand position (fingers 2-3-2), two notes too fast for the hand's
    # move to D5, then quarters again.
    written = np.array([0.0, 0.5, 1.0, 1.05, 1.55, 2.05, 2.55])
    pitches = [62, 64, 62, 74, 72, 74, 72]
    fingers = [2, 3, 2, None, None, None, None]
    notes = [Note(t, 0.4 if t != 1.0 else 0.04, p, 64, finger=f) for t, p, f in zip(written, pitches, fingers)]
    plan = planner.plan(Score(notes, name="t", tempi=(120.0,)))
    gaps = np.diff([n.onset for n in plan.notes])
    slowed = {
        a.chord: float(a.message.split(" played ")[1].split(" ms")[0]) for a in plan.adjustments if a.kind == "slowed"
    }
    assert 3 in slowed and not {0, 1, 2} & set(slowed)  # the start as written, the leap late
    for b in range(1, len(written)):  # every interval as written, plus what its chord is late
        assert gaps[b - 1] * 1e3 == pytest.approx((written[b] - written[b - 1]) * 1e3 + slowed.get(b, 0.0), abs=0.06)
    assert plan.tempo_factor == pytest.approx(gaps.sum() / written[-1])


@settings(max_examples=15, deadline=None)
@given(
    st.lists(st.sampled_from([55, 57, 59, 60, 62, 64, 65, 67, 69, 71, 72]), min_size=2, max_size=8),
    st.sampled_from([0.2, 0.4, 0.8]),
)
def test_plan_timing_properties(planner, pitches, step):
    """Press starts precede onsets by the press delay, onsets keep the score's order and
    their written intervals except where the plan says it slows down, and each note ends
    after it starts; uniformly slowed, every interval by one factor."""
    plan = planner.plan(_melody(pitches, step))
    on = np.array([n.onset for n in plan.notes])
    assert np.all(np.diff(on) > 0)
    slowed = {a.chord for a in plan.adjustments if a.kind == "slowed"}
    for b, gap in enumerate(np.diff(on), start=1):
        assert gap >= step - 1e-9 and (b in slowed or gap == pytest.approx(step, abs=1e-6))
    uniform = planner.plan(_melody(pitches, step), uniform=True)
    assert np.allclose(np.diff([n.onset for n in uniform.notes]), step * uniform.tempo_factor)
    for n in plan.notes:
        assert n.press_start < n.onset < n.offset
        assert n.lift_start <= n.offset
    assert plan.times[0] == 0.0 and plan.times[-1] > max(n.offset for n in plan.notes)


def test_unplayable_notes_are_listed_not_dropped(planner):
    score = Score(
        (Note(0.0, 0.4, 20, 64), Note(0.5, 0.9, 60, 64))
        + tuple(Note(1.0, 1.4, p, 64) for p in (60, 62, 64, 65, 67, 69, 71)),
        name="t",
    )
    plan = planner.plan(score)
    reasons = [s.reason for s in plan.skipped]
    assert any("outside the keyboard" in r for r in reasons)
    assert sum("more notes than fingers" in r for r in reasons) == 2
    assert len(plan.notes) + len(plan.skipped) == len(score.notes)


def test_no_notes_is_a_clear_error(planner):
    with pytest.raises(ConfigError, match="no notes"):
        planner.plan(Score((), name="empty"))


def test_same_input_same_midi_bytes(planner, tmp_path):
    score = _melody([60, 62, 64])
    for k in range(2):
        plan = planner.plan(score)
        simulate(plan, planner.scene).save_midi(tmp_path / f"{k}.mid")
    assert (tmp_path / "0.mid").read_bytes() == (tmp_path / "1.mid").read_bytes()


def test_unscaled_plays_each_note_as_soon_as_the_hand_can(planner):
    beat = 1.0
    score = Score(
        tuple(
            Note(k * beat, (k + 0.9) * beat, p, 64, finger=f) for k, (p, f) in enumerate(((60, 2), (62, 3), (72, 4)))
        ),
        tempi=(60.0,),
    )
    scaled = planner.plan(score, tempo="max")
    unscaled = planner.plan(score, scaling=False)
    on_s = [n.onset for n in scaled.notes]
    on_u = [n.onset for n in unscaled.notes]
    assert np.isclose(on_s[1] - on_s[0], on_s[2] - on_s[1], atol=1e-9)  # scaling keeps the rhythm
    assert on_u[1] - on_u[0] < on_u[2] - on_u[1] - 0.1  # the hop to C5 takes longer than C4 -> D4
    assert unscaled.tempo_mode == "unscaled"
    assert on_u[2] - on_u[0] <= on_s[2] - on_s[0] + 1e-9  # never later than the scaled plan


def test_rehearsed_triads_play_no_worse_than_unrehearsed(planner):
    rehearsing = Planner(planner.scene, rehearse=True)
    score = load_score(SONGS / "triads.mid")
    plan = rehearsing.plan(score)
    assert plan.rehearsed and plan.untrained_chords == 6
    report = evaluate(plan, simulate(plan, rehearsing.scene))
    assert report.note_f1_50ms.f1 >= 0.94  # measured: 1.000 on these keys
    assert report.onset_error_ms["max"] < 20.0
    # Off by request: the same chords, not rehearsed, and played no better.
    off = Planner(rehearsing.scene, rehearse=False).plan(score)
    assert off.rehearsed is False and off.untrained_chords == 6
    assert not any("rehearsed" in a.message for a in off.adjustments)
    assert evaluate(off, simulate(off, rehearsing.scene)).note_f1_50ms.f1 <= report.note_f1_50ms.f1


def test_the_plan_says_what_it_did_in_typed_fields(planner):
    """Velocities beyond a finger's range are clamped and listed; a note released early to
    free its finger is listed; the adjustments render as the report's lines."""
    score = Score(
        (Note(0.0, 1.0, 62, 127, finger=2), Note(0.25, 0.5, 64, 60, finger=3), Note(0.5, 1.0, 62, 60, finger=2)),
        name="typed",
    )
    plan = planner.plan(score)
    assert plan.score_name == "typed" and plan.hand_pressed == 0 and plan.hand_presses == {}
    assert isinstance(plan.hand_positions, bool) and isinstance(plan.untrained_chords, int)
    kinds = [a.kind for a in plan.adjustments]
    assert "velocity" in kinds and "early release" in kinds
    clamped = next(a for a in plan.adjustments if a.kind == "velocity")
    assert clamped.note.velocity == 127 and clamped.chord == 0
    assert str(clamped) == clamped.message and "velocity 127 is outside finger 2's range" in clamped.message
    early = next(a for a in plan.adjustments if a.kind == "early release")
    assert early.note.pitch == 62 and early.message.startswith("D4 at 0.00 s released ")
    report = evaluate(plan, simulate(plan, planner.scene))
    assert report.adjustments == [a.message for a in plan.adjustments]


def test_plan_performance_is_a_fresh_planner(planner):
    score = _melody([60, 62, 64])
    a, b = plan_performance(score, planner.scene), planner.plan(score)
    assert np.array_equal(a.q, b.q) and [n.onset for n in a.notes] == [n.onset for n in b.notes]
