"""The field's own measures of a performance against its score, each computed as the field
computes it, on notes given as (onset, offset, pitch, velocity) in seconds.

- :func:`key_press_scores`: RoboPianist's key-press precision, recall and F1 — at every
  20 Hz control step the 88 keys that should be down against those that are, as binary
  vectors (scikit-learn's ``precision_recall_fscore_support`` with ``average="binary"``,
  ``zero_division=1``), averaged over the steps of the written piece.
- :func:`onset_offset_scores`: the transcription field's note F1 with offsets (as mir_eval
  computes it, :mod:`pianohand.matching`: onsets within 50 ms, offsets within 20 % of the
  note's length or 50 ms, whichever is more).
- :func:`lead_in`: the one constant shift allowed between a performance and the written
  times, so that "at the written timing" does not count the hand's way to its first key.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pianohand.matching import precision_recall_f1

STEP = 0.05  # s: RoboPianist's control step (20 Hz)
LOWEST_KEY, KEYS = 21, 88  # A0 and the 88 keys of the piano
OFFSET_RATIO = 0.2  # mir_eval's default: an offset within 20 % of the note's length...
OFFSET_MIN = 0.05  # ... or within 50 ms


@dataclass(frozen=True)
class NoteScores:
    """Precision, recall and F1 of one measure, each in [0, 1]."""

    precision: float
    recall: float
    f1: float


def shifted(notes, by: float) -> list[tuple[float, float, int, int]]:
    """``notes`` ``by`` seconds earlier."""
    return [(on - by, off - by, p, v) for on, off, p, v in notes]


def lead_in(pairs) -> float:
    """The constant lead-in of a performance from (written onset, planned onset) pairs: how
    much later than written the earliest written note is planned (0 for no pairs). It is
    the plan's, not what was played: a missed first note does not move it."""
    pairs = list(pairs)
    if not pairs:
        return 0.0
    written, planned = min(pairs)
    return float(planned - written)


def key_states(notes, steps: int, step: float = STEP) -> np.ndarray:
    """(steps, 88) booleans: which keys are down at each control step. A note holds its key
    down from the step its onset rounds to until the step its offset rounds to (at least
    one step); notes off the 88 keys or outside the steps are left out."""
    down = np.zeros((steps, KEYS), dtype=bool)
    for on, off, pitch, _ in notes:
        key = int(pitch) - LOWEST_KEY
        if not 0 <= key < KEYS:
            continue
        a = int(round(on / step))
        b = max(int(round(off / step)), a + 1)
        a, b = max(a, 0), min(b, steps)
        if a < b:
            down[a:b, key] = True
    return down


def step_scores(target: np.ndarray, actual: np.ndarray) -> NoteScores:
    """Per-step binary precision, recall and F1 of ``actual`` against ``target`` ((steps,
    keys) booleans), each 1 where its denominator is 0 (``zero_division=1``), averaged over
    the steps."""
    if not len(target):
        return NoteScores(1.0, 1.0, 1.0)
    tp = np.sum(target & actual, axis=1).astype(float)
    fp = np.sum(~target & actual, axis=1).astype(float)
    fn = np.sum(target & ~actual, axis=1).astype(float)
    precision = np.divide(tp, tp + fp, out=np.ones_like(tp), where=tp + fp > 0)
    recall = np.divide(tp, tp + fn, out=np.ones_like(tp), where=tp + fn > 0)
    f1 = np.divide(2 * tp, 2 * tp + fp + fn, out=np.ones_like(tp), where=2 * tp + fp + fn > 0)
    return NoteScores(float(precision.mean()), float(recall.mean()), float(f1.mean()))


def key_press_scores(written, played, step: float = STEP) -> NoteScores:
    """RoboPianist's key-press scores of ``played`` against ``written`` (both at the written
    timing: see :func:`lead_in`), over the control steps of the written piece, from 0 to
    its last offset."""
    end = max((off for _, off, _, _ in written), default=0.0)
    steps = max(int(np.ceil(end / step - 1e-9)), 1)
    return step_scores(key_states(written, steps, step), key_states(played, steps, step))


def note_arrays(notes) -> tuple[np.ndarray, np.ndarray]:
    """``notes`` as mir_eval takes them: (n, 2) intervals (each at least 1 ms long) and pitches in Hz."""
    intervals = np.array([[on, max(off, on + 1e-3)] for on, off, _, _ in notes], dtype=float).reshape(-1, 2)
    pitches = 440.0 * 2.0 ** ((np.array([p for _, _, p, _ in notes], dtype=float) - 69.0) / 12.0)
    return intervals, pitches


def onset_offset_scores(reference, estimate, onset_tolerance: float = 0.05) -> NoteScores:
    """mir_eval's note precision, recall and F1 with offsets (:mod:`pianohand.matching`,
    comparing only notes near one another): the same pitch, the onset
    within ``onset_tolerance`` s, the offset within OFFSET_RATIO of the reference note's
    length or OFFSET_MIN s, whichever is more."""
    if not reference or not estimate:
        same = float(not reference and not estimate)
        return NoteScores(same, same, same)
    ref_i, ref_p = note_arrays(reference)
    est_i, est_p = note_arrays(estimate)
    p, r, f = precision_recall_f1(
        ref_i, ref_p, est_i, est_p, onset_tolerance, offset_ratio=OFFSET_RATIO, offset_min_tolerance=OFFSET_MIN
    )
    return NoteScores(float(p), float(r), float(f))
