"""How well a performance played its score: note and frame F1, onset, offset and velocity errors.

Notes are matched as ``mir_eval.transcription`` matches them (onsets within a tolerance,
same pitch, offsets ignored; :mod:`pianohand.matching`, comparing only notes near one
another) against the plan's notes: the score at the times the plan plays it. The headline
note F1 is against the score as written: every note of the input on the
keyboard counts, so a note the plan skipped is a miss (a note written twice at once, a
"duplicate", counts once; notes off the simulated keyboard are not the hand's). The F1
against the plan alone, and RoboPianist's frame-level key F1, are reported beside it.

Under the sustain pedal notes sound as MIDI sounds them (:func:`~pianohand.score.pedal.sustained`):
the plan's notes with the plan's pedal, the played ones with the pedal the keyboard sensed,
for offsets and the frame F1. The pedal's own changes are matched to the plan's
(:func:`pedal_scores`).
"""

from __future__ import annotations

from bisect import bisect_left
from collections import Counter
from dataclasses import asdict, dataclass, field

import numpy as np

from pianohand.matching import match_notes, precision_recall_f1
from pianohand.measures import NoteScores, key_press_scores, note_arrays, onset_offset_scores, shifted
from pianohand.plan import Plan
from pianohand.score.pedal import Intervals, sustained
from pianohand.sim import Recording

VELOCITY_BINS = ((1, 20), (21, 40), (41, 60), (61, 80), (81, 100), (101, 127))
FRAME_RATE = 100.0  # Hz, for the frame-level F1
UNCOUNTED = ("duplicate", "outside the keyboard")  # skipped notes that are not the score's notes for the hand


@dataclass
class Report:
    """Everything :func:`evaluate` measured; ``to_dict`` gives plain JSON-ready data."""

    notes_planned: int
    notes_played: int
    notes_written: int  # planned + skipped, without duplicates and notes off the keyboard
    note_f1_50ms: NoteScores  # against the score as written (a skipped note is a miss)
    note_f1_plan_50ms: NoteScores  # against the plan's notes only
    note_f1_10ms: NoteScores  # against the score as written
    #: The transcription field's note F1 with offsets (mir_eval: onset 50 ms, offset within
    #: 20 % or 50 ms) against the score as written, its notes held to their written offsets.
    note_f1_offsets: NoteScores
    #: Onset F1 (50 ms) at the written times, after one constant lead-in: what a listener
    #: holding the score hears (a slowed passage misses).
    note_f1_unwarped: NoteScores
    #: RoboPianist's key-press F1 (:func:`~pianohand.measures.key_press_scores`) at the
    #: written timing, after the lead-in.
    key_press_f1: NoteScores
    frame_f1: NoteScores  # 100 Hz (frame, key) F1 against the written notes, in the plan's time
    frame_f1_plan: NoteScores  # the same against the plan's notes (as shortened)
    onset_error_ms: dict  # median, p95, max of |played - planned| over matched notes
    offset_error_ms: dict  # |played - written| offsets (the sound's end under the pedal), plan time
    offset_error_plan_ms: dict  # |played - planned| offsets
    #: Played key-down time over the written duration (in plan time) of the matched notes:
    #: median, and the shares under 0.8 and 0.5.
    durations: dict
    lead_in_s: float  # the plan's constant shift from the written times (Plan.lead_in)
    velocity_mae: float
    velocity_mae_by_bin: dict
    written_tempo: float
    played_tempo: float
    tempo_factor: float
    fastest_tempo: float
    skipped: dict  # reason kind -> count
    skipped_notes: list
    adjustments: list
    planning_seconds: float
    simulation_seconds: float
    simulated_seconds: float
    matches: list = field(default_factory=list)  # (planned index, played index, onset error s, velocity error)
    #: Per hand that played ("right", "left": the plan's, each present even if all its notes were
    #: skipped): notes written and planned for it, the share of its written notes played
    #: (±50 ms), onset error and velocity MAE over its matched notes.
    by_hand: dict = field(default_factory=dict)
    #: When the two hands came into contact in the simulation (a fault; empty for one hand).
    hands_touched: list = field(default_factory=list)
    #: The sustain pedal: its changes planned and played, how many matched (±50 ms, same
    #: direction), and the timing error of those (:func:`pedal_scores`).
    pedal: dict = field(default_factory=dict)

    @property
    def realtime_factor(self) -> float:
        return self.simulated_seconds / self.simulation_seconds if self.simulation_seconds > 0 else float("nan")

    def to_dict(self) -> dict:
        d = asdict(self)
        d["realtime_factor"] = self.realtime_factor
        return d


def note_scores(reference, estimate, onset_tolerance: float) -> NoteScores:
    """mir_eval's onset-only note precision, recall and F1 (:func:`~pianohand.matching.precision_recall_f1`)."""
    ref_i, ref_p = note_arrays(reference)
    est_i, est_p = note_arrays(estimate)
    if not len(ref_i) and not len(est_i):
        return NoteScores(1.0, 1.0, 1.0)
    if not len(ref_i) or not len(est_i):
        return NoteScores(0.0, 0.0, 0.0)
    p, r, f = precision_recall_f1(ref_i, ref_p, est_i, est_p, onset_tolerance)
    return NoteScores(float(p), float(r), float(f))


def written_scores(plan_scores: NoteScores, planned: int, played: int, written: int) -> NoteScores:
    """``plan_scores`` (against ``planned`` notes, from ``played`` ones) against the ``written``
    notes of the score instead: the same matches, the notes not planned missed."""
    matched = plan_scores.recall * planned
    if not written:
        return NoteScores(float(not played), float(not played), float(not played))
    p = matched / played if played else 0.0
    r = matched / written
    return NoteScores(p, r, 0.0 if p + r == 0 else 2 * p * r / (p + r))


def _frame_runs(notes, rate: float) -> dict[int, list[tuple[int, int]]]:
    """Per pitch, the frames [a, b) its notes sound in, merged and sorted."""
    by_pitch: dict[int, list[tuple[int, int]]] = {}
    for on, off, pitch, _ in notes:
        a, b = int(round(on * rate)), int(round(off * rate))
        if b > a:
            by_pitch.setdefault(pitch, []).append((a, b))
    merged = {}
    for pitch, runs in by_pitch.items():
        out: list[list[int]] = []
        for a, b in sorted(runs):
            if out and a <= out[-1][1]:
                out[-1][1] = max(out[-1][1], b)
            else:
                out.append([a, b])
        merged[pitch] = [(a, b) for a, b in out]
    return merged


def _overlap(x: list[tuple[int, int]], y: list[tuple[int, int]]) -> int:
    """Frames two sorted, merged run lists share."""
    i = j = total = 0
    while i < len(x) and j < len(y):
        total += max(0, min(x[i][1], y[j][1]) - max(x[i][0], y[j][0]))
        if x[i][1] < y[j][1]:
            i += 1
        else:
            j += 1
    return total


def frame_scores(reference, estimate, rate: float = FRAME_RATE) -> NoteScores:
    """RoboPianist's measure: every (frame, key) counts, pressed or not, against the target
    (counted over runs of frames, so the cost grows with the notes, not the seconds)."""
    ref, est = _frame_runs(reference, rate), _frame_runs(estimate, rate)
    tp = sum(_overlap(runs, est.get(pitch, [])) for pitch, runs in ref.items())
    p = tp / max(sum(b - a for runs in est.values() for a, b in runs), 1)
    r = tp / max(sum(b - a for runs in ref.values() for a, b in runs), 1)
    return NoteScores(p, r, 0.0 if p + r == 0 else 2 * p * r / (p + r))


def _stats_ms(values) -> dict:
    a = np.abs(np.asarray(values, dtype=float)) * 1e3
    if not a.size:
        return {"median": float("nan"), "p95": float("nan"), "max": float("nan"), "n": 0}
    return {"median": float(np.median(a)), "p95": float(np.percentile(a, 95)), "max": float(a.max()), "n": int(a.size)}


def matched(reference, played, onset_tolerance: float = 0.05) -> list[tuple[int, int]]:
    """Pairs (index into ``reference``, index into ``played``), by reference index, of the
    notes (onset, offset, pitch, velocity) matched by pitch and onset within ``onset_tolerance`` s."""
    ref_i, ref_p = note_arrays(reference)
    est_i, est_p = note_arrays(played)
    if not (len(ref_i) and len(est_i)):
        return []
    return [(int(ri), int(ei)) for ri, ei in match_notes(ref_i, ref_p, est_i, est_p, onset_tolerance)]


def _changes(pedal: Intervals) -> list[tuple[float, bool]]:
    return [(t, down) for a, b in pedal for t, down in ((a, True), (b, False))]


def pedal_scores(planned: Intervals, played: Intervals, tolerance: float = 0.05) -> dict:
    """The pedal's changes planned and played (down and up each a change), those matched —
    the nearest played change of the same direction within ``tolerance`` s of a planned one,
    each used once — and their timing error (ms)."""
    want, got = _changes(planned), _changes(played)
    errors = []
    for down in (True, False):
        mine = [u for u, d in got if d == down]  # in time order, as the intervals are
        used = [False] * len(mine)
        for t in (t for t, d in want if d == down):
            free, j = [], bisect_left(mine, t - tolerance)
            while j < len(mine) and mine[j] <= t + tolerance and len(free) < 2:
                free += [j] if not used[j] else []
                j += 1
            if free:
                j = min(free, key=lambda j: abs(mine[j] - t))
                used[j] = True
                errors.append(mine[j] - t)
    return {"planned": len(want), "played": len(got), "matched": len(errors), "error_ms": _stats_ms(errors)}


def evaluate(plan: Plan, recording: Recording, onset_tolerance: float = 0.05) -> Report:
    """Compare what the keyboard emitted with what the score asks (notes as they sound under
    the pedal: see the module doc): headline figures against the notes as written, the
    plan's own beside them."""
    reference = sustained(plan.expected(), plan.pedal)
    written = sustained(plan.written(), plan.pedal)
    played = recording.sounding()
    matches = [
        (ri, ei, played[ei][0] - reference[ri][0], played[ei][3] - reference[ri][3])
        for ri, ei in matched(reference, played, onset_tolerance)
    ]
    vel_err = [abs(m[3]) for m in matches]
    kinds = Counter(s.kind for s in plan.skipped)
    count = len(reference) + sum(v for k, v in kinds.items() if k not in UNCOUNTED)
    at_tolerance = note_scores(reference, played, onset_tolerance)
    offsets = onset_offset_scores(written, played, onset_tolerance)
    return Report(
        notes_planned=len(reference),
        notes_played=len(played),
        notes_written=count,
        note_f1_50ms=written_scores(at_tolerance, len(reference), len(played), count),
        note_f1_plan_50ms=at_tolerance,
        note_f1_10ms=written_scores(note_scores(reference, played, 0.01), len(reference), len(played), count),
        note_f1_offsets=written_scores(offsets, len(reference), len(played), count),
        **_at_written_timing(plan, recording, onset_tolerance),
        frame_f1=frame_scores(written, played),
        frame_f1_plan=frame_scores(reference, played),
        onset_error_ms=_stats_ms([m[2] for m in matches]),
        offset_error_ms=_stats_ms([played[ei][1] - written[ri][1] for ri, ei, _, _ in matches]),
        offset_error_plan_ms=_stats_ms([played[ei][1] - reference[ri][1] for ri, ei, _, _ in matches]),
        durations=_durations(plan.written(), recording.notes_played(), matches),
        velocity_mae=float(np.mean(vel_err)) if vel_err else float("nan"),
        velocity_mae_by_bin=_by_bin(reference, matches),
        written_tempo=plan.written_tempo,
        played_tempo=plan.played_tempo,
        tempo_factor=plan.tempo_factor,
        fastest_tempo=plan.written_tempo / plan.fastest_factor,
        skipped=dict(kinds),
        skipped_notes=[{"onset": s.note.onset, "pitch": s.note.pitch, "reason": s.reason} for s in plan.skipped],
        adjustments=[str(a) for a in plan.adjustments],
        planning_seconds=plan.planning_seconds,
        simulation_seconds=float(recording.info.get("wall", 0.0)),
        simulated_seconds=recording.duration,
        matches=matches,
        by_hand=_by_hand(plan, matches),
        hands_touched=list(recording.info.get("hands_touched", [])),
        pedal=pedal_scores(plan.pedal, recording.pedal()) if plan.pedal or recording.controls else {},
    )


def _at_written_timing(plan: Plan, recording: Recording, onset_tolerance: float) -> dict:
    """The figures at the score's own times: the written notes (skipped ones too) against
    the keys played, moved back by the plan's lead-in."""
    notes = [p.note for p in plan.notes] + [k.note for k in plan.skipped if k.kind not in UNCOUNTED]
    score = [(n.onset, n.offset, n.pitch, n.velocity) for n in notes]
    lead, keys = plan.lead_in(), recording.notes_played()
    score_then = shifted(score, -lead)  # in the plan's time; both moved on together if any comes before 0 s
    early = min((n[0] for n in score_then + keys), default=0.0)
    return {
        "note_f1_unwarped": note_scores(
            shifted(score_then, min(early, 0.0)), shifted(keys, min(early, 0.0)), onset_tolerance
        ),
        "key_press_f1": key_press_scores(score, shifted(keys, lead)),
        "lead_in_s": lead,
    }


def _durations(written, keys, matches) -> dict:
    """Played key-down time over written duration of the matched notes (see Report.durations)."""
    ratios = np.array(
        [(keys[ei][1] - keys[ei][0]) / max(written[ri][1] - written[ri][0], 1e-9) for ri, ei, _, _ in matches]
    )
    if not ratios.size:
        return {"median_ratio": float("nan"), "under_0.8": float("nan"), "under_0.5": float("nan"), "n": 0}
    return {
        "median_ratio": float(np.median(ratios)),
        "under_0.8": float(np.mean(ratios < 0.8)),
        "under_0.5": float(np.mean(ratios < 0.5)),
        "n": int(ratios.size),
    }


def _by_bin(reference, matches) -> dict:
    out = {}
    for lo, hi in VELOCITY_BINS:
        sel = [abs(m[3]) for m in matches if lo <= reference[m[0]][3] <= hi]
        if sel:
            out[f"{lo}-{hi}"] = {"mae": float(np.mean(sel)), "n": len(sel)}
    return out


def _by_hand(plan: Plan, matches: list) -> dict:
    """The figures of each hand that played (see :attr:`Report.by_hand`), keyed by the hand
    that plays each note (:meth:`Plan.side_of`, not the score's label): every hand of the
    plan, one whose notes were all skipped too."""
    hand_of = [plan.side_of(p.note) for p in plan.notes]
    out = {}
    for side in plan.sides:
        mine = [m for m in matches if hand_of[m[0]] == side]
        planned = hand_of.count(side)
        written = planned + sum(1 for k in plan.skipped if plan.side_of(k.note) == side and k.kind not in UNCOUNTED)
        out[side] = {
            "written": written,
            "planned": planned,
            "recall_50ms": len(mine) / written if written else float("nan"),
            "onset_error_ms": _stats_ms([m[2] for m in mine]),
            "velocity_mae": float(np.mean([abs(m[3]) for m in mine])) if mine else float("nan"),
        }
    return out
