"""Which hand plays which note: as the score says, or a split computed for this robot.

In order of precedence: a note's ``hand`` as given (a PIG fingering file's sign or channel;
the tracks of a MIDI file, :func:`track_hands`), then :func:`split` for the rest — a dynamic
program over chords. A state is a chord cut at one pitch: the notes below go to the left
hand, the rest to the right. Costs:

* **reach** — a hand's notes (with those it still holds) spanning more than this hand
  reaches comfortably (the reach table's thumb-to-little-finger spans), or more than five;
* **travel** — each hand's centre moving from its last notes, in semitones, more when
  there is little time for it;
* **order** — the left hand's notes above the right hand's;
* **register** — a weak pull of each hand toward its side of middle C, which decides only
  where nothing else does (the first chords, a hand alone).

Notes still sounding from the chord before stay with the hand that plays them. Without
MuJoCo: it needs only pitches, times and the reach table.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, replace

import numpy as np

from pianohand.score.fingering import Spans
from pianohand.score.score import Note, Score

HANDS = ("left", "right")
RIGHT_WORDS = ("right", "rh", "r.h.", "treble", "upper", "melody")
LEFT_WORDS = ("left", "lh", "l.h.", "bass", "lower")

MIDDLE = 60  # middle C: the register's dividing line
REACH_COST = 0.5  # per semitone a hand's notes span beyond its comfortable reach
OVER_REACH_COST = 40.0  # per semitone beyond its widest reach
CROWD_COST = 100.0  # per note beyond five in one hand
TRAVEL_COST = 0.2  # per semitone a hand's centre moves
HURRY = 0.25  # s: travel costs more when the chords are closer than this
ORDER_COST = 3.0  # per semitone the left hand's highest note lies above the right hand's lowest
REGISTER_COST = 0.05  # per semitone a note lies on the other hand's side of MIDDLE
BALANCE_COST = 2.5  # per note one hand plays more than the other in a chord
APART = 5  # semitones the hands' nearest notes keep apart: nearer, their forearms (14 cm wide) meet
NEAR_COST = 1.0  # per semitone the hands' nearest notes lie nearer than APART
ONE_HAND_MISSES = 0.1  # share of chords one hand cannot hold above which auto plays two hands
THUMB_NEAR = 9  # semitones: nearer than this to the other hand, a hand plays its innermost note with the thumb


def track_hands(names: list[str], mean_pitches: list[float]) -> list[str | None]:
    """The hand of each of a file's tracks: named so (right/RH/treble…, left/LH/bass…), or —
    exactly two tracks, unnamed — the higher one the right; else None (to be split)."""
    out: list[str | None] = []
    for name in names:
        words = name.lower().replace("-", " ").replace("_", " ").split()
        right = any(w in RIGHT_WORDS for w in words)
        left = any(w in LEFT_WORDS for w in words)
        out.append("right" if right and not left else "left" if left and not right else None)
    if len(names) == 2 and None in out:
        if out[0] is None and out[1] is None:
            high = int(mean_pitches[1] > mean_pitches[0])
            out = ["right" if k == high else "left" for k in range(2)]
        else:
            known = out[0] if out[0] is not None else out[1]
            other = "left" if known == "right" else "right"
            out = [h if h is not None else other for h in out]
    return out


@dataclass(frozen=True)
class _Hand:
    """One hand along a path: its centre pitch after its last notes (None: it has not
    played yet) and the notes it holds, as (pitch, offset)."""

    centre: float | None = None
    holding: tuple[tuple[int, float], ...] = ()

    def at(self, onset: float) -> list[int]:
        """The pitches it still holds at ``onset``."""
        return [p for p, off in self.holding if off > onset + 1e-9]

    def then(self, notes: list[Note], onset: float) -> "_Hand":
        """The hand after playing ``notes`` at ``onset``."""
        held = tuple((p, off) for p, off in self.holding if off > onset + 1e-9)
        if not notes:
            return _Hand(self.centre, held)
        return _Hand(float(np.mean([n.pitch for n in notes])), held + tuple((n.pitch, n.offset) for n in notes))


def _part_cost(pitches: list[int], spans: Spans) -> float:
    """The reach and crowding cost of one hand holding ``pitches``."""
    if not pitches:
        return 0.0
    span = max(pitches) - min(pitches)
    comfortable, widest = spans.comfortable[(1, 5)], spans.widest[(1, 5)]
    cost = REACH_COST * max(0, span - comfortable) + OVER_REACH_COST * max(0, span - widest)
    return cost + CROWD_COST * max(0, len(set(pitches)) - 5)


def _choices(chord: tuple[Note, ...]) -> list[int]:
    """The cuts (notes below go left) that keep every given hand."""
    out = []
    for k in range(len(chord) + 1):
        if all(n.hand is None or n.hand == ("left" if i < k else "right") for i, n in enumerate(chord)):
            out.append(k)
    return out


def split(score: Score, spans: Spans | None = None) -> Score:
    """``score`` with a hand on every note: given hands kept, the others chosen by the
    dynamic program of the module doc (each state carries the centres and held notes of
    the cheapest path into it). A chord whose given hands no cut keeps (the hands crossed)
    keeps them as given."""
    if all(n.hand is not None for n in score.notes):
        return score
    spans = spans or Spans.default()
    chords = score.chords()
    # Per chord, per cut: (total cost, back pointer, left hand, right hand, cut).
    layers: list[list[tuple[float, int, _Hand, _Hand, int]]] = []
    start = [(0.0, -1, _Hand(), _Hand(), -1)]
    for j, chord in enumerate(chords):
        onset = chord[0].onset
        gap = onset - chords[j - 1][0].onset if j else 1.0
        layer = []
        for cut in _choices(chord) or [-1]:  # -1: the hands as given
            left, right = _parts(chord, cut)
            best = None
            for b, prev in enumerate(layers[-1] if layers else start):
                cost = prev[0] + _cost(left, right, prev[2], prev[3], onset, gap, spans)
                if best is None or cost < best[0] - 1e-12:
                    best = (cost, b, prev[2].then(left, onset), prev[3].then(right, onset), cut)
            layer.append(best)
        layers.append(layer)
    hands = _backtrack(layers, chords)
    notes = [replace(n, hand=h) for chord, hs in zip(chords, hands) for n, h in zip(chord, hs)]
    return replace(score, notes=tuple(notes))


def _parts(chord: tuple[Note, ...], cut: int) -> tuple[list[Note], list[Note]]:
    if cut < 0:
        return [n for n in chord if n.hand == "left"], [n for n in chord if n.hand != "left"]
    return list(chord[:cut]), list(chord[cut:])


def _cost(left: list[Note], right: list[Note], lh: _Hand, rh: _Hand, onset: float, gap: float, spans: Spans) -> float:
    """The cost of playing ``left`` and ``right`` at ``onset`` with the hands as ``lh`` and
    ``rh`` left them, ``gap`` s after the chord before."""
    lp, rp = [n.pitch for n in left], [n.pitch for n in right]
    held_left, held_right = lh.at(onset), rh.at(onset)
    cost = _part_cost(lp + held_left, spans) + _part_cost(rp + held_right, spans)
    hurry = 1.0 + max(0.0, HURRY - gap) / HURRY
    for notes, hand in ((lp, lh), (rp, rh)):
        if notes and hand.centre is not None:
            cost += TRAVEL_COST * hurry * abs(float(np.mean(notes)) - hand.centre)
    low_right = min(rp + held_right, default=None)
    high_left = max(lp + held_left, default=None)
    if low_right is not None and high_left is not None:
        cost += ORDER_COST * max(0, high_left - low_right) + NEAR_COST * max(0, APART - (low_right - high_left))
    cost += REGISTER_COST * (sum(max(0, p - MIDDLE) for p in lp) + sum(max(0, MIDDLE - p) for p in rp))
    return cost + BALANCE_COST * abs(len(lp) + len(held_left) - len(rp) - len(held_right))


def _backtrack(layers, chords) -> list[list[str]]:
    """Each chord's notes' hands along the cheapest path."""
    k = int(np.argmin([s[0] for s in layers[-1]]))
    picks = []
    for j in range(len(layers) - 1, -1, -1):
        picks.append(layers[j][k][4])
        k = layers[j][k][1]
    picks.reverse()
    out = []
    for chord, cut in zip(chords, picks):
        left, _ = _parts(chord, cut)
        ids = {id(n) for n in left}
        out.append(["left" if id(n) in ids else "right" for n in chord])
    return out


def agreement(split_score: Score, reference: Score) -> float:
    """The share of ``reference``'s notes (with hands) that ``split_score`` gives the same
    hand, matched by onset and pitch."""
    mine = {(round(n.onset, 6), n.pitch): n.hand for n in split_score.notes}
    given = [(round(n.onset, 6), n.pitch, n.hand) for n in reference.notes if n.hand is not None]
    if not given:
        return float("nan")
    return sum(mine.get((t, p)) == h for t, p, h in given) / len(given)


def _overlapping(notes: tuple[Note, ...]):
    """A function giving the notes of ``notes`` (sorted by onset) that sound in part of
    (t0, t1): a bisection over the onsets, so a piece's cost grows with its length."""
    onsets = [n.onset for n in notes]
    longest = max((n.duration for n in notes), default=0.0)

    def during(t0: float, t1: float) -> list[Note]:
        lo, hi = bisect.bisect_left(onsets, t0 - longest - 1e-9), bisect.bisect_left(onsets, t1 - 1e-9)
        return [m for m in notes[lo:hi] if m.offset > t0 + 1e-9]

    return during


def thumbs_inward(score: Score, near: int = THUMB_NEAR) -> Score:
    """``score`` (hands given) with the thumb on each hand's innermost note wherever the
    other hand sounds within ``near`` semitones of it and the score gives no finger: the
    two hands' other fingers, side by side, collide (their press poses, measured: the index
    fingers an octave minus a tone apart or nearer; the thumbs a semitone apart clear)."""
    during = _overlapping(score.notes)
    out = []
    for n in score.notes:
        if n.finger is not None or n.hand not in HANDS:
            out.append(n)
            continue
        now = during(n.onset, n.offset)
        mine = [m.pitch for m in now if m.hand == n.hand and abs(m.onset - n.onset) < 1e-6]
        other = [m.pitch for m in now if m.hand != n.hand]
        inner = n.pitch == (min(mine) if n.hand == "right" else max(mine))
        gap = (n.pitch - max(other, default=-99)) if n.hand == "right" else (min(other, default=999) - n.pitch)
        out.append(replace(n, finger=1) if inner and 0 <= gap <= near else n)
    return replace(score, notes=tuple(out))


def hands_needed(score: Score, spans: Spans | None = None) -> str:
    """Which hands ``--hands auto`` plays ``score`` with: "both" where the score gives notes
    to both hands, or one hand alone cannot hold more than ONE_HAND_MISSES of its chords
    (more than five notes sounding at once, or wider than its widest reach); else the one
    hand the score names, or the right hand (a melody, with a double stop here and there)."""
    given = {n.hand for n in score.notes}
    if {"left", "right"} <= given:
        return "both"
    if given == {"left"}:
        return "left"
    widest = (spans or Spans.default()).widest[(1, 5)]
    during = _overlapping(score.notes)
    chords = score.chords()
    misses = 0
    for chord in chords:
        onset = chord[0].onset
        sounding = [n.pitch for n in during(onset, onset + 1e-6)]
        misses += len(set(sounding)) > 5 or bool(sounding) and max(sounding) - min(sounding) > widest
    return "both" if misses > ONE_HAND_MISSES * len(chords) else "right"
