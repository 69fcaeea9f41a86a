"""The largest inputs pianohand accepts: one place for every limit (docs/reliability.md).

A limit keeps a mistake (a note held for years, a tempo of 10⁻⁶ BPM) from turning into
hours of simulation or gigabytes of memory; each error that enforces one names it.
"""

from __future__ import annotations

MAX_SECONDS = 7200.0  # longest performance, written or played (2 h: longer than almost any single piece)
MAX_NOTES = 100_000  # notes in one score (a MAESTRO performance holds ~5,900 on average)
MAX_FILE_BYTES = 64 * 2**20  # largest input file read whole (MIDI, JSON, fingering, CSV)
MAX_TICKS = 10_000_000  # the last event of a MIDI file (pretty_midi reads no further)
TEMPO_RANGE = (1.0, 1000.0)  # BPM a tempo may be set to
MAX_PRESS_SECONDS = 10.0  # the longest single press (time_from_start) a collection draws
MAX_WORKERS = 256  # worker processes of `collect` and `evaluate`
MAX_TIMEOUT = 7 * 24 * 3600.0  # the longest --timeout of one piece of `evaluate` (a week)


def length_text(seconds: float) -> str:
    """A length for a message: '2 h', '15.5 min', '3.2e+07 h'."""
    if seconds >= 3600:
        h = seconds / 3600
        return f"{h:.3g} h" if h < 1e4 else f"{h:.2g} h"
    if seconds >= 60:
        return f"{seconds / 60:.3g} min"
    return f"{seconds:.3g} s"
