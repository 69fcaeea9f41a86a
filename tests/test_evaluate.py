"""`pianohand evaluate`: a repertoire played on local workers (or Ray), a row per piece as it
ends, failures and timeouts as rows, an interrupted run resumed to the same results."""

import importlib.util
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from pianohand.batch import Batch, evaluate_repertoire
from pianohand.cli import app
from pianohand.errors import ConfigError
from pianohand.performance import PlayOptions, play
from pianohand.repertoire import pieces

SONGS = Path(__file__).resolve().parents[1] / "assets" / "songs"
FIGURES = ("status", "notes", "f1", "f1_plan", "tempo_factor", "onset_median_ms", "velocity_mae", "skipped")
ONCE = PlayOptions(practice=1)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    d = tmp_path_factory.mktemp("pieces")
    for name in ("alle_meine_entchen", "trill", "c_major_scale"):
        shutil.copy(SONGS / f"{name}.mid", d / f"{name}.mid")
    (d / "nested").mkdir()
    (d / "nested" / "broken.mid").write_bytes(b"MThd not really")
    (d / "notes.txt").write_text("not a piece: no MIDI suffix, not played")
    return d


def _figures(rows):
    """Each row's figures (NaN as None: NaN equals nothing)."""
    same = lambda v: None if isinstance(v, float) and math.isnan(v) else v  # noqa: E731
    return {r.piece: tuple(same(getattr(r, k)) for k in FIGURES) for r in rows}


@pytest.fixture(scope="module")
def two_workers(folder, tmp_path_factory):
    out = tmp_path_factory.mktemp("two")
    return out, evaluate_repertoire([str(folder)], out, ONCE, Batch(workers=2))


def test_every_piece_gets_a_row_and_the_summary_its_plots(folder, two_workers):
    out, done = two_workers
    by = {r.piece.split("/", 1)[1]: r for r in done.rows}
    assert set(by) == {"alle_meine_entchen", "trill", "c_major_scale", "nested/broken"}
    assert by["nested/broken"].status == "error" and "only formats 0, 1 and 2 exist" in by["nested/broken"].error
    assert all(by[n].status == "ok" and by[n].f1 == 1.0 for n in ("alle_meine_entchen", "trill", "c_major_scale"))
    lines = (out / "results.jsonl").read_text().splitlines()
    assert len(lines) == 4 and (out / "results.csv").read_text().count("\n") == 5
    text = done.summary.read_text()
    assert "pieces played / failed / timed out | 3 / 1 / 0" in text
    for png in ("f1.png", "f1_density.png", "tempo.png"):
        assert (out / png).stat().st_size > 1000


def test_a_piece_plays_the_same_in_a_worker_as_alone(folder, two_workers, tmp_path):
    out, done = two_workers
    alone = play(folder / "trill.mid", tmp_path / "alone", ONCE)
    row = next(r for r in done.rows if r.piece.endswith("/trill"))
    worker = out / row.folder / "played.mid"
    assert worker.read_bytes() == alone.files["midi"].read_bytes()
    assert row.f1 == alone.report.note_f1_50ms.f1 and row.velocity_mae == alone.report.velocity_mae


def test_a_piece_past_its_timeout_is_a_row_and_the_run_goes_on(folder, tmp_path):
    done = evaluate_repertoire([str(folder / "trill.mid"), str(folder / "nested")], tmp_path, ONCE, Batch(timeout=0.2))
    assert [r.status for r in done.rows] == ["timeout", "error"]
    assert "within its timeout of 0.2 s" in done.rows[0].error


def test_an_earlier_run_is_kept_unless_resumed(folder, two_workers):
    out, _ = two_workers
    r = CliRunner().invoke(app, ["evaluate", str(folder), "--out", str(out)])
    assert r.exit_code == 2 and "add --resume" in r.output and len(r.output.strip().splitlines()) <= 3
    again = evaluate_repertoire([str(folder)], out, ONCE, Batch(resume=True))
    assert again.skipped == 4 and len(again.rows) == 4


@pytest.mark.parametrize("where", ["workers", "ray"])
def test_interrupted_and_resumed_gives_the_results_of_one_run(folder, two_workers, tmp_path, where):
    if where == "ray" and importlib.util.find_spec("ray") is None:
        pytest.skip("Ray is not installed (pip install '.[ray]')")
    _, whole = two_workers
    out = tmp_path / "out"
    cmd = [sys.executable, "-c", "from pianohand.cli import app; app()", "evaluate", str(folder)]
    cmd += ["--out", str(out), "--workers", "1", "--practice", "1"] + (["--ray"] if where == "ray" else [])
    proc = subprocess.Popen(cmd, env={**os.environ, "COLUMNS": "200"}, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    rows = out / "results.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (rows.exists() and rows.read_text().count("\n") >= 1):
        time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 2 and b"--resume" in err
    kept = rows.read_text().count("\n")
    assert 1 <= kept < 4
    resumed = evaluate_repertoire([str(folder)], out, ONCE, Batch(workers=1, resume=True, ray=where == "ray"))
    assert resumed.skipped == kept
    assert _figures(resumed.rows) == _figures(whole.rows)
    for row in (r for r in whole.rows if r.status == "ok"):
        assert (out / row.folder / "played.mid").read_bytes() == (
            two_workers[0] / row.folder / "played.mid"
        ).read_bytes()


@pytest.mark.skipif(importlib.util.find_spec("ray") is not None, reason="Ray is installed: the run below is real")
def test_ray_without_the_extra_is_one_line(folder, tmp_path):
    r = CliRunner().invoke(app, ["evaluate", str(folder / "trill.mid"), "--ray", "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and "pip install 'pianohand[ray]'" in r.output


@pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="Ray is not installed (pip install '.[ray]')")
def test_ray_gives_the_figures_of_local_workers(folder, two_workers, tmp_path):
    done = evaluate_repertoire([str(folder)], tmp_path, ONCE, Batch(ray=True, workers=2))
    assert _figures(done.rows) == _figures(two_workers[1].rows)
    trill = next(r.folder for r in done.rows if r.piece.endswith("/trill")) + "/played.mid"
    assert (tmp_path / trill).read_bytes() == (two_workers[0] / trill).read_bytes()


def test_results_rows_are_json(two_workers):
    out, _ = two_workers
    text = (out / "results.jsonl").read_text()
    rows = [json.loads(line) for line in text.splitlines()]
    assert {r["status"] for r in rows} == {"ok", "error"}
    assert "NaN" not in text and any(r["f1"] is None for r in rows)  # standard JSON: a figure not measured is null


def test_pieces_are_named_under_their_folder_even_the_current_one(folder, monkeypatch):
    monkeypatch.chdir(folder)
    names = [p.name for p in pieces(["."])]
    assert names == [f"{folder.name}/{n}" for n in ("alle_meine_entchen", "c_major_scale", "nested/broken", "trill")]
    with pytest.raises(ConfigError, match="does not exist"):
        pieces(["no/such/folder"])
