"""The press-model file: its format, what it depends on besides the hand, and writing it."""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

import torch

from pianohand.fileio import atomic_open
from pianohand.keyboard.layout import KeyDimensions
from pianohand.keyboard.sensing import VelocitySensing
from pianohand.press.checksum import contents_digest

FORMAT = "pianohand-press-model"
# 2: the duration regressor predicts delay / time_from_start; 3: networks trained on black
# keys may sit beside the white ones (``black``). Both are read.
FORMAT_VERSION = 3
READS = (2, 3)


def key_model() -> dict:
    """What a press model depends on besides the hand: the keys' mechanics and sensing."""
    dims, sensing = asdict(KeyDimensions()), asdict(VelocitySensing())
    return {"dimensions": {k: float(v) for k, v in dims.items()}, "sensing": _plain(sensing)}


def _plain(obj):
    if isinstance(obj, dict):
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    return float(obj) if isinstance(obj, (int, float)) and not isinstance(obj, bool) else obj


def save(contents: dict, path: str | Path) -> None:
    """Write a model file atomically, with the digest of all its fields."""
    with atomic_open(path, "wb") as fh:
        torch.save({**contents, "contents_sha256": contents_digest(contents)}, fh)
