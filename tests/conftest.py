import os
from pathlib import Path

import pytest
import torch

from pianohand.scene import build_scene

HERE = Path(__file__).resolve().parent


def pytest_xdist_auto_num_workers(config) -> int:
    """``-n auto``: one worker more than the cores, at most 4. Many tests wait on the
    processes they start, and a third worker fills that time: on 2 cores the suite took
    354 s with 3 workers and 398 s with 2."""
    return min(4, (os.cpu_count() or 1) + 1)


def pytest_configure(config) -> None:
    """On an xdist worker, torch computes on one thread: the workers already fill the cores,
    and torch's threads spinning against each other's made MDN training 40x slower."""
    if os.environ.get("PYTEST_XDIST_WORKER"):
        torch.set_num_threads(1)


def menagerie_root() -> str | None:
    """MENAGERIE_ROOT if it holds the Shadow Hand, else the shared copy beside the repo."""
    env = os.environ.get("MENAGERIE_ROOT")
    for candidate in ([env] if env else []) + [str(HERE.parent.parent / "shared" / "menagerie")]:
        if candidate and (Path(candidate) / "shadow_hand" / "right_hand.xml").is_file():
            return str(Path(candidate).resolve())
    return None


@pytest.fixture(scope="session")
def menagerie() -> str:
    root = menagerie_root()
    if root is None:
        pytest.skip("Menagerie Shadow Hand not found (set MENAGERIE_ROOT)")
    return root


@pytest.fixture(scope="session")
def scene():
    return build_scene()


@pytest.fixture
def calibration() -> dict:
    """A calibration of four presses of the index finger: one silent, one that did not
    release, two usable."""
    return {
        "hold": 0.15,
        "lift": 0.08,
        "fingers": {
            "ff": {
                "input": [10, 20, 30, 40],
                "played": [0, 18, 33, 35],
                "delay": [float("nan"), 0.30, 0.25, 0.20],
                "release": [float("nan"), 0.09, 0.08, float("nan")],
            }
        },
    }
