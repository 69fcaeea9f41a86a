"""Notes played from one hand position: strokes of its fingers, mount and wrist still.

Each finger's :class:`~pianohand.press.straight.PressPath` moves only its own joints, so the
reference of a phrase is the position plus, for each finger, its path at the depth its
strokes give it at each instant; a finger's strokes follow one another, each starting where
the one before left it. Onsets are met by starting each stroke its press delay early.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pianohand.errors import ConfigError
from pianohand.hand.fingers import Finger
from pianohand.ik.solver import HandIK
from pianohand.keyboard.sensing import NoteEvent
from pianohand.press.settled import RATE, REST, Ready, finger_rows, perform
from pianohand.press.straight import PressPath, Stroke, depth_profile, timing
from pianohand.scene import Scene


@dataclass(frozen=True)
class Strike:
    """One note of a phrase: ``finger`` starts ``stroke`` at ``start`` (s from the phrase's start)."""

    finger: Finger
    start: float
    stroke: Stroke


def depths(path: PressPath, strikes: list[Strike], times: np.ndarray) -> np.ndarray:
    """``path``'s finger's depth at ``times`` under its ``strikes`` (in start order), at its
    hover point before the first; each stroke starts at the depth the one before left."""
    out = np.zeros_like(times)
    start = 0.0
    for k, s in enumerate(strikes):
        if k and s.start < strikes[k - 1].start + timing(path, strikes[k - 1].stroke).edges[3]:
            raise ConfigError(
                f"finger {s.finger.number} strikes again at {s.start:.3f} s before its stroke from "
                f"{strikes[k - 1].start:.3f} s has begun to lift: give the note before a shorter hold"
            )
        on = times >= s.start
        out[on] = depth_profile(path, s.stroke, times[on] - s.start, start=start)
        start = s.stroke.rise_to
    return out


def reference(
    ready: Ready, ik: HandIK, paths: dict[Finger, PressPath], strikes: list[Strike]
) -> tuple[np.ndarray, np.ndarray]:
    """(times, controls) at RATE of ``strikes`` from ``ready``'s position: each finger's servos
    follow its path, every other servo holds."""
    missing = {s.finger for s in strikes} - set(paths)
    if missing:
        raise ConfigError(
            f"no press path for finger {min(f.number for f in missing)}: give one for every finger struck"
        )
    end = max((s.start + timing(paths[s.finger], s.stroke).duration for s in strikes), default=0.0)
    times = np.arange(0.0, end + REST + 0.5 / RATE, 1.0 / RATE)
    ctrl = np.tile(ready.hold, (times.size, 1))
    for f, path in paths.items():
        mine = sorted((s for s in strikes if s.finger == f), key=lambda s: s.start)
        if not mine:
            continue
        q = path.at(depths(path, mine, times))
        rows = finger_rows(ready, ik, f)
        ctrl[:, rows] += (q - ready.position.q) @ ready.A[rows].T
    return times, ctrl


def play_phrase(
    scene: Scene, ik: HandIK, ready: Ready, paths: dict[Finger, PressPath], strikes: list[Strike]
) -> list[NoteEvent]:
    """``strikes`` simulated from ``ready``: the keyboard's events, times from the phrase's start."""
    return perform(scene, ready, *reference(ready, ik, paths, strikes))
