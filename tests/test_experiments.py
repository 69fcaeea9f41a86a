"""The experiments at reduced repetitions: their files exist, are well-formed and agree;
the results page is built from them; the planner's unscaled mode and the placements."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from typer.testing import CliRunner

from pianohand.cli import app
from pianohand.errors import ConfigError
from pianohand.experiments import EXPERIMENTS, Settings, experiment, run
from pianohand.experiments.base import _finite, placement, read_rows
from pianohand.experiments.results import write_results
from pianohand.plan import Planner, _earliest
from pianohand.scene import build_scene
from pianohand.score import Note, Score


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("experiments")
    s = Settings(out=out, quick=True, seed=7)
    return out, s, {name: run(exp, s) for name, exp in EXPERIMENTS.items()}


def test_every_experiment_writes_csv_json_png_that_agree(quick):
    out, s, summaries = quick
    assert set(summaries) == {"velocity", "timing", "note-values", "trill", "piece", "localize", "reach"}
    for name, exp in EXPERIMENTS.items():
        rows = read_rows(out / f"{name}.csv")
        assert rows and list(rows[0]) == list(exp.columns)
        saved = json.loads((out / f"{name}.json").read_text())
        assert saved["rows"] == len(rows)
        assert saved["seed"] == 7 and saved["quick"] is True
        # The summary is the CSV's: recomputing it from the file gives the saved numbers.
        again = _finite(exp.summarize(rows, s))
        assert _close(saved["results"], again), name
        assert (out / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _close(a, b) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_close(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(_close(x, y) for x, y in zip(a, b))
    if isinstance(a, float) or isinstance(b, float):
        return a is not None and b is not None and math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-12)
    return a == b


def test_quick_results_meet_the_issue_figures(quick):
    _, _, r = quick
    timing = r["timing"]["results"]
    assert timing["scaled"]["mean_abs_error_ms"] <= 10.0  # the JND for short notes
    assert timing["unscaled"]["mean_abs_error_ms"] > 50.0  # without scaling the hop shows
    notes = r["note-values"]["results"]
    assert notes["half"]["mean_abs_error_percent"] <= 5.0 and notes["whole"]["mean_abs_error_percent"] <= 5.0
    assert r["trill"]["results"]["fastest_clean_median_ioi_ms"] <= 150.0
    for f, v in r["velocity"]["results"]["fingers"].items():
        assert v["range"][1] > 70, f
    assert r["localize"]["results"]["n_key"]["position_error_mm"]["max"] < 2.0
    assert r["reach"]["results"]["widest_span_semitones"] >= 12


def test_results_page_is_built_from_the_summaries(quick, tmp_path):
    out, _, summaries = quick
    page = write_results(out, tmp_path / "docs" / "results.md")
    text = page.read_text()
    for s in summaries.values():
        assert f"## {s['title']}" in text and s["command"] in text
        assert (tmp_path / "docs" / "results" / s["files"]["png"]).exists()
    ms = summaries["timing"]["results"]["scaled"]["mean_abs_error_ms"]
    assert f"{ms:.2f} ms" in text
    assert "nan" not in text.lower()


def test_results_page_needs_summaries(tmp_path):
    with pytest.raises(ConfigError, match="no experiment summaries"):
        write_results(tmp_path, tmp_path / "results.md")


def test_unknown_experiment_is_a_one_line_error():
    with pytest.raises(ConfigError, match="choose one of velocity"):
        experiment("tempo")
    r = CliRunner().invoke(app, ["experiment", "tempo"])
    assert r.exit_code == 2 and "no experiment 'tempo'" in r.output and "Traceback" not in r.output
    with pytest.raises(ConfigError, match="--reps"):
        Settings(reps=0)


def test_placements_are_seeded_and_bounded():
    a, b = placement(3, 5), placement(3, 5)
    assert a == b and placement(3, 0).x == 0.0
    assert placement(4, 5) != a
    for rep in range(1, 30):
        p = placement(11, rep)
        assert abs(p.x) <= 0.01 and abs(p.y) <= 0.005 and abs(p.yaw) <= math.radians(1.0)


@given(st.lists(st.tuples(st.integers(0, 6), st.integers(1, 6), st.floats(0.0, 2.0)), max_size=25))
@settings(max_examples=200, deadline=None)
def test_earliest_times_meet_every_constraint_tightly(edges):
    n = 7
    pairs = [(k - 1, k) for k in range(1, n)] + [(min(a, b - 1), b) for a, b, _ in edges if min(a, b - 1) < b]
    required = np.array([0.05] * (n - 1) + [r for a, b, r in edges if min(a, b - 1) < b])
    t = _earliest(n, required, pairs)
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    for (a, b), r in zip(pairs, required):
        assert t[b] - t[a] >= r - 1e-12
    for b in range(1, n):  # each chord as early as its constraints allow: one of them is tight
        assert any(abs(t[b] - t[a] - r) < 1e-12 for (a, bb), r in zip(pairs, required) if bb == b)


def test_unscaled_plays_each_note_as_soon_as_the_hand_can():
    planner = Planner(build_scene(keyboard="48-84"))
    beat = 1.0
    score = Score(tuple(Note(k * beat, (k + 0.9) * beat, p, 64, finger=f) for k, (p, f) in
                        enumerate(((60, 2), (62, 3), (72, 4)))), tempi=(60.0,))
    scaled = planner.plan(score, tempo="max")
    unscaled = planner.plan(score, scaling=False)
    on_s = [n.onset for n in scaled.notes]
    on_u = [n.onset for n in unscaled.notes]
    assert np.isclose(on_s[1] - on_s[0], on_s[2] - on_s[1], atol=1e-9)  # scaling keeps the rhythm
    assert on_u[1] - on_u[0] < on_u[2] - on_u[1] - 0.1  # the hop to C5 takes longer than C4 -> D4
    assert unscaled.tempo_mode == "unscaled"
    assert on_u[2] - on_u[0] <= on_s[2] - on_s[0] + 1e-9  # never later than the scaled plan


# ---------------------------------------------------------------- rehearsal
def test_chord_fingerings_are_cheapest_first_and_match_the_viterbi():
    from pianohand.score.fingering import assign_fingers, chord_fingerings

    chord = tuple(Note(0.0, 1.0, p, 64) for p in (60, 64, 67))
    combos = chord_fingerings(chord)
    assert len(combos) == len(set(combos)) > 3
    assert all(len(c) == 3 and list(c) == sorted(c) for c in combos)
    alone = assign_fingers(Score(chord))
    assert tuple(n.finger for n in alone.notes) == combos[0]
    given = chord_fingerings((replace_finger(chord[0], 2),) + chord[1:])
    assert given and all(c[0] == 2 for c in given)


def replace_finger(note, finger):
    from dataclasses import replace

    return replace(note, finger=finger)


@pytest.fixture(scope="module")
def rehearsing():
    return Planner(build_scene(keyboard="48-84"), rehearse=True)


def test_rehearsal_measures_each_note_of_a_chord(rehearsing):
    from pianohand.rehearse import rehearse

    notes = [Note(0.0, 1.0, p, 64, finger=f) for p, f in ((62, 2), (65, 3), (69, 4))]
    pose, _ = rehearsing._pose({n.finger: n.pitch for n in notes}, set(), None, {})
    assert not isinstance(pose, str)
    assert not all(rehearsing._trained(pose, n) for n in notes)  # a spread chord: an IK pose
    params = [rehearsing.press.press_params(n.finger, n.velocity) for n in notes]
    r = rehearse(rehearsing, pose, notes, params, [p.delay for p in params])
    assert all(v > 0 for v in r.velocity)
    assert all(abs(v - 64) <= 20 for v in r.velocity)
    assert all(0.02 < d < 0.5 for d in r.delay)
    assert [len(a) for a in r.at_note_on] == [2, 2, 2]
    # A note stands trained in its finger's own press pose, and not in another finger's.
    own = rehearsing.poses.hover(2, 62)
    assert rehearsing._trained(own, notes[0]) and not rehearsing._trained(own, notes[1])


def test_spread_fingers_press_without_sweeping_onto_their_neighbours(rehearsing, monkeypatch):
    """C4-E4-G4 with fingers 2-3-5 stands in an IK pose with the fingers spread: each
    abduction follows its press, so no tip sweeps onto the next key; without that the
    spread fingers catch their neighbours."""
    from pianohand.rehearse import rehearse

    notes = [Note(0.0, 1.0, p, 60, finger=f) for p, f in ((60, 2), (64, 3), (67, 5))]
    pose, _ = rehearsing._pose({n.finger: n.pitch for n in notes}, set(), None, {})
    assert not any(rehearsing._trained(pose, n) for n in notes)
    params = [rehearsing.press.press_params(n.finger, n.velocity) for n in notes]
    for n in notes:  # not pressed: nothing to follow
        idx = rehearsing._press_joints(n.finger)[0]
        assert rehearsing._sweep(pose, n, idx, pose[idx], rehearsing.poses.hover(n.finger, n.pitch)[idx]) == 0.0
    r = rehearse(rehearsing, pose, notes, params, [p.delay for p in params])
    assert r.clean, r
    monkeypatch.setattr(Planner, "_sweep", lambda self, *a: 0.0)
    assert not rehearse(rehearsing, pose, notes, params, [p.delay for p in params]).clean


def test_rehearsed_triads_play_no_worse_than_unrehearsed(rehearsing):
    from pathlib import Path

    from pianohand.evaluate import evaluate
    from pianohand.score import load_score
    from pianohand.sim import simulate

    score = load_score(Path(__file__).resolve().parents[1] / "assets" / "songs" / "triads.mid")
    plan = rehearsing.plan(score)
    assert plan.info["rehearsed"] and plan.info["untrained_chords"] == 6
    report = evaluate(plan, simulate(plan, rehearsing.scene))
    assert report.note_f1_50ms.f1 >= 0.94  # measured: 1.000 on these keys
    assert report.onset_error_ms["max"] < 20.0
    # Off by request: the same chords, not rehearsed, and played no better.
    off = Planner(rehearsing.scene, rehearse=False).plan(score)
    assert off.info["rehearsed"] is False and off.info["untrained_chords"] == 6
    assert not any("rehearsed" in a for a in off.adjustments)
    assert evaluate(off, simulate(off, rehearsing.scene)).note_f1_50ms.f1 <= report.note_f1_50ms.f1
