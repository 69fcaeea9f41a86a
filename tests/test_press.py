"""Press models: data checks, training, safe model files, the PressModel facade, collection."""

import csv
import pickle

import numpy as np
import pytest
import torch
from typer.testing import CliRunner

from pianohand.cli import app
from pianohand.errors import ConfigError
from pianohand.hand.fingers import REFERENCE_KEYS
from pianohand.press.collect import (
    COLUMNS,
    HOVER_FIELDS,
    CollectSettings,
    PressAttempt,
    Presser,
    collect,
    hover_settings,
)
from pianohand.press.data import load_press_data
from pianohand.press.format import save
from pianohand.press.model import PressModel, PressParams, default_model_path
from pianohand.press.profile import HOLD_PUSH, HOLD_PUSHES
from pianohand.press.train import TrainSettings, merged, train
from pianohand.scene import build_scene

runner = CliRunner()


def _synthetic(path, hand="builtin", n=600, seed=0, key=60, gain=1.0, settings=None):
    """A collection-shaped file whose velocity and delay follow a known law (``gain`` times
    as loud for the same press), every press on ``key``."""
    rng = np.random.default_rng(seed)
    with open(path, "w", newline="") as fh:
        for k, v in (settings or CollectSettings(hand=hand)).header().items():
            fh.write(f"# {k}: {v}\n")
        w = csv.writer(fh)
        w.writerow(COLUMNS)
        for i in range(n):
            finger = ("ff", "th")[i % 2]
            j2, j3, j4, t = rng.uniform(0, 1.5), rng.uniform(0, 1.5), rng.uniform(0, 1.2), rng.uniform(0.2, 1.75)
            if finger == "th":
                j2 = j3 = 0.0
                vel = int(np.clip(gain * 80 * j4 / t, 0, 127))
            else:
                j4 = 0.0
                vel = int(np.clip(gain * 60 * j3 / t, 0, 127))
            dur = 0.6 * t if vel > 0 else ""
            w.writerow([i, finger, key, j2, j3, j4, t, vel, dur, 0])
    return path


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    path = _synthetic(tmp_path_factory.mktemp("data") / "press.csv")
    contents, metrics = train(load_press_data(path), TrainSettings(epochs=150, patience=30, hidden=32, seed=1))
    model_path = tmp_path_factory.mktemp("model") / "press.pt"
    save(contents, model_path)
    return model_path, contents, metrics


def test_training_learns_the_delay_and_reports_metrics(trained):
    _, contents, metrics = trained
    assert {m.finger for m in metrics} == {"th", "ff"}
    for m in metrics:
        assert np.isfinite(m.test_nll) and m.duration_median_ms < 15.0  # delay = 0.6 · time_from_start


def test_model_file_round_trips_exactly(trained):
    path, contents, _ = trained
    model = PressModel.load(path, hand="builtin")
    again = PressModel(contents)
    for v in (10, 40, 90):
        assert model.press_params("ff", v) == again.press_params("ff", v)
    loaded = torch.load(path, weights_only=True)
    for k, t in contents["fingers"]["ff"]["mdn_state"].items():
        assert torch.equal(loaded["fingers"]["ff"]["mdn_state"][k], t)
    assert loaded["fingers"]["ff"]["y_norm"] == contents["fingers"]["ff"]["y_norm"]
    p = model.press_params(2, 50)
    assert p.finger == "ff" and p.j4 == 0.0 and 0.05 <= p.time_from_start
    assert model.press_delay("ff", p) == pytest.approx(0.6 * p.time_from_start, abs=0.03)
    lo, hi = model.velocity_range("ff")
    assert model.press_params("ff", 500).velocity == hi and model.press_params("ff", 500).clamped


def test_black_key_networks_are_trained_merged_and_used_for_black_keys(trained, tmp_path):
    path, white, _ = trained
    # The same presses play half as loud on C#4: a model of white keys would ask black
    # keys for half the speed they need.
    black_csv = _synthetic(tmp_path / "black.csv", n=600, seed=5, key=61, gain=0.5)
    black, metrics = train(load_press_data(black_csv), TrainSettings(epochs=150, patience=30, hidden=32, seed=1))
    assert set(black["black"]) == {"th", "ff"} and not black["fingers"] and all(m.black for m in metrics)
    both = PressModel(merged(white, black))
    assert both.trained_on("ff", True) and not PressModel(white).trained_on("ff", True)
    for k, t in white["fingers"]["ff"]["mdn_state"].items():  # the white networks kept as they were
        assert torch.equal(both.contents["fingers"]["ff"]["mdn_state"][k], t)
    assert both.press_params("ff", 40) == PressModel(white).press_params("ff", 40)
    w, b = both.press_params("ff", 40), both.press_params("ff", 40, black=True)
    assert b.black and not w.black
    assert 1.5 < (b.j3 / b.time_from_start) / (w.j3 / w.time_from_start) < 2.6  # twice the speed, for half the gain
    assert both.press_delay("ff", b) == pytest.approx(0.6 * b.time_from_start, abs=0.03)
    assert {(m["finger"], m["black"]) for m in both.contents["metrics"]} == {
        ("th", False),
        ("ff", False),
        ("th", True),
        ("ff", True),
    }
    # Merging needs data collected alike; the CLI refuses black keys without white ones.
    other = _synthetic(tmp_path / "deep.csv", key=61, settings=CollectSettings(black_depth=0.04))
    deep, _ = train(load_press_data(other), TrainSettings(epochs=5, hidden=8, seed=1))
    with pytest.raises(ConfigError, match="black_depth"):
        merged(white, deep)
    r = runner.invoke(app, ["train-mdn", str(other), "--out", str(tmp_path / "d.pt"), "--base", str(path)])
    assert r.exit_code == 2 and "black_depth" in r.output and "Traceback" not in r.output
    assert not (tmp_path / "d.pt").exists()
    r = runner.invoke(app, ["train-mdn", str(black_csv), "--out", str(tmp_path / "b.pt"), "--epochs", "5"])
    assert r.exit_code == 2 and "on black keys only" in r.output and "Traceback" not in r.output
    out = tmp_path / "both.pt"
    args = ["train-mdn", str(black_csv), "--out", str(out), "--base", str(path), "--epochs", "5", "--no-calibrate"]
    r = runner.invoke(app, args)
    assert r.exit_code == 0, r.output
    assert PressModel.load(out).trained_on("th", True)


def test_model_files_of_format_2_still_load(trained, tmp_path):
    _, contents, _ = trained
    save(dict(contents, format_version=2), tmp_path / "v2.pt")
    assert PressModel.load(tmp_path / "v2.pt").press_params("ff", 40) == PressModel(contents).press_params("ff", 40)
    save(dict(contents, format_version=1), tmp_path / "v1.pt")
    with pytest.raises(ConfigError, match="reads 2 and 3: retrain it"):
        PressModel.load(tmp_path / "v1.pt")


def test_foreign_tampered_and_code_carrying_files_are_refused(trained, tmp_path):
    path, contents, _ = trained
    with pytest.raises(ConfigError, match="trained for the 'builtin' hand"):
        PressModel.load(path, hand="menagerie")
    other = dict(contents, key_model={"dimensions": {}, "sensing": {}})
    save(other, tmp_path / "keys.pt")
    with pytest.raises(ConfigError, match="other dimensions or sensing"):
        PressModel.load(tmp_path / "keys.pt")
    raw = bytearray(path.read_bytes())
    raw[len(raw) // 2 : len(raw) // 2 + 64] = b"\x00" * 64
    (tmp_path / "broken.pt").write_bytes(bytes(raw))
    with pytest.raises(ConfigError, match="not a readable press model|damaged"):
        PressModel.load(tmp_path / "broken.pt")

    class Evil:
        def __reduce__(self):
            return (print, ("this must never run",))

    with open(tmp_path / "evil.pt", "wb") as fh:
        torch.save({"format": "pianohand-press-model", "x": Evil()}, fh)
    with pytest.raises(ConfigError, match="not a readable press model"):
        PressModel.load(tmp_path / "evil.pt")
    (tmp_path / "plain.pt").write_bytes(pickle.dumps([1, 2, 3]))
    with pytest.raises(ConfigError):
        PressModel.load(tmp_path / "plain.pt")


def test_bad_data_gives_one_clear_error(tmp_path):
    (tmp_path / "empty.csv").write_text("")
    with pytest.raises(ConfigError, match="is empty"):
        load_press_data(tmp_path / "empty.csv")
    (tmp_path / "cols.csv").write_text("attempt,finger,key\n0,ff,60\n")
    with pytest.raises(ConfigError, match="lacks the column"):
        load_press_data(tmp_path / "cols.csv")
    good = _synthetic(tmp_path / "good.csv", n=10).read_text().splitlines()
    good[-1] = good[-1].replace(good[-1].split(",")[6], "nan", 1)
    (tmp_path / "nan.csv").write_text("\n".join(good) + "\n")
    with pytest.raises(ConfigError, match="NaN"):
        load_press_data(tmp_path / "nan.csv")
    with pytest.raises(ConfigError, match="does not exist"):
        load_press_data(tmp_path / "missing.csv")
    _synthetic(tmp_path / "menagerie.csv", hand="menagerie", n=100)
    r = runner.invoke(app, ["train-mdn", str(tmp_path / "menagerie.csv"), "--out", str(tmp_path / "m.pt")])
    assert r.exit_code == 2 and "collected with the 'menagerie' hand" in r.output and "Traceback" not in r.output
    few = _synthetic(tmp_path / "few.csv", n=30)
    with pytest.raises(ConfigError, match="needs at least"):
        train(load_press_data(few))


def test_collection_resumes_to_the_same_rows(tmp_path):
    settings = CollectSettings(fingers=("ff", "th"), keys=(60,), seed=3, keyboard="53-72")
    straight, halves = tmp_path / "straight.csv", tmp_path / "halves.csv"
    list(collect(straight, settings, 6))
    list(collect(halves, settings, 3))
    with pytest.raises(ConfigError, match="--resume"):
        list(collect(halves, settings, 6))
    with pytest.raises(ConfigError, match="other settings"):
        list(collect(halves, CollectSettings(fingers=("ff",), keys=(60,), seed=4, keyboard="53-72"), 6, resume=True))
    list(collect(halves, settings, 6, resume=True))
    rows = lambda p: [r for r in p.read_text().splitlines() if not r.startswith("#")]  # noqa: E731
    assert rows(straight) == rows(halves) and len(rows(straight)) == 7
    data = load_press_data(straight)
    assert set(data.finger) <= {"ff", "th"} and np.all(data.velocity >= 0)


@pytest.mark.parametrize("hand", ["builtin", "menagerie"])
def test_the_shipped_default_models_load_and_answer(hand):
    model = PressModel.default(hand)
    assert set(model.fingers) == {"th", "ff", "mf", "rf", "lf"}
    for f in model.fingers:
        assert model.trained_on(f, black=True)
        lo, hi = model.velocity_range(f)
        assert 1 <= lo < 20 and 60 < hi <= 127
        p = model.press_params(f, (lo + hi) / 2)
        assert 0.05 <= p.time_from_start <= 2.0 and not p.clamped
        assert 0.0 < model.press_delay(f, p) < 2.0
    other = "menagerie" if hand == "builtin" else "builtin"
    with pytest.raises(ConfigError, match=f"trained for the '{hand}' hand"):
        PressModel.load(default_model_path(hand), hand=other)


def test_a_hand_without_a_shipped_model_is_one_clear_error():
    with pytest.raises(ConfigError, match="does not exist"):
        PressModel.default("robot")


def test_a_calibrated_model_plays_the_press_that_played_closest(trained, calibration):
    _, contents, _ = trained
    cal = calibration
    model = PressModel({**contents, "calibration": cal})
    p = model.press_params("ff", 31)
    assert (p.press_delay, p.release_delay, p.expected_velocity) == (0.25, 0.08, 33)
    assert p == PressModel({**contents, "calibration": cal}).press_params("ff", 31)
    assert model.velocity_range("ff") == (18, 33) and model.press_params("ff", 60).clamped
    raw = model.press_params("ff", 31, calibrated=False)
    assert np.isnan(raw.press_delay) and raw.velocity == 31


def test_release_delays_interpolate_the_measured_holds():
    measured = ((0.03, 0.16), (0.15, 0.12), (0.6, 0.09))
    p = PressParams("ff", 0.1, 0.2, 0.0, 0.3, 40, False, release_delay=0.09, release_delays=measured)
    assert p.release_delay_after(0.6) == 0.09 and p.release_delay_after(5.0) == 0.09
    assert p.release_delay_after(0.0) == 0.16 and p.release_delay_after(0.09) == pytest.approx(0.14)
    assert PressParams("ff", 0.1, 0.2, 0.0, 0.3, 40, False, release_delay=0.09).release_delay_after(0.01) == 0.09


def test_a_black_key_is_pressed_more_slowly_for_the_same_velocity():
    """Black keys are shorter and pressed from their own pose: the shipped calibration
    measured them apart, and a press the white keys play at 40 plays louder on them."""
    model = PressModel.default()
    white, black = model.press_params("mf", 40), model.press_params("mf", 40, black=True)
    assert black.time_from_start > white.time_from_start + 0.02
    assert abs(black.expected_velocity - 40) <= 3 and abs(white.expected_velocity - 40) <= 3
    assert model.velocity_range("lf", black=True)[1] > model.velocity_range("lf")[1]


@pytest.mark.parametrize("black", [False, True])
def test_shipped_calibration_replays_in_simulation(black):
    """A calibrated press, simulated afresh from its press pose, plays what the model says,
    on white keys and on black ones."""
    model = PressModel.default()
    head = model.contents["data_header"]
    presser = Presser(
        build_scene(keyboard="60-84"), CollectSettings(keyboard="60-84", **{k: float(head[k]) for k in HOVER_FIELDS})
    )
    key = REFERENCE_KEYS[3][black] + 12  # an octave above the calibrated key: the press pose slides
    p = model.press_params("mf", 40, black=black)
    played, release, held_at = presser.press_cycle(
        PressAttempt(0, "mf", key, p.j2, p.j3, p.j4, p.time_from_start),
        model.calibration["hold"],
        model.calibration["lift"],
    )
    assert played.velocity == p.expected_velocity and abs(played.velocity - 40) <= 3
    assert played.duration_to_signal == pytest.approx(p.press_delay, abs=2e-3)
    assert release == pytest.approx(p.release_delay, abs=2e-3)
    assert np.allclose(held_at, p.hold, atol=1e-3)
    short = model.calibration["short_holds"][0]
    _, release, _ = presser.press_cycle(
        PressAttempt(0, "mf", key, p.j2, p.j3, p.j4, p.time_from_start), short, model.calibration["lift"]
    )
    assert release == pytest.approx(p.release_delay_after(short), abs=2e-3)


def test_calibrate_cli_measures_both_colours_and_writes_a_loadable_model(trained, tmp_path):
    model_path, contents, _ = trained
    out = tmp_path / "calibrated.pt"
    r = runner.invoke(app, ["calibrate", str(model_path), "--out", str(out), "--step", "60"])
    assert r.exit_code == 0, r.output
    cal = PressModel.load(out).calibration
    for code in ("ff", "th"):
        white, black = cal["fingers"][code], cal["black"][code]
        lo, hi = PressModel(contents).velocity_range(code, calibrated=False)
        assert white["input"] == black["input"] == sorted({*range(lo, hi + 1, 60), hi})
    assert "white" in r.output and "wrote" in r.output
    r = runner.invoke(app, ["calibrate", str(tmp_path / "none.pt")])
    assert r.exit_code == 2 and "none.pt does not exist" in r.output and "Traceback" not in r.output


def test_the_thumb_holds_a_black_key_with_the_firmer_push_its_calibration_found():
    model = PressModel.default()
    presser = Presser(build_scene(keyboard="53-72"), CollectSettings(**hover_settings(model.contents["data_header"])))
    p = model.press_params("th", 40, black=True)
    assert p.black and p.hold_push == HOLD_PUSHES[1] and model.press_params("ff", 40).hold_push == HOLD_PUSH
    attempt = PressAttempt(0, "th", 61, p.j2, p.j3, p.j4, p.time_from_start)
    first = presser.press(attempt)
    assert abs(first.velocity - 40) <= 3
    gentle, _, _ = presser.press_cycle(attempt, 0.6, 0.08, first, HOLD_PUSH)
    firm, release, _ = presser.press_cycle(attempt, 0.6, 0.08, first, HOLD_PUSHES[1])
    assert gentle.velocity == 0  # the key rose under the thumb while it was held
    assert firm.velocity == first.velocity and 0.0 < release < 0.1


def test_a_presser_given_a_pose_presses_from_it_for_every_attempt():
    """The same press from the finger's press pose given explicitly plays what it plays by
    default; from the pose raised 3 cm it does not reach the key."""
    model = PressModel.default()
    settings = CollectSettings(**hover_settings(model.contents["data_header"]))
    scene = build_scene(keyboard="53-72")
    own = Presser(scene, settings)
    p = model.press_params("rf", 60)
    attempt = PressAttempt(0, "rf", 65, p.j2, p.j3, p.j4, p.time_from_start)
    pose = own.poses.pose("rf", 65)
    given = Presser(scene, settings, pose=pose).press(attempt)
    assert given.velocity == own.press(attempt).velocity and abs(given.velocity - 60) <= 3
    z = own.ik.joint_names.index(scene.hand.mount_joints[2])
    raised = pose.copy()
    raised[z] += 0.03
    assert Presser(scene, settings, pose=raised).press(attempt).velocity == 0
