"""What a scene and a plan must satisfy: a keyboard with the keys the press poses are
solved over, and a performance no longer than pianohand plays."""

from __future__ import annotations

from pianohand.bounds import MAX_SECONDS, length_text
from pianohand.errors import ConfigError
from pianohand.hand.fingers import reference_span
from pianohand.keyboard.layout import Keyboard
from pianohand.keyboard.notes import note_name
from pianohand.scene import Scene


def check_keyboard(scene: Scene) -> None:
    """A ConfigError when the keyboard lacks keys the press poses are solved over."""
    check_keys(scene.keyboard, scene.hand.side)


def check_keys(kb: Keyboard, side: str) -> None:
    """A ConfigError when ``kb`` lacks keys the press poses of the hand(s) ``side`` are solved over."""
    low, high = reference_span(side)
    if kb.lowest > low or kb.highest < high:
        raise ConfigError(
            f"the keyboard {note_name(kb.lowest)}-{note_name(kb.highest)} leaves out keys the hand's press poses "
            f"are solved over ({note_name(low)}-{note_name(high)}): give a range that includes them, or --keyboard auto"
        )


def check_length(planned: list, bpm: float | None) -> None:
    """A ConfigError when the performance would last longer than MAX_SECONDS."""
    end = max(p.offset for p in planned)
    if end <= MAX_SECONDS:
        return
    fix = f"choose --tempo {bpm * end / MAX_SECONDS:.3g} or faster" if bpm else "shorten the piece"
    raise ConfigError(
        f"as planned the performance would last {length_text(end)}: pianohand plays at most {length_text(MAX_SECONDS)}; {fix}"
    )
