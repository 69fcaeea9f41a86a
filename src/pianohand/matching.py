"""Matching played notes to reference notes as ``mir_eval.transcription`` does, in memory
that grows with the notes.

``mir_eval.transcription.match_notes`` compares every reference note with every played one
(n × m distance matrices: 3.2 GB each for 20,000 notes). Only notes within the onset
tolerance of one another can match, so :func:`match_notes` looks at those pairs alone — the
played notes near each reference onset, found in onset order — tests them with mir_eval's
own arithmetic (onsets and offsets rounded to N_DECIMALS, pitches in cents, offsets within
a share of the reference note's length), builds mir_eval's graph in its order and finds the
same maximum matching with the same Hopcroft-Karp search (:func:`bipartite_match`, as
``mir_eval.util._bipartite_match``): the same pairs, and the same precision, recall and F1
(:func:`precision_recall_f1`).
"""

from __future__ import annotations

import numpy as np

N_DECIMALS = 4  # mir_eval.transcription's rounding of onset distances
PITCH_TOLERANCE = 50.0  # cents, mir_eval's default
_SLACK = 1e-3  # s beyond the tolerance searched: rounding to N_DECIMALS moves a distance by at most 5e-5 s


def candidate_pairs(ref_onsets: np.ndarray, est_onsets: np.ndarray, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """(reference index, played index) of every pair whose onsets lie within ``tolerance``
    plus a little slack of one another (a superset of those that match), by reference
    index, then played index."""
    order = np.argsort(est_onsets, kind="stable")
    onsets = est_onsets[order]
    lo = np.searchsorted(onsets, ref_onsets - tolerance - _SLACK, side="left")
    hi = np.searchsorted(onsets, ref_onsets + tolerance + _SLACK, side="right")
    counts = np.maximum(hi - lo, 0)
    ref = np.repeat(np.arange(ref_onsets.size), counts)
    starts = np.repeat(lo - np.concatenate([[0], np.cumsum(counts)[:-1]]), counts)
    est = order[starts + np.arange(ref.size)]
    keep = np.lexsort((est, ref))
    return ref[keep], est[keep]


def match_notes(
    ref_intervals: np.ndarray,
    ref_pitches: np.ndarray,
    est_intervals: np.ndarray,
    est_pitches: np.ndarray,
    onset_tolerance: float = 0.05,
    pitch_tolerance: float = PITCH_TOLERANCE,
    offset_ratio: float | None = None,
    offset_min_tolerance: float = 0.05,
) -> list[tuple[int, int]]:
    """``mir_eval.transcription.match_notes`` (``strict`` False): the maximum matching
    (reference index, played index), sorted, of notes whose onsets lie within
    ``onset_tolerance`` s and pitches (Hz) within ``pitch_tolerance`` cents, and — unless
    ``offset_ratio`` is None — offsets within ``offset_ratio`` of the reference note's
    length or ``offset_min_tolerance`` s, whichever is more."""
    ref_on, est_on = ref_intervals[:, 0], est_intervals[:, 0]
    ri, ei = candidate_pairs(ref_on, est_on, onset_tolerance)
    onset_hit = np.around(np.abs(ref_on[ri] - est_on[ei]), decimals=N_DECIMALS) <= onset_tolerance
    pitch_hit = np.abs(1200 * (np.log2(ref_pitches)[ri] - np.log2(est_pitches)[ei])) <= pitch_tolerance
    hit = onset_hit & pitch_hit
    if offset_ratio is not None:
        durations = np.abs(np.diff(ref_intervals, axis=-1)).flatten()
        tolerances = np.maximum(offset_ratio * durations, offset_min_tolerance)
        offsets = np.around(np.abs(ref_intervals[ri, 1] - est_intervals[ei, 1]), decimals=N_DECIMALS)
        hit &= offsets <= tolerances[ri]
    graph: dict[int, list[int]] = {}
    for r, e in zip(ri[hit].tolist(), ei[hit].tolist()):
        graph.setdefault(e, []).append(r)
    return sorted(bipartite_match(graph).items())


def precision_recall_f1(
    ref_intervals: np.ndarray,
    ref_pitches: np.ndarray,
    est_intervals: np.ndarray,
    est_pitches: np.ndarray,
    onset_tolerance: float = 0.05,
    offset_ratio: float | None = None,
    offset_min_tolerance: float = 0.05,
) -> tuple[float, float, float]:
    """Precision, recall and F1 of :func:`match_notes`, as
    ``mir_eval.transcription.precision_recall_f1_overlap`` gives them (its ``offset_ratio``
    and ``offset_min_tolerance``; pitches within 50 cents)."""
    if not ref_pitches.size or not est_pitches.size:
        return 0.0, 0.0, 0.0
    matching = match_notes(
        ref_intervals,
        ref_pitches,
        est_intervals,
        est_pitches,
        onset_tolerance,
        offset_ratio=offset_ratio,
        offset_min_tolerance=offset_min_tolerance,
    )
    precision = float(len(matching)) / len(est_pitches)
    recall = float(len(matching)) / len(ref_pitches)
    return precision, recall, f_measure(precision, recall)


def f_measure(precision: float, recall: float, beta: float = 1.0) -> float:
    """``mir_eval.util.f_measure``."""
    if precision == 0 and recall == 0:
        return 0.0
    return (1 + beta**2) * precision * recall / ((beta**2) * precision + recall)


def bipartite_match(graph: dict) -> dict:
    """A maximum matching of the bipartite ``graph`` (left vertex -> its right vertices):
    {right vertex: left vertex}. Hopcroft-Karp as ``mir_eval.util._bipartite_match`` runs it
    (after David Eppstein's, UC Irvine, 27 Apr 2002), step for step, so it finds the same."""
    matching = {}
    for u in graph:  # a greedy matching to start from
        for v in graph[u]:
            if v not in matching:
                matching[v] = u
                break
    while True:
        # The residual graph in layers: pred[u] is u's neighbour in the layer before (the
        # flag ``unmatched`` in the first layer), preds[v] v's; unmatched: the free
        # vertices of the last layer.
        preds: dict = {}
        unmatched: list = []
        pred = {u: unmatched for u in graph}
        for v in matching:
            del pred[matching[v]]
        layer = list(pred)
        while layer and not unmatched:
            new_layer: dict = {}
            for u in layer:
                for v in graph[u]:
                    if v not in preds:
                        new_layer.setdefault(v, []).append(u)
            layer = []
            for v in new_layer:
                preds[v] = new_layer[v]
                if v in matching:
                    layer.append(matching[v])
                    pred[matching[v]] = v
                else:
                    unmatched.append(v)
        if not unmatched:
            return matching
        for v in unmatched:
            _augment(v, matching, preds, pred, unmatched)


def _augment(v, matching: dict, preds: dict, pred: dict, unmatched: list) -> bool:
    """Search back through the layers from ``v`` for an alternating path; flip it if found."""
    if v in preds:
        layer = preds.pop(v)
        for u in layer:
            if u in pred:
                pu = pred.pop(u)
                if pu is unmatched or _augment(pu, matching, preds, pred, unmatched):
                    matching[v] = u
                    return True
    return False
