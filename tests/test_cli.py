import csv
import json

import pytest
from typer.testing import CliRunner

from pianohand.assets import asset
from pianohand.cli import app
from pianohand.version import __version__

runner = CliRunner()


def test_version():
    r = runner.invoke(app, ["--version"])
    assert r.exit_code == 0 and __version__ in r.output


def test_info_prints_the_scene():
    r = runner.invoke(app, ["info", "--keyboard", "pc-200"])
    assert r.exit_code == 0
    for text in ("C2-C6", "49", "builtin", "timestep"):
        assert text in r.output


@pytest.mark.parametrize(
    "args, words",
    [
        (["info", "--keyboard", "bogus"], "unknown keyboard preset"),
        (["info", "--keyboard", "72-60"], "inverted key range"),
        (["info", "--keyboard", "C#4-C5"], "is black"),
        (["info", "--hand", "robot"], "unknown hand model"),
        (["localize", "--finger", "7"], "unknown finger"),
        (["localize", "--keys", "C3,C#4"], "is black"),
        (["localize", "--keys", "C3"], "at least two different keys"),
        (["localize", "--keys", "C3,H4"], "note"),
        (["reach", "--base", "H4"], "cannot read note"),
        (["reach", "--base", "C9"], "not on this keyboard"),
    ],
)
def test_bad_input_is_one_line(args, words):
    r = runner.invoke(app, args)
    assert r.exit_code == 2
    assert "Traceback" not in r.output
    lines = [line for line in r.output.splitlines() if line.strip()]
    assert len(lines) == 1 and words in lines[0], r.output


def test_missing_menagerie_is_one_line(monkeypatch, tmp_path):
    monkeypatch.setenv("MENAGERIE_ROOT", str(tmp_path))
    r = runner.invoke(app, ["info", "--hand", "menagerie"])
    assert r.exit_code == 2
    lines = [line for line in r.output.splitlines() if line.strip()]
    assert len(lines) == 1 and "MENAGERIE_ROOT" in lines[0]


@pytest.mark.menagerie
@pytest.mark.parametrize(
    "song, tempo, hands, notes",
    [("alle_meine_entchen", "120", ["right"], 27), ("two_hands", "score", ["left", "right"], 40)],
)
def test_the_menagerie_hands_play_from_their_shipped_model(menagerie, monkeypatch, tmp_path, song, tempo, hands, notes):
    """`--hand menagerie` plays Alle meine Entchen at 120 BPM, and the two-hand minuet with
    both Menagerie hands, with nothing trained first."""
    monkeypatch.setenv("MENAGERIE_ROOT", menagerie)
    path = asset("songs") / f"{song}.mid"
    r = runner.invoke(app, ["play", str(path), "--hand", "menagerie", "--tempo", tempo, "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["hand"] == "menagerie" and report["hands"] == hands
    assert report["metrics"]["note_f1_50ms"]["f1"] == 1.0 and report["metrics"]["notes_played"] == notes


def test_reach_writes_csv_and_png(tmp_path):
    r = runner.invoke(app, ["reach", "--out", str(tmp_path), "--max-interval", "2"])
    assert r.exit_code == 0, r.output
    rows = list(csv.DictReader(open(tmp_path / "reach.csv")))
    pairs = [row for row in rows if row["kind"] == "pair"]
    assert len(pairs) == 10 and all(int(row["widest_white_semitones"]) == 2 for row in pairs)
    assert (tmp_path / "reach.png").stat().st_size > 10_000
