"""`pianohand evaluate` and `play` as a hostile user drives them: names used as paths, damaged
results files, resumes with other options or paths, OSErrors, signals, options checked before
any piece (the second hardening issue, parts A-D and G: one test per cause)."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from cli_lines import one_line as _one_line
from inputs import midi_bytes
from pianohand.batch import Batch, evaluate_repertoire
from pianohand.cli import app
from pianohand.errors import ConfigError, PianohandError
from pianohand.options import PlayOptions
from pianohand.repertoire import pieces

ONCE = PlayOptions(practice=1)
TWO_NOTES = midi_bytes([(0, 48, 60), (48, 48, 62)])
SONGS = Path(__file__).resolve().parents[1] / "assets" / "songs"
runner = CliRunner()


def _write(path: Path, data: bytes = TWO_NOTES) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
    return path


def _inside(path: Path, folder: Path) -> bool:
    return os.path.realpath(path).startswith(os.path.realpath(folder) + os.sep)


@pytest.fixture(scope="module")
def named(tmp_path_factory):
    """One run over pieces named like paths and like the run's own files."""
    d = tmp_path_factory.mktemp("named")
    sentinel = _write(d / "played.mid", b"an earlier file beside --out: never written over")
    files = [_write(d / "src" / n) for n in ("...mid", "summary.md.mid", "f1.png.mid", "results.jsonl.mid")]
    out = d / "out"
    return d, sentinel, out, evaluate_repertoire([str(f) for f in files], out, ONCE, Batch())


# A. Piece names are used as paths and as row keys.
def test_a_name_of_dots_writes_inside_out_and_over_nothing(named):
    d, sentinel, out, done = named
    assert sentinel.read_bytes().startswith(b"an earlier file")
    assert not (d / "report.json").exists()
    row = next(r for r in done.rows if r.path.endswith("...mid"))
    assert row.status == "ok" and _inside(out / row.folder / "played.mid", out / "pieces")


def test_pieces_named_like_the_runs_files_keep_to_their_folders(named):
    _, _, out, done = named
    assert [r.status for r in done.rows] == ["ok"] * 4
    assert len({r.folder for r in done.rows}) == 4
    assert (out / "summary.md").is_file() and (out / "f1.png").is_file()
    assert (out / "results.jsonl").read_text().count("\n") == 4
    assert all((out / r.folder / "report.json").is_file() for r in done.rows)


def test_shared_names_never_share_a_folder_nor_a_key(tmp_path):
    a = _write(tmp_path / "a" / "songs" / "x.mid")
    b = _write(tmp_path / "b" / "songs" / "x.mid")
    c = _write(tmp_path / "c" / "songs" / "x~1.mid")  # the suffix the duplicates once took
    found = pieces([tmp_path / "a" / "songs", tmp_path / "b" / "songs", tmp_path / "c" / "songs"])
    assert len({p.folder for p in found}) == 3 and len({p.name for p in found}) == 3
    assert {p.path for p in found} == {os.path.realpath(f) for f in (a, b, c)}


def test_names_and_folders_do_not_follow_the_order_of_the_paths(tmp_path):
    for k in range(3):
        _write(tmp_path / f"d{k}" / "songs" / "x.mid")
    paths = [tmp_path / f"d{k}" / "songs" for k in range(3)]
    forward = {p.path: (p.name, p.folder) for p in pieces(paths)}
    assert forward == {p.path: (p.name, p.folder) for p in pieces(paths[::-1])}


def test_a_resume_with_the_paths_in_another_order_plays_each_piece_once(tmp_path):
    for k in ("a", "b"):
        _write(tmp_path / k / "songs" / "x.mid", b"MThd not a piece")
    out, paths = tmp_path / "out", [str(tmp_path / "a" / "songs"), str(tmp_path / "b" / "songs")]
    first = evaluate_repertoire(paths, out, ONCE, Batch())
    again = evaluate_repertoire(paths[::-1], out, ONCE, Batch(resume=True))
    assert again.skipped == 2 and [r.path for r in again.rows] == [r.path for r in first.rows][::-1]
    assert (out / "results.jsonl").read_text().count("\n") == 2


def test_an_out_inside_the_folder_evaluated_is_never_searched(tmp_path):
    songs = tmp_path / "songs"
    _write(songs / "two.mid")
    out = songs / "results"
    evaluate_repertoire([str(songs)], out, ONCE, Batch())
    assert list((out / "pieces").rglob("played.mid"))
    assert [p.name for p in pieces([songs], out)] == ["songs/two"]
    again = evaluate_repertoire([str(songs)], out, ONCE, Batch(resume=True))
    assert again.skipped == 1 and len(again.rows) == 1
    _one_line(["evaluate", out / "pieces", "--out", out], "inside --out's pieces/")


# B. --resume trusts results.jsonl.
@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished run of two pieces that fail fast (rows without a worker's minutes)."""
    d = tmp_path_factory.mktemp("finished")
    for name in ("a", "b"):
        _write(d / "songs" / f"{name}.mid", b"MThd not a piece")
    evaluate_repertoire([str(d / "songs")], d / "out", ONCE, Batch())
    return d


def _copy(finished, tmp_path) -> Path:
    out = tmp_path / "out"
    out.mkdir()
    for f in (finished / "out").iterdir():
        if f.is_file():
            (out / f.name).write_bytes(f.read_bytes())
    return out


@pytest.mark.parametrize(
    "line, words",
    [
        (b"[1, 2]", "a JSON array, not an object"),
        (b'"a row"', "a JSON string, not an object"),
        (b"\xff\xfe not UTF-8", "not UTF-8"),
        (b"{", "not JSON"),
        (b"", "not JSON"),
    ],
)
def test_a_damaged_line_stops_the_resume_and_the_file_is_kept(finished, tmp_path, line, words):
    out = _copy(finished, tmp_path)
    lines = (out / "results.jsonl").read_bytes().split(b"\n")
    damaged = b"\n".join([lines[0], line, *lines[1:]])
    (out / "results.jsonl").write_bytes(damaged)
    _one_line(["evaluate", finished / "songs", "--out", out, "--resume", "--practice", "1"], "line 2", words)
    assert (out / "results.jsonl").read_bytes() == damaged


@pytest.mark.parametrize(
    "field, value, words",
    [("notes", "3", "notes is not a whole number"), ("f1", "1", "f1 is not a number"), ("status", "done", "status")],
)
def test_a_field_of_the_wrong_type_stops_the_resume(finished, tmp_path, field, value, words):
    out = _copy(finished, tmp_path)
    rows = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    rows[0][field] = value
    text = "".join(json.dumps(r) + "\n" for r in rows)
    (out / "results.jsonl").write_text(text)
    _one_line(["evaluate", finished / "songs", "--out", out, "--resume", "--practice", "1"], "line 1", words)
    assert (out / "results.jsonl").read_text() == text


def test_a_torn_last_line_is_dropped_and_only_that(finished, tmp_path):
    out = _copy(finished, tmp_path)
    first, second = (out / "results.jsonl").read_text().splitlines()
    (out / "results.jsonl").write_text(first + "\n" + second[: len(second) // 2])
    done = evaluate_repertoire([str(finished / "songs")], out, ONCE, Batch(resume=True))
    assert done.skipped == 1 and len(done.rows) == 2
    lines = (out / "results.jsonl").read_text().splitlines()
    assert lines[0] == first and json.loads(lines[1]) == json.loads(second) | {"wall_s": json.loads(lines[1])["wall_s"]}


def test_a_resume_with_other_options_is_refused(finished, tmp_path):
    out = _copy(finished, tmp_path)
    before = (out / "results.jsonl").read_bytes()
    _one_line(
        ["evaluate", finished / "songs", "--out", out, "--resume", "--practice", "1", "--tempo", "100"], "--tempo"
    )
    _one_line(["evaluate", finished / "songs", "--out", out, "--resume"], "--practice 1, not 3")
    assert (out / "results.jsonl").read_bytes() == before
    (out / "run.json").unlink()
    _one_line(["evaluate", finished / "songs", "--out", out, "--resume", "--practice", "1"], "run.json")


# C. OSErrors of evaluate.
def test_an_out_that_is_a_file_or_cannot_be_made(finished, tmp_path):
    songs = finished / "songs"
    _write(tmp_path / "file", b"x")
    _one_line(["evaluate", songs, "--out", tmp_path / "file"], "--out names the file")
    _one_line(["evaluate", songs, "--out", tmp_path / "file" / "sub"], "cannot make --out")
    (tmp_path / "o").mkdir()
    (tmp_path / "o" / "results.csv").mkdir()
    _one_line(["evaluate", songs, "--out", tmp_path / "o"], "results.csv is a folder")
    _one_line(["evaluate", tmp_path / ("x" * 300 + ".mid"), "--out", tmp_path / "p"], "File name too long")


# D. Signals.
def _cli(*args) -> subprocess.Popen:
    # -X faulthandler: a fatal error in the child prints its stack, which the assertions show.
    cmd = [sys.executable, "-X", "faulthandler", "-c", "from pianohand.cli import app; app()", *map(str, args)]
    env = {**os.environ, "COLUMNS": "200"}
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def _wait_for(predicate, seconds: float = 120) -> None:
    deadline = time.monotonic() + seconds
    while not predicate():
        assert time.monotonic() < deadline, "timed out waiting"
        time.sleep(0.05)


def test_sigterm_stops_play_and_leaves_nothing(tmp_path):
    out = tmp_path / "made" / "out"
    proc = _cli("play", SONGS / "alle_meine_entchen.mid", "--out", out, "--practice", "1")
    _wait_for(lambda: out.is_dir() and any(out.glob(".pianohand-*")))
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 2 and b"interrupted" in err and b"Traceback" not in err, (proc.returncode, err[-3000:])
    assert not (tmp_path / "made").exists()


def test_sigterm_stops_evaluate_and_its_worker_and_resume_completes(tmp_path):
    songs = tmp_path / "songs"
    for name in ("alle_meine_entchen", "c_major_scale"):
        _write(songs / f"{name}.mid", (SONGS / f"{name}.mid").read_bytes())
    out = tmp_path / "out"
    proc = _cli("evaluate", songs, "--out", out, "--workers", "1", "--practice", "1")
    _wait_for(lambda: any((out / "pieces").glob("*/.pianohand-*")))
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 2 and b"--resume" in err and b"Traceback" not in err, (proc.returncode, err[-3000:])
    time.sleep(3)  # a worker left alive would write its piece now
    assert not list((out / "pieces").rglob("played.mid")) and not list(out.rglob(".pianohand-*"))
    assert (out / "results.jsonl").read_text() == ""
    done = evaluate_repertoire([str(songs)], out, ONCE, Batch(resume=True))
    assert [r.status for r in done.rows] == ["ok", "ok"] and (out / "summary.md").is_file()


def test_a_piece_stopped_by_its_timeout_leaves_no_staging_folder(tmp_path):
    # 240 quarter notes up and down C4-G4: two minutes of music, far more than the timeout,
    # however fast the machine, and begun (its staging folder made) well within it.
    notes = [(96 * i, 90, (60, 62, 64, 65, 67, 65, 64, 62)[i % 8]) for i in range(240)]
    song = _write(tmp_path / "song.mid", midi_bytes(notes))
    done = evaluate_repertoire([str(song)], tmp_path / "out", ONCE, Batch(timeout=4.0))
    assert [r.status for r in done.rows] == ["timeout"]
    assert not (tmp_path / "out" / done.rows[0].folder).exists()
    assert not list((tmp_path / "out").rglob(".pianohand-*"))


def test_an_interrupt_while_the_summary_is_written_is_resumed(finished, tmp_path, monkeypatch):
    out = _copy(finished, tmp_path)
    (out / "summary.md").unlink()

    def interrupted(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr("pianohand.batch.write_summary", interrupted)
    with pytest.raises(PianohandError, match="while the summary was written: 2 of 2 .* --resume"):
        evaluate_repertoire([str(finished / "songs")], out, ONCE, Batch(resume=True))
    monkeypatch.undo()
    done = evaluate_repertoire([str(finished / "songs")], out, ONCE, Batch(resume=True))
    assert done.skipped == 2 and (out / "summary.md").is_file()


# G. Every option checked before the first piece.
@pytest.mark.parametrize(
    "option, words",
    [
        (["--hand", "foo"], "unknown --hand 'foo'"),
        (["--keyboard", "200-300"], "outside the MIDI range"),
        (["--keyboard", "60-64"], "leaves out keys"),
        (["--model", "/nonexistent.pt"], "does not exist"),
        (["--hands", "three"], "unknown --hands"),
        (["--timeout", "nan"], "--timeout must be a finite number"),
        (["--timeout", "0"], "--timeout must be positive"),
        (["--tempo", "0"], "--tempo must be"),
    ],
)
def test_evaluate_checks_every_option_before_the_first_piece(finished, tmp_path, option, words):
    _one_line(["evaluate", finished / "songs", "--out", tmp_path / "o", *option], *words.split("|"))
    assert not (tmp_path / "o").exists()


def test_workers_have_an_upper_bound(finished, tmp_path):
    r = runner.invoke(app, ["evaluate", str(finished / "songs"), "--out", str(tmp_path / "o"), "--workers", "1000"])
    assert r.exit_code == 2 and "less than or equal to 256" in r.output and not (tmp_path / "o").exists()
    with pytest.raises(ConfigError, match="--workers must be 1..256"):
        evaluate_repertoire([str(finished / "songs")], tmp_path / "o", ONCE, Batch(workers=1000))


def test_a_fifo_or_a_link_loop_is_named_for_what_it_is(tmp_path):
    os.mkfifo(tmp_path / "pipe.mid")
    os.symlink(tmp_path / "loop.mid", tmp_path / "loop.mid")
    _one_line(["evaluate", tmp_path / "pipe.mid", "--out", tmp_path / "o"], "FIFO")
    _one_line(["evaluate", tmp_path / "loop.mid", "--out", tmp_path / "o"], "symbolic link loop")
    _write(tmp_path / "two.mid")
    found = {Path(p.source).name for p in pieces([tmp_path])}
    assert found == {"pipe.mid", "loop.mid", "two.mid"}  # in a folder each gets its row
    done = evaluate_repertoire([str(tmp_path)], tmp_path / "o", ONCE, Batch())
    errors = {Path(r.path).name: r.error for r in done.rows if r.status == "error"}
    assert "FIFO" in errors["pipe.mid"] and "link loop" in errors["loop.mid"]
