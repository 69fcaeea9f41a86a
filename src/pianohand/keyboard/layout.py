"""Keyboard geometry: presets, key dimensions and where every key lies in the keyboard frame.

The keyboard frame has its origin at the front edge of the lowest white key's slot, on the
white-key top surface; x runs along the keyboard toward higher notes, y from the front edge
toward the back (the hinges), z up. Lengths are metres, angles radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from pianohand.errors import ConfigError
from pianohand.keyboard.notes import is_black, note_name, parse_note, white_ordinal

#: Named key ranges (lowest, highest MIDI note).
PRESETS: dict[str, tuple[int, int]] = {
    "full": (21, 108),  # 88 keys, A0-C8
    "88": (21, 108),
    "pc-200": (36, 84),  # Roland PC-200 MK II, 49 keys, C2-C6 (the thesis' keyboard)
    "49": (36, 84),
    "61": (36, 96),
    "76": (28, 103),
}
DEFAULT_PRESET = "full"


@dataclass(frozen=True)
class KeyDimensions:
    """Sizes and mechanics of the keys; defaults follow a real acoustic piano.

    Forces are measured at a key's front edge: ``rest_force`` is what starts the key
    moving (gravity included), ``bottom_force`` what holds it at full travel.
    """

    white_pitch: float = 0.0235
    white_width: float = 0.0225
    white_length: float = 0.150
    white_height: float = 0.0225
    black_width: float = 0.011
    black_length: float = 0.095
    black_rise: float = 0.012  # black top above the white tops
    black_height: float = 0.020
    front_travel: float = 0.010  # white key front edge at its stop
    white_mass: float = 0.05
    black_mass: float = 0.025
    rest_force: float = 0.5
    bottom_force: float = 0.8
    damping: float = 0.002  # N·m·s/rad at a white key's hinge; black keys scale by length²
    armature: float = 1e-5

    def __post_init__(self) -> None:
        for name in (
            "white_pitch",
            "white_width",
            "white_length",
            "white_height",
            "black_width",
            "black_length",
            "black_height",
            "front_travel",
            "white_mass",
            "black_mass",
            "rest_force",
            "bottom_force",
        ):
            if not getattr(self, name) > 0:
                raise ConfigError(f"key dimension {name} must be positive, got {getattr(self, name)}")
        if self.white_width >= self.white_pitch:
            raise ConfigError("white_width must be smaller than white_pitch (keys need a gap)")
        if self.black_length >= self.white_length:
            raise ConfigError("black_length must be shorter than white_length")
        if self.front_travel >= self.white_length:
            raise ConfigError("front_travel must be smaller than white_length")
        if self.bottom_force < self.rest_force:
            raise ConfigError("bottom_force must be at least rest_force (the spring pushes back harder when pressed)")

    @property
    def gap(self) -> float:
        """Clearance between neighbouring keys."""
        return self.white_pitch - self.white_width

    @property
    def front_length(self) -> float:
        """Depth of a white key's full-width front part (in front of the black keys)."""
        return self.white_length - self.black_length

    @property
    def max_angle(self) -> float:
        """Hinge angle at the hard stop, the same for white and black keys."""
        return math.asin(self.front_travel / self.white_length)


@dataclass(frozen=True)
class Box:
    """An axis-aligned box in a key's body frame (hinge at the origin)."""

    center: tuple[float, float, float]
    half_size: tuple[float, float, float]


@dataclass(frozen=True)
class Key:
    """One key: its note, where it is in the keyboard frame and its collision boxes."""

    note: int
    name: str
    index: int  # 0 for the lowest key
    black: bool
    hinge: tuple[float, float, float]  # keyboard frame; the hinge axis is +x
    site: tuple[float, float, float]  # keyboard frame: front edge, centred, on the top surface
    length: float  # hinge to front edge
    boxes: tuple[Box, ...]
    mass: float
    max_angle: float  # hinge angle at the hard stop

    @property
    def front_travel(self) -> float:
        """Drop of the front edge at the hard stop."""
        return self.travel_at(0.0)

    def travel_at(self, depth: float) -> float:
        """Drop at the hard stop of the key's top ``depth`` m behind its front edge."""
        return (self.length - depth) * math.sin(self.max_angle)

    @property
    def center_x(self) -> float:
        """x of the key's centre line (its front part for white keys)."""
        return self.site[0]


@dataclass(frozen=True)
class Keyboard:
    """A contiguous range of piano keys from ``lowest`` to ``highest`` (MIDI numbers).

    Both ends must be white keys, as on every real keyboard.
    """

    lowest: int = PRESETS[DEFAULT_PRESET][0]
    highest: int = PRESETS[DEFAULT_PRESET][1]
    dims: KeyDimensions = field(default_factory=KeyDimensions)

    def __post_init__(self) -> None:
        for end in (self.lowest, self.highest):
            if not 0 <= end <= 127:
                raise ConfigError(f"key range end {end} is outside the MIDI range 0..127")
        if self.highest < self.lowest:
            raise ConfigError(
                f"empty or inverted key range {self.lowest}..{self.highest}: lowest must not exceed highest"
            )
        for end, word in ((self.lowest, "lowest"), (self.highest, "highest")):
            if is_black(end):
                raise ConfigError(
                    f"the {word} key {note_name(end)} ({end}) is black: a keyboard starts and ends on white keys"
                )

    @classmethod
    def preset(cls, name: str, dims: KeyDimensions | None = None) -> "Keyboard":
        """A named keyboard: 'full'/'88' (A0-C8), 'pc-200'/'49' (C2-C6), '61', '76'."""
        key = name.strip().lower()
        if key not in PRESETS:
            raise ConfigError(
                f"unknown keyboard preset {name!r}: choose one of {', '.join(sorted(PRESETS))} or give a range like 36-84"
            )
        lo, hi = PRESETS[key]
        return cls(lo, hi, dims or KeyDimensions())

    @classmethod
    def parse(cls, text: str, dims: KeyDimensions | None = None) -> "Keyboard":
        """A keyboard from a preset name or a range 'LOW-HIGH' / 'LOW..HIGH' (numbers or names)."""
        stripped = text.strip()
        if stripped.lower() in PRESETS:
            return cls.preset(stripped, dims)
        for sep in ("..", ":", "-"):
            lo, found, hi = stripped.partition(sep)
            if found and lo.strip() and hi.strip():
                return cls(parse_note(lo), parse_note(hi), dims or KeyDimensions())
        return cls.preset(stripped, dims)

    # ------------------------------------------------------------------ keys
    @cached_property
    def keys(self) -> tuple[Key, ...]:
        """Every key from lowest to highest."""
        return tuple(self._make_key(n, n - self.lowest) for n in range(self.lowest, self.highest + 1))

    @cached_property
    def _by_note(self) -> dict[int, Key]:
        return {k.note: k for k in self.keys}

    def key(self, note: int | str) -> Key:
        """The key of a MIDI note or note name; a clear error when it is not on this keyboard."""
        n = parse_note(note)
        if n not in self._by_note:
            raise ConfigError(f"{note_name(n)} ({n}) is not on this keyboard ({self.describe()})")
        return self._by_note[n]

    def __contains__(self, note: object) -> bool:
        return isinstance(note, int) and self.lowest <= note <= self.highest

    @property
    def notes(self) -> range:
        return range(self.lowest, self.highest + 1)

    @property
    def n_keys(self) -> int:
        return self.highest - self.lowest + 1

    @property
    def n_white(self) -> int:
        return sum(1 for n in self.notes if not is_black(n))

    @property
    def width(self) -> float:
        """Length of the key bed along x."""
        return self.n_white * self.dims.white_pitch

    def describe(self) -> str:
        return (
            f"{note_name(self.lowest)}-{note_name(self.highest)}, MIDI {self.lowest}-{self.highest}, {self.n_keys} keys"
        )

    def site_positions(self) -> np.ndarray:
        """(n_keys, 3) key sites in the keyboard frame."""
        return np.array([k.site for k in self.keys])

    # ------------------------------------------------------------- geometry
    def _slot_left(self, white_note: int) -> float:
        return (white_ordinal(white_note) - white_ordinal(self.lowest)) * self.dims.white_pitch

    def _black_center(self, note: int) -> float:
        """Black keys sit on a grid of twelve equal slots per octave (a real keyboard's back)."""
        d = self.dims
        octave_left = self._slot_left(12 * (note // 12))
        return octave_left + (note % 12 + 0.5) * 7 * d.white_pitch / 12

    def _make_key(self, note: int, index: int) -> Key:
        d = self.dims
        L = d.white_length
        if is_black(note):
            cx = self._black_center(note)
            length = d.black_length
            top = d.black_rise
            box = Box(
                center=(0.0, -length / 2, -d.black_height / 2),
                half_size=(d.black_width / 2, length / 2, d.black_height / 2),
            )
            return Key(
                note=note,
                name=note_name(note),
                index=index,
                black=True,
                hinge=(cx, L, top),
                site=(cx, L - length, top),
                length=length,
                boxes=(box,),
                mass=d.black_mass,
                max_angle=d.max_angle,
            )
        left = self._slot_left(note)
        front_lo, front_hi = left + d.gap / 2, left + d.white_pitch - d.gap / 2
        back_lo, back_hi = front_lo, front_hi
        if note - 1 >= self.lowest and is_black(note - 1):
            back_lo = self._black_center(note - 1) + d.black_width / 2 + d.gap / 2
        if note + 1 <= self.highest and is_black(note + 1):
            back_hi = self._black_center(note + 1) - d.black_width / 2 - d.gap / 2
        cx = (front_lo + front_hi) / 2
        h = d.white_height
        fl = d.front_length
        front = Box(
            center=(0.0, -L + fl / 2, -h / 2),
            half_size=((front_hi - front_lo) / 2, fl / 2, h / 2),
        )
        back = Box(
            center=((back_lo + back_hi) / 2 - cx, -(L - fl) / 2, -h / 2),
            half_size=((back_hi - back_lo) / 2, (L - fl) / 2, h / 2),
        )
        return Key(
            note=note,
            name=note_name(note),
            index=index,
            black=False,
            hinge=(cx, L, 0.0),
            site=(cx, 0.0, 0.0),
            length=L,
            boxes=(front, back),
            mass=d.white_mass,
            max_angle=d.max_angle,
        )
