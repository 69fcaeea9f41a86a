"""The sustain pedal in a score: when it is down, and how long notes sound under it.

MIDI sends the pedal as controller 64: a value of 64 or more holds it down, less lets it up.
Under the pedal a released key keeps sounding until the pedal comes up, or until its key is
struck again, whichever is first (:func:`sustained`): that is what a MIDI synthesizer plays,
and what the evaluation compares.
"""

from __future__ import annotations

from bisect import bisect_right
from typing import Iterable, Sequence

SUSTAIN_CC = 64  # the sustain pedal's MIDI controller
DOWN = 64  # CC64 values from this up hold the pedal down

#: (down, up) times of the pedal, s, in order and apart.
Intervals = tuple[tuple[float, float], ...]


def pedal_intervals(changes: Iterable[tuple[float, int]], end: float) -> Intervals:
    """The pedal's (down, up) intervals from its CC64 changes (time, value), in time order
    (a pedal still down at ``end`` comes up there; one down for no time is dropped)."""
    out: list[tuple[float, float]] = []
    down: float | None = None
    for t, value in sorted(changes, key=lambda c: c[0]):
        if value >= DOWN and down is None:
            down = float(t)
        elif value < DOWN and down is not None:
            if t > down:
                out.append((down, float(t)))
            down = None
    if down is not None and end > down:
        out.append((down, float(end)))
    return tuple(out)


def sustained(notes: Sequence[tuple[float, float, int, int]], pedal: Intervals) -> list[tuple[float, float, int, int]]:
    """``notes`` (onset, offset, pitch, velocity) as they sound with ``pedal``: a note whose
    key is released while the pedal is down sounds until it comes up, or until the same
    key's next (later) onset if that is sooner; every other note as it is."""
    if not pedal:
        return list(notes)
    downs = [a for a, _ in pedal]
    onsets: dict[int, list[float]] = {}
    for on, _, pitch, _ in notes:
        onsets.setdefault(pitch, []).append(on)
    for times in onsets.values():
        times.sort()
    out = []
    for on, off, pitch, vel in notes:
        k = bisect_right(downs, off) - 1
        end = off
        if k >= 0 and off < pedal[k][1]:
            mine = onsets[pitch]
            j = bisect_right(mine, on)
            end = min(pedal[k][1], mine[j] if j < len(mine) else float("inf"))
        out.append((on, max(off, end), pitch, vel))
    return out
