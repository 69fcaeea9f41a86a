"""Fingering speed: notes per second of the Viterbi fingering on a random 10,000-note melody
(steps of -3..+3 semitones, sixteenths) and on the same count in three-note chords.

Usage: python scripts/bench_fingering.py [--notes 10000]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from pianohand.score import Note, Score, assign_fingers


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--notes", type=int, default=10_000)
    n = ap.parse_args().notes
    rng = np.random.default_rng(0)
    pitches = np.clip(60 + np.cumsum(rng.integers(-3, 4, n)), 40, 90)
    melody = Score(tuple(Note(i * 0.125, i * 0.125 + 0.1, int(p), 64) for i, p in enumerate(pitches)))
    roots = pitches[: n // 3]
    chords = Score(tuple(Note(i * 0.5, i * 0.5 + 0.4, int(r) + d, 64) for i, r in enumerate(roots) for d in (0, 4, 7)))
    for name, score in (("melody", melody), ("triads", chords)):
        assign_fingers(score)  # warm up (reach table read, numpy)
        t = time.perf_counter()
        out = assign_fingers(score)
        dt = time.perf_counter() - t
        print(f"{name}: {len(score)} notes in {dt:.3f} s = {len(score) / dt:,.0f} notes/s ({len(out.skipped)} skipped)")


if __name__ == "__main__":
    main()
