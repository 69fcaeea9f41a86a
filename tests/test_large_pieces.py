"""Large pieces: progress as they are planned and simulated, memory that grows with the
notes (nothing of a size n × n, no array kept that the performance does not need), and the
note limit said plainly. Memory itself is measured by scripts/bench_memory.py."""

import struct
import warnings

import mir_eval
import numpy as np
import pytest
from typer.testing import CliRunner

from inputs import midi_bytes
from pianohand.bounds import MAX_NOTES
from pianohand.cli import app
from pianohand.errors import ConfigError
from pianohand.evaluation import evaluate, matched, note_scores
from pianohand.matching import match_notes, precision_recall_f1
from pianohand.performance import PlayOptions, play
from pianohand.plan import Planner
from pianohand.plan.controls import Controls
from pianohand.practice import practise
from pianohand.scene import build_scene
from pianohand.score import Note, Score
from pianohand.sim import Simulator, initial_data, uniform_spacing

runner = CliRunner()
SCALE = midi_bytes([(48 * k, 40, p) for k, p in enumerate((60, 62, 64, 65, 67, 65, 64, 62))])  # eighths, 120 BPM


class Recorder:
    """A progress that keeps every stage begun: [description, total, steps done]."""

    def __init__(self):
        self.stages: list[list] = []

    def __call__(self, description: str, total: int):
        stage = [description, total, 0]
        self.stages.append(stage)

        def advance():
            stage[2] += 1

        return advance


@pytest.fixture(scope="module")
def small():
    """A scene, a planner and a plan of a short melody."""
    scene = build_scene(keyboard="48-84")
    planner = Planner(scene)
    notes = tuple(Note(0.25 * k, 0.25 * k + 0.2, p, 64) for k, p in enumerate((60, 62, 64, 62, 60, 64, 67, 64)))
    return scene, planner, planner.plan(Score(notes))


def test_planning_and_simulating_report_their_progress_to_the_end(tmp_path):
    song = tmp_path / "scale.mid"
    song.write_bytes(SCALE)
    told = Recorder()
    perf = play(song, tmp_path / "o", PlayOptions(practice=1), progress=told)
    assert perf.report.notes_played == 8
    kinds = [d.split(" ")[0] for d, _, _ in told.stages]
    assert kinds[0] == "preparing" and set(kinds) == {"preparing", "planning", "simulating"}, told.stages
    for description, total, done in told.stages:
        assert total > 0 and done == total, (description, total, done)  # each stage ends at its total
    seconds = [total for d, total, _ in told.stages if d == "simulating"]
    assert seconds == [int(np.ceil(perf.recording.duration))]  # a step per simulated second
    assert [total for d, total, _ in told.stages if d == "planning"][0] == 2 * 8  # two steps a chord


def test_practice_runs_are_told_apart_and_one_plan_is_kept(small):
    """Each run's stages are labelled; the best run's plan is not kept while the next is
    made: when it is not the last, it is planned again — the same plan, which played what
    its run played."""
    scene, planner, plan = small
    told = Recorder()
    score = Score(tuple(n.note for n in plan.notes))
    done = practise(planner, score, runs=2, progress=told)
    labels = [d for d, _, _ in told.stages]
    assert labels[:3] == ["planning (run 1 of 2)"] * labels.count("planning (run 1 of 2)") + ["simulating (run 1 of 2)"]
    assert "simulating (run 2 of 2)" in labels and all(n == total for _, total, n in told.stages)
    if done.chosen == len(done.runs) - 1:
        assert labels[-1] == "simulating (run 2 of 2)"
    else:  # the first run played best here
        assert labels[-1] == "planning (run 1, the best, again)", labels
        again = planner.plan(score)  # the first run's plan: no corrections
        assert np.array_equal(again.q, done.plan.q) and np.array_equal(again.times, done.plan.times)
    run = done.runs[done.chosen]
    report = evaluate(done.plan, done.recording)
    assert round(report.note_f1_plan_50ms.recall * report.notes_planned) == run.played


def test_play_shows_its_stages_on_stderr(tmp_path, monkeypatch):
    """On a terminal (rich takes TTY_COMPATIBLE=1 for one) a bar for planning and for simulating."""
    song = tmp_path / "scale.mid"
    song.write_bytes(SCALE)
    monkeypatch.setenv("TTY_COMPATIBLE", "1")
    r = runner.invoke(app, ["play", "--practice", "1", str(song), "--out", str(tmp_path / "o")])
    assert r.exit_code == 0, r.output
    assert "preparing" in r.stderr and "planning" in r.stderr and "simulating" in r.stderr, r.stderr
    assert "16/16" in r.stderr  # planning's bar full: two steps for each of the 8 chords
    monkeypatch.setenv("TTY_COMPATIBLE", "0")  # elsewhere (a pipe, a log) no bar: a failed run prints its error alone
    r = runner.invoke(app, ["play", "--practice", "1", str(song), "--out", str(tmp_path / "p")])
    assert r.exit_code == 0 and "planning" not in r.stderr, r.stderr


def _many_notes(n: int) -> bytes:
    """A type-0 MIDI file of ``n`` notes, each a tick long and a tick apart (96 ticks per beat, 120 BPM)."""
    events = b"".join(bytes((1, 60 + k % 12, 64, 1, 60 + k % 12, 0)) for k in range(n))  # running status: note-ons
    track = b"\x00\x90" + events[1:] + b"\x00\xff\x2f\x00"
    return b"MThd" + struct.pack(">IHHH", 6, 0, 1, 96) + b"MTrk" + struct.pack(">I", len(track)) + track


def test_more_notes_than_the_limit_are_refused_in_one_line(tmp_path):
    song = tmp_path / "huge.mid"
    song.write_bytes(_many_notes(MAX_NOTES + 1))
    r = runner.invoke(app, ["play", "--practice", "1", str(song), "--out", str(tmp_path / "o")])
    lines = [line for line in r.output.splitlines() if line.strip()]
    assert r.exit_code == 2 and len(lines) == 1, r.output
    assert "has 100,001 notes: pianohand plays at most 100,000; split the piece" in " ".join(r.output.split())
    assert not (tmp_path / "o").exists()


def _notes(rng, n, m):
    """Reference and played notes (onset, offset, pitch, velocity): chords, repeated keys,
    onsets on and near the tolerance."""
    onsets = np.round(rng.uniform(0, 4, n) / 0.025) * 0.025
    ref = [(float(t), float(t) + 0.2, int(p), 64) for t, p in zip(onsets, rng.integers(60, 65, n))]
    shift = rng.choice([0.0, 0.05, -0.05, 0.04999, 0.05004, 0.0500499, 0.01], m) + rng.normal(0, 0.01, m) * (
        rng.random(m) < 0.5
    )
    base = onsets[rng.integers(0, n, m)]
    est = [(float(abs(t)), float(abs(t)) + 0.2, int(p), 64) for t, p in zip(base + shift, rng.integers(60, 65, m))]
    return ref, est


def _arrays(notes):
    intervals = np.array([[a, b] for a, b, _, _ in notes])
    return intervals, 440.0 * 2.0 ** ((np.array([p for _, _, p, _ in notes], float) - 69.0) / 12.0)


def _mir_eval(ref, est, tolerance, offset_ratio=None):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        args = (*_arrays(ref), *_arrays(est))
        pairs = mir_eval.transcription.match_notes(*args, onset_tolerance=tolerance, offset_ratio=offset_ratio)
        scores = mir_eval.transcription.precision_recall_f1_overlap(
            *args, onset_tolerance=tolerance, offset_ratio=offset_ratio
        )
    return sorted(pairs), tuple(float(x) for x in scores[:3])


@pytest.mark.parametrize("seed", range(40))
def test_notes_are_matched_as_mir_eval_matches_them(seed):
    """The same pairs and scores as mir_eval's n × m matching, from the notes near one another alone."""
    rng = np.random.default_rng(seed)
    ref, est = _notes(rng, int(rng.integers(1, 80)), int(rng.integers(1, 80)))
    for tolerance in (0.05, 0.01):
        pairs, scores = _mir_eval(ref, est, tolerance)
        assert matched(ref, est, tolerance) == pairs
        s = note_scores(ref, est, tolerance)
        assert (s.precision, s.recall, s.f1) == scores
    # With offsets too (within 20 % of the note's length or 50 ms), as the transcription field scores.
    ref = [(a, a + rng.choice([0.05, 0.2, 0.5, 1.0]), p, v) for a, _, p, v in ref]
    est = [(a, a + rng.choice([0.05, 0.2, 0.25, 0.5, 0.55, 1.0]), p, v) for a, _, p, v in est]
    pairs, scores = _mir_eval(ref, est, 0.05, offset_ratio=0.2)
    args = (*_arrays(ref), *_arrays(est))
    assert match_notes(*args, 0.05, offset_ratio=0.2) == pairs
    assert precision_recall_f1(*args, 0.05, offset_ratio=0.2) == scores


def test_matching_many_notes_looks_only_near_each_onset():
    """20,000 notes against 20,000: mir_eval's matrices would take 3.2 GB each."""
    rng = np.random.default_rng(0)
    onsets = np.arange(20_000) * 0.125
    ref = [(t, t + 0.1, 60 + k % 5, 64) for k, t in enumerate(onsets)]
    est = [(t + rng.normal(0, 0.01), t + 0.1, p, v) for t, _, p, v in ref]
    pairs = matched(ref, est)
    assert len(pairs) == 20_000 and all(i == j for i, j in pairs)


def test_a_plans_actuator_references_are_made_from_its_joints_as_the_whole_product(small):
    scene, planner, plan = small
    assert isinstance(plan.ctrl, Controls)  # no second (T, nu) array beside q
    whole = planner.actuators.ctrl(plan.q)
    assert np.array_equal(np.asarray(plan.ctrl), whole)
    assert plan.ctrl.shape == whole.shape and len(plan.ctrl) == len(whole)
    for rows in (slice(0, 1), slice(3, 700), slice(len(whole) - 5, None)):
        assert np.array_equal(plan.ctrl.rows(*rows.indices(len(whole))[:2]), whole[rows])
        assert np.array_equal(plan.ctrl[rows], whole[rows])
    assert np.array_equal(plan.ctrl[0], whole[0]) and np.array_equal(plan.ctrl[-1, 3], whole[-1, 3])
    assert np.array_equal(plan.ctrl[:, scene.pedal_actuator], whole[:, scene.pedal_actuator])


@pytest.mark.parametrize("uniform", [False, True])
def test_each_chunk_is_fed_what_the_whole_reference_gives(small, uniform):
    """The simulator reads the reference a chunk at a time, its feed-forward velocities too:
    the controls of every chunk are those of the whole reference, to the bit."""
    scene, planner, plan = small
    times = np.arange(plan.times.size) / 512.0 if uniform else plan.times  # evenly spaced: np.gradient's other way
    sim = Simulator(scene, initial_data(plan, scene))
    whole = np.asarray(plan.ctrl)
    velocities = sim.feed_forward(times, whole)
    spacing = uniform_spacing(times)
    assert (spacing is not None) == uniform
    end = float(times[-1])
    for t0 in (0.0, 0.0005, 0.3, 0.5, 1.0, end - 0.01, end, end + 0.5):
        for n in (1, 7, 250, 5000):
            want = sim.step_controls(times, whole, t0, n, velocities)
            assert np.array_equal(sim.chunk_controls(times, plan.ctrl.rows, t0, n, spacing), want), (t0, n)


def test_a_plan_plays_the_same_from_its_references_as_from_an_array(small):
    scene, planner, plan = small
    a = Simulator(scene, initial_data(plan, scene)).track(plan.times, np.asarray(plan.ctrl), duration=plan.duration)
    b = Simulator(scene, initial_data(plan, scene)).track(plan.times, plan.ctrl, duration=plan.duration)
    assert a.events == b.events and len(a.events) == 16


def test_a_reference_made_as_read_is_checked_as_read(small):
    scene, planner, plan = small
    q = np.asarray(plan.q)
    q[len(q) // 2, 0] = np.nan
    sim = Simulator(scene, initial_data(plan, scene))
    with pytest.raises(ConfigError, match="reference contains NaN or infinite values"):
        sim.track(plan.times, planner.actuators.controls(q), duration=plan.duration)


def test_a_performance_keeps_no_key_angles(small):
    """The runs are judged by their notes: their recordings keep no key angles (100 bytes
    every 2 ms played)."""
    scene, planner, plan = small
    done = practise(planner, Score(tuple(n.note for n in plan.notes)), runs=1)
    assert done.recording.key_angles.shape == (0, scene.keyboard.n_keys) and done.recording.times.size == 0
    assert len(done.recording.notes_played()) == 8
