"""The finger table: piano numbers 1-5 and Shadow Hand codes th/ff/mf/rf/lf."""

from __future__ import annotations

from dataclasses import dataclass

from pianohand.errors import ConfigError
from pianohand.keyboard.notes import is_black


@dataclass(frozen=True)
class Finger:
    """One finger, independent of which hand or model carries it."""

    number: int  # piano fingering number, 1 = thumb
    code: str  # Shadow Hand code
    name: str

    @property
    def is_thumb(self) -> bool:
        return self.code == "th"

    def __str__(self) -> str:
        return self.code


FINGERS: tuple[Finger, ...] = (
    Finger(1, "th", "thumb"),
    Finger(2, "ff", "index"),
    Finger(3, "mf", "middle"),
    Finger(4, "rf", "ring"),
    Finger(5, "lf", "little"),
)
#: Per finger (by piano number), the (white, black) key it presses every key of that colour
#: from: its hover pose over the reference key, slid along the keyboard. The white keys are
#: the five-finger position C4-G4 of the thesis' experiments; the black keys lie beside them.
REFERENCE_KEYS: dict[int, tuple[int, int]] = {1: (60, 61), 2: (62, 61), 3: (64, 63), 4: (65, 66), 5: (67, 68)}


#: ``MIRROR - n`` is key ``n`` mirrored about D4: black keys onto black keys, C onto E, F onto B.
MIRROR = 124


def reference_keys(side: str = "right") -> dict[int, tuple[int, int]]:
    """Each finger's (white, black) reference key for a hand: the right hand's
    :data:`REFERENCE_KEYS`, or for the left hand (the right one's mirror image) their
    mirror images about D4 (thumb on E4, little finger on A3)."""
    if side not in ("right", "left"):
        raise ConfigError(f"unknown hand side {side!r}: use 'right' or 'left'")
    if side == "right":
        return REFERENCE_KEYS
    return {f: (MIRROR - w, MIRROR - b) for f, (w, b) in REFERENCE_KEYS.items()}


def reference_span(side: str = "right") -> tuple[int, int]:
    """The white keys that bound every reference key of a hand (C4-A4 for the right hand,
    G3-E4 for the left): a keyboard must reach them for the press poses to be solved."""
    keys = [k for pair in reference_keys(side).values() for k in pair]
    low, high = min(keys), max(keys)
    return low - is_black(low), high + is_black(high)


_LOOKUP: dict[str, Finger] = {}
for _f in FINGERS:
    for _alias in (str(_f.number), _f.code, _f.name, f"{_f.code}j"):
        _LOOKUP[_alias] = _f


def parse_finger(value: "int | str | Finger") -> Finger:
    """A finger from its piano number (1-5), code (th, ff, mf, rf, lf) or name (thumb ... little)."""
    if isinstance(value, Finger):
        return value
    key = str(value).strip().lower()
    if key in _LOOKUP:
        return _LOOKUP[key]
    raise ConfigError(
        f"unknown finger {value!r}: use a piano number 1-5 or th, ff, mf, rf, lf (thumb, index, middle, ring, little)"
    )


def parse_fingers(values: "str | list[int | str] | tuple") -> tuple[Finger, ...]:
    """Several fingers from a list or a comma-separated string ('2,3' or 'ff,mf'); 'all' for every finger."""
    if isinstance(values, str):
        if values.strip().lower() == "all":
            return FINGERS
        values = [v for v in values.split(",") if v.strip()]
    fingers = tuple(parse_finger(v) for v in values)
    if not fingers:
        raise ConfigError("no finger given: name at least one of 1-5 or th, ff, mf, rf, lf")
    return fingers
