"""When each note's press starts, sounds, lifts and ends (pure numpy).

Each note sounds at the plan time of its written onset and ends at the plan time of its
written offset (:class:`~pianohand.plan.tempo.Timeline`: a note held through a passage the
hand slows down lasts longer). Its press starts its press delay before the onset; its
finger lifts the release delay before the offset, so that the note-off lands on it. A note
whose finger (or hand) a later chord needs is released in time for that chord's move: its
recovery (the lift, or the longest release delay measured when the key lingers) and the
chord's settle before the move.
"""

from __future__ import annotations

import math

import numpy as np

from pianohand.keyboard.notes import note_name
from pianohand.plan.durations import DEFAULT_RELEASE_DELAY, LEAD_IN, MIN_HOLD
from pianohand.plan.tempo import Timeline, chord_press_delays, freeing
from pianohand.plan.types import Adjustment, Build, Chord, PlannedNote
from pianohand.press.params import PressParams
from pianohand.press.profile import HOLD_EASE
from pianohand.score.score import Note, Score


def release_delays(params: list[PressParams]) -> np.ndarray:
    """Per press, its calibrated release delay (DEFAULT_RELEASE_DELAY without one)."""
    return np.array([p.release_delay if math.isfinite(p.release_delay) else DEFAULT_RELEASE_DELAY for p in params])


def recovery(params: list[PressParams], release_delays: np.ndarray, lift_time: float) -> np.ndarray:
    """Per note, seconds from the start of its lift until its finger is back at its hover
    pose and its key is up: the lift, or the longest release delay the calibration measured
    when the key lingers longer (the finger lags its lifting reference)."""
    longest = np.array([max((r for _, r in p.release_delays), default=rel) for p, rel in zip(params, release_delays)])
    lift = np.array([p.lift_time if math.isfinite(p.lift_time) else lift_time for p in params])
    return np.maximum(lift, np.maximum(release_delays, longest))


def release_delay(params: PressParams, long_hold: float, sounding: float) -> float:
    """The release delay of a note sounding ``sounding`` s: the hold (from the eased hold to
    the lift) depends on the release delay, which depends on the hold — a few fixed-point
    steps from the long hold's ``long_hold``."""
    r = long_hold
    for _ in range(3 if params.release_delays else 0):
        r = params.release_delay_after(max(sounding - HOLD_EASE - r, 0.0))
    return r


def schedule(built: Build, timeline: Timeline, lift_time: float, origin: float | None = None) -> list[PlannedNote]:
    """Every note of ``built`` at the plan times ``timeline`` gives its written times, after
    the lead-in: ``origin`` is the plan time of the timeline's zero (default: the lead-in
    before the earliest press)."""
    chords, notes, note_chord, params = built.chords, built.notes, built.note_chord, built.params
    delays, release_delays = built.press_delays, built.release_delays
    at = timeline.times
    if origin is None:
        origin = lead_in(built, timeline)
    chord_delay = chord_press_delays(note_chord, delays, len(chords))
    back = recovery(params, release_delays, lift_time)
    planned = []
    for i, n in enumerate(notes):
        onset = origin + float(timeline.at(n.onset))
        offset = written = timeline.end(n.onset, onset, n.duration)
        shortened = 0.0
        k = built.need_by[i]
        if k is not None:
            latest = (
                origin + at[k] - chord_delay[k] - chords[k].settle - freeing(chords[k], back[i]) + release_delays[i]
            )
            if offset > latest:
                shortened = offset - latest
                offset = latest
        # A note sounds at least MIN_HOLD, so its press has reached the key.
        offset = max(offset, onset + MIN_HOLD)
        lift = offset - release_delay(params[i], release_delays[i], offset - onset)
        if k is not None:  # a longer release starts the lift sooner, never later than the next chord allows
            lift = min(lift, latest - release_delays[i])
        cut_by = why_cut(n, chords[k]) if shortened > 0 else ""
        planned.append(
            PlannedNote(n, onset, offset, onset - delays[i], lift, params[i], note_chord[i], shortened, written, cut_by)
        )
    return planned


def why_cut(note: Note, chord: Chord) -> str:
    """What of ``chord`` needs ``note``'s finger or hand before its written offset: the
    finger itself (striking the key again, or another), the finger moving over its key while
    the hand stays, or the hand's move."""
    when = f"at {chord.onset:.2f} s"
    again = [n for n in chord.notes if n.finger == note.finger]
    if again and again[0].pitch == note.pitch:
        return f"finger {note.finger} strikes {note_name(note.pitch)} again {when}"
    if again:
        return f"finger {note.finger} plays {note_name(again[0].pitch)} {when}"
    names = " ".join(note_name(n.pitch) for n in chord.notes)
    if chord.finger_move is not None and note.finger in chord.finger_move:
        return f"finger {note.finger} moves over its key for {names} {when}"
    return f"the hand moves to play {names} {when}"


def lead_in(built: Build, timeline: Timeline) -> float:
    """The plan time of ``timeline``'s zero that leaves LEAD_IN before ``built``'s earliest press."""
    return LEAD_IN + float(max(built.press_delays)) - float(np.min(timeline.times))


def early_releases(planned: list[PlannedNote]) -> list[Adjustment]:
    """The notes released before their written offset, by how much and why, for the report."""
    out = []
    for pn in planned:
        if pn.shortened <= 1e-4:
            continue
        written = pn.written_offset - pn.onset
        share = f" ({pn.shortened / written:.0%} of it)" if math.isfinite(written) and written > 0 else ""
        message = (
            f"{note_name(pn.note.pitch)} at {pn.note.onset:.2f} s released {pn.shortened * 1e3:.0f} ms early{share}: "
            f"{pn.cut_by or f'its finger {pn.note.finger} is needed'}"
        )
        out.append(Adjustment("early release", pn.chord, message, pn.note))
    return out


def refingered(score: Score, planned: list) -> list[Adjustment]:
    """An adjustment for each chord whose given fingers could not play it."""
    by_note = {(p.note.onset, p.note.pitch): p for p in planned}
    chords: dict[float, list] = {}
    for n in score.refingered:
        chords.setdefault(n.onset, []).append(n)
    out = []
    for onset, given in chords.items():
        now = [by_note.get((n.onset, n.pitch)) for n in given]
        names = ", ".join(note_name(n.pitch) for n in given)
        twice = len({n.finger for n in given}) < len(given)
        why = "a finger given twice" if twice else "beyond this hand's reach"
        fingers = ", ".join(str(p.note.finger) if p else "skipped" for p in now)
        chord = next((p.chord for p in now if p), -1)
        message = (
            f"{names} at {onset:.2f} s: the fingering's fingers {', '.join(str(n.finger) for n in given)} cannot "
            f"play it ({why}); fingered {fingers}"
        )
        out.append(Adjustment("refingered", chord, message, given[0]))
    return out
