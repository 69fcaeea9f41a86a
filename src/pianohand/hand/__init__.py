"""The Shadow Dexterous Hand: built-in and Menagerie models (:mod:`~pianohand.hand.models`),
finger table, postures, mount.

This package's own namespace stays free of MuJoCo (the score and fingering code reads its
finger table): import the models from their modules.
"""

from pianohand.hand.fingers import FINGERS, Finger, parse_finger, parse_fingers
from pianohand.hand.postures import POSTURES, finger_posture, hand_posture

__all__ = ["FINGERS", "POSTURES", "Finger", "finger_posture", "hand_posture", "parse_finger", "parse_fingers"]
