"""PIG-style fingering files (the PIG dataset's text format): fingers for a score's notes."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

from pianohand.errors import ConfigError
from pianohand.fileio import read_input
from pianohand.keyboard.notes import parse_note
from pianohand.score.score import Score
from pianohand.values import is_integer

FIX = "give a PIG fingering file (id onset offset pitch onvel offvel channel finger per line)"
MATCH = 0.02  # s: a fingering line gives its finger to the note of its pitch this close to its onset


def _entry(parts: list[str], where: str) -> tuple[float, int, int, str]:
    """(onset, pitch, finger 1-5, hand) of one line's fields: the left hand where the finger
    is negative or the channel is 1."""
    if len(parts) < 8:
        raise ConfigError(
            f"{where}: a fingering line needs 8 fields (id onset offset pitch onvel offvel channel finger), "
            f"got {len(parts)}"
        )
    try:
        onset, pitch = float(parts[1]), parse_note(parts[3])
    except (ValueError, ConfigError) as exc:
        raise ConfigError(f"{where}: cannot read this fingering line ({exc})") from None
    first = parts[7].split("_")[0]
    if not math.isfinite(onset):
        raise ConfigError(f"{where}: the onset must be a finite number of seconds, got {parts[1]}")
    if not is_integer(first) or not 1 <= abs(int(first)) <= 5:
        raise ConfigError(f"{where}: finger must be 1-5 (negative for the left hand), got {parts[7][:20]}")
    left = int(first) < 0 or parts[6] == "1"
    return onset, pitch, abs(int(first)), "left" if left else "right"


def read_fingering(path: str | Path, score: Score) -> Score:
    """Fingers from a PIG-style text file (``id onset offset pitch onvel offvel channel
    finger`` per line; fingers 1-5, negative for the left hand, ``1_2`` finger changes take
    the first), matched to the score's notes by pitch and onset (within MATCH s); each
    matched note also gets its hand (left: a negative finger, or channel 1)."""
    path = Path(path)
    text = read_input(path, "fingering file", FIX).decode("utf-8", errors="replace")
    by_pitch: dict[int, list[tuple[float, int, str]]] = {}
    for k, line in enumerate(text.splitlines(), start=1):
        parts = line.split()
        if not parts or parts[0].startswith("//") or parts[0].startswith("#"):
            continue
        onset, pitch, finger, hand = _entry(parts, f"{path}:{k}")
        by_pitch.setdefault(pitch, []).append((onset, finger, hand))
    out = []
    for n in score.notes:
        match = next(((f, h) for t, f, h in by_pitch.get(n.pitch, ()) if abs(t - n.onset) <= MATCH), None)
        out.append(replace(n, finger=match[0], hand=match[1]) if match is not None else n)
    return replace(score, notes=tuple(out), info={**score.info, "fingering": str(path)})
