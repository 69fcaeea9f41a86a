"""The piano keyboard: geometry, presets, MJCF, velocity sensing and localization."""

from pianohand.keyboard.layout import PRESETS, Box, Key, Keyboard, KeyDimensions
from pianohand.keyboard.notes import is_black, note_name, parse_note
from pianohand.keyboard.sensing import KeySensor, NoteEvent, VelocityCurve, VelocitySensing

__all__ = [
    "PRESETS",
    "Box",
    "Key",
    "KeyDimensions",
    "Keyboard",
    "KeySensor",
    "NoteEvent",
    "VelocityCurve",
    "VelocitySensing",
    "is_black",
    "note_name",
    "parse_note",
]
