"""Press data hardening: values outside their physical ranges are refused where the data is
read (``train-mdn``), and ``collect --resume`` mends a torn last row instead of appending
onto it."""

import math

import pytest
import torch
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from pianohand.cli import app
from pianohand.errors import ConfigError
from pianohand.press.collect import COLUMNS, CollectSettings, collect, existing_attempts
from pianohand.press.data import load_press_data
from pianohand.press.format import save
from pianohand.press.model import PressModel, default_model_path

runner = CliRunner()
QUICK = settings(deadline=None, max_examples=60, derandomize=True, suppress_health_check=list(HealthCheck))
SETTINGS = CollectSettings(fingers=("ff", "th"), keys=(60,), seed=3, keyboard="53-72")
CLI_SETTINGS = ["--fingers", "ff,th", "--keys", "C4", "--seed", "3", "--keyboard", "53-72", "--workers", "1"]
# The hand's joint ranges (rad: FFJ2, FFJ3 ... alike on fingers 2-5; THJ4), and the rest.
RANGES = {"j2": (0.0, 1.5708), "j3": (-0.261799, 1.5708), "j4": (0.0, 1.22173), "time_from_start": (0.0, 10.0)}
WATCH = 0.15  # s a press is watched after its time_from_start (collect.HOLD_AFTER)
# Three good rows: a finger's sounded press, a thumb's, a finger's silent one.
ROWS = [
    {"attempt": "0", "finger": "ff", "key": "60", "j2": "0.5", "j3": "1.2", "j4": "0.0", "time_from_start": "0.8"}
    | {"velocity": "40", "duration_to_signal": "0.5", "others": "0"},
    {"attempt": "1", "finger": "th", "key": "62", "j2": "0.0", "j3": "0.0", "j4": "0.9", "time_from_start": "0.3"}
    | {"velocity": "20", "duration_to_signal": "0.31", "others": "0"},
    {"attempt": "2", "finger": "mf", "key": "64", "j2": "0.1", "j3": "0.2", "j4": "0.0", "time_from_start": "1.7"}
    | {"velocity": "0", "duration_to_signal": "", "others": "1"},
]


def _csv(path, rows, header=None):
    """A collection file of ``rows`` (dicts of cells) with a collection's settings header."""
    head = "".join(f"# {k}: {v}\n" for k, v in (header or SETTINGS.header()).items())
    path.write_text(head + ",".join(COLUMNS) + "\n" + "".join(",".join(r[c] for c in COLUMNS) + "\n" for r in rows))
    return path


def _refused(path, *words):
    """The one-line ConfigError load_press_data raises for ``path``, holding ``words``."""
    with pytest.raises(ConfigError) as err:
        load_press_data(path)
    msg = str(err.value)
    assert "\n" not in msg and str(path) in msg and "fix or remove it" in msg, msg
    for w in words:
        assert w in msg, msg
    return msg


def _outside(column: str, time_from_start: float) -> st.SearchStrategy[float]:
    """Finite values clearly outside ``column``'s physical range."""
    lo, hi = (0.0, time_from_start + WATCH) if column == "duration_to_signal" else RANGES[column]
    margin = 0.0 if column == "time_from_start" else 0.02  # past the tolerances (1 mrad, 10 ms)
    below = st.floats(max_value=lo - margin, allow_nan=False, allow_infinity=False)
    above = st.floats(min_value=hi + margin, allow_nan=False, allow_infinity=False, exclude_min=margin == 0.0)
    return st.one_of(below, above)


# ------------------------------------------------------------------ physical ranges
@pytest.mark.parametrize(
    "column, value",
    [
        ("duration_to_signal", "1e300"),  # a press that sounds 1e300 s after it starts
        ("duration_to_signal", "-0.1"),
        ("time_from_start", "-1"),
        ("time_from_start", "1e300"),
        ("time_from_start", "0"),
        ("j2", "1e300"),
        ("j3", "-1.0"),
        ("j4", "2.5"),
    ],
)
def test_the_issues_absurd_values_are_refused_naming_file_row_column_value_and_range(tmp_path, column, value):
    rows = [dict(r) for r in ROWS]
    rows[1][column] = value
    _refused(_csv(tmp_path / "c.csv", rows), "row 2", column, value, "lies outside")


def test_a_key_off_the_collected_keyboard_is_refused(tmp_path):
    rows = [dict(r) for r in ROWS]
    rows[2]["key"] = "100"  # a MIDI note, but not on the keyboard 53-72 the header names
    _refused(_csv(tmp_path / "c.csv", rows), "row 3", "key 100", "53..72")


@QUICK
@given(
    row=st.integers(0, 2),
    column=st.sampled_from(["j2", "j3", "j4", "time_from_start", "duration_to_signal"]),
    data=st.data(),
)
def test_any_finite_value_outside_its_range_is_refused_in_one_line(tmp_path_factory, row, column, data):
    rows = [dict(r) for r in ROWS]
    value = data.draw(_outside(column, float(rows[row]["time_from_start"])))
    rows[row][column] = repr(value)
    path = _csv(tmp_path_factory.mktemp("c") / "c.csv", rows)
    msg = _refused(path, f"row {row + 1}", column)
    assert repr(value) in msg or "..." in msg


IN_RANGE = st.fixed_dictionaries(
    {
        "finger": st.sampled_from(["th", "ff", "mf", "rf", "lf"]),
        "key": st.integers(53, 72),
        "j2": st.floats(*RANGES["j2"]),
        "j3": st.floats(*RANGES["j3"]),
        "j4": st.floats(*RANGES["j4"]),
        "time_from_start": st.floats(0.0, 10.0, exclude_min=True),
        "velocity": st.integers(0, 127),
        "delay": st.floats(0.0, 1.0),  # of the watch: time_from_start + 0.15 s
    }
)


@QUICK
@given(drawn=st.lists(IN_RANGE, min_size=1, max_size=4))
def test_any_values_within_their_ranges_are_read_as_written(tmp_path_factory, drawn):
    rows = []
    for i, d in enumerate(drawn):
        delay = min(d["delay"] * (d["time_from_start"] + WATCH), d["time_from_start"] + WATCH)
        cells = {c: repr(d[c]) for c in ("j2", "j3", "j4", "time_from_start")}
        rows.append(
            cells
            | {"attempt": str(i), "finger": d["finger"], "key": str(d["key"]), "velocity": str(d["velocity"])}
            | {"duration_to_signal": repr(delay) if d["velocity"] else "", "others": "0"}
        )
    data = load_press_data(_csv(tmp_path_factory.mktemp("c") / "c.csv", rows))
    assert len(data) == len(rows)
    assert list(data.time_from_start) == [d["time_from_start"] for d in drawn]
    assert list(data.j2) == [d["j2"] for d in drawn] and list(data.key) == [d["key"] for d in drawn]
    assert all(math.isnan(x) == (d["velocity"] == 0) for x, d in zip(data.duration, drawn))


@pytest.mark.parametrize(
    "name, value, words",
    [
        ("time_range", "0.2,1e300", "must lie in (0, 10] s"),
        ("j2_range", "0,3", "must lie within 0..1.5708 rad"),
        ("time_range", "abc", "must be LOW,HIGH"),  # the model would parse it when it plays
    ],
)
def test_a_header_range_outside_the_physical_ranges_is_refused(tmp_path, name, value, words):
    path = _csv(tmp_path / "c.csv", ROWS, header=SETTINGS.header() | {name: value})
    with pytest.raises(ConfigError, match="the header's " + name) as err:
        load_press_data(path)
    assert words in str(err.value) and "\n" not in str(err.value)


def test_train_mdn_refuses_out_of_range_data_before_training(tmp_path):
    """The CLI path: exit 2 with one 'error:' line naming the row, no model written."""
    rows = [dict(r) for r in ROWS]
    rows[2]["time_from_start"] = "1e300"
    path, out = _csv(tmp_path / "c.csv", rows), tmp_path / "m.pt"
    r = runner.invoke(app, ["train-mdn", str(path), "--out", str(out), "--epochs", "1", "--no-calibrate"])
    lines = [ln for ln in r.output.splitlines() if ln.strip()]
    assert r.exit_code == 2 and len(lines) == 1 and lines[0].startswith("error: "), r.output
    assert "row 3: time_from_start 1e300 lies outside (0, 10] s" in lines[0] and "fix or remove it" in lines[0]
    assert not out.exists()


def test_collect_refuses_ranges_the_hand_cannot_reach(tmp_path):
    with pytest.raises(ConfigError, match="j3_range must lie within -0.261799..1.5708 rad"):
        CollectSettings(j3_range=(0.0, 2.0))
    out = tmp_path / "c.csv"
    r = runner.invoke(app, ["collect", str(out), "--count", "1", "--j2-range", "0,1e300"])
    assert r.exit_code == 2 and "j2_range must lie within 0..1.5708 rad" in r.output, r.output
    assert not out.exists()


def test_a_model_of_data_outside_the_ranges_is_refused_and_the_shipped_ones_load(tmp_path):
    for hand in ("builtin", "menagerie"):
        PressModel.load(default_model_path(hand), hand=hand)
    contents = torch.load(default_model_path("builtin"), weights_only=True)
    contents.pop("contents_sha256")
    ff = contents["fingers"]["ff"]
    ym, ys = ff["y_norm"]
    bad = {**contents, "fingers": {**contents["fingers"], "ff": {**ff, "y_norm": [[*ym[:2], 1e297], ys]}}}
    save(bad, tmp_path / "time.pt")  # a model trained on a time_from_start of 1e300 s, its checksum intact
    with pytest.raises(ConfigError, match="outside the physical ranges.*time_from_start"):
        PressModel.load(tmp_path / "time.pt")
    save({**contents, "data_header": {**contents["data_header"], "time_range": "0.08,1e300"}}, tmp_path / "h.pt")
    with pytest.raises(ConfigError, match="outside the physical ranges.*time_range"):
        PressModel.load(tmp_path / "h.pt")


# ------------------------------------------------------------------ torn last rows
@pytest.fixture(scope="module")
def straight(tmp_path_factory):
    """Four attempts collected in one run: (the file's bytes, its header, its rows)."""
    path = tmp_path_factory.mktemp("straight") / "straight.csv"
    list(collect(path, SETTINGS, 4))
    raw = path.read_bytes()
    cut = raw.index(b"\r\n") + 2  # after the column header (the first line the csv writer ends with \r\n)
    rows = raw[cut:].split(b"\r\n")[:-1]
    assert len(rows) == 4
    return raw, raw[:cut], rows


def _torn(row: bytes, how: str) -> bytes:
    """``row`` as an interrupted write leaves it: no newline, and maybe cut short."""
    fields = row.split(b",")
    return {
        "fields": b",".join(fields[:4]),  # parseable, too few columns
        "mid-number": b",".join(fields[:6]) + b"," + fields[6][:4],  # time_from_start cut short
        "whole": row,  # looks complete: only the missing newline tells
        "cr": row + b"\r",  # cut between the \r and the \n
    }[how]


@pytest.mark.parametrize("how", ["fields", "mid-number", "whole", "cr"])
@pytest.mark.parametrize("at", [3, 0])
def test_resume_drops_a_torn_last_row_and_writes_the_file_of_one_run(straight, tmp_path, how, at):
    raw, head, rows = straight
    path = tmp_path / "torn.csv"
    path.write_bytes(head + b"".join(r + b"\r\n" for r in rows[:at]) + _torn(rows[at], how))
    assert existing_attempts(path) == set(range(at))  # the torn row is no attempt made
    list(collect(path, SETTINGS, 4, resume=True))
    assert path.read_bytes() == raw
    assert len(load_press_data(path)) == 4


def test_train_mdn_refuses_a_torn_last_row_and_points_to_resume(straight, tmp_path):
    _, head, rows = straight
    path = tmp_path / "torn.csv"
    path.write_bytes(head + b"".join(r + b"\r\n" for r in rows[:3]) + _torn(rows[3], "whole"))
    with pytest.raises(ConfigError, match=r"row 4 has no newline after it.*collect --resume") as err:
        load_press_data(path)
    assert "\n" not in str(err.value)


def test_cli_collect_resume_mends_a_torn_row(straight, tmp_path):
    raw, head, rows = straight
    path = tmp_path / "torn.csv"
    path.write_bytes(head + rows[0] + b"\r\n" + rows[1] + b"\r\n" + _torn(rows[2], "mid-number"))
    r = runner.invoke(app, ["collect", str(path), "--count", "4", "--resume", *CLI_SETTINGS])
    assert r.exit_code == 0, r.output
    assert path.read_bytes() == raw


def test_a_malformed_row_before_the_last_is_refused_and_the_file_left_alone(straight, tmp_path):
    _, head, rows = straight
    path = tmp_path / "bad.csv"
    before = head + rows[0] + b"\r\n" + _torn(rows[1], "fields") + b"\r\n" + rows[2] + b"\r\n" + _torn(rows[3], "cr")
    path.write_bytes(before)
    with pytest.raises(ConfigError, match="row 2 has 4 field"):
        list(collect(path, SETTINGS, 4, resume=True))
    assert path.read_bytes() == before
    r = runner.invoke(app, ["collect", str(path), "--count", "4", "--resume", *CLI_SETTINGS])
    lines = [ln for ln in r.output.splitlines() if ln.strip()]
    assert r.exit_code == 2 and len(lines) == 1 and "row 2 has 4 field(s)" in lines[0], r.output
    assert "fix or remove it" in lines[0] and path.read_bytes() == before


def test_a_column_header_without_its_newline_gets_one(straight, tmp_path):
    raw, head, _ = straight
    path = tmp_path / "head.csv"
    path.write_bytes(head[:-2])  # the column header written, its \r\n not
    list(collect(path, SETTINGS, 4, resume=True))
    assert path.read_bytes() == raw.replace(b"others\r\n", b"others\n", 1)
    assert len(load_press_data(path)) == 4
