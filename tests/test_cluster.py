"""Collections on Ray: the same presses, rows and file as local workers for the same seed."""

import importlib.util

import pytest
from typer.testing import CliRunner

from pianohand.cli import app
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


@pytest.mark.skipif(HAS_RAY, reason="Ray is installed")
def test_collect_ray_without_the_extra_is_one_line(tmp_path):
    r = CliRunner().invoke(app, ["collect", str(tmp_path / "c.csv"), "--count", "4", "--ray"])
    assert r.exit_code == 2 and "pip install 'pianohand[ray]'" in r.output and "Traceback" not in r.output
