"""The field's measures, computed as the field computes them: RoboPianist's key-press F1
(a case worked by hand, and scikit-learn's own per-step scores on random piano rolls), the
transcription note F1 with offsets, the lead-in."""

import numpy as np
import pretty_midi
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.metrics import precision_recall_fscore_support

from inputs import midi_bytes
from pianohand.measures import (
    KEYS,
    key_press_scores,
    key_states,
    lead_in,
    onset_offset_scores,
    shifted,
    step_scores,
)
from pianohand.performance import DEFAULT_SONG, PlayOptions, play
from pianohand.score import load_score


def test_a_case_worked_by_hand():
    # Written: C4 over steps 0-3 (0.0-0.2 s), E4 over steps 2-3 (0.1-0.2 s): 4 steps.
    # Played: C4 over steps 0-1 (released early), G4 over step 3 (a wrong key).
    written = [(0.0, 0.2, 60, 64), (0.1, 0.2, 64, 64)]
    played = [(0.0, 0.1, 60, 64), (0.15, 0.2, 67, 64)]
    # step 0: true {C4}, pred {C4}:     P 1,   R 1,   F1 1
    # step 1: true {C4}, pred {C4}:     P 1,   R 1,   F1 1
    # step 2: true {C4, E4}, pred {}:   P 1 (zero division), R 0, F1 0
    # step 3: true {C4, E4}, pred {G4}: P 0,   R 0,   F1 0
    s = key_press_scores(written, played)
    assert s.precision == pytest.approx(3 / 4) and s.recall == pytest.approx(2 / 4) and s.f1 == pytest.approx(2 / 4)


def test_steps_with_no_key_down_either_way_count_as_perfect():
    s = key_press_scores([(0.0, 0.1, 60, 64), (0.3, 0.4, 62, 64)], [(0.0, 0.1, 60, 64), (0.3, 0.4, 62, 64)])
    assert (s.precision, s.recall, s.f1) == (1.0, 1.0, 1.0)  # steps 2-5 are silent on both sides


ROLLS = st.integers(1, 12).flatmap(
    lambda steps: st.tuples(
        st.lists(st.lists(st.booleans(), min_size=KEYS, max_size=KEYS), min_size=steps, max_size=steps),
        st.lists(st.lists(st.booleans(), min_size=KEYS, max_size=KEYS), min_size=steps, max_size=steps),
    )
)


@settings(max_examples=100, deadline=None, derandomize=True)
@given(rolls=ROLLS, sparsity=st.integers(0, 3))
def test_agrees_with_scikit_learn_on_random_piano_rolls(rolls, sparsity):
    target, actual = (np.array(r, dtype=bool) for r in rolls)
    if sparsity:  # mostly silent rolls: the zero-division cases
        target &= np.random.default_rng(sparsity).random(target.shape) < 0.1 * sparsity
        actual &= np.random.default_rng(sparsity + 10).random(actual.shape) < 0.1 * sparsity
    ours = step_scores(target, actual)
    theirs = np.array(
        [
            precision_recall_fscore_support(t, a, average="binary", zero_division=1)[:3]
            for t, a in zip(target.astype(int), actual.astype(int))
        ]
    ).mean(axis=0)
    assert np.allclose([ours.precision, ours.recall, ours.f1], theirs)


def test_key_states_round_to_steps_and_keep_to_the_88_keys():
    down = key_states([(0.0, 0.12, 21, 1), (0.26, 0.27, 108, 1), (0.0, 1.0, 20, 1), (0.0, 1.0, 109, 1)], steps=6)
    assert down[:, 0].tolist() == [True, True, False, False, False, False]  # 0.12 s rounds to step 2
    assert down[:, 87].tolist() == [False, False, False, False, False, True]  # shorter than a step: one step
    assert down.sum() == 3


def test_onsets_and_offsets_both_count_with_offsets():
    written = [(0.0, 1.0, 60, 64), (1.0, 1.5, 62, 64)]
    assert onset_offset_scores(written, written).f1 == 1.0
    cut = [(0.0, 0.7, 60, 64), (1.0, 1.47, 62, 64)]  # 0.3 s short of 1 s (> 20 %); 30 ms short (< 50 ms)
    s = onset_offset_scores(written, cut)
    assert s.precision == s.recall == s.f1 == 0.5
    assert onset_offset_scores([], []).f1 == 1.0 and onset_offset_scores(written, []).f1 == 0.0


def test_the_lead_in_is_the_plans_at_its_first_written_note():
    assert lead_in([(1.0, 3.5), (0.5, 2.0), (2.0, 4.0)]) == 1.5
    assert lead_in([]) == 0.0
    assert shifted([(2.0, 3.0, 60, 64)], 1.5) == [(0.5, 1.5, 60, 64)]


@pytest.fixture(scope="module")
def default_song(tmp_path_factory):
    return play(None, tmp_path_factory.mktemp("default"), PlayOptions(practice=1))


def test_the_reports_key_press_f1_is_the_one_computed_from_the_files(default_song):
    perf = default_song
    written = [(n.onset, n.offset, n.pitch, n.velocity) for n in load_score(DEFAULT_SONG).notes]
    pm = pretty_midi.PrettyMIDI(str(perf.files["midi"]))
    keys = [(n.start, n.end, n.pitch, n.velocity) for n in pm.instruments[0].notes]
    lead = perf.report.lead_in_s
    assert 0.0 < lead < 2.0
    assert key_press_scores(written, shifted(keys, lead)).f1 == pytest.approx(perf.report.key_press_f1.f1, abs=1e-3)


def test_notes_cut_short_show_against_the_score_and_not_against_the_plan(default_song):
    r = default_song.report
    cut = [p for p in default_song.plan.notes if p.shortened > 0.1]
    assert cut and r.durations["under_0.8"] > 0  # the plan cuts notes: the written figures say so
    assert r.offset_error_ms["median"] > r.offset_error_plan_ms["median"]
    assert r.frame_f1.f1 < r.frame_f1_plan.f1
    assert r.note_f1_offsets.f1 < r.note_f1_50ms.f1 == 1.0


def test_a_uniformly_slowed_piece_misses_at_the_written_times(tmp_path):
    song = tmp_path / "scale.mid"
    song.write_bytes(midi_bytes([(k * 96, 80, 60 + d) for k, d in enumerate((0, 2, 4, 5, 7, 5, 4, 2))]))
    slow = play(song, tmp_path / "slow", PlayOptions(practice=1, tempo=60.0)).report  # written at 120 BPM
    assert slow.tempo_factor == pytest.approx(2.0, rel=0.01)
    assert slow.note_f1_50ms.f1 == 1.0 and slow.note_f1_unwarped.f1 <= 0.25 and slow.key_press_f1.f1 < 0.6
