"""What the hand needs between chords, and when it plays them (pure numpy).

The written times are the constraints. Each requirement says ``t[b] - t[a] ≥ required``
for two chords: a chord's press needs the previous chord sounded and the hand moved and
settled; a note whose finger (or hand) a later chord needs must have sounded MIN_HOLD,
lifted and recovered before that chord's move. :func:`paced` plays every chord its written
interval after the one before unless a requirement needs more: the piece slows down only
there, by as much as that requirement needs. The thesis' uniform scaling (eq. 3.5-3.6) stays
as :func:`fastest_factor`: the one factor λ on every written interval that fits all of them.
Written durations are not requirements: a note is released early, and the report says so,
when a later chord needs its finger.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass

import numpy as np

from pianohand import values
from pianohand.keyboard.notes import note_name
from pianohand.motion.timing import whole_note_length
from pianohand.plan.durations import AFTER_HIT, MIN_HOLD, MIN_IOI, RISE_AFTER, SETTLE
from pianohand.plan.types import Adjustment, Chord, Requirements, TempoError
from pianohand.score.score import Note


@dataclass(frozen=True, eq=False)
class Pacing:
    """Chord times (from the first) and, per chord, the segment (an index into the
    requirements) that held it back beyond its written interval (-1: none did)."""

    times: np.ndarray
    cause: np.ndarray


@dataclass(frozen=True, eq=False)
class Timeline:
    """Written time to plan time: the chords written at ``onsets`` play at ``times``,
    linearly in between and at ``rate`` seconds per written second after the last; with
    ``durations`` False a note lasts ``rate`` times its written duration wherever it is."""

    onsets: np.ndarray
    times: np.ndarray
    rate: float
    durations: bool = True

    def at(self, t: "float | np.ndarray") -> np.ndarray:
        """Plan times of written times ``t``."""
        t = np.asarray(t, dtype=float)
        last = self.onsets[-1]
        inside = np.interp(t, self.onsets, self.times)
        return np.where(t > last, self.times[-1] + self.rate * (t - last), inside)

    def end(self, onset: float, plan_onset: float, duration: float) -> float:
        """The plan time a note written at ``onset`` for ``duration`` s ends (it sounds at ``plan_onset``)."""
        if not self.durations:
            return plan_onset + self.rate * duration
        return float(self.at(onset + duration)) + plan_onset - float(self.at(onset))

    @property
    def factor(self) -> float:
        """Played length / written length, first chord to last (``rate`` for one chord)."""
        span = float(self.onsets[-1] - self.onsets[0])
        return float(self.times[-1] - self.times[0]) / span if span > 1e-9 else self.rate


def tempo_mode(tempo: "str | float") -> tuple[str, float | None]:
    """("score" | "max" | "bpm", the BPM asked for or None) from ``"score"``, ``"max"`` or a number."""
    value = values.tempo(tempo)
    return (value, None) if isinstance(value, str) else ("bpm", value)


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
    required, written, pairs, freed = [], [], [], []
    for k in range(1, len(chords)):
        # Without a move the fingers press independently; onsets stay MIN_IOI apart. Fingers
        # that move while the hand stays do so while the chord before presses.
        if move[k] > 0 and chords[k].finger_move is not None:
            need = move[k] + chords[k].settle - chords[k - 1].settle + chord_delay[k] - chord_delay[k - 1]
        else:
            need = AFTER_HIT + move[k] + SETTLE + chord_delay[k] if move[k] > 0 else 0.0
        required.append(max(MIN_IOI, need))
        written.append(onset[k] - onset[k - 1])
        pairs.append((k - 1, k))
        freed.append(None)
    need_by = _needed_by(chords, notes, note_chord, move)
    for i, k in enumerate(need_by):
        if k is not None:
            # The finger comes to rest at its hover pose (settle) before it presses again.
            required.append(MIN_HOLD + freeing(chords[k], recovery[i]) + chords[k].settle + chord_delay[k])
            written.append(onset[k] - notes[i].onset)
            pairs.append((note_chord[i], k))
            freed.append(i)
    return Requirements(np.array(required), np.array(written), pairs, need_by, freed)


def freeing(chord: Chord, recovery: float) -> float:
    """Seconds from the lift start of a note whose finger (or hand) ``chord`` needs to the
    end of the move into ``chord``: the finger's ``recovery``, then the move — or, when the
    move rises over the keys (lifting the finger off its key itself), both at once, the move
    starting RISE_AFTER into the lift."""
    if chord.rises:
        return max(RISE_AFTER + chord.move_time, recovery)
    return recovery + chord.move_time


def _needed_by(chords: list[Chord], notes: list[Note], note_chord: list[int], move: np.ndarray) -> list[int | None]:
    """Per note, the first later chord it is not held through that needs its finger (to
    press, or to move while the hand stays) or moves the hand. A note is held through the
    chords right after its own, if any."""
    n = len(chords)
    next_move = [n] * (n + 1)
    for k in range(n - 1, 0, -1):
        next_move[k] = k if move[k] > 0 and chords[k].finger_move is None else next_move[k + 1]
    uses: dict[int, list[int]] = {}
    for k, c in enumerate(chords):
        for f in sorted(set(c.fingers) | set(c.finger_move or ())):  # pressed, or moved while the hand stays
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


def paced(onsets: np.ndarray, rate: float, required: np.ndarray, pairs: list[tuple[int, int]]) -> Pacing:
    """Chord times (from the first): each chord ``rate`` times its written interval after
    the one before, later only where a requirement ``t[b] - t[a] ≥ required`` needs it
    (pairs run forward: a < b); what a chord is held back delays every chord after it.
    With ``rate`` 0, every chord as soon as the hand can."""
    n = len(onsets)
    t = rate * (np.asarray(onsets, dtype=float) - float(onsets[0]))
    cause = np.full(n, -1)
    into: dict[int, list[tuple[int, float, int]]] = {}
    for j, ((a, b), r) in enumerate(zip(pairs, required)):
        into.setdefault(b, []).append((a, float(r), j))
    delay = 0.0
    for b in range(1, n):
        t[b] += delay
        for a, r, j in into.get(b, ()):
            if t[a] + r > t[b] + 1e-9:
                delay += t[a] + r - t[b]
                t[b], cause[b] = t[a] + r, j
    return Pacing(t, cause)


def slowdowns(
    chords: list[Chord], notes: list[Note], needs: Requirements, pacing: Pacing, rate: float, leaders: dict[int, str]
) -> list[Adjustment]:
    """Each chord the hand plays later than its written interval after the one before, by
    how much and why (``leaders``: the joint leading each chord's move), for the report."""
    out = []
    for b in np.flatnonzero(pacing.cause >= 0):
        b, j = int(b), int(pacing.cause[b])
        late = pacing.times[b] - pacing.times[b - 1] - rate * (chords[b].onset - chords[b - 1].onset)
        if late < 1e-6:
            continue
        move = chords[b].move_time
        moving = f"the hand's move into it takes {move * 1e3:.0f} ms ({leaders.get(b, 'its joints at their limits')})"
        i = needs.notes[j]
        if i is not None:
            why = f"finger {notes[i].finger} must first lift from {note_name(notes[i].pitch)} and come to rest"
            why += f", and {moving}" if move > 0 else ""
        elif move > 0:
            why = moving
        else:
            why = f"onsets stay at least {MIN_IOI * 1e3:.0f} ms apart"
        names = " ".join(note_name(n.pitch) for n in chords[b].notes)
        out.append(
            Adjustment("slowed", b, f"{names} at {chords[b].onset:.2f} s played {late * 1e3:.1f} ms late: {why}")
        )
    return out


def earliest(n_chords: int, required: np.ndarray, pairs: list[tuple[int, int]]) -> np.ndarray:
    """Chord times (from the first) when each chord is played as soon as every requirement
    ``t[b] - t[a] ≥ required`` allows (pairs run forward: a < b)."""
    return paced(np.zeros(n_chords), 0.0, required, pairs).times
