"""Fuzzing: generated MIDI files, PressGoal JSON, fingering files, collection CSVs, damaged
model files and option values through the readers and the CLI.

Every input must give a valid result or a PianohandError of one line, no other exception,
leave the input unchanged, stay within a memory bound, and leave a whole output set or none.
CI runs about 3,000 inputs in about two minutes (``pianohand evaluate``'s piece names, damaged
results files and whole runs with resumes among them); ``PIANOHAND_FUZZ=10`` runs ten times as many
(and, from 2 on, a half-hour piece in a subprocess), and ``PIANOHAND_FUZZ_REPORT=FILE``
appends each test's input count and worst peak memory to FILE as JSON lines.
"""

import json
import math
import os
import resource
import struct
import subprocess
import sys
import tempfile
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from inputs import midi_bytes
from pianohand import values
from pianohand.bounds import MAX_NOTES, MAX_SECONDS
from pianohand.cli import app
from pianohand.errors import PianohandError
from pianohand.keyboard.layout import Keyboard
from pianohand.keyboard.notes import parse_note
from pianohand.plan.tempo import tempo_mode
from pianohand.press.data import load_press_data
from pianohand.press.model import PressModel, contents_digest, default_model_path
from pianohand.repertoire import pieces
from pianohand.rows import Result, Results, Stored, stored
from pianohand.score import Note, Score, load_score, read_fingering

SCALE = int(os.environ.get("PIANOHAND_FUZZ", "1"))
PEAK_LIMIT = 512 * 2**20  # bytes a reader may allocate for one input (tracemalloc; pretty_midi: ~260 MB at 10^7 ticks)
FUZZ = settings(deadline=None, suppress_health_check=list(HealthCheck), derandomize=True)
runner = CliRunner()


@pytest.fixture(scope="module", autouse=True)
def report():
    """After the module: each test's input count and worst peak to PIANOHAND_FUZZ_REPORT."""
    yield
    for tally in (MIDI, GOALS, FINGERING, COLLECTIONS, MODELS, OPTIONS, PLAYS, HOSTILE_RUNS, NAMES, STORED, RUNS):
        tally.report()


class Tally:
    """Inputs run and the worst peak memory of one test, reported when it ends."""

    def __init__(self, name: str):
        self.name, self.inputs, self.worst, self.exits = name, 0, 0, {}

    def run(self, fn, *args, new_input: bool = True):
        """``fn(*args)`` under tracemalloc: its result, or the PianohandError it raised
        (``new_input``: one more input; False for another reading of the same one)."""
        tracemalloc.start()
        try:
            got = fn(*args)
            self.exits["valid"] = self.exits.get("valid", 0) + 1
            return got
        except PianohandError as exc:
            self.exits["refused"] = self.exits.get("refused", 0) + 1
            return exc
        finally:
            self.worst = max(self.worst, tracemalloc.get_traced_memory()[1])
            tracemalloc.stop()
            self.inputs += new_input
            assert self.worst <= PEAK_LIMIT, f"{self.name}: one input allocated {self.worst / 2**20:.0f} MB"

    def report(self) -> None:
        path = os.environ.get("PIANOHAND_FUZZ_REPORT")
        if path:
            with open(path, "a") as fh:
                fh.write(
                    json.dumps(
                        {"test": self.name, "inputs": self.inputs, "peak_mb": self.worst / 2**20, "exits": self.exits}
                    )
                    + "\n"
                )


def _one_line(exc: PianohandError, path: Path | None = None) -> None:
    text = str(exc)
    assert text and "\n" not in text, repr(text)
    if path is not None:
        assert any(w in text for w in (path.name, "--", "channel", "track")), text


def _valid(score: Score) -> None:
    assert 0 < len(score.notes) <= MAX_NOTES
    for n in score.notes:
        assert math.isfinite(n.onset) and 0 <= n.onset < n.offset <= MAX_SECONDS + 1e-6
        assert 0 <= n.pitch <= 127 and 1 <= n.velocity <= 127


def _score_or_refusal(tally: Tally, path: Path, raw: bytes, *args) -> None:
    """``raw`` written to ``path`` and loaded: a valid score or a one-line refusal, the file unchanged."""
    path.write_bytes(raw)
    got = tally.run(load_score, path, *args)
    if isinstance(got, PianohandError):
        _one_line(got, path)
    else:
        _valid(got)
    assert path.read_bytes() == raw


# ------------------------------------------------------------------ MIDI files
def _vlq(n: int) -> bytes:
    out = [n & 0x7F]
    n >>= 7
    while n:
        out.append(0x80 | (n & 0x7F))
        n >>= 7
    return bytes(reversed(out))


SMALL = st.integers(0, 200)
DELTAS = st.one_of(SMALL, SMALL, SMALL, st.integers(0, 0x0FFFFFFF))
CHANNELS = st.one_of(st.just(0), st.integers(0, 15))
EVENTS = st.one_of(
    st.tuples(st.just("note"), SMALL, CHANNELS, st.integers(0, 127), st.integers(0, 127), DELTAS),
    st.tuples(st.just("note"), SMALL, CHANNELS, st.integers(21, 108), st.integers(1, 127), SMALL),
    st.tuples(st.just("on"), DELTAS, CHANNELS, st.integers(0, 127), st.integers(0, 127)),
    st.tuples(st.just("off"), DELTAS, CHANNELS, st.integers(0, 127), st.integers(0, 127)),
    st.tuples(st.just("tempo"), DELTAS, st.one_of(st.integers(100_000, 2_000_000), st.integers(0, 0xFFFFFF))),
    st.tuples(st.just("cc"), DELTAS, CHANNELS, st.integers(0, 127), st.integers(0, 127)),
    st.tuples(st.just("meta"), SMALL, st.integers(0, 127), st.binary(max_size=8)),
    st.tuples(st.just("raw"), st.binary(max_size=6)),
)


def _track(events) -> bytes:
    body = b""
    for e in events:
        if e[0] == "note":  # note-on, then its note-off (velocity 0) after e[5] ticks
            body += _vlq(e[1]) + bytes([0x90 | e[2], e[3], e[4]]) + _vlq(e[5]) + bytes([0x90 | e[2], e[3], 0])
        elif e[0] in ("on", "off", "cc"):
            status = {"on": 0x90, "off": 0x80, "cc": 0xB0}[e[0]] | e[2]
            body += _vlq(e[1]) + bytes([status, e[3], e[4]])
        elif e[0] == "tempo":
            body += _vlq(e[1]) + b"\xff\x51\x03" + e[2].to_bytes(3, "big")
        elif e[0] == "meta":
            body += _vlq(e[1]) + bytes([0xFF, e[2]]) + _vlq(len(e[3])) + e[3]
        else:
            body += e[1]
    body += b"\x00\xff\x2f\x00"
    return b"MTrk" + struct.pack(">I", len(body)) + body


@st.composite
def midi_files(draw) -> bytes:
    """Strange but well-formed files (most of them), or damaged ones: a byte flipped, the
    file cut short, or bytes inserted."""
    kind = draw(st.sampled_from([0, 1, 1, 1, 2, 3]))
    division = draw(st.one_of(st.sampled_from([96, 480, 960, 1, 24]), st.integers(-32768, 32767)))
    tracks = draw(st.lists(st.lists(EVENTS, max_size=12), min_size=1, max_size=3))
    raw = b"MThd" + struct.pack(">IHHh", 6, kind, len(tracks), division) + b"".join(_track(t) for t in tracks)
    damage = draw(st.sampled_from(["none"] * 6 + ["flip", "cut", "insert"]))
    if damage != "none" and len(raw) > 14:
        at = draw(st.integers(0, len(raw) - 1))
        if damage == "flip":
            raw = raw[:at] + bytes([raw[at] ^ draw(st.integers(1, 255))]) + raw[at + 1 :]
        elif damage == "cut":
            raw = raw[:at]
        else:
            raw = raw[:at] + draw(st.binary(min_size=1, max_size=8)) + raw[at:]
    return raw


MIDI = Tally("midi reader")


@settings(FUZZ, max_examples=1000 * SCALE)
@given(
    raw=midi_files(),
    track=st.one_of(st.none(), st.none(), st.none(), st.integers(0, 3), st.sampled_from(["piano", "²", ""])),
    channel=st.one_of(st.none(), st.none(), st.none(), st.integers(-1, 16)),
)
def test_midi_files_read_or_refused(tmp_path_factory, raw, track, channel):
    _score_or_refusal(MIDI, tmp_path_factory.mktemp("midi") / "song.mid", raw, track, channel)


# ------------------------------------------------------------------ PressGoal JSON
SCALARS = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**30), 10**30),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(["C4", "F#3", "Bb2", "²", "th", "lf", "64", "", "H9"]),
    st.text(max_size=6),
)
JSON_VALUES = st.recursive(SCALARS, lambda inner: st.lists(inner, max_size=4), max_leaves=12)
FIELDS = ["target_keys", "fingers", "target_velocities", "press_time", "angled_fingers", "note_divisor"]


@st.composite
def goal_files(draw) -> str:
    goals = []
    for _ in range(draw(st.integers(0, 4))):
        goal = {
            "target_keys": draw(st.lists(st.sampled_from(["C4", "D4", "E4", "G4", 60, 62]), min_size=1, max_size=3)),
        }
        n = len(goal["target_keys"])
        goal["fingers"] = draw(st.lists(st.sampled_from([1, 2, 3, 4, 5, "ff", "th"]), min_size=n, max_size=n))
        goal["target_velocities"] = draw(st.lists(st.integers(1, 127), min_size=n, max_size=n))
        goal["press_time"] = draw(st.lists(st.floats(0.05, 2.0), min_size=n, max_size=n))
        for name in draw(st.lists(st.sampled_from(FIELDS), max_size=3)):
            goal[name] = draw(JSON_VALUES)
        goals.append(goal)
    text = json.dumps(draw(st.sampled_from([goals, {"press_goals": goals}, goals[:1]])))
    if draw(st.booleans()):
        at = draw(st.integers(0, len(text)))
        text = text[:at] + draw(st.sampled_from(["", "NaN", "Infinity", "[", "}", "\x00", '"', "-1e400"])) + text[at:]
    return text


GOALS = Tally("PressGoal reader")


@settings(FUZZ, max_examples=500 * SCALE)
@given(text=goal_files())
def test_press_goals_read_or_refused(tmp_path_factory, text):
    _score_or_refusal(GOALS, tmp_path_factory.mktemp("goals") / "goals.json", text.encode())


# ------------------------------------------------------------------ fingering files
TOKENS = st.one_of(
    st.sampled_from(["0", "0.0", "0.5", "C4", "E4", "60", "64", "2", "-3", "1_2", "6", "inf", "nan", "²", "x", "//"]),
    st.text(max_size=5).filter(lambda t: t.strip() and "\n" not in t and "\r" not in t),
)
PIG_LINES = st.tuples(
    st.integers(0, 9).map(str),
    st.sampled_from(["0.0", "0.5", "0.01", "1e-3"]),
    st.sampled_from(["0.5", "1.0"]),
    st.sampled_from(["C4", "E4", "60", "64", "G#3"]),
    st.just("64"),
    st.just("64"),
    st.sampled_from(["0", "1"]),
    st.sampled_from(["1", "2", "5", "-2", "1_2", "3_1", "0", "6", "²"]),
).map(list)
FINGERING = Tally("fingering reader")
SCORE = Score((Note(0.0, 0.5, 60, 64), Note(0.5, 1.0, 64, 64)))


@settings(FUZZ, max_examples=300 * SCALE)
@given(lines=st.lists(st.one_of(PIG_LINES, PIG_LINES, st.lists(TOKENS, max_size=10)), max_size=6))
def test_fingering_files_read_or_refused(tmp_path_factory, lines):
    path = tmp_path_factory.mktemp("fingering") / "song.txt"
    text = "\n".join(" ".join(line) for line in lines)
    path.write_text(text)
    got = FINGERING.run(read_fingering, path, SCORE)
    if isinstance(got, PianohandError):
        _one_line(got, path)
    else:
        assert all(n.finger is None or 1 <= n.finger <= 5 for n in got.notes)
    assert path.read_text() == text


# ------------------------------------------------------------------ collections and models
CSV_HEADER = "attempt,finger,key,j2,j3,j4,time_from_start,velocity,duration_to_signal,others"
CSV_CELLS = st.one_of(
    st.sampled_from(["0", "1", "62", "ff", "th", "0.3", "0.5", "40", "0.09", "", "inf", "nan", "1e300", "-1", "²"]),
    st.text(max_size=4).filter(lambda t: "," not in t and "\n" not in t and "\r" not in t),
)
CSV_ROWS = st.one_of(
    st.tuples(
        st.integers(0, 99).map(str),
        st.sampled_from(["ff", "mf", "th"]),
        st.sampled_from(["60", "62", "64"]),
        st.floats(0, 1.5).map(str),
        st.floats(0, 1.5).map(str),
        st.floats(0, 1.2).map(str),
        st.floats(0.2, 1.75).map(str),
        st.integers(0, 127).map(str),
        st.sampled_from(["0.08", "0.1", ""]),
        st.just("0"),
    ).map(list),
    st.lists(CSV_CELLS, max_size=11),
)
COLLECTIONS = Tally("collection reader")


@settings(FUZZ, max_examples=200 * SCALE)
@given(header=st.sampled_from(["# hand: builtin\n", "", "# x\n"]), rows=st.lists(CSV_ROWS, max_size=5))
def test_collections_read_or_refused(tmp_path_factory, header, rows):
    path = tmp_path_factory.mktemp("collection") / "presses.csv"
    text = header + CSV_HEADER + "\n" + "\n".join(",".join(r) for r in rows) + "\n"
    path.write_text(text)
    got = COLLECTIONS.run(load_press_data, path)
    if isinstance(got, PianohandError):
        _one_line(got, path)
    else:
        assert len(got) == sum(1 for r in rows if ",".join(r)) and np.all(np.isfinite(got.time_from_start))
    assert path.read_text() == text


MODEL = default_model_path("builtin").read_bytes()
MODELS = Tally("press-model reader")


@settings(FUZZ, max_examples=60 * SCALE)
@given(at=st.integers(0, len(MODEL) - 1), change=st.sampled_from(["flip", "cut", "insert"]), byte=st.integers(1, 255))
def test_damaged_models_refused(tmp_path_factory, at, change, byte):
    raw = {
        "flip": MODEL[:at] + bytes([MODEL[at] ^ byte]) + MODEL[at + 1 :],
        "cut": MODEL[:at],
        "insert": MODEL[:at] + bytes([byte]) + MODEL[at:],
    }[change]
    path = tmp_path_factory.mktemp("model") / "press.pt"
    path.write_bytes(raw)
    got = MODELS.run(PressModel.load, path)
    if isinstance(got, PianohandError):
        _one_line(got, path)
    else:  # a byte the zip reader ignores (a header's time stamp, padding): the same model, every field
        assert contents_digest(got.contents) == contents_digest(PressModel.default().contents)
    assert path.read_bytes() == raw


# ------------------------------------------------------------------ option values
OPTION_TEXT = st.one_of(
    st.text(max_size=8),
    st.sampled_from(["C4", "C4-C5", "²-C8", "36..84", "full", "1e-300", "nan", "-inf", "120", "1e400", "max", "0"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)
OPTIONS = Tally("option values")


@settings(FUZZ, max_examples=300 * SCALE)
@given(text=OPTION_TEXT)
def test_option_values_read_or_refused(text):
    readers = (parse_note, Keyboard.parse, tempo_mode, values.track, lambda t: values.pair(t, "--time-range"))
    for k, fn in enumerate(readers):
        got = OPTIONS.run(fn, text, new_input=k == 0)
        if isinstance(got, PianohandError):
            _one_line(got)


# ------------------------------------------------------------------ the CLI, whole runs
PLAYS = Tally("pianohand play")


@settings(FUZZ, max_examples=30 * SCALE)
@given(
    notes=st.lists(st.tuples(st.integers(0, 960), st.integers(1, 400), st.integers(30, 100)), min_size=1, max_size=5),
    extra=st.lists(
        st.sampled_from(
            [
                ["--tempo", "max"],
                ["--tempo", "0.5"],
                ["--tempo", "240"],
                ["--keyboard", "C4-C5"],
                ["--keyboard", "full"],
                ["--track", "1"],
                ["--channel", "3"],
                ["--plot", "{out}/roll.png"],
                ["--plot", "{out}/played.mid"],
                ["--transpose", "40"],
                ["--strict"],
                ["--uniform"],
            ]
        ),
        max_size=3,
    ),
)
def test_play_writes_a_whole_output_set_or_none(tmp_path_factory, notes, extra):
    folder = tmp_path_factory.mktemp("play")
    song, out = folder / "song.mid", folder / "out"
    raw = midi_bytes(notes)
    song.write_bytes(raw)
    args = [a.format(out=out) for pair in extra for a in pair]
    r = runner.invoke(app, ["play", "--practice", "1", str(song), "--out", str(out), *args])
    PLAYS.inputs += 1
    PLAYS.exits[r.exit_code] = PLAYS.exits.get(r.exit_code, 0) + 1
    assert r.exit_code in (0, 2) and "Traceback" not in r.output, r.output
    wanted = {"played.mid", "report.json"} | ({"roll.png"} if "{out}/roll.png" in sum(extra, []) else set())
    written = {p.name for p in out.iterdir()} if out.exists() else set()
    if r.exit_code == 0:
        assert written == wanted, (written, r.output)
        assert json.loads((out / "report.json").read_text())["metrics"]["notes_written"] >= 1
    else:
        lines = [line for line in r.output.splitlines() if line.strip()]
        assert len(lines) == 1 and lines[0].startswith("error: "), r.output
        assert written == set(), written
    assert song.read_bytes() == raw


# ------------------------------------------------------------------ memory, in a subprocess
LIMIT = 3 * 2**30  # address space of the subprocess: a runaway allocation fails at once
HOSTILE = [
    ("years", midi_bytes([(0, 0x0FFFFFF, 60)], ticks_per_beat=1, tempo=0xFFFFFF)),
    ("hours", midi_bytes([(0, 72000 * 96, 60)])),
    ("slowest", midi_bytes([(0, 96, 60), (96, 400, 62)], ticks_per_beat=1, tempo=0xFFFFFF)),
]


HOSTILE_RUNS = Tally("pianohand play in a subprocess (peak RSS)")


def _limited() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (LIMIT, LIMIT))


@pytest.mark.parametrize("name, raw", HOSTILE, ids=[h[0] for h in HOSTILE])
def test_hostile_files_in_bounded_memory(tmp_path, name, raw):
    song = tmp_path / f"{name}.mid"
    song.write_bytes(raw)
    cmd = [sys.executable, "-m", "pianohand.cli", "play", "--practice", "1", str(song), "--out", str(tmp_path / "o")]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120, preexec_fn=_limited)
    HOSTILE_RUNS.inputs += 1  # the largest child's peak RSS so far (ru_maxrss is in KB)
    HOSTILE_RUNS.worst = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024
    lines = [line for line in (r.stdout + r.stderr).splitlines() if line.strip()]
    assert r.returncode == 2 and len(lines) == 1 and "at most 2 h" in lines[0], r.stdout + r.stderr
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
@pytest.mark.skipif(SCALE < 2, reason="a longer run: PIANOHAND_FUZZ=2 or more")
def test_a_long_piece_plays_in_bounded_memory(tmp_path):
    """Half an hour of one held note plays, within the address-space limit."""
    song = tmp_path / "long.mid"
    song.write_bytes(midi_bytes([(0, 3600 * 96, 60)]))
    cmd = [sys.executable, "-m", "pianohand.cli", "play", "--practice", "1", str(song), "--out", str(tmp_path / "o")]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=1200, preexec_fn=_limited)
    assert r.returncode == 0 and (tmp_path / "o" / "played.mid").exists(), r.stderr


# ------------------------------------------------------------------ evaluate: names, folders, resumes
NAMES = Tally("evaluate: piece names and folders")
STORED = Tally("evaluate: damaged results files")
RUNS = Tally("pianohand evaluate, whole runs")
NAME = st.text(st.sampled_from(list("ab.~-_ |é♪")), min_size=1, max_size=12).filter(lambda s: s not in (".", ".."))
OWN = st.sampled_from(["summary.md", "results.jsonl", "f1.png", "run.json", "pieces", "..", ".", "...", "x~1"])
FILE = st.tuples(st.one_of(NAME, OWN), st.sampled_from([".mid", ".MID", ".midi", ".mid"]))
TREE = st.lists(
    st.tuples(st.lists(st.one_of(NAME, OWN).filter(lambda s: s not in (".", "..")), max_size=2), FILE),
    min_size=1,
    max_size=8,
)


def _tree(root: Path, tree) -> list[Path]:
    """The files of ``tree`` ((folders, (name, suffix))) under ``root/songs``, each holding its own bytes."""
    made = []
    for k, (dirs, (name, suffix)) in enumerate(tree):
        path = root.joinpath("songs", *dirs, name + suffix)
        if path.parent.is_file() or path.is_dir():
            continue
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(b"MThd " + str(k).encode())
        made.append(path)
    return made


def _pieces_of(paths, out):
    return {p.path: (p.name, p.folder) for p in pieces(paths, out)}


@settings(FUZZ, max_examples=300 * SCALE)
@given(tree=TREE, picks=st.lists(st.integers(0, 20), max_size=6), where=st.sampled_from(["apart", "inside", "same"]))
def test_pieces_keep_to_their_folders_whatever_the_names(tree, picks, where):
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        made = _tree(root, tree)
        if not made:
            return
        out = {"apart": root / "out", "inside": root / "songs" / "out", "same": root / "songs"}[where]
        _tree(out / "pieces", [([], ("played", ".mid"))])  # a last run's output: never a piece
        candidates = [root / "songs", *made, *{p.parent for p in made}]
        paths = [candidates[k % len(candidates)] for k in picks] or [root / "songs"]
        got = NAMES.run(_pieces_of, paths, out)
        if isinstance(got, PianohandError):
            _one_line(got)
            return
        pieces_dir = os.path.realpath(out / "pieces")
        assert len({f for _, f in got.values()}) == len(got) and len({n for n, _ in got.values()}) == len(got)
        for key, (name, folder) in got.items():
            assert not key.startswith(pieces_dir + os.sep)
            assert os.path.realpath(out / folder).startswith(pieces_dir + os.sep)
            assert Path(folder).parts[0] == "pieces" and len(Path(folder).parts) == 2
            assert not Path(folder).parts[1].startswith(".")
        assert got == _pieces_of(paths[::-1], out)  # the order of the paths changes nothing but the order


def _finished_rows(out: Path) -> bytes:
    """The results.jsonl of a finished run of three pieces (rows made as the run makes them)."""
    out.mkdir(parents=True, exist_ok=True)
    results = Results(out, Stored([], False))
    for k, status in enumerate(["ok", "error", "timeout"]):
        results.add(
            Result(
                f"songs/p{k}",
                f"/songs/p{k}.mid",
                status,
                folder=f"pieces/p{k}-{k:012x}",
                notes=k,
                f1=0.5 if status == "ok" else float("nan"),
                skipped={"beyond reach": k},
            )
        )
    return (out / "results.jsonl").read_bytes()


VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-3, 10**20),
    st.floats(allow_nan=False),
    st.text(max_size=5),
    st.lists(st.integers(), max_size=2),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)
DAMAGE = st.one_of(
    st.tuples(st.just("line"), st.integers(0, 3), st.binary(max_size=20)),
    st.tuples(st.just("json"), st.integers(0, 3), VALUES),
    st.tuples(
        st.just("field"),
        st.integers(0, 2),
        st.sampled_from(["piece", "status", "notes", "f1", "skipped", "folder", "wall_s", "extra"]),
        VALUES,
    ),
    st.tuples(st.just("drop"), st.integers(0, 2), st.sampled_from(["piece", "path", "skipped"])),
    st.tuples(st.just("cut"), st.integers(0, 10_000)),
)


def _damaged(raw: bytes, damage) -> bytes:
    lines = raw.split(b"\n")[:-1]
    kind = damage[0]
    if kind == "cut":
        return raw[: damage[1] % (len(raw) + 1)]
    if kind in ("line", "json"):
        text = damage[2] if kind == "line" else json.dumps(damage[2]).encode()
        lines.insert(damage[1] % (len(lines) + 1), text.replace(b"\n", b" "))
    else:
        row = json.loads(lines[damage[1]])
        if kind == "field":
            row[damage[2]] = damage[3]
        else:
            row.pop(damage[2])
        lines[damage[1]] = json.dumps(row).encode()
    return b"\n".join(lines) + b"\n"


@settings(FUZZ, max_examples=250 * SCALE)
@given(damage=DAMAGE, torn=st.booleans())
def test_damaged_results_resume_or_are_refused_untouched(damage, torn):
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        whole = _finished_rows(out)
        raw = _damaged(whole, damage)
        if torn and raw.endswith(b"\n"):
            raw = raw[:-9]  # the last line cut short by an interrupted write
        (out / "results.jsonl").write_bytes(raw)
        got = STORED.run(stored, out)
        assert (out / "results.jsonl").read_bytes() == raw
        if isinstance(got, PianohandError):
            _one_line(got)
            assert "results.jsonl line" in str(got)
            return
        complete = raw.split(b"\n")[:-1] if not raw.endswith(b"\n") else raw.split(b"\n")[:-1]
        assert len(got.rows) in (len(complete), len(complete) + 1)  # every whole line a row; a torn one dropped
        assert got.cut == (not raw.endswith(b"\n") and raw != b"")
        for r in got.rows:
            assert r.status in ("ok", "error", "timeout") and isinstance(r.piece, str) and r.notes >= 0


@settings(FUZZ, max_examples=4 * SCALE)
@given(names=st.lists(FILE, min_size=1, max_size=3), damage=DAMAGE)
def test_evaluate_and_resume_give_rows_or_one_line(names, damage):
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        made = _tree(root, [([], f) for f in names])
        out = root / "out"
        args = ["evaluate", str(root / "songs"), "--out", str(out), "--workers", "1", "--practice", "1"]
        r = runner.invoke(app, args)
        RUNS.inputs += 1
        assert r.exit_code == 0 and "Traceback" not in r.output, r.output
        raw = (out / "results.jsonl").read_bytes()
        assert raw.count(b"\n") == len(made)
        damaged = (
            _damaged(raw, damage) if damage[0] != "cut" else raw[: raw.rfind(b"\n", 0, len(raw) - 1) + 1] + b'{"pi'
        )
        (out / "results.jsonl").write_bytes(damaged)
        r = runner.invoke(app, [*args, "--resume"])
        RUNS.exits[r.exit_code] = RUNS.exits.get(r.exit_code, 0) + 1
        assert r.exit_code in (0, 2) and "Traceback" not in r.output, r.output
        if r.exit_code == 2:
            lines = [line for line in r.output.splitlines() if line.strip()]
            assert len(lines) == 1 and "results.jsonl line" in lines[0], r.output
            assert (out / "results.jsonl").read_bytes() == damaged
        else:
            rows = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
            assert sorted(r["path"] for r in rows) == sorted(os.path.realpath(p) for p in made)
