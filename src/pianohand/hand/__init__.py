"""The Shadow Dexterous Hand: built-in and Menagerie models, finger table, postures, mount."""

from pianohand.errors import ConfigError
from pianohand.hand.fingers import FINGERS, Finger, parse_finger, parse_fingers
from pianohand.hand.mount import Mount, MountAxis
from pianohand.hand.postures import POSTURES, finger_posture, hand_posture
from pianohand.hand.table import FingerParts, finger_parts, finger_table

HAND_MODELS = ("builtin", "menagerie")


def load_hand(model: str = "builtin", side: str = "right", menagerie_root=None):
    """MjSpec of a hand model ('builtin' or 'menagerie') with its side's name prefix and fingertip sites."""
    from pianohand.hand.table import add_fingertip_sites

    key = str(model).strip().lower()
    if key == "builtin":
        from pianohand.hand.shadow import build_shadow_hand

        spec = build_shadow_hand(side)
    elif key == "menagerie":
        from pianohand.hand.menagerie import load_menagerie_hand

        spec = load_menagerie_hand(side, menagerie_root)
    else:
        raise ConfigError(f"unknown hand model {model!r}: choose one of {', '.join(HAND_MODELS)}")
    from pianohand.hand.shadow import prefix_for

    add_fingertip_sites(spec, prefix_for(side))
    return spec


__all__ = [
    "FINGERS", "Finger", "FingerParts", "HAND_MODELS", "Mount", "MountAxis", "POSTURES",
    "finger_parts", "finger_posture", "finger_table", "hand_posture", "load_hand",
    "parse_finger", "parse_fingers",
]
