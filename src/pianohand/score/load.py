"""One entry for every kind of score file: MIDI, or a JSON list of PressGoals."""

from __future__ import annotations

from pathlib import Path

from pianohand.score.goals import load_press_goals
from pianohand.score.midi import load_midi
from pianohand.score.pig import read_fingering
from pianohand.score.score import Score


def load_score(
    path: str | Path,
    track: "int | str | None" = None,
    channel: int | None = None,
    transpose: int = 0,
    fingering: "str | Path | None" = None,
    tempo: float = 120.0,
) -> Score:
    """A score from a MIDI file or a JSON list of PressGoals (``.json``, played at
    ``tempo`` BPM), transposed by ``transpose`` semitones. Fingers come from
    ``fingering`` or, when it exists, a PIG-style file beside the MIDI (``song.txt`` or
    ``song_fingering.txt``)."""
    path = Path(path)
    if path.suffix.lower() == ".json":
        _, score = load_press_goals(path, tempo)
    else:
        score = load_midi(path, track=track, channel=channel)
        if fingering is None:
            for cand in (path.with_suffix(".txt"), path.with_name(path.stem + "_fingering.txt")):
                if cand.is_file():
                    fingering = cand
                    break
        if fingering is not None:
            score = read_fingering(fingering, score)
    if transpose:
        score = score.transposed(int(transpose))
    return score
