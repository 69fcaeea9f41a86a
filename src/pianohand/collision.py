"""Collision bit masks shared by every model part.

Keys collide with the hand only (never with each other or the case); the case collides
with the hand; the hand collides with everything.
"""

HAND = 1
KEY = 2
CASE = 4

HAND_CONTYPE, HAND_CONAFFINITY = HAND, HAND | KEY | CASE
KEY_CONTYPE, KEY_CONAFFINITY = KEY, HAND
CASE_CONTYPE, CASE_CONAFFINITY = CASE, HAND
