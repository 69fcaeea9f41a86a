"""Fingering: which finger plays each note, by dynamic programming over chords (Viterbi).

A state is an assignment of fingers to one chord's notes, rising with pitch (a right hand
never crosses inside a chord). Costs come from this hand's kinematics:

* **spread** — fingers of a chord away from their reference spacing (thumb to little
  finger over C-G) must spread or squeeze, which costs;
* **spans** — two fingers of one chord must stand no wider apart than the reach analysis
  found them to reach (``pianohand reach``); beyond their comfortable span costs extra;
* **hand travel** — a finger presses a key from its reference pose slid along the
  keyboard, so finger *f* on key *k* puts the hand at ``x(k) − x(ref_f)`` (white-key
  widths); moving the hand between chords costs its distance, more when there is little
  time for it;
* **no finger over the thumb** between consecutive chords (the thumb passing under a
  finger, as in a scale, costs a little);
* **thumb off black keys** where possible;
* **chords without the thumb** where possible — the thumb reaches a chord's key only from
  a pose far from the one its presses were learned in;
* **repeated finger** on a different key soon after: it must lift, move and press again.

Notes whose finger the score gives keep it (states that contradict it are excluded).
Deterministic: ties break toward the lower state index. The left hand, the right one's
mirror image, is fingered as the right hand fingers the piece mirrored about D4
(:data:`~pianohand.hand.fingers.MIRROR`): its thumb the highest finger of a chord.
"""

from __future__ import annotations

import csv
import itertools
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from pianohand.assets import asset
from pianohand.errors import ConfigError
from pianohand.hand.fingers import MIRROR, REFERENCE_KEYS
from pianohand.keyboard.notes import is_black, note_name, white_ordinal
from pianohand.score.score import Note, Score, Skip

FINGERS = (1, 2, 3, 4, 5)

TRAVEL_COST = 1.0  # per white-key width of hand travel
MOVE_COST = 2.0  # per move of the hand at all: each needs a lift, a slide and a new press
HURRY_COST = 0.25  # per white-key width per second lacking below 1 s between chords
STRETCH_COST = 1.0  # per semitone beyond a pair's comfortable span
SPREAD_COST = 3.0  # per white-key width the chord's fingers stand away from their reference spacing
CROSSING_COST = 50.0  # a finger over the thumb
THUMB_UNDER_COST = 1.0  # the thumb under a finger (a hand shift, as in a scale)
THUMB_BLACK_COST = 3.0
THUMB_CHORD_COST = 8.0  # the thumb in a chord of two or more notes
REPEAT_COST = 1.5  # same finger, other key, within REPEAT_WINDOW
REPEAT_WINDOW = 0.5  # s


def key_x(note: int) -> float:
    """Position along the keyboard in white-key widths (C4 = 35; black keys halfway)."""
    if is_black(note):
        return white_ordinal(note - 1) + 0.5
    return float(white_ordinal(note))


@dataclass(frozen=True)
class Spans:
    """Widest interval (semitones) two fingers reach at once, and reach comfortably."""

    widest: dict  # (low finger, high finger) -> semitones
    comfortable: dict

    @classmethod
    def from_reach_csv(cls, path: str | Path) -> "Spans":
        """Read the ``pair`` rows of a ``pianohand reach`` table."""
        path = Path(path)
        if not path.is_file():
            raise ConfigError(f"reach table {path} does not exist: make one with `pianohand reach`")
        widest, comfortable = {}, {}
        with open(path, newline="") as fh:
            for row in csv.DictReader(fh):
                if row.get("kind") != "pair":
                    continue
                a, b = (int(x) for x in row["fingers"].split("-"))
                widest[(a, b)] = max(int(row["widest_white_semitones"]), int(row["widest_black_semitones"]))
                comfortable[(a, b)] = int(row["widest_comfortable_semitones"])
        missing = [p for p in itertools.combinations(FINGERS, 2) if p not in widest]
        if missing:
            raise ConfigError(f"reach table {path} lacks finger pair {missing[0][0]}-{missing[0][1]}: remake it")
        return cls(widest, comfortable)

    @classmethod
    def default(cls, hand: str = "builtin") -> "Spans":
        """The shipped reach table of ``hand`` (``assets/reach/<hand>.csv``); the built-in
        hand's for a hand without one."""
        folder = asset("reach")
        path = folder / f"{hand}.csv"
        return cls.from_reach_csv(path if path.is_file() else folder / "builtin.csv")


@dataclass(frozen=True)
class _States:
    """Every playable finger assignment of one chord, as arrays over the states."""

    fingers: list[tuple[int, ...]]
    cost: np.ndarray  # (S,) of the chord on its own
    position: np.ndarray  # (S,) hand position, white-key widths
    pitch: np.ndarray  # (S, 5) pitch under each finger, -1 where the finger is free

    def __len__(self) -> int:
        return len(self.fingers)


def _chord_states(chord: tuple[Note, ...], spans: Spans, allowed: tuple[int, ...] = FINGERS) -> _States:
    pitches = [n.pitch for n in chord]
    fingers, costs, positions, under = [], [], [], []
    for combo in itertools.combinations(allowed, len(chord)):
        if any(n.finger is not None and n.finger != f for n, f in zip(chord, combo)):
            continue
        cost, ok = 0.0, True
        for (i, a), (j, b) in itertools.combinations(enumerate(combo), 2):
            interval = pitches[j] - pitches[i]
            if interval > spans.widest[(a, b)]:
                ok = False
                break
            cost += STRETCH_COST * max(0, interval - spans.comfortable[(a, b)])
        if not ok:
            continue
        cost += sum(THUMB_BLACK_COST for p, f in zip(pitches, combo) if f == 1 and is_black(p))
        if len(combo) > 1:
            # Measured on this hand: the thumb reaches a chord's key only from a pose far
            # from the one its presses were learned in, and such chords often fail to sound.
            cost += THUMB_CHORD_COST * (combo[0] == 1)
        offsets = [key_x(p) - key_x(REFERENCE_KEYS[f][int(is_black(p))]) for p, f in zip(pitches, combo)]
        cost += SPREAD_COST * (max(offsets) - min(offsets))
        row = np.full(5, -1)
        row[np.array(combo) - 1] = pitches
        fingers.append(combo)
        costs.append(cost)
        positions.append(np.mean(offsets))
        under.append(row)
    return _States(fingers, np.array(costs), np.array(positions, dtype=float), np.array(under).reshape(-1, 5))


def mirrored(note: Note) -> Note:
    """``note`` mirrored about D4: how the right hand sees a left hand's note."""
    return replace(note, pitch=MIRROR - note.pitch)


def chord_fingerings(chord: tuple[Note, ...], spans: Spans | None = None, side: str = "right") -> list[tuple[int, ...]]:
    """Every finger assignment a hand can hold ``chord`` with (its notes by pitch; given
    fingers kept), cheapest first by the chord's own cost (spread, spans, thumb)."""
    ordered = tuple(sorted(chord, key=lambda n: n.pitch))
    if side == "left":
        # Mirrored, the chord's notes come in the opposite order: turn the fingers back.
        mine = chord_fingerings(tuple(mirrored(n) for n in ordered), spans)
        return [combo[::-1] for combo in mine]
    st = _chord_states(ordered, spans or Spans.default())
    return [st.fingers[i] for i in np.argsort(st.cost, kind="stable")]


def _transition_terms(a: _States, b: _States) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Sa, Sb) matrices between two chords' states: hand travel, the gap-independent
    costs (moving at all, crossings), and the number of fingers repeated on another key."""
    move = np.abs(b.position[None, :] - a.position[:, None])
    fixed = MOVE_COST * (move > 1e-9)
    big = 1 << 20
    # A finger below the key the thumb just played (over the thumb) is barred; the thumb
    # above a key a finger just played (under the fingers) costs a little.
    thumb_a = np.where(a.pitch[:, 0] >= 0, a.pitch[:, 0], -big)
    thumb_b = np.where(b.pitch[:, 0] >= 0, b.pitch[:, 0], -big)
    low_b = np.where(b.pitch[:, 1:] >= 0, b.pitch[:, 1:], big).min(axis=1)
    high_a = a.pitch[:, 1:].max(axis=1)
    fixed = fixed + CROSSING_COST * (low_b[None, :] < thumb_a[:, None])
    fixed = fixed + THUMB_UNDER_COST * ((high_a[:, None] >= 0) & (thumb_b[None, :] > high_a[:, None]))
    pa, pb = a.pitch[:, None, :], b.pitch[None, :, :]
    repeats = np.sum((pa >= 0) & (pb >= 0) & (pa != pb), axis=2)
    return move, fixed, repeats


def _transitions(terms: tuple[np.ndarray, np.ndarray, np.ndarray], gap: float) -> np.ndarray:
    move, fixed, repeats = terms
    cost = (TRAVEL_COST + HURRY_COST * max(0.0, 1.0 - gap) / max(gap, 0.05)) * move + fixed
    return cost + REPEAT_COST * repeats if gap < REPEAT_WINDOW else cost


def assign_fingers(
    score: Score, spans: Spans | None = None, fingers: "tuple[int, ...] | None" = None, side: str = "right"
) -> Score:
    """The score with a finger on every note (given ones kept), chosen among ``fingers``
    (default all five) for the notes without one, for the ``side`` hand. Notes no finger
    assignment can play (chords of more than five notes, spans beyond reach) are skipped
    with the reason."""
    if side == "left":
        done = assign_fingers(score.with_notes([mirrored(n) for n in score.notes]), spans, fingers)
        return replace(
            done,
            notes=tuple(mirrored(n) for n in done.notes),
            skipped=score.skipped + tuple(_mirrored_skip(k) for k in done.skipped[len(score.skipped) :]),
            refingered=tuple(mirrored(n) for n in done.refingered),
        )
    spans = spans or Spans.default()
    allowed = tuple(sorted(set(fingers or FINGERS) | {n.finger for n in score.notes if n.finger is not None}))
    cache: dict = {}

    def states_of(chord: tuple[Note, ...]) -> _States:
        sig = tuple((n.pitch, n.finger) for n in chord)
        if sig not in cache:
            cache[sig] = _chord_states(chord, spans, allowed)
        return cache[sig]

    chords, skipped, refingered = [], [], []
    for chord in score.chords():
        chord, dropped, anew = _playable(chord, states_of)
        skipped += dropped
        refingered += anew
        if chord:
            chords.append(chord)
    score = replace(score, refingered=score.refingered + tuple(refingered))
    if not chords:
        return score.with_notes([], skipped)
    terms: dict = {}
    states = [states_of(c) for c in chords]
    cost = states[0].cost.copy()
    back: list[np.ndarray] = []
    for k in range(1, len(chords)):
        pair = (id(states[k - 1]), id(states[k]))
        if pair not in terms:
            terms[pair] = _transition_terms(states[k - 1], states[k])
        total = cost[:, None] + _transitions(terms[pair], chords[k][0].onset - chords[k - 1][0].onset)
        arg = np.argmin(total, axis=0)
        back.append(arg)
        cost = total[arg, np.arange(len(states[k]))] + states[k].cost
    idx = int(np.argmin(cost))
    path = [idx]
    for arg in reversed(back):
        idx = int(arg[idx])
        path.append(idx)
    path.reverse()
    notes = [replace(n, finger=f) for chord, st, i in zip(chords, states, path) for n, f in zip(chord, st.fingers[i])]
    return score.with_notes(notes, skipped)


def _mirrored_skip(skip: Skip) -> Skip:
    """A skip of the mirrored score as the left hand's: its note, and the name in its reason."""
    note = mirrored(skip.note)
    return replace(skip, note=note, reason=skip.reason.replace(note_name(skip.note.pitch), note_name(note.pitch)))


def _playable(chord: tuple[Note, ...], states_of) -> tuple[tuple[Note, ...], list[Skip], list[Note]]:
    """The chord cut down until some finger assignment can play it, what was cut, and the
    notes (as given) whose given fingers cannot play it, so they are chosen anew."""
    skipped: list[Skip] = []
    anew: list[Note] = []
    notes = list(chord)
    if len(set(n.pitch for n in notes)) < len(notes):
        seen, keep = set(), []
        for n in notes:
            if n.pitch in seen:
                skipped.append(Skip(n, f"{note_name(n.pitch)} is already sounding in this chord", "duplicate"))
            else:
                seen.add(n.pitch)
                keep.append(n)
        notes = keep
    if len(notes) > len(FINGERS):
        # Keep the outer voices (bass and melody); drop inner notes.
        inner = notes[1:-1]
        drop = set(id(n) for n in inner[: len(notes) - len(FINGERS)])
        skipped += [
            Skip(n, f"chord of {len(chord)} notes: more notes than fingers", "more notes than fingers")
            for n in notes
            if id(n) in drop
        ]
        notes = [n for n in notes if id(n) not in drop]
    while notes and not len(states_of(tuple(notes))):
        if any(n.finger is not None for n in notes) and len(states_of(tuple(replace(n, finger=None) for n in notes))):
            anew += [n for n in notes if n.finger is not None]
            notes = [replace(n, finger=None) for n in notes]
            continue
        if len(notes) == 1:  # a single note always fits some finger unless its given finger is impossible
            break
        span = notes[-1].pitch - notes[0].pitch
        skipped.append(
            Skip(
                notes[1] if len(notes) > 2 else notes[0],
                f"chord spans {span} semitones: wider than this hand reaches",
                "span too wide",
            )
        )
        notes.remove(skipped[-1].note)
    return tuple(notes), skipped, anew
