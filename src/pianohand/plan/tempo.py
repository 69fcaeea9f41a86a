"""What the hand needs between chords, and the tempo factor that gives it (pure numpy).

The score's onsets are scaled by one factor λ for the whole piece (thesis eq. 3.5-3.6: the
shortest whole note every segment fits into). Each requirement says ``λ · written ≥
required`` for a segment between two chords: a chord's press needs the previous chord
sounded and the hand moved and settled; a note whose finger (or hand) a later chord needs
must have sounded MIN_HOLD, lifted and recovered before that chord's move. Written
durations are not requirements: a note is released early, and the report says so, when a
later chord needs its finger.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np

from pianohand.errors import ConfigError
from pianohand.motion.timing import whole_note_length
from pianohand.plan.durations import AFTER_HIT, MIN_HOLD, MIN_IOI, SETTLE
from pianohand.plan.types import Chord, TempoError
from pianohand.score.score import Note


@dataclass(frozen=True, eq=False)
class Requirements:
    """``λ · written[j] ≥ required[j]`` for the segment from chord ``pairs[j][0]`` to chord
    ``pairs[j][1]``; per note, the first later chord that needs its finger or moves the
    hand (None: none does), before which it must be released."""

    required: np.ndarray
    written: np.ndarray
    pairs: list[tuple[int, int]]
    need_by: list[int | None]


def tempo_mode(tempo: "str | float") -> tuple[str, float | None]:
    """("score" | "max" | "bpm", the BPM asked for or None) from ``"score"``, ``"max"`` or a number."""
    if isinstance(tempo, str):
        t = tempo.strip().lower()
        if t in ("score", "max"):
            return t, None
        try:
            tempo = float(t)
        except ValueError:
            raise ConfigError(f"tempo must be 'score', 'max' or a number of BPM, got {tempo!r}") from None
    if not (tempo > 0 and math.isfinite(tempo)):
        raise ConfigError(f"tempo must be a positive number of BPM, got {tempo}")
    return "bpm", float(tempo)


def chord_press_delays(note_chord: list[int], delays: np.ndarray, n_chords: int) -> np.ndarray:
    """Per chord, the longest press delay among its notes: how early its first press starts."""
    chord_delay = np.zeros(n_chords)
    np.maximum.at(chord_delay, np.asarray(note_chord, dtype=int), delays)
    return chord_delay


def requirements(
    chords: list[Chord], notes: list[Note], note_chord: list[int], delays: np.ndarray, recovery: np.ndarray
) -> Requirements:
    """The segments the hand needs (see the module doc), from the chords' moves and the
    notes' press delays and recovery times."""
    chord_delay = chord_press_delays(note_chord, delays, len(chords))
    onset = np.array([c.onset for c in chords])
    move = np.array([c.move_time for c in chords])
    required, written, pairs = [], [], []
    for k in range(1, len(chords)):
        # Without a move the fingers press independently; onsets stay MIN_IOI apart.
        required.append(max(MIN_IOI, AFTER_HIT + move[k] + SETTLE + chord_delay[k] if move[k] > 0 else 0.0))
        written.append(onset[k] - onset[k - 1])
        pairs.append((k - 1, k))
    need_by = _needed_by(chords, notes, note_chord, move)
    for i, k in enumerate(need_by):
        if k is not None:
            # The finger comes to rest at its hover pose (SETTLE) before it presses again.
            required.append(MIN_HOLD + recovery[i] + move[k] + SETTLE + chord_delay[k])
            written.append(onset[k] - notes[i].onset)
            pairs.append((note_chord[i], k))
    return Requirements(np.array(required), np.array(written), pairs, need_by)


def _needed_by(chords: list[Chord], notes: list[Note], note_chord: list[int], move: np.ndarray) -> list[int | None]:
    """Per note, the first later chord it is not held through that needs its finger or
    moves the hand. A note is held through the chords right after its own, if any."""
    n = len(chords)
    next_move = [n] * (n + 1)
    for k in range(n - 1, 0, -1):
        next_move[k] = k if move[k] > 0 else next_move[k + 1]
    uses: dict[int, list[int]] = {}
    for k, c in enumerate(chords):
        for f in c.fingers:
            uses.setdefault(f, []).append(k)
    held = [set(c.held) for c in chords]
    out: list[int | None] = []
    for i, note in enumerate(notes):
        k = note_chord[i] + 1
        while k < n and i in held[k]:
            k += 1
        mine = uses.get(note.finger, [])
        j = bisect.bisect_left(mine, k)
        first = min(next_move[k] if k < n else n, mine[j] if j < len(mine) else n)
        out.append(first if first < n else None)
    return out


def fastest_factor(required: np.ndarray, written: np.ndarray) -> float:
    """The smallest λ the hand allows (thesis eq. 3.5: the shortest whole note every
    segment fits into, a segment's note value being its written length in seconds)."""
    ok = written > 1e-9
    fastest = whole_note_length(required[ok], 1.0 / written[ok]) if ok.any() else 0.0
    return max(float(fastest), 1e-3)


def tempo_factor(fastest: float, want: float | None, written_bpm: float, strict: bool) -> float:
    """λ: ``want`` (None: as fast as possible) unless the hand needs more (a TempoError
    when ``strict``)."""
    if want is None:
        return fastest
    if fastest > want * (1 + 1e-9):
        if strict:
            raise TempoError(
                f"too fast for the hand: it plays this at most at {written_bpm / fastest:.1f} BPM, "
                f"not {written_bpm / want:.1f} (drop --strict to slow down, or use --tempo max)"
            )
        return fastest
    return want


def earliest(n_chords: int, required: np.ndarray, pairs: list[tuple[int, int]]) -> np.ndarray:
    """Chord times (from the first) when each chord is played as soon as every requirement
    ``t[b] - t[a] ≥ required`` allows (pairs run forward: a < b)."""
    t = np.zeros(n_chords)
    into: dict[int, list[tuple[int, float]]] = {}
    for (a, b), r in zip(pairs, required):
        into.setdefault(b, []).append((a, float(r)))
    for b in range(1, n_chords):
        t[b] = max(t[a] + r for a, r in into[b])
    return t
