"""MIDI note numbers, scientific pitch names (C4 = 60) and white/black classification."""

from __future__ import annotations

import numbers
import re

from pianohand.errors import ConfigError
from pianohand.values import is_integer

PITCH_CLASS_NAMES = ("C", "C#", "D", "D#", "E", "F", "F#", "G", "G#", "A", "A#", "B")
BLACK_PITCH_CLASSES = frozenset({1, 3, 6, 8, 10})
# Index of each white pitch class within the octave's seven white keys.
WHITE_INDEX = {0: 0, 2: 1, 4: 2, 5: 3, 7: 4, 9: 5, 11: 6}

_NAME_RE = re.compile(r"^\s*([A-Ga-g])([#♯b♭]?)(-?[0-9]{1,3})\s*$")
_NATURAL = {"C": 0, "D": 2, "E": 4, "F": 5, "G": 7, "A": 9, "B": 11}


def is_black(note: int) -> bool:
    """True when MIDI ``note`` is a black key."""
    return note % 12 in BLACK_PITCH_CLASSES


def note_name(note: int) -> str:
    """Scientific pitch name of MIDI ``note``, sharps for black keys (60 -> 'C4')."""
    if not 0 <= note <= 127:
        raise ConfigError(f"MIDI note {note} is outside 0..127")
    return f"{PITCH_CLASS_NAMES[note % 12]}{note // 12 - 1}"


def parse_note(value: int | str) -> int:
    """MIDI number from an int, a digit string or a pitch name ('C4', 'F#3', 'Bb2')."""
    if isinstance(value, bool) or not isinstance(value, (numbers.Integral, str)):
        raise ConfigError(f"cannot read note {value!r}: give a MIDI number (60) or a name like C4, F#3, Bb2")
    if isinstance(value, numbers.Integral):
        note = int(value)
    else:
        text = value.strip()
        if is_integer(text):
            note = int(text)
        else:
            match = _NAME_RE.match(text)
            if match is None:
                raise ConfigError(f"cannot read note {value!r}: give a MIDI number (60) or a name like C4, F#3, Bb2")
            letter, accidental, octave = match.groups()
            note = _NATURAL[letter.upper()] + 12 * (int(octave) + 1)
            note += {"#": 1, "♯": 1, "b": -1, "♭": -1}.get(accidental, 0)
    if not 0 <= note <= 127:
        raise ConfigError(f"note {value!r} is outside the MIDI range 0..127")
    return note


def white_ordinal(note: int) -> int:
    """Number of white keys strictly below white MIDI ``note`` counted from MIDI 0."""
    if is_black(note):
        raise ConfigError(f"{note_name(note)} is a black key")
    return 7 * (note // 12) + WHITE_INDEX[note % 12]
