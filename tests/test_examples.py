"""The Python examples of the README and the docs run as written."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = ("README.md", "docs/api.md", "docs/kinematics.md")


def _blocks(page: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", (ROOT / page).read_text(), flags=re.S)


def test_the_pages_have_examples():
    assert [len(_blocks(p)) for p in PAGES] == [3, 2, 1]


@pytest.mark.parametrize("page", PAGES)
def test_a_pages_examples_run_in_order(page, tmp_path):
    """Each page's blocks one after another in a fresh interpreter (later blocks use earlier
    ones' names), from a folder holding the repository's assets, as a newcomer runs them."""
    (tmp_path / "assets").symlink_to(ROOT / "assets")
    code = "\n".join(_blocks(page))
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    if "save_midi(" in code:
        assert (tmp_path / "played.mid").read_bytes()[:4] == b"MThd"
