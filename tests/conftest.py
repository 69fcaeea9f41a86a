import os
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent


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
    from pianohand.scene import build_scene

    return build_scene()
