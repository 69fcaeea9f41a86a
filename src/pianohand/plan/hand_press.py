"""Planning hand presses: chords the fingers cannot press, pressed by the mount.

The chord's fingertips hover at one height over the front of their keys (each higher by
what its key travels less than the deepest; :mod:`pianohand.press.hand`), in a hover pose
the IK finds with those targets, refused where neighbouring fingers overlap by more than
hand.OVERLAP. The descent time that plays the chord's mean velocity is searched in up to
HAND_SEARCH rehearsals, each time scaled by the ratio of the key speed it played to the one
asked for, within the mount's limits; from hand.HEIGHTS higher up when even the fastest
descent plays too softly. The chord's own fingering is tried first, then (when allowed) the
others, cheapest first: the first that rehearses cleanly, else the first in which every
note sounds once and no other key sounds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from pianohand.ik import HandIK
from pianohand.ik.poses import PressPoses
from pianohand.keyboard.notes import is_black, note_name
from pianohand.motion.limits import JointLimits
from pianohand.plan.chords import refingerings
from pianohand.plan.joints import JointMap
from pianohand.plan.memo import Memo
from pianohand.plan.rehearsal import Rehearsal, Rehearser
from pianohand.plan.types import Chord
from pianohand.press import hand
from pianohand.press.hand import HandPress
from pianohand.press.model import PressModel
from pianohand.press.params import PressParams
from pianohand.scene import Scene
from pianohand.score.fingering import Spans
from pianohand.score.score import Note

HAND_OFFSETS = 0.01  # s within which a hand-pressed chord's notes must end (the hand lifts them together)
HAND_SEARCH = 4  # rehearsals at most to find a hand press's descent time
HAND_VELOCITY_TOLERANCE = 3.0  # MIDI velocity steps within which a hand press's mean velocity is taken


@dataclass(frozen=True, eq=False)
class HandPressed:
    """A chord as the hand presses it: its notes (maybe refingered), hover pose, press
    parameters (the rehearsed press delay, velocities and release delay), the press, and
    what its rehearsal played (for a person)."""

    notes: tuple[Note, ...]
    pose: np.ndarray
    params: tuple[PressParams, ...]
    press: HandPress
    played: str


@dataclass(frozen=True, eq=False)
class _Found:
    fingers: tuple[int, ...]
    rehearsal: Rehearsal
    pose: np.ndarray
    params: tuple[PressParams, ...]
    press: HandPress


class HandPresser:
    """Hand presses for chords of one hand (searches kept: a piece repeats its chords)."""

    def __init__(
        self,
        scene: Scene,
        ik: HandIK,
        poses: PressPoses,
        rehearser: Rehearser,
        model: PressModel,
        limits: JointLimits,
        joints: JointMap,
        lift_time: float,
        spans: Spans,
    ):
        self.scene, self.ik, self.poses, self.rehearser, self.model = scene, ik, poses, rehearser, model
        self.limits, self.joints, self.lift_time, self.spans = limits, joints, lift_time, spans
        self._hand_ik: HandIK | None = None  # hover poses for hand presses (made when first needed)
        self._poses: Memo[np.ndarray | None] = Memo()
        self._found: Memo[_Found | None] = Memo()

    def targets(self, notes: tuple[Note, ...]) -> tuple[dict[int, np.ndarray], float]:
        """Where each finger of a hand-pressed chord hovers, as an offset from its hover
        point in the hand press's hover spec (along its key, and up by what its key travels
        less than the deepest), and that deepest travel (m)."""
        kb = self.scene.keyboard
        black = any(kb.key(n.pitch).black for n in notes)
        rot = self.scene.keyboard_pose.rotation()
        depth, travel, spec_depth = {}, {}, {}
        for n in notes:
            key = kb.key(n.pitch)
            depth[n.finger] = hand.BLACK_DEPTH if key.black else (hand.BESIDE_BLACK_DEPTH if black else hand.DEPTH)
            spec_depth[n.finger] = self.ik.spec.black_depth if key.black else hand.DEPTH
            travel[n.finger] = key.travel_at(depth[n.finger])
        deepest = max(travel.values())
        return ({f: rot[:, 1] * (depth[f] - spec_depth[f]) + rot[:, 2] * (deepest - travel[f]) for f in depth}, deepest)

    def pose(self, notes: tuple[Note, ...], previous: np.ndarray | None, height: float) -> np.ndarray | None:
        """A hover pose for pressing ``notes`` by the hand, the fingertips ``height`` above
        their keys; None if the IK finds none, or only one where neighbouring fingers
        overlap by more than hand.OVERLAP."""
        targets = {n.finger: n.pitch for n in notes}
        key = (tuple(sorted(targets.items())), round(height, 6))
        return self._poses.get(key, lambda: self._solve(notes, targets, previous, height))

    def _solve(
        self, notes: tuple[Note, ...], targets: dict[int, int], previous: np.ndarray | None, height: float
    ) -> np.ndarray | None:
        if self._hand_ik is None:
            fixed = {j: v for j, v in hand.FIXED.items() if self.scene.hand.prefix + j in self.ik.joint_names}
            self._hand_ik = HandIK(
                self.scene, replace(self.ik.spec, white_depth=hand.DEPTH, thumb_height=None), fixed=fixed
            )
        # From the first finger's own press pose (the thumb's turns the wrist aside).
        first = min(targets, key=lambda f: (f == 1, f))
        own = self.poses.find(first, targets[first]).q
        start = own if own is not None else previous
        r = self._hand_ik.solve(targets, previous=start, offsets=self.targets(notes)[0], height=height)
        overlap = self._hand_ik.neighbour_overlap(r.q) if r.success else None
        # A rehearsal starts in the pose; a performance must reach it, fingers not passing through each other.
        return r.q if r.success and (overlap is None or overlap[2] <= hand.OVERLAP) else None

    def press(self, notes: tuple[Note, ...], time: float, height: float) -> HandPress:
        """The hand press for ``notes`` from their hand pose ``height`` above the keys,
        descending over ``time`` s (at least as long as the mount's limits allow)."""
        hold = height + self.targets(notes)[1] + hand.PUSH
        depth = hold + hand.OVERSHOOT
        z = self.joints.mount_z
        vmax, amax = self.limits.velocity[z], self.limits.acceleration[z]
        fastest = hand.shortest_time(depth, vmax, amax)
        return HandPress(
            depth, hold, max(time, fastest), max(self.lift_time, hand.shortest_time(hold, vmax, amax)), contact=height
        )

    def pressed(
        self, chord: Chord, previous: np.ndarray | None, ignore: list[int], refinger: bool
    ) -> HandPressed | None:
        """The chord pressed by the hand in its own fingering — or, with ``refinger``, the
        cheapest other one — that rehearses cleanly, or else the first in which every note
        sounds once and no other key sounds (a neighbour touched). None if no fingering
        does, or the notes do not end together (the hand holds them all)."""
        if max(n.offset for n in chord.notes) - min(n.offset for n in chord.notes) > HAND_OFFSETS:
            return None
        key = (tuple((n.pitch, n.finger, n.velocity) for n in chord.notes), refinger, tuple(ignore))
        found = self._found.get(key, lambda: self._search(chord, previous, ignore, refinger))
        if found is None:
            return None
        r = found.rehearsal
        played = f"fingers {'-'.join(map(str, found.fingers))}, velocity {'/'.join(str(v) for v in r.velocity)}" + (
            f", touching {', '.join(note_name(k) for k in r.touched)}" if r.touched else ""
        )
        notes = tuple(replace(n, finger=f) for n, f in zip(chord.notes, found.fingers))
        return HandPressed(notes, found.pose, found.params, found.press, played)

    def _search(self, chord: Chord, previous: np.ndarray | None, ignore: list[int], refinger: bool) -> _Found | None:
        fingerings = [(tuple(chord.fingers), chord.notes)] + (
            refingerings(chord.notes, self.spans, self.scene.hand.side) if refinger else []
        )
        tried: dict[tuple[int, ...], _Found | None] = {}
        for strict in (True, False):
            for combo, notes in fingerings:
                if combo not in tried:
                    tried[combo] = self._press_for(combo, notes, previous, ignore)
                found = tried[combo]
                if found is not None and (found.rehearsal.clean or not strict):
                    return found
        return None

    def _press_for(
        self, combo: tuple[int, ...], notes: tuple[Note, ...], previous: np.ndarray | None, ignore: list[int]
    ) -> _Found | None:
        """The hand press of ``notes`` as fingered whose rehearsed mean velocity comes
        nearest the notes' mean, at each height of hand.HEIGHTS in turn — higher only while
        the fastest descent the mount allows still plays too softly. None without a hand
        pose, or if a note did not sound once, another key sounded or a key did not come up
        at the lift."""
        kb = self.scene.keyboard
        want = float(np.mean([n.velocity for n in notes]))
        params = [self.model.press_params(n.finger, n.velocity, black=is_black(n.pitch)) for n in notes]
        white = next((n for n in notes if not kb.key(n.pitch).black), notes[0])
        key = kb.key(white.pitch)
        # The key speed the velocity asks for, where the fingertip meets its key.
        speed = float(self.scene.sensing.curve.speed(want)) * (key.length - hand.DEPTH) / key.length
        best = None
        for extra in hand.HEIGHTS:
            height = self.ik.spec.height + extra
            pose = self.pose(notes, previous, height)
            if pose is None:
                continue
            best, sounded, fastest = self._descents(notes, params, pose, height, speed, want, ignore, best)
            if not sounded or not fastest or best[0] >= want - HAND_VELOCITY_TOLERANCE:
                break  # higher up only when it sounded, too softly, as fast as the mount allows
        if best is None:
            return None
        _, r, release_delay, press, pose = best
        delay = float(np.mean(r.press_delay))  # the chord's notes sound around the onset
        # The fingers' own velocity ranges do not bound the hand: the velocity asked for stands.
        return _Found(
            combo,
            r,
            pose,
            tuple(
                replace(
                    p,
                    velocity=n.velocity,
                    clamped=False,
                    press_delay=delay,
                    release_delay=release_delay,
                    release_delays=(),
                    hold=(),
                    expected_velocity=v,
                    lift_time=press.lift_time,
                    time_from_start=press.descent_time,
                )
                for n, p, v in zip(notes, params, r.velocity)
            ),
            press,
        )

    def _descents(
        self,
        notes: tuple[Note, ...],
        params: list[PressParams],
        pose: np.ndarray,
        height: float,
        speed: float,
        want: float,
        ignore: list[int],
        best: tuple | None,
    ) -> tuple[tuple | None, bool, bool]:
        """The descent-time search from ``height``: the best (played, rehearsal, release
        delay, press, pose) so far, whether every note sounded, and whether the last
        descent was the fastest the mount allows."""
        curve = self.scene.sensing.curve
        depth = self.press(notes, 1.0, height).depth
        press = self.press(notes, hand.time_for_speed(speed, height, depth), height)
        fastest = sounded = False
        for _ in range(HAND_SEARCH):
            r, release_delay = self.rehearser.hand_press(pose, notes, params, press, ignore)
            if not all(v > 0 for v in r.velocity) or r.strays or r.doubled or not math.isfinite(release_delay):
                break
            sounded = True
            played = float(np.mean(r.velocity))
            if best is None or abs(played - want) < abs(best[0] - want):
                best = (played, r, release_delay, press, pose)
            if abs(played - want) <= HAND_VELOCITY_TOLERANCE:
                break
            # Velocity is logarithmic in key speed: scale the time by the speed ratio.
            ratio = float(curve.speed(played) / curve.speed(want))
            scaled = self.press(notes, press.descent_time * ratio, height)
            fastest = abs(scaled.descent_time - press.descent_time) < 1e-4
            if fastest:
                break  # at the mount's limits
            press = scaled
        return best, sounded, fastest
