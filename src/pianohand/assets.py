"""Where the shipped files are: the bundled songs, the press models and the reach tables.

An installed package carries them inside it, in ``pianohand/_assets`` (the wheel maps the
repository's ``assets/`` there), read through ``importlib.resources``; a checkout (an
editable install) reads the repository's ``assets/`` itself.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

PACKAGED = "_assets"  # the folder inside the installed package


def assets() -> Path:
    """The folder of the shipped files: the package's own where it has one, else the checkout's."""
    packaged = files("pianohand") / PACKAGED
    if packaged.is_dir():
        return Path(str(packaged))
    return Path(__file__).resolve().parents[2] / "assets"


def asset(*parts: str) -> Path:
    """A shipped file, by its path under ``assets/`` (e.g. ``asset("songs", "trill.mid")``)."""
    return assets().joinpath(*parts)
