"""One straight press simulated from a settled press-ready position: what it sounded.

:func:`run_press` plays one :class:`~pianohand.press.straight.Stroke` of one finger from a
:class:`~pianohand.press.settled.Ready` position (a phrase of one strike: only that finger's
servos move) and reads the keyboard's MIDI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pianohand.ik.solver import HandIK
from pianohand.press.phrase import Strike, reference
from pianohand.press.settled import Ready, perform
from pianohand.press.straight import PressPath, Stroke, timing
from pianohand.scene import Scene


@dataclass(frozen=True)
class Trial:
    """What one press sounded: its key's first ``velocity`` (0: silent), the ``delay`` (s)
    from the stroke's start to that note-on (NaN: silent), the ``others`` it sounded
    ((note, velocity), in order), whether the key stayed down until the lift (``held``) and
    was ``released`` after it."""

    note: int
    velocity: int
    delay: float
    others: tuple[tuple[int, int], ...]
    held: bool
    released: bool

    @property
    def clean(self) -> bool:
        """Sounded its key and no other, held it until the lift and let it go."""
        return self.velocity > 0 and not self.others and self.held and self.released


def run_press(scene: Scene, ik: HandIK, ready: Ready, path: PressPath, stroke: Stroke) -> Trial:
    """``stroke`` of ``path``'s finger from ``ready``, simulated: what the keyboard sounded."""
    events = perform(scene, ready, *reference(ready, ik, {path.finger: path}, [Strike(path.finger, 0.0, stroke)]))
    ons = [e for e in events if e.on and e.note == path.note]
    lift = timing(path, stroke).edges[3]
    offs = [e.time for e in events if not e.on and e.note == path.note]
    held = bool(ons) and not any(t < lift for t in offs)
    released = bool(ons) and any(t >= lift for t in offs)
    return Trial(
        path.note,
        int(ons[0].velocity) if ons else 0,
        float(ons[0].time) if ons else math.nan,
        tuple((e.note, int(e.velocity)) for e in events if e.on and e.note != path.note),
        held,
        released,
    )
