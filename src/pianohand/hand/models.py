"""Hand models by name: the built-in Shadow Hand or the official Menagerie one."""

from __future__ import annotations

import os

import mujoco

from pianohand.errors import ConfigError
from pianohand.hand.menagerie import load_menagerie_hand
from pianohand.hand.shadow import build_shadow_hand, prefix_for
from pianohand.hand.table import add_fingertip_sites

HAND_MODELS = ("builtin", "menagerie")


def load_hand(
    model: str = "builtin", side: str = "right", menagerie_root: str | os.PathLike | None = None
) -> mujoco.MjSpec:
    """MjSpec of a hand model ('builtin' or 'menagerie') with its side's name prefix and fingertip sites."""
    key = str(model).strip().lower()
    if key == "builtin":
        spec = build_shadow_hand(side)
    elif key == "menagerie":
        spec = load_menagerie_hand(side, menagerie_root)
    else:
        raise ConfigError(f"unknown hand model {model!r}: choose one of {', '.join(HAND_MODELS)}")
    add_fingertip_sites(spec, prefix_for(side))
    return spec
