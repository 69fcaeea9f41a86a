"""The experiments at reduced repetitions: their files exist, are well-formed and agree;
the results page is built from them; the placements."""

import json
import math

import pytest
from typer.testing import CliRunner

from pianohand.cli import app
from pianohand.errors import ConfigError
from pianohand.experiments import EXPERIMENTS, Settings, experiment, run
from pianohand.experiments.base import finite, placement, read_rows
from pianohand.experiments.results import write_results

# The experiments run once, in the module's fixture: its tests stay on one worker.
pytestmark = pytest.mark.xdist_group("experiments")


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
        again = finite(exp.summarize(rows, s))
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
