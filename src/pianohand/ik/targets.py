"""Hover targets: where a fingertip waits above a key, ready to press (thesis §3.4, §3.8)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pianohand.errors import ConfigError
from pianohand.keyboard.layout import Keyboard
from pianohand.scene import KeyboardPose


@dataclass(frozen=True)
class HoverSpec:
    """Where fingertips hover over keys.

    ``height``: fingertip skin above the key's top surface (the thesis used 3 cm; ≤ 2 cm
    keeps presses short). ``white_depth`` / ``black_depth``: along the key from its front
    edge — white keys are targeted on their full-width front part, in front of the black
    keys. ``heading_tolerance``: how far (rad) the distal phalanx may turn away from the
    key's direction at no cost. ``thumb_height``: the thumb's own height (default
    ``height``) — its press joint has little travel left once it reaches a key.
    """

    height: float = 0.015
    white_depth: float = 0.03
    black_depth: float = 0.035
    heading_tolerance: float = math.radians(15.0)
    thumb_height: float | None = None

    def __post_init__(self) -> None:
        for name in ("height", "thumb_height"):
            h = getattr(self, name)
            if h is not None and not (0.0 <= h <= 0.05):
                raise ConfigError(f"hover {name} must be in [0, 0.05] m, got {h}")
        if not (0.005 <= self.white_depth <= 0.05):
            raise ConfigError(f"white_depth must be in [0.005, 0.05] m (the front part), got {self.white_depth}")
        if not (0.005 <= self.black_depth <= 0.09):
            raise ConfigError(f"black_depth must be in [0.005, 0.09] m, got {self.black_depth}")
        if not (0.0 <= self.heading_tolerance <= math.pi / 2):
            raise ConfigError("heading_tolerance must be in [0, pi/2] rad")


@dataclass(frozen=True)
class KeyTarget:
    """A fingertip-site target over one key, in the world."""

    note: int
    point: np.ndarray  # where the fingertip site should be
    along: np.ndarray  # unit vector along the key, away from the player (horizontal)
    across: np.ndarray  # unit vector along the keyboard (horizontal)
    surface: np.ndarray  # the point on the key's top surface below the target


def key_target(
    keyboard: Keyboard,
    pose: KeyboardPose,
    note: int,
    tip_radius: float,
    spec: HoverSpec = HoverSpec(),
    height: float | None = None,
) -> KeyTarget:
    """The hover target of a fingertip (skin ``tip_radius`` around its site) over ``note``;
    ``height`` overrides the spec's (0 puts the skin on the key top)."""
    key = keyboard.key(note)
    depth = spec.black_depth if key.black else spec.white_depth
    h = spec.height if height is None else height
    surface_kb = np.array([key.site[0], key.site[1] + depth, key.site[2]])
    surface = pose.to_world(keyboard, surface_kb[None])[0]
    rot = pose.rotation()
    along, across = rot[:, 1].copy(), rot[:, 0].copy()
    point = surface + np.array([0.0, 0.0, h + tip_radius])
    return KeyTarget(key.note, point, along, across, surface)
