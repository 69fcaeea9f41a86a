"""Collections on Ray: the same presses, rows and file as local workers for the same seed."""

import importlib.util
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from pianohand.cli import app
from pianohand.cluster import worker_env
from pianohand.press.collect import CollectSettings, collect

HAS_RAY = importlib.util.find_spec("ray") is not None
SETTINGS = CollectSettings(fingers=("ff", "th"), keys=(60, 62), seed=5, keyboard="53-72")


def _rows(path):
    return [r for r in path.read_text().splitlines() if not r.startswith("#")]


@pytest.mark.skipif(not HAS_RAY, reason="Ray is not installed (pip install '.[ray]')")
def test_collect_on_ray_writes_the_file_local_workers_write(tmp_path):
    local, on_ray = tmp_path / "local.csv", tmp_path / "ray.csv"
    assert sum(collect(local, SETTINGS, 8, workers=2, chunk=2)) == 8
    assert sum(collect(on_ray, SETTINGS, 8, workers=2, chunk=2, ray=True)) == 8
    assert _rows(on_ray) == _rows(local) and len(_rows(local)) == 9


def test_ray_workers_get_one_thread_and_the_drivers_hand_and_model_folders(monkeypatch):
    monkeypatch.setenv("MENAGERIE_ROOT", "/data/mujoco_menagerie")
    monkeypatch.delenv("PIANOHAND_MODELS", raising=False)
    env = worker_env()
    assert env["OMP_NUM_THREADS"] == env["MKL_NUM_THREADS"] == "1"
    assert env["MENAGERIE_ROOT"] == "/data/mujoco_menagerie" and "PIANOHAND_MODELS" not in env


@pytest.mark.skipif(HAS_RAY, reason="Ray is installed")
def test_collect_ray_without_the_extra_is_one_line(tmp_path):
    r = CliRunner().invoke(app, ["collect", str(tmp_path / "c.csv"), "--count", "4", "--ray"])
    assert r.exit_code == 2 and "pip install 'pianohand[ray]'" in r.output and "Traceback" not in r.output


def _interrupt_after_first_row(cmd: list[str], path: Path, rows_before: int, sig=signal.SIGINT) -> bytes:
    """Run the CLI ``cmd``, send it ``sig`` once ``path`` has more than ``rows_before`` lines; its stderr."""
    proc = subprocess.Popen(cmd, env={**os.environ, "COLUMNS": "200"}, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline and not (path.exists() and path.read_text().count("\n") > rows_before):
        time.sleep(0.2)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 2, err
    return err


@pytest.mark.parametrize(
    "where, sig", [("workers", signal.SIGINT), ("workers", signal.SIGTERM), ("ray", signal.SIGINT)]
)
def test_collect_interrupted_and_resumed_writes_the_file_of_one_run(tmp_path, where, sig):
    if where == "ray" and not HAS_RAY:
        pytest.skip("Ray is not installed (pip install '.[ray]')")
    # Ray runs every chunk of 32 at once on two CPUs: enough of them that some are left.
    count = 100 if where == "ray" else 40
    settings = CollectSettings(fingers=("ff", "th"), keys=(60,), seed=7, keyboard="53-72")
    straight = tmp_path / "straight.csv"
    list(collect(straight, settings, count))
    path = tmp_path / "cut.csv"
    cmd = [sys.executable, "-c", "from pianohand.cli import app; app()", "collect", str(path), "--count", str(count)]
    cmd += ["--workers", "2", "--seed", "7", "--fingers", "ff,th", "--keys", "C4", "--keyboard", "53-72"]
    cmd += ["--ray"] if where == "ray" else []
    header = len(settings.header()) + 1
    err = _interrupt_after_first_row(cmd, path, header, sig)
    assert b"--resume" in err
    assert header < path.read_text().count("\n") < header + count
    subprocess.run(cmd + ["--resume"], check=True, capture_output=True)
    assert _rows(path) == _rows(straight) and len(_rows(path)) == count + 1
