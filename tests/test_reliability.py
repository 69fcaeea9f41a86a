"""Every input gets a clear answer: the hardening issue's reproductions, one test each.

Each bad input must end in exit status 2 with one line naming the problem and the fix (or
play correctly), never a traceback, and never leave a partial set of outputs.
"""

import json
import os

import pytest
import torch
from typer.testing import CliRunner

from cli_lines import one_line as _one_line
from inputs import goals_json, midi_bytes, smpte
from pianohand.bounds import MAX_SECONDS
from pianohand.cli import app
from pianohand.errors import ConfigError
from pianohand.plan import Planner
from pianohand.press.model import PressModel, default_model_path
from pianohand.scene import build_scene
from pianohand.score import Note, Score, load_score
from pianohand.sim import simulate

runner = CliRunner()


def _file(tmp_path, name, content):
    path = tmp_path / name
    path.write_bytes(content) if isinstance(content, bytes) else path.write_text(content)
    return path


# 1. Long times: refused by the limits, in seconds, before anything is sampled.
@pytest.mark.parametrize(
    "name, content, words",
    [
        ("years.mid", midi_bytes([(0, 0x0FFFFFF, 60)], ticks_per_beat=1, tempo=0xFFFFFF), "lasts"),
        ("hours.mid", midi_bytes([(0, 72000 * 96, 60)]), "lasts 10 h"),
        ("held.json", goals_json(press_time=[1e9]), "press_time must be seconds"),
        ("divisor.json", goals_json(note_divisor=1e-9), "note_divisor too small"),
    ],
)
def test_long_inputs_are_refused(tmp_path, name, content, words):
    path = _file(tmp_path, name, content)
    line = _one_line(["play", "--practice", "1", path, "--out", tmp_path / "o"], words)
    assert "(2 h)" in line or "at most 2 h" in line
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("tempo", ["1e-6", "1e-300", "100000", "nan", "inf", "-5"])
def test_tempo_outside_its_range(tmp_path, tempo):
    _one_line(["play", "--practice", "1", "--tempo", tempo, "--out", tmp_path / "o"], "--tempo must be")


def test_collect_time_range_bounded(tmp_path):
    _one_line(["collect", tmp_path / "c.csv", "--count", "2", "--time-range", "1e9,1e9"], "time_range must lie")
    assert not (tmp_path / "c.csv").exists()


def test_a_performance_longer_than_the_limit_is_refused_before_sampling():
    """The written piece fits, but played at 1 BPM it would not."""
    score = Score(tuple(Note(k * 60.0, k * 60.0 + 1.0, 60 + 2 * (k % 3), 64) for k in range(100)), tempi=(60.0,))
    planner = Planner(build_scene(keyboard="48-84"))
    with pytest.raises(ConfigError, match="would last") as e:
        planner.plan(score, tempo=1.0)
    assert f"{MAX_SECONDS / 3600:g} h" in str(e.value) and "--tempo" in str(e.value)


# 2. Digits that str.isdigit() takes but int() does not.
@pytest.mark.parametrize(
    "args",
    [
        ["play", "--practice", "1", "--keyboard", "²-C8"],
        ["info", "--keyboard", "²-C8"],
        ["localize", "--keys", "²,C4"],
        ["collect", "x.csv", "--keys", "²"],
        ["reach", "--base", "²"],
        ["reach", "--base", "C٣"],
    ],
)
def test_superscript_digits(args, tmp_path):
    out = ["--out", tmp_path / "o"] if args[0] == "play" else []
    _one_line(args + out, "cannot read note")


def test_superscript_track_is_a_name(tmp_path):
    _one_line(["play", "--practice", "1", "--track", "²", "--out", tmp_path / "o"], "no track named '²'")


# 3. --channel on a type-2 file: each track its own piece.
def test_channel_of_a_type_2_file(tmp_path):
    path = _file(tmp_path, "t2.mid", midi_bytes([(0, 96, 60), (96, 96, 62)], kind=2, tracks=2))
    score = load_score(path, channel=0)
    assert [(round(n.onset, 3), n.pitch) for n in score.notes] == [(0.0, 60), (0.0, 60), (0.5, 62), (0.5, 62)]


# 4-5. PressGoal JSON: Infinity, deep nesting, booleans, duplicate fingers, huge numbers.
@pytest.mark.parametrize(
    "text, words",
    [
        (goals_json().replace("[64]", "[Infinity]"), "Infinity, which is not a number"),
        ("[" * 100_000 + "]" * 100_000, "nests its JSON too deeply"),
        (goals_json(target_keys=[True]), "cannot read note True"),
        (goals_json(target_velocities=[1e300]), "whole numbers 1..127, got 1e+300"),
        (goals_json(target_velocities=[True]), "whole numbers 1..127"),
        (goals_json(target_velocities=[64.5]), "whole numbers 1..127"),
        (
            goals_json(target_keys=["C4", "E4"], fingers=[2, 2], target_velocities=[64, 64], press_time=[0.4, 0.4]),
            "finger 2 is given C4 and E4",
        ),
        (goals_json(press_time="0.4"), "press_time must be a list"),
        ('"just a string"', "non-empty JSON list"),
        (b"\xff\xfe[]", "is not UTF-8"),
    ],
)
def test_bad_press_goals(tmp_path, text, words):
    path = _file(tmp_path, "g.json", text)
    before = path.read_bytes()
    _one_line(["play", "--practice", "1", path, "--out", tmp_path / "o"], words, str(path))
    assert path.read_bytes() == before


# 6. CSVs that are not UTF-8 or hold impossible values.
@pytest.mark.parametrize(
    "content, words",
    [
        ("# hand: builtin\nattempt,finger\n\xe9\xe9\n".encode("latin-1"), "is not UTF-8 text"),
        (
            "attempt,finger,key,j2,j3,j4,time_from_start,velocity,duration_to_signal,others\n"
            "0,ff,inf,0.1,0.1,0,0.5,40,0.1,0\n",
            "key must be a whole number",
        ),
        (
            "attempt,finger,key,j2,j3,j4,time_from_start,velocity,duration_to_signal,others\n"
            "0,ff,62,0.1,0.1,0,0.5,1e300,0.1,0\n",
            "velocity must be a whole number",
        ),
    ],
)
def test_bad_collections(tmp_path, content, words):
    path = _file(tmp_path, "c.csv", content)
    _one_line(["train-mdn", path, "--out", tmp_path / "m.pt"], words)
    assert not (tmp_path / "m.pt").exists()


def test_resume_of_a_non_utf8_csv(tmp_path):
    path = _file(tmp_path, "c.csv", "# hand: builtin\n\xe9\n".encode("latin-1"))
    _one_line(["collect", path, "--count", "2", "--resume"], "is not UTF-8 text")


# 7. Model files: any damaged field fails the checksum; not-a-model files say so.
def test_damaged_calibration_fails_the_checksum(tmp_path):
    contents = torch.load(default_model_path("builtin"), weights_only=True)
    contents["calibration"] = {"hold": 0.15}
    torch.save(contents, tmp_path / "m.pt")
    _one_line(
        ["play", "--practice", "1", "--model", tmp_path / "m.pt", "--out", tmp_path / "o"],
        "do not match their checksum",
    )


def test_text_file_as_model(tmp_path):
    path = _file(tmp_path, "m.pt", "hello\n")
    _one_line(
        ["play", "--practice", "1", "--model", path, "--out", tmp_path / "o"],
        "is not a press model (not a PyTorch model file)",
    )


def test_the_shipped_model_passes_its_checksum():
    assert PressModel.default().fingers == ("th", "ff", "mf", "rf", "lf")


# 8-9. Output sets: no clashes, nothing partial.
@pytest.mark.parametrize(
    "extra, words",
    [
        (["--plot", "{out}/played.mid"], "--out's played.mid and --plot both name"),
        (["--plot", "{out}/r.png", "--audio", "{out}/r.png"], "--plot and --audio both name"),
        (["--audio", "{out}/report.json"], "--out's report.json and --audio both name"),
        (["--plot", "{song}"], "--plot names the input"),
        (["--plot", "/proc/x.png"], "cannot write --plot /proc/x.png"),
    ],
)
def test_outputs_that_cannot_be_written_together(tmp_path, extra, words):
    song = _file(tmp_path, "s.mid", midi_bytes([(0, 96, 60)]))
    out = tmp_path / "o"
    args = [a.format(out=out, song=song) for a in extra]
    _one_line(["play", "--practice", "1", song, "--out", out, "--force", *args], words)
    assert not out.exists() and song.read_bytes() == midi_bytes([(0, 96, 60)])


def test_an_interrupted_play_writes_nothing(tmp_path, monkeypatch):
    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr("pianohand.performance.write_report", interrupt)
    out = tmp_path / "o"
    line = _one_line(["play", "--practice", "1", "--out", out], "interrupted: nothing was written")
    assert "outputs appear only when it finishes" in line
    assert not out.exists()


# 10. Keys the plan needs are simulated: low, high and drum-channel pieces play.
@pytest.mark.parametrize("pitches", [(36, 38, 40), (100, 102, 104)])
def test_automatic_keyboard_covers_low_and_high_pieces(tmp_path, pitches):
    song = _file(tmp_path, "s.mid", midi_bytes([(96 * k, 96, p) for k, p in enumerate(pitches)]))
    r = runner.invoke(app, ["play", "--practice", "1", str(song), "--out", str(tmp_path / "o")])
    assert r.exit_code == 0, r.output
    report = json.loads((tmp_path / "o" / "report.json").read_text())
    assert report["metrics"]["note_f1_50ms"]["f1"] == 1.0


def test_explicit_keyboard_without_the_pose_keys(tmp_path):
    _one_line(["play", "--practice", "1", "--keyboard", "C4-C4", "--out", tmp_path / "o"], "leaves out keys", "C4-A4")


# 11. --track with --channel, and track messages on drum-only files.
def test_track_and_channel_together(tmp_path):
    song = _file(tmp_path, "s.mid", midi_bytes([(0, 96, 60)], tracks=3))
    _one_line(
        ["play", "--practice", "1", song, "--track", "1", "--channel", "0", "--out", tmp_path / "o"], "give one of them"
    )


def test_track_of_a_drums_only_file(tmp_path):
    song = _file(tmp_path, "d.mid", midi_bytes([(0, 96, 36)], channel=9))
    _one_line(
        ["play", "--practice", "1", song, "--track", "0", "--out", tmp_path / "o"], "only drum tracks", "--channel 9"
    )


# Misleading messages.
def test_paths_that_are_not_files(tmp_path):
    (tmp_path / "loop").symlink_to(tmp_path / "loop")
    os.mkfifo(tmp_path / "fifo")
    _one_line(["play", "--practice", "1", tmp_path, "--out", tmp_path / "o"], "is a folder, not a MIDI file")
    _one_line(["play", "--practice", "1", tmp_path / "loop", "--out", tmp_path / "o"], "symbolic link loop")
    _one_line(["play", "--practice", "1", tmp_path / "fifo", "--out", tmp_path / "o"], "not a regular file")
    _one_line(
        ["play", "--practice", "1", "--fingering", tmp_path / "none.txt", "--out", tmp_path / "o"],
        "none.txt does not exist",
    )


def test_an_unreadable_input_is_not_called_an_output(tmp_path, monkeypatch):
    def refuse(path, mode="r", *args, **kwargs):
        raise PermissionError(13, "Permission denied", str(path))

    song = _file(tmp_path, "s.mid", midi_bytes([(0, 96, 60)]))
    monkeypatch.setattr("pianohand.fileio.open", refuse, raising=False)
    line = _one_line(
        ["play", "--practice", "1", song, "--out", tmp_path / "o"], "cannot read", "Permission denied", "MIDI file"
    )
    assert "--out" not in line and not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    "content, words",
    [
        (smpte(midi_bytes([(0, 96, 60)])), "SMPTE"),
        (midi_bytes([(0, 96, 60)], tempo=0), "tempo of 0"),
        (midi_bytes([(0, 20_000_000, 60)], ticks_per_beat=960, tempo=100_000), "tick 20,000,000"),
    ],
)
def test_midi_problems_named(tmp_path, content, words):
    _one_line(["play", "--practice", "1", _file(tmp_path, "s.mid", content), "--out", tmp_path / "o"], words)


def test_refingered_chord_is_reported(tmp_path):
    song = _file(tmp_path, "c.mid", midi_bytes([(0, 96, 60), (0, 96, 64)]))
    _file(tmp_path, "c.txt", "0 0.0 0.5 C4 64 64 0 2\n1 0.0 0.5 E4 64 64 0 2\n")
    r = runner.invoke(app, ["play", "--practice", "1", str(song), "--out", str(tmp_path / "o")])
    assert r.exit_code == 0, r.output
    assert "fingers 2, 2 cannot play it (a finger given twice)" in " ".join(r.output.split())


# Memory grows with the notes, not the seconds.
def test_a_long_held_note_costs_no_more_samples():
    scene = build_scene(keyboard="48-84")
    planner = Planner(scene)
    sizes = {}
    for held in (1.0, 30.0, 120.0):
        plan = planner.plan(Score((Note(0.0, held, 62, 64, finger=2),)))
        rec = simulate(plan, scene)
        assert [(p, v > 0) for _, _, p, v in rec.notes_played()] == [(62, True)]
        sizes[held] = (plan.times.size, rec.times.size)
    # The reference holds still through the hold; the held key creeps for some seconds
    # (the finger's servo settling against it), then is still too.
    assert sizes[1.0][0] == sizes[30.0][0] == sizes[120.0][0] < 200, sizes
    assert sizes[120.0][1] <= 1.05 * sizes[30.0][1] < 5000, sizes


def test_view_without_a_display_is_refused_before_any_work(tmp_path, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    _one_line(["play", "--practice", "1", "--view", "--out", tmp_path / "o"], "--view needs a display", "--video")
    assert not (tmp_path / "o").exists()


def test_a_model_out_that_is_a_folder_is_refused_before_any_work(tmp_path):
    """Training and calibrating take minutes: a folder given as the model file is refused first."""
    data = _file(tmp_path, "c.csv", "not read\n")
    _one_line(["train-mdn", data, "--out", tmp_path], "--out names the folder", "give a model file path")
    model = tmp_path / "m.pt"
    model.write_bytes(default_model_path().read_bytes())
    _one_line(["calibrate", model, "--out", tmp_path], "--out names the folder")
    assert model.read_bytes() == default_model_path().read_bytes()
