"""Planning a performance: fingered notes → one joint reference for every actuator.

Each chord (notes whose onsets coincide) gets a hover pose: for one note the pressing
finger's press pose (:mod:`pianohand.ik.poses`), the pose its press model learned from;
for several, their press poses combined when they stand in one hand position, else an
IK solve; with fingers still holding keys (legato), the previous pose with the new
fingers added, or an IK solve that holds the held fingertips. When that plan is too slow,
runs of notes whose fingers keep their keys share one pose (a hand position). The hand
moves between poses with the synchronized PTP planner; a long move lifts it over the
keys (the mount up, across and down). Each note's press comes
from the :class:`~pianohand.press.model.PressModel` for its velocity and starts its delay
before the onset, so that the note-on lands on it; the press reference stops at the
note-on, eases to a gentle hold, and lifts back along a quintic starting the release
delay before the offset, so that the note-off lands on it.

Tempo: the score's onsets are scaled by one factor λ for the whole piece (thesis
eq. 3.5-3.6: the shortest whole note every segment fits into). ``tempo="score"`` plays
as written when the hand is fast enough, and otherwise slows down just enough;
``"max"`` plays as fast as the hand can; a number plays at that many BPM if it can.
``strict`` fails instead of slowing down. Without ``scaling`` (the thesis' execution
without trajectory scaling, Fig. 4.8 and 4.15), each chord is played as soon as the hand
can after the one before, whatever the score's rhythm.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from pianohand.errors import ConfigError, PianohandError
from pianohand.hand.fingers import parse_finger
from pianohand.hand.limits import hand_joint_limits
from pianohand.ik import HandIK, HoverSpec
from pianohand.ik.poses import PressPoses
from pianohand.keyboard.notes import note_name
from pianohand.motion.limits import JointLimits
from pianohand.motion.ptp import ptp
from pianohand.motion.quintic import smoothstep5
from pianohand.motion.timing import whole_note_length
from pianohand.motion.trajectory import JointTrajectory
from pianohand.press.calibrate import LIFT_TIME
from pianohand.press.collect import FREEZE_AFTER, HOLD_EASE, hold_reference, hover_settings
from pianohand.press import hand
from pianohand.press.hand import HandPress
from pianohand.press.model import PressModel, PressParams
from pianohand.rehearse import Rehearsal, rehearse, rehearse_hand_press
from pianohand.scene import Scene
from pianohand.score.fingering import Spans, assign_fingers, chord_fingerings
from pianohand.score.score import Note, Score, Skip, fit_to_range

CONTROL_RATE = 500.0  # Hz
LEAD_IN = 0.4  # s at the first pose before the first press starts
TAIL = 0.4  # s after the last note-off
SETTLE = 0.04  # s between arriving at a pose and a press starting from it
AFTER_HIT = 0.01  # s after a chord's note-ons before the hand may move on
MIN_HOLD = 0.03  # s a note sounds at least before its finger may lift
MIN_IOI = 0.05  # s between consecutive onsets at the fastest (distinct notes, not a smear)
HOP = 0.03  # m of mount travel along the keyboard above which the hand lifts over the keys
HOP_HEIGHT = 0.015  # m
OVER_HEIGHT = 0.03  # m the hand rises to change posture over the keys (fingers swing lower on the way)
AUTO_REHEARSE = 32  # chords off their press poses up to which a piece is rehearsed by default
COMPOSITE_TOLERANCE = 0.001  # m a fingertip of a composite hand pose may miss its hover point
HAND_OFFSETS = 0.01  # s within which a hand-pressed chord's notes must end (the hand lifts them together)
HAND_SEARCH = 4  # rehearsals at most to find a hand press's descent time
HAND_VELOCITY_TOLERANCE = 3.0  # MIDI velocity steps within which a hand press's mean velocity is taken
DEFAULT_RELEASE = 0.09  # s from the lift to the note-off when the press model has no calibration


class TempoError(PianohandError):
    """The passage is too fast for the hand and ``strict`` forbids slowing down."""


@dataclass(frozen=True)
class PlannedNote:
    """A note as it is to be played (plan time, seconds)."""

    note: Note  # as written (with its finger)
    onset: float
    offset: float
    press_start: float
    release_start: float
    params: PressParams
    chord: int
    shortened: float = 0.0  # s cut from the written (scaled) duration to free the finger


@dataclass
class Plan:
    """Joint and actuator references at the control rate, and the notes they should play."""

    joint_names: tuple[str, ...]
    times: np.ndarray  # (T,)
    q: np.ndarray  # (T, nq) kinematic-model joint references
    ctrl: np.ndarray  # (T, nu) actuator references for the scene
    notes: tuple[PlannedNote, ...]
    skipped: tuple[Skip, ...]
    tempo_factor: float  # λ: played durations / written durations
    written_tempo: float  # BPM
    tempo_mode: str
    fastest_factor: float  # the smallest λ the hand allows
    planning_seconds: float = 0.0
    adjustments: tuple[str, ...] = ()
    info: dict = field(default_factory=dict)

    @property
    def played_tempo(self) -> float:
        return self.written_tempo / self.tempo_factor

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    def expected(self) -> list[tuple[float, float, int, int]]:
        """(onset, offset, pitch, velocity) of every planned note."""
        return [(n.onset, n.offset, n.note.pitch, n.note.velocity) for n in self.notes]


@dataclass
class _Chord:
    notes: list[Note]
    onset: float  # written, s
    pose: np.ndarray | None = None
    held: list[int] = field(default_factory=list)  # earlier notes (indices) held down through this chord
    move: JointTrajectory | None = None
    hand_press: HandPress | None = None  # pressed by the mount (every note at once), not the fingers

    @property
    def fingers(self) -> list[int]:
        return [n.finger for n in self.notes]


class Planner:
    """Plans performances for one scene and press model (IK and poses cached across calls)."""

    def __init__(self, scene: Scene, press_model: PressModel | None = None, spans: Spans | None = None,
                 control_rate: float = CONTROL_RATE, rehearse: bool | None = None):
        if control_rate <= 0:
            raise ConfigError(f"control rate must be positive, got {control_rate}")
        self.scene = scene
        self.press = press_model or PressModel.default(scene.hand.model)
        head = self.press.contents.get("data_header", {})
        spec = HoverSpec(**hover_settings(head))
        self.ik = HandIK(scene, spec)
        self.poses = PressPoses(self.ik)
        self.spans = spans or Spans.default(scene.hand.model)
        self.control_rate = float(control_rate)
        self.limits: JointLimits = hand_joint_limits(scene.hand.prefix, scene.hand.mount, self.ik.joint_names)
        self.A, self.c = scene.actuator_map(self.ik.joint_names)
        cal = self.press.calibration or {}
        self.lift = float(cal.get("lift", LIFT_TIME))
        names = self.ik.joint_names
        self._mount_xy = [names.index(j) for j in scene.hand.mount_joints[:2]]
        self._mount_z = names.index(scene.hand.mount_joints[2])
        self._finger_joints = {f: [names.index(j) for j in scene.hand.finger(f).joints] for f in range(1, 6)}
        # Each finger's abduction joint (J4), and its range.
        self._abduction = {f: names.index(f"{scene.hand.prefix}{parse_finger(f).code.upper()}J4") for f in range(2, 6)}
        self._abduction_range = {f: tuple(float(x) for x in self.ik.model.joint(names[i]).range)
                                 for f, i in self._abduction.items()}
        self._moves: dict[tuple[bytes, bytes], JointTrajectory] = {}  # pieces return to the same poses
        self._poses_cache: dict[tuple, np.ndarray | str] = {}
        # Rehearse chords whose fingers do not all stand in their press poses: True, False,
        # or None — when a piece has at most AUTO_REHEARSE of them.
        self.rehearse = rehearse
        self._rehearsals: dict[tuple, Rehearsal] = {}
        self._hand_ik: HandIK | None = None  # hover poses for hand presses (made when first needed)
        self._hand_presses: dict[tuple, tuple | None] = {}

    # ----------------------------------------------------------------- poses
    def _press_joints(self, finger: int) -> tuple[list[int], "callable"]:
        """Indices of the joints a press moves, and the goal values from press params."""
        f = parse_finger(finger)
        p = self.scene.hand.prefix
        names = self.ik.joint_names
        if f.is_thumb:
            return [names.index(f"{p}THJ4")], lambda pp: np.array([pp.j4])
        c = f.code.upper()
        idx = [names.index(f"{p}{c}J3"), names.index(f"{p}{c}J2"), names.index(f"{p}{c}J1")]
        return idx, lambda pp: np.array([pp.j3, pp.j2, pp.j2])

    def _pose(self, targets: dict[int, int], angled: set[int], previous: np.ndarray | None, held: dict
              ) -> tuple[np.ndarray | str, dict]:
        """A hover pose with each finger of ``targets`` over its key (or the reason there is
        none), and the held notes it keeps.

        One finger, nothing held: its press pose. Fingers held down (legato): the previous
        pose with the new fingers in their press poses when the hand stands right for them,
        else an IK solve that keeps the held fingertips where they are, or — if none
        exists — the pose without them (they are then released before the move). Several
        fingers: their press poses combined when they share a hand position; with the
        thumb, the fingers combined and the thumb brought to its key; else an IK solve with
        every finger over its key, from the first finger's press pose."""
        if not (held and previous is not None):
            key = (tuple(sorted(targets.items())), tuple(sorted(angled)))
            if key not in self._poses_cache:
                self._poses_cache[key] = self._free_pose(targets, angled, previous)
            return self._poses_cache[key], {}
        styles = {f: ("angled" if f in angled else self.poses.style(f)) for f in targets}
        # Where the hand already stands right for the new fingers, they join the held ones.
        kept = self._composite(previous, targets) if not angled else None
        if kept is not None:
            return kept, held
        holds = {f: self.ik.fingertip(previous, f) for f in held}
        r = self.ik.solve(targets, holds=holds, previous=previous, styles=styles)
        if r.success:
            return r.q, held
        return self._free_pose(targets, angled, previous), {}

    def _free_pose(self, targets: dict[int, int], angled: set[int], previous: np.ndarray | None) -> np.ndarray | str:
        """The pose for ``targets`` with nothing held (see :meth:`_pose`), or the reason there is none."""
        styles = {f: ("angled" if f in angled else self.poses.style(f)) for f in targets}
        first = next(iter(targets))
        if len(targets) == 1 and not angled:
            try:
                return self.poses.hover(first, targets[first])
            except ConfigError as exc:
                return str(exc)
        try:
            start = self.poses.hover(first, targets[first])
        except ConfigError:
            start = previous
        if not angled:
            composite = self._composite(start, targets)
            if composite is not None:
                return composite
            fingers = {f: k for f, k in targets.items() if f != 1}
            if 1 in targets and fingers:
                # The fingers in their shared press pose, the thumb brought to its key.
                f0 = next(iter(fingers))
                try:
                    base = self._composite(self.poses.hover(f0, fingers[f0]), fingers)
                except ConfigError:
                    base = None
                if base is not None:
                    r = self.ik.solve({1: targets[1]}, holds={f: self.ik.fingertip(base, f) for f in fingers},
                                      previous=base, styles={1: styles[1]})
                    if r.success:
                        return r.q
        r = self.ik.solve(targets, styles=styles, previous=start)
        return r.q if r.success else r.reason

    def _composite(self, base: np.ndarray, targets: dict[int, int]) -> np.ndarray | None:
        """``base`` (the first finger's press pose) with every other finger's joints from
        its own press pose — so each finger presses as its press model learned — when that
        puts every fingertip within COMPOSITE_TOLERANCE of its hover point (the fingers
        stand in one hand position); otherwise None."""
        q = base.copy()
        for f, key in targets.items():
            try:
                own = self.poses.hover(f, key)
            except ConfigError:
                return None
            q[self._finger_joints[f]] = own[self._finger_joints[f]]
        for f, key in targets.items():
            if np.linalg.norm(self.ik.fingertip(q, f) - self.ik.target(f, key).point) > COMPOSITE_TOLERANCE:
                return None
        return q

    @staticmethod
    def _positions(chords: list[_Chord]) -> list[tuple[int, int, dict[int, int]]]:
        """Runs of consecutive chords one hand pose serves — every finger keeps one key and
        no key has two fingers — as (first, end, {finger: key})."""
        runs, start, mapping = [], 0, {}
        for j, c in enumerate(chords):
            m = dict(mapping)
            ok = True
            for n in c.notes:
                if m.get(n.finger, n.pitch) != n.pitch or any(f != n.finger and k == n.pitch for f, k in m.items()):
                    ok = False
                    break
                m[n.finger] = n.pitch
            if ok:
                mapping = m
            else:
                runs.append((start, j, mapping))
                start, mapping = j, {n.finger: n.pitch for n in c.notes}
        runs.append((start, len(chords), mapping))
        return runs

    # ------------------------------------------------------------------ plan
    def plan(self, score: Score, tempo: "str | float" = "score", strict: bool = False, scaling: bool = True) -> Plan:
        """The plan for ``score`` (see the module doc for ``tempo``, ``strict`` and ``scaling``).

        Every note is first planned from its finger's own press pose — the pose its press
        model was learned and calibrated from, so velocities and note times are the
        model's. When that is too slow for the tempo asked for (or for ``"max"``), the
        piece is planned again in hand positions — one pose for each run of notes whose
        fingers keep their keys, so the hand does not move between them — and that plan
        is taken if it is faster."""
        t0 = time.perf_counter()
        kb = self.scene.keyboard
        if not score.notes:
            raise ConfigError(f"{score.name} has no notes to play")
        mode, bpm = _tempo_mode(tempo)
        score = fit_to_range(score, kb.lowest, kb.highest)
        given = frozenset((n.onset, n.pitch) for n in score.notes if n.finger is not None)
        score = assign_fingers(score, self.spans)
        want = None if mode == "max" else (1.0 if mode == "score" else score.tempo / bpm)
        rehearsed = bool(self.rehearse)
        built = self._built(score, want, given, rehearsed)
        if self.rehearse is None and 0 < built[8][1] <= AUTO_REHEARSE:  # (positions, untrained chords)
            built, rehearsed = self._built(score, want, given, True), True
        kept, notes, note_chord, params, skipped, adjustments, delay, release, (positions, untrained), cuts, at, fastest \
            = built
        if scaling:
            factor = self._tempo(fastest, want, score.tempo, strict)
            at = factor * np.array([c.onset for c in kept])
        else:
            mode, factor = "unscaled", 1.0
            span = kept[-1].onset - kept[0].onset
            if span > 1e-9:
                factor = float(at[-1] - at[0]) / span  # the tempo it comes out at, for the report
        planned = self._schedule(kept, notes, note_chord, params, delay, release, at, 1.0 if not scaling else factor,
                                 cuts)
        for pn in planned:
            if pn.shortened > 1e-4:
                adjustments.append(f"{note_name(pn.note.pitch)} at {pn.note.onset:.2f} s released "
                                   f"{pn.shortened * 1e3:.0f} ms early to free finger {pn.note.finger}")
        times, q = self._sample(kept, planned)
        ctrl = q @ self.A.T + self.c
        plan = Plan(self.ik.joint_names, times, q, ctrl, tuple(planned), tuple(skipped), factor, score.tempo, mode,
                    fastest, adjustments=tuple(adjustments), info={"score": score.name, "hand_positions": positions,
                          "untrained_chords": untrained, "rehearsed": rehearsed,
                          "hand_pressed": sum(c.hand_press is not None for c in kept),
                          "hand_presses": {k: c.hand_press for k, c in enumerate(kept) if c.hand_press is not None}})
        plan.planning_seconds = time.perf_counter() - t0
        return plan

    def _built(self, score: Score, want: float | None, given: frozenset, rehearse: bool) -> tuple:
        """The plan of every note from its own press pose, or — when that is slower than
        ``want`` — in hand positions if those are faster (see :meth:`_build`)."""
        built = self._build(score, False, given, rehearse)
        if want is None or built[-1] > want * (1 + 1e-9):
            fast = self._build(score, True, given, rehearse)
            if fast[-1] < built[-1]:
                built = fast
        return built

    def _build(self, score: Score, positions: bool, given: frozenset, rehearse: bool) -> tuple:
        """Poses, moves, press parameters and legato holds for every chord; with
        ``positions``, one pose per hand position. Returns the chords kept, the notes with
        their chord index and press parameters, the skipped notes, the adjustments, the
        delays, whether positions were used, the chord each note must be released before,
        and the fastest tempo factor."""
        skipped = list(score.skipped)
        adjustments: list[str] = []
        chords = [_Chord(list(c), c[0].onset) for c in score.chords()]
        notes: list[Note] = []
        note_chord: list[int] = []
        params: list[PressParams] = []
        kept: list[_Chord] = []
        previous = None
        down: set[int] = set()  # notes of the previous chord, or held through it
        run_of = {}
        run_end = {}
        untrained_chords = 0  # chords whose fingers do not all stand in their press poses
        for first, end, mapping in (self._positions(chords) if positions else
                                    [(j, j + 1, {n.finger: n.pitch for n in c.notes}) for j, c in enumerate(chords)]):
            run_end[first] = end
            for j in range(first, end):
                run_of[j] = (first, mapping)
        run_pose: dict[int, np.ndarray | None] = {}
        for j, chord in enumerate(chords):
            # Notes still sounding at this onset whose finger this chord leaves free stay down (legato).
            held = {notes[i].finger: i for i in sorted(down)
                    if notes[i].offset > chord.onset + 1e-9 and notes[i].finger not in chord.fingers}
            first, mapping = run_of[j]
            angled = {n.finger for n in chord.notes if n.angled}
            if first not in run_pose:
                # One pose for the whole run: the hand stays, the fingers press.
                pose, held = self._pose(mapping, angled, previous, held)
                run_pose[first] = None if isinstance(pose, str) else pose
            if run_pose[first] is not None and (previous is None or j == first or previous is run_pose[first]):
                pose = run_pose[first]
                if not all(self._trained(pose, n) for n in chord.notes):
                    # A finger the position does not stand in its press pose: the chord's
                    # own pose instead, when that one does.
                    own, own_held = self._pose({n.finger: n.pitch for n in chord.notes}, angled, previous, held)
                    if not isinstance(own, str) and all(self._trained(own, n) for n in chord.notes):
                        pose, held = own, own_held
            else:
                pose, held = self._pose({n.finger: n.pitch for n in chord.notes}, angled, previous, held)
            chord_params = None
            if isinstance(pose, str) and not held and len(chord.notes) > 1 and \
                    not any((n.onset, n.pitch) in given for n in chord.notes):
                pose, chord_params = self._reached(chord, pose, angled, previous, rehearse, adjustments)
            if isinstance(pose, str):
                skipped += [Skip(n, f"{note_name(n.pitch)} with finger {n.finger}: unreachable ({pose})", "unreachable")
                            for n in chord.notes]
                continue
            untrained = not all(self._trained(pose, n) for n in chord.notes)
            untrained_chords += untrained
            if chord_params is None:  # (else pressed by the hand, and rehearsed)
                chord_params = [self.press.press_params(n.finger, n.velocity) for n in chord.notes]
                if rehearse and untrained:
                    # The chord's own pose (not a hand position's) and nothing held: the hand
                    # may press it; and with no finger given, another fingering may be tried.
                    alone = not held and (run_pose[first] is not pose or run_end[first] == first + 1)
                    free = alone and not any((n.onset, n.pitch) in given for n in chord.notes)
                    pose, chord_params = self._rehearsed(chord, pose, chord_params, angled, previous,
                                                         [notes[i].pitch for i in held.values()], free, alone,
                                                         adjustments)
            chord.pose = pose
            chord.held = sorted(held.values())
            for n, p in zip(chord.notes, chord_params):
                if p.clamped:
                    adjustments.append(f"{note_name(n.pitch)} at {n.onset:.2f} s: velocity {n.velocity} is outside "
                                       f"finger {n.finger}'s range, played at {p.velocity}")
                notes.append(n)
                note_chord.append(len(kept))
                params.append(p)
            # Into and out of a hand press the fingers change depth along the keys: above them.
            over = chord.hand_press is not None or bool(kept and kept[-1].hand_press is not None)
            chord.move = None if previous is None or previous is pose else self._move(previous, pose, over)
            previous = pose
            down = set(chord.held) | set(range(len(notes) - len(chord.notes), len(notes)))
            kept.append(chord)
        if not kept:
            raise ConfigError(f"{score.name}: no note can be played ({skipped[0].reason if skipped else 'no notes'})")
        delay = np.array([_delay(self.press, p) for p in params])
        release = np.array([p.release if math.isfinite(p.release) else DEFAULT_RELEASE for p in params])
        required, written, pairs, cuts = self._requirements(kept, notes, note_chord, delay, self._free(params, release))
        return (kept, notes, note_chord, params, skipped, adjustments, delay, release, (positions, untrained_chords),
                cuts, _earliest(len(kept), required, pairs), self._fastest(required, written))

    def _trained(self, pose: np.ndarray, note: Note) -> bool:
        """Whether ``note``'s finger stands in ``pose`` as in its own press pose (every
        joint but the mount's slides the same, the fingertip within COMPOSITE_TOLERANCE):
        its press then plays as its press model learned."""
        try:
            own = self.poses.hover(note.finger, note.pitch)
        except ConfigError:
            return False
        same = np.ones(len(pose), bool)
        same[self._mount_xy] = False
        others = [i for f, idx in self._finger_joints.items() if f != note.finger for i in idx]
        same[others] = False
        return (float(np.max(np.abs(pose[same] - own[same]))) < 1e-9 and
                float(np.linalg.norm(self.ik.fingertip(pose, note.finger) - self.ik.fingertip(own, note.finger)))
                < COMPOSITE_TOLERANCE)

    def _rehearsal(self, pose: np.ndarray, notes: list[Note], params: list[PressParams], ignore: list[int]
                   ) -> Rehearsal:
        delays = [_delay(self.press, p) for p in params]
        key = (pose.tobytes(), tuple((n.finger, n.pitch) for n in notes), tuple(params), tuple(ignore))
        if key not in self._rehearsals:
            if len(self._rehearsals) > 4096:
                self._rehearsals.clear()
            self._rehearsals[key] = rehearse(self, pose, notes, params, delays, ignore)
        return self._rehearsals[key]

    def _refingerings(self, chord: _Chord) -> list[tuple[tuple[int, ...], list[Note]]]:
        """The chord's other fingerings, cheapest first, as (fingers, its notes so fingered)."""
        was = tuple(chord.fingers)
        return [(combo, [replace(n, finger=f) for n, f in zip(chord.notes, combo)])
                for combo in chord_fingerings(tuple(replace(n, finger=None) for n in chord.notes), self.spans)
                if combo != was]

    def _reached(self, chord: _Chord, reason: str, angled: set[int], previous: np.ndarray | None, rehearse: bool,
                 adjustments: list[str]) -> tuple[np.ndarray | str, list[PressParams] | None]:
        """For a chord of free fingers with no pose (``reason``): its pose in the cheapest
        other fingering that has one (``chord.notes`` refingered; press parameters None,
        from the model) or else — when rehearsing and no finger is angled — pressed by
        the hand (:meth:`_hand_pressed`: its pose and rehearsed press parameters); or
        ``reason`` again. The adjustments say which."""
        names = "-".join(note_name(n.pitch) for n in chord.notes)
        was = tuple(chord.fingers)
        for combo, alt in self._refingerings(chord):
            pose, _ = self._pose({n.finger: n.pitch for n in alt}, angled, previous, {})
            if not isinstance(pose, str):
                adjustments.append(f"{names} at {chord.onset:.2f} s fingered {'-'.join(map(str, combo))} instead of "
                                   f"{'-'.join(map(str, was))}: {reason}")
                chord.notes = alt
                return pose, None
        if rehearse and not angled:
            pressed = self._hand_pressed(chord, previous, [], True)
            if pressed is not None:
                chord.notes, pose, params, chord.hand_press, played = pressed
                adjustments.append(f"{names} at {chord.onset:.2f} s pressed by the hand ({played}): {reason}")
                return pose, params
        return reason, None

    def _rehearsed(self, chord: _Chord, pose: np.ndarray, params: list[PressParams], angled: set[int],
                   previous: np.ndarray | None, ignore: list[int], free: bool, alone: bool,
                   adjustments: list[str]) -> tuple[np.ndarray, list[PressParams]]:
        """The chord's pose and press parameters after rehearsing it (:mod:`pianohand.rehearse`):
        the delays its notes showed replace the model's. When it does not sound cleanly
        and ``free``, its other fingerings are rehearsed, cheapest first, and the first
        that does is taken (``chord.notes`` refingered). When none does and the chord is
        ``alone`` (nothing held, its own pose) and asks for no angled finger, the hand
        presses it (:meth:`_hand_pressed`; in another fingering only when ``free``), and
        ``chord.hand_press`` is set. The adjustments say what was done."""
        r = self._rehearsal(pose, chord.notes, params, ignore)
        names = "-".join(note_name(n.pitch) for n in chord.notes)
        if not r.clean and free and len(chord.notes) > 1:
            was = tuple(chord.fingers)
            for combo, alt in self._refingerings(chord):
                alt_pose, _ = self._pose({n.finger: n.pitch for n in alt}, angled, previous, {})
                if isinstance(alt_pose, str):
                    continue
                alt_params = [self.press.press_params(n.finger, n.velocity) for n in alt]
                alt_r = self._rehearsal(alt_pose, alt, alt_params, ignore)
                if alt_r.clean:
                    adjustments.append(f"{names} at {chord.onset:.2f} s fingered {'-'.join(map(str, combo))} instead "
                                       f"of {'-'.join(map(str, was))}: {_faults(chord.notes, r)} when rehearsed")
                    chord.notes, pose, params, r = alt, alt_pose, alt_params, alt_r
                    break
        if not r.clean and alone and not angled and len(chord.notes) > 1:
            pressed = self._hand_pressed(chord, previous, ignore, free)
            if pressed is not None:
                by_fingers = f"pressed by fingers {'-'.join(map(str, chord.fingers))}, {_faults(chord.notes, r)}"
                chord.notes, pose, params, chord.hand_press, played = pressed
                adjustments.append(f"{names} at {chord.onset:.2f} s pressed by the hand ({played}): {by_fingers} "
                                   "when rehearsed")
                return pose, params
        if not r.clean:
            adjustments.append(f"{names} at {chord.onset:.2f} s with fingers {'-'.join(map(str, chord.fingers))}: "
                               f"{_faults(chord.notes, r)} when rehearsed alone")
        return pose, [replace(p, delay=d, expected_velocity=v, hold=self._hold_in(pose, n, p, at)) if v > 0 else p
                      for n, p, d, v, at in zip(chord.notes, params, r.delay, r.velocity, r.at_note_on)]

    def _hand_targets(self, notes: list[Note]) -> tuple[dict[int, np.ndarray], float]:
        """Where each finger of a hand-pressed chord hovers, as an offset from its hover
        point in :attr:`_hand_ik`'s spec (see :mod:`pianohand.press.hand`: along its key, and
        up by what its key travels less than the deepest), and that deepest travel (m)."""
        kb = self.scene.keyboard
        black = any(kb.key(n.pitch).black for n in notes)
        rot = self.scene.keyboard_pose.rotation()
        depth, travel, spec_depth = {}, {}, {}
        for n in notes:
            key = kb.key(n.pitch)
            depth[n.finger] = hand.BLACK_DEPTH if key.black else (hand.BESIDE_BLACK_DEPTH if black else hand.DEPTH)
            spec_depth[n.finger] = self.ik.spec.black_depth if key.black else hand.DEPTH
            travel[n.finger] = (key.length - depth[n.finger]) * math.sin(key.max_angle)
        deepest = max(travel.values())
        return ({f: rot[:, 1] * (depth[f] - spec_depth[f]) + rot[:, 2] * (deepest - travel[f]) for f in depth},
                deepest)

    def _hand_pose(self, notes: list[Note], previous: np.ndarray | None, height: float) -> np.ndarray | None:
        """A hover pose for pressing ``notes`` by the hand (:meth:`_hand_targets`), the
        fingertips ``height`` above their keys; None if the IK finds none, or only one where
        neighbouring fingers overlap by more than hand.OVERLAP."""
        if self._hand_ik is None:
            fixed = {j: v for j, v in hand.FIXED.items() if self.scene.hand.prefix + j in self.ik.joint_names}
            self._hand_ik = HandIK(self.scene, replace(self.ik.spec, white_depth=hand.DEPTH, thumb_height=None),
                                   fixed=fixed)
        targets = {n.finger: n.pitch for n in notes}
        key = ("hand", tuple(sorted(targets.items())), round(height, 6))
        if key not in self._poses_cache:
            # From the first finger's own press pose (the thumb's turns the wrist aside).
            first = min(targets, key=lambda f: (f == 1, f))
            try:
                start = self.poses.hover(first, targets[first])
            except ConfigError:
                start = previous
            r = self._hand_ik.solve(targets, previous=start, offsets=self._hand_targets(notes)[0], height=height)
            overlap = self._hand_ik.neighbour_overlap(r.q) if r.success else None
            # A rehearsal starts in the pose; a performance must reach it, fingers not passing through each other.
            self._poses_cache[key] = (r.q if r.success and (overlap is None or overlap[2] <= hand.OVERLAP)
                                      else r.reason or "neighbouring fingers overlap")
        pose = self._poses_cache[key]
        return None if isinstance(pose, str) else pose

    def _hand_press(self, notes: list[Note], time: float, height: float) -> HandPress:
        """The hand press for ``notes`` from their hand pose ``height`` above the keys,
        descending over ``time`` s (at least as long as the mount's limits allow)."""
        hold = height + self._hand_targets(notes)[1] + hand.PUSH
        depth = hold + hand.OVERSHOOT
        vmax, amax = self.limits.velocity[self._mount_z], self.limits.acceleration[self._mount_z]
        fastest = hand.shortest_time(depth, vmax, amax)
        return HandPress(depth, hold, max(time, fastest), max(self.lift, hand.shortest_time(hold, vmax, amax)),
                         contact=height)

    def _hand_pressed(self, chord: _Chord, previous: np.ndarray | None, ignore: list[int], refinger: bool
                      ) -> tuple[list[Note], np.ndarray, list[PressParams], HandPress, str] | None:
        """The chord pressed by the hand in its own fingering — or, with ``refinger``, the
        cheapest other one — that rehearses cleanly, or else the first in which every note
        sounds once and no other key sounds (a neighbour touched): its notes (refingered),
        pose, press parameters (the rehearsed delay, velocities and release), hand press
        and what it played (for the adjustments). None if no fingering does, or the notes
        do not end together (the hand holds them all). Cached: a piece repeats its chords."""
        if max(n.offset for n in chord.notes) - min(n.offset for n in chord.notes) > HAND_OFFSETS:
            return None
        key = (tuple((n.pitch, n.finger, n.velocity) for n in chord.notes), refinger, tuple(ignore))
        if key not in self._hand_presses:
            self._hand_presses[key] = self._search_hand_press(chord, previous, ignore, refinger)
        found = self._hand_presses[key]
        if found is None:
            return None
        combo, pose, params, press, r = found
        played = (f"fingers {'-'.join(map(str, combo))}, velocity {'/'.join(str(v) for v in r.velocity)}"
                  + (f", touching {', '.join(note_name(k) for k in r.touched)}" if r.touched else ""))
        return [replace(n, finger=f) for n, f in zip(chord.notes, combo)], pose, list(params), press, played

    def _search_hand_press(self, chord: _Chord, previous: np.ndarray | None, ignore: list[int], refinger: bool
                           ) -> tuple[tuple[int, ...], np.ndarray, list[PressParams], HandPress, Rehearsal] | None:
        """:meth:`_hand_pressed`'s search, as (fingers, pose, press parameters, hand press,
        rehearsal)."""
        fingerings = [(tuple(chord.fingers), chord.notes)] + (self._refingerings(chord) if refinger else [])
        tried: dict[tuple[int, ...], tuple | None] = {}
        for strict in (True, False):
            for combo, notes in fingerings:
                if combo not in tried:
                    tried[combo] = self._hand_press_for(notes, previous, ignore)
                found = tried[combo]
                if found is not None and (found[0].clean or not strict):
                    r, pose, params, press = found
                    return combo, pose, params, press, r
        return None

    def _hand_press_for(self, notes: list[Note], previous: np.ndarray | None, ignore: list[int]
                        ) -> tuple[Rehearsal, np.ndarray, list[PressParams], HandPress] | None:
        """The hand press of ``notes`` as fingered whose rehearsed mean velocity comes
        nearest the notes' mean, with its rehearsal, pose and press parameters. At each
        hover height of hand.HEIGHTS in turn — higher only while the fastest descent the
        mount allows still plays too softly — the descent time is searched: each
        rehearsal's time scaled by the ratio of the key speed it played to the one asked
        for. None without a hand pose, or if a note did not sound once, another key
        sounded or a key did not come up at the lift."""
        curve = self.scene.sensing.curve
        kb = self.scene.keyboard
        want = float(np.mean([n.velocity for n in notes]))
        params = [self.press.press_params(n.finger, n.velocity) for n in notes]
        white = next((n for n in notes if not kb.key(n.pitch).black), notes[0])
        key = kb.key(white.pitch)
        # The key speed the velocity asks for, where the fingertip meets its key.
        speed = float(curve.speed(want)) * (key.length - hand.DEPTH) / key.length
        best = None
        for extra in hand.HEIGHTS:
            height = self.ik.spec.height + extra
            pose = self._hand_pose(notes, previous, height)
            if pose is None:
                continue
            depth = self._hand_press(notes, 1.0, height).depth
            press = self._hand_press(notes, hand.time_for_speed(speed, height, depth), height)
            fastest = sounded = False
            for _ in range(HAND_SEARCH):
                r, release = rehearse_hand_press(self, pose, notes, params, press, ignore)
                if not all(v > 0 for v in r.velocity) or r.strays or r.doubled or not math.isfinite(release):
                    break
                sounded = True
                played = float(np.mean(r.velocity))
                if best is None or abs(played - want) < abs(best[0] - want):
                    best = (played, r, release, press, pose)
                if abs(played - want) <= HAND_VELOCITY_TOLERANCE:
                    break
                # Velocity is logarithmic in key speed: scale the time by the speed ratio.
                ratio = float(curve.speed(played) / curve.speed(want))
                scaled = self._hand_press(notes, press.time * ratio, height)
                fastest = abs(scaled.time - press.time) < 1e-4
                if fastest:
                    break  # at the mount's limits
                press = scaled
            if not sounded or not fastest or best[0] >= want - HAND_VELOCITY_TOLERANCE:
                break  # higher up only when it sounded, too softly, as fast as the mount allows
        if best is None:
            return None
        _, r, release, press, pose = best
        delay = float(np.mean(r.delay))  # the chord's notes sound around the onset
        # The fingers' own velocity ranges do not bound the hand: the velocity asked for stands.
        return r, pose, [replace(p, velocity=n.velocity, clamped=False, delay=delay, release=release, releases=(),
                                 hold=(), expected_velocity=v, lift=press.lift, time_from_start=press.time)
                         for n, p, v in zip(notes, params, r.velocity)], press

    def _hold_in(self, pose: np.ndarray, note: Note, params: PressParams, at_note_on: tuple[float, ...]
                 ) -> tuple[float, ...]:
        """The hold reference for ``note`` pressed from ``pose``, as calibration makes it
        (where the press actuators were at the note-on, HOLD_PUSH further along the
        press), in the convention of :class:`PressParams` (relative to the finger's own
        press pose, which :meth:`_sample` shifts back onto ``pose``)."""
        idx, goal_of = self._press_joints(note.finger)
        try:
            own = self.poses.hover(note.finger, note.pitch)[idx]
        except ConfigError:
            own = pose[idx]
        base = pose[idx]
        act = (lambda j: j) if len(idx) == 1 else (lambda j: np.array([j[0], j[1] + j[2]]))
        held = hold_reference(np.asarray(at_note_on), act(base), act(base + goal_of(params) - own))
        return tuple(float(x) for x in held - act(base) + act(own))

    def _move(self, a: np.ndarray, b: np.ndarray, over: bool = False) -> JointTrajectory:
        """PTP from ``a`` to ``b``. When the mount travels far along the keyboard the hand
        goes over the keys: the mount up, across and down, three PTPs, with the fingers as
        they were until the descent, when they take their new posture. With ``over``, or
        when a fingertip would sweep along the keys (:meth:`_sweeping`), the hand goes up
        even where it stays, and the fingers change posture up there before it comes down
        (cached: pieces return to the same poses)."""
        key = (a.tobytes(), b.tobytes(), over)
        if key not in self._moves:
            if len(self._moves) > 4096:
                self._moves.clear()
            self._moves[key] = self._plan_move(a, b, over)
        return self._moves[key]

    def _sweeping(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether a fingertip near the keys at both ends moves more than HOP along them from
        ``a`` to ``b``: moved straight, it would catch the keys on the way."""
        rot = self.scene.keyboard_pose.rotation()
        low = self.scene.keyboard_pose.z + self.scene.keyboard.dims.black_rise + 2.0 * self.ik.spec.height
        for f in range(1, 6):
            ta, tb = self.ik.fingertip(a, f), self.ik.fingertip(b, f)
            if max(ta[2], tb[2]) < low and float(np.linalg.norm((rot.T @ (tb - ta))[:2])) > HOP:
                return True
        return False

    def _plan_move(self, a: np.ndarray, b: np.ndarray, over: bool) -> JointTrajectory:
        names = self.ik.joint_names
        across_keys = self.scene.keyboard_pose.rotation()[:2, 0]
        travel = abs(float(np.dot(b[self._mount_xy] - a[self._mount_xy], across_keys)))
        over = over or self._sweeping(a, b)
        if travel <= HOP and not over:
            return ptp(a, b, self.limits, joint_names=names)
        # The mount goes up, across and down; the rest of the hand changes posture as it
        # comes down over the new keys.
        mount = list(self._mount_xy) + [self._mount_z]
        rest = [i for i in range(len(names)) if i not in mount]
        m_names, r_names = tuple(names[i] for i in mount), tuple(names[i] for i in rest)
        # Across at one height above both poses: the hand comes down only over the new keys.
        up_a, top_b = a[mount].copy(), b[mount].copy()
        up_a[2] = top_b[2] = max(a[self._mount_z], b[self._mount_z]) + (OVER_HEIGHT if over else HOP_HEIGHT)
        legs = [ptp(x, y, self.limits, joint_names=m_names) for x, y in ((a[mount], up_a), (up_a, top_b), (top_b, b[mount]))]
        # Not blended: legs at full speed leave no room for a blend window within the limits
        # (measured: no junction blends at 80-100 % speed, and legs slowed to 70 % so that
        # they blend take longer than these unblended ones).
        posture = ptp(a[rest], b[rest], self.limits, joint_names=r_names)
        if over:
            # Over the keys the fingers change posture; the hand comes down once they have,
            # and have caught up with it (their servos lag).
            wait = posture.duration + SETTLE - legs[1].duration
            if wait > 1e-9:
                still = np.zeros((2, len(mount)))
                legs.insert(2, JointTrajectory(m_names, [0.0, wait], np.tile(top_b, (2, 1)), still, still))
            path = JointTrajectory.concatenate([leg for leg in legs if leg.duration > 0] or legs[:1])
            return JointTrajectory.stack([(path, 0.0), (posture, legs[0].duration)], names)
        path = JointTrajectory.concatenate([leg for leg in legs if leg.duration > 0] or legs[:1])
        return JointTrajectory.stack([(path, 0.0), (posture, max(0.0, path.duration - legs[-1].duration))], names)

    def _free(self, params: list[PressParams], release: np.ndarray) -> np.ndarray:
        """Per note, seconds from the start of its lift until its finger is back at its
        hover pose and its key is up: the lift, or the longest release the calibration
        measured when the key lingers longer (the finger lags its lifting reference)."""
        longest = np.array([max((r for _, r in p.releases), default=rel) for p, rel in zip(params, release)])
        lift = np.array([p.lift if math.isfinite(p.lift) else self.lift for p in params])
        return np.maximum(lift, np.maximum(release, longest))

    def _requirements(self, chords, notes, note_chord, delay, free):
        """The λ constraints and, per note, the chord before which it must be released.

        Returns (required, written, pairs, need_by): ``λ · written[j] ≥ required[j]`` for
        every j, written[j] being the time from chord ``pairs[j][0]`` to chord ``pairs[j][1]`` —
        a chord's press needs the previous chord sounded, the hand moved and settled; a
        note whose finger (or hand) the next chord needs must have sounded MIN_HOLD and
        been lifted before that chord's move. Written durations are not constraints: a
        note is released early, and the report says so, when the next chord needs it."""
        lead = _leads(note_chord, delay, len(chords))
        onset = np.array([c.onset for c in chords])
        move = np.array([c.move.duration if c.move is not None else 0.0 for c in chords])
        required, written, pairs = [], [], []
        for k in range(1, len(chords)):
            # Without a move the fingers press independently; onsets stay MIN_IOI apart.
            required.append(max(MIN_IOI, AFTER_HIT + move[k] + SETTLE + lead[k] if move[k] > 0 else 0.0))
            written.append(onset[k] - onset[k - 1])
            pairs.append((k - 1, k))
        need_by: list[int | None] = [None] * len(notes)
        for i, n in enumerate(notes):
            # The first later chord that needs this finger, or moves the hand.
            for k in range(note_chord[i] + 1, len(chords)):
                if i in chords[k].held:  # held down through this chord's move (legato)
                    continue
                if n.finger in chords[k].fingers or move[k] > 0:
                    need_by[i] = k
                    # The finger comes to rest at its hover pose (SETTLE) before it presses again.
                    required.append(MIN_HOLD + free[i] + move[k] + SETTLE + lead[k])
                    written.append(onset[k] - n.onset)
                    pairs.append((note_chord[i], k))
                    break
        return np.array(required), np.array(written), pairs, need_by

    @staticmethod
    def _fastest(required: np.ndarray, written: np.ndarray) -> float:
        """The smallest λ the hand allows (thesis eq. 3.5: the shortest whole note every
        segment fits into, a segment's note value being its written length in seconds)."""
        ok = written > 1e-9
        fastest = whole_note_length(required[ok], 1.0 / written[ok]) if ok.any() else 0.0
        return max(float(fastest), 1e-3)

    @staticmethod
    def _tempo(fastest: float, want: float | None, written_bpm: float, strict: bool) -> float:
        """λ: ``want`` (None: as fast as possible) unless the hand needs more."""
        if want is None:
            return fastest
        if fastest > want * (1 + 1e-9):
            if strict:
                raise TempoError(f"too fast for the hand: it plays this at most at {written_bpm / fastest:.1f} BPM, "
                                 f"not {written_bpm / want:.1f} (drop --strict to slow down, or use --tempo max)")
            return fastest
        return want

    def _schedule(self, chords, notes, note_chord, params, delay, release, at, factor, need_by) -> list[PlannedNote]:
        """Notes at their chords' times ``at`` (relative), held ``factor`` times as long as written."""
        origin = LEAD_IN + max(delay) - float(np.min(at))
        lead = _leads(note_chord, delay, len(chords))
        free = self._free(params, release)
        planned = []
        for i, n in enumerate(notes):
            onset = origin + at[note_chord[i]] + factor * (n.onset - chords[note_chord[i]].onset)
            offset = onset + factor * n.duration
            shortened = 0.0
            k = need_by[i]
            if k is not None:
                c = chords[k]
                move = c.move.duration if c.move is not None else 0.0
                latest = origin + at[k] - lead[k] - move - SETTLE - free[i] + release[i]
                if offset > latest:
                    shortened = offset - latest
                    offset = latest
            # A note sounds at least MIN_HOLD, so its press has reached the key.
            offset = max(offset, onset + MIN_HOLD)
            lift = offset - _release(params[i], release[i], offset - onset)
            if k is not None:  # a longer release starts the lift sooner, never later than the next chord allows
                lift = min(lift, latest - release[i])
            planned.append(PlannedNote(n, onset, offset, onset - delay[i], lift, params[i], note_chord[i], shortened))
        return planned

    def _sample(self, chords, planned) -> tuple[np.ndarray, np.ndarray]:
        end = max(p.offset for p in planned) + self.lift + TAIL
        dt = 1.0 / self.control_rate
        times = np.arange(0.0, end + dt / 2, dt)
        q = np.tile(chords[0].pose, (times.size, 1))
        # Base: hold each pose, move to the next one ending SETTLE before its first press.
        starts = {}
        for p in planned:
            starts[p.chord] = min(starts.get(p.chord, math.inf), p.press_start)
        for k in range(1, len(chords)):
            c = chords[k]
            if c.move is None:  # the same pose as the chord before
                continue
            end_k = starts[k] - SETTLE
            begin = end_k - c.move.duration
            inside = (times >= begin) & (times < end_k)
            q[inside] = c.move.sample(times[inside] - begin).positions
            q[times >= end_k] = c.pose
        # Presses on top: quintic to the waypoint, stopped at the note-on, eased to the
        # gentle hold reference, held, lifted.
        for k, c in enumerate(chords):
            if c.hand_press is not None:  # the mount presses: every note of the chord at once
                mine = [p for p in planned if p.chord == k]
                start, release = min(p.press_start for p in mine), min(p.release_start for p in mine)
                q[:, self._mount_z] -= hand.descent(times, c.hand_press, start, release)
                # Each finger holds its key down, flexing as its own press does.
                hold = hand.FLEX * hand.holding(times, c.hand_press, start, release)
                for p in mine:
                    idx, goal_of = self._press_joints(p.note.finger)
                    try:
                        own = self.poses.hover(p.note.finger, p.note.pitch)[idx[0]]
                    except ConfigError:
                        continue
                    q[:, idx[0]] += np.sign(goal_of(p.params)[0] - own) * hold
        for p in planned:
            if chords[p.chord].hand_press is not None:
                continue
            idx, goal_of = self._press_joints(p.note.finger)
            base = chords[p.chord].pose[idx]
            # The press moves the joints as it did from the finger's own press pose.
            try:
                own, has_own = self.poses.hover(p.note.finger, p.note.pitch)[idx], True
            except ConfigError:
                own, has_own = base, False
            goal = base + goal_of(p.params) - own
            T = p.params.time_from_start
            stop = min(T, p.onset - p.press_start + FREEZE_AFTER)
            reached = smoothstep5(stop / T)
            frozen = base + reached * (goal - base)
            held = base + _hold_joints(p.params.hold) - own if p.params.hold else frozen
            # Spread, a finger's tip sweeps sideways as it flexes: its abduction follows the
            # press so that it sweeps as in its own press pose.
            if has_own and p.note.finger != 1 and not self._trained(chords[p.chord].pose, p.note):
                sweep = self._sweep(chords[p.chord].pose, p.note, idx, frozen, own + reached * (goal_of(p.params) - own))
                j4 = chords[p.chord].pose[self._abduction[p.note.finger]]
                idx = idx + [self._abduction[p.note.finger]]
                base, goal = np.append(base, j4), np.append(goal, j4 + sweep / max(reached, 1e-6))
                frozen, held = np.append(frozen, j4 + sweep), np.append(held, j4 + sweep)
            a, b, h, r, e = np.searchsorted(times, [p.press_start, p.press_start + stop, p.press_start + stop + HOLD_EASE,
                                                    p.release_start, p.release_start + self.lift])
            h = min(h, r)
            seg = smoothstep5((times[a:b] - p.press_start) / T)
            q[a:b, idx] += seg[:, None] * (goal - base)
            seg = smoothstep5((times[b:h] - p.press_start - stop) / HOLD_EASE)
            q[b:h, idx] += (frozen - base) + seg[:, None] * (held - frozen)
            q[h:r, idx] += held - base
            seg = smoothstep5((times[r:e] - p.release_start) / self.lift)
            q[r:e, idx] += (1.0 - seg)[:, None] * (held - base)
        return times, q

    def _sweep(self, pose: np.ndarray, note: Note, idx: list[int], frozen: np.ndarray, own_frozen: np.ndarray
               ) -> float:
        """The change of ``note``'s finger abduction (J4) that makes its tip, pressed from
        ``pose`` to its note-on (press joints at ``frozen``), as far along the keyboard
        from where it hovered as the same press moves it from its own press pose (press
        joints at ``own_frozen``); within the joint's range."""
        along = self.scene.keyboard_pose.rotation()[:, 0]
        f, j = note.finger, self._abduction[note.finger]
        side = lambda q: float(self.ik.fingertip(q, f) @ along)  # noqa: E731
        own_pose = self.poses.hover(f, note.pitch)
        pressed_own = own_pose.copy()
        pressed_own[idx] = own_frozen
        want = side(pressed_own) - side(own_pose)
        q = pose.copy()
        q[idx] = frozen
        start = side(pose)
        lo, hi = self._abduction_range[note.finger]
        for _ in range(3):  # Newton steps on the tip's sideways offset
            off = side(q) - start - want
            dq = q.copy()
            dq[j] += 1e-4
            slope = (side(dq) - start - want - off) / 1e-4
            if abs(slope) < 1e-6:
                break
            q[j] = min(max(q[j] - off / slope, lo), hi)
        return float(q[j] - pose[j])


def _faults(notes: list[Note], r: Rehearsal) -> str:
    silent = [note_name(n.pitch) for n, v in zip(notes, r.velocity) if v == 0]
    parts = ([f"{', '.join(silent)} did not sound"] if silent else []) + (
        [f"{', '.join(note_name(k) for k in r.strays)} sounded too"] if r.strays else []) + (
        [f"a finger touched {', '.join(note_name(k) for k in r.touched)}"] if r.touched else []) + (
        [f"{', '.join(note_name(k) for k in r.doubled)} sounded twice"] if r.doubled else [])
    return "; ".join(parts) or "clean"


def _earliest(n_chords: int, required: np.ndarray, pairs: list[tuple[int, int]]) -> np.ndarray:
    """Chord times (from the first) when each chord is played as soon as every constraint
    ``t[b] - t[a] ≥ required`` allows (pairs run forward: a < b)."""
    t = np.zeros(n_chords)
    into: dict[int, list[tuple[int, float]]] = {}
    for (a, b), r in zip(pairs, required):
        into.setdefault(b, []).append((a, float(r)))
    for b in range(1, n_chords):
        t[b] = max(t[a] + r for a, r in into[b])
    return t


def _hold_joints(hold: tuple[float, ...]) -> np.ndarray:
    """Press-actuator values (J3, J0) or (J4,) as the joints a press moves (J3, J2, J1 = J0/2)."""
    return np.array([hold[0], hold[1] / 2, hold[1] / 2]) if len(hold) == 2 else np.array(hold)


def _leads(note_chord: list[int], delay: np.ndarray, n_chords: int) -> np.ndarray:
    """Per chord, the longest press delay among its notes: how early its first press starts."""
    lead = np.zeros(n_chords)
    np.maximum.at(lead, np.asarray(note_chord, dtype=int), delay)
    return lead


def _delay(model: PressModel, p: PressParams) -> float:
    return p.delay if math.isfinite(p.delay) else model.hit_delay(p.finger, p)


def _release(params: PressParams, release: float, sounding: float) -> float:
    """Seconds from the lift to the note-off of a note sounding ``sounding`` s: the hold
    (from the eased hold to the lift) depends on the release, which depends on the hold —
    a few fixed-point steps from the long hold's ``release``."""
    r = release
    for _ in range(3 if params.releases else 0):
        r = params.release_after(max(sounding - HOLD_EASE - r, 0.0))
    return r


def _tempo_mode(tempo: "str | float") -> tuple[str, float | None]:
    if isinstance(tempo, str):
        t = tempo.strip().lower()
        if t in ("score", "max"):
            return t, None
        try:
            tempo = float(t)
        except ValueError:
            raise ConfigError(f"tempo must be 'score', 'max' or a number of BPM, got {tempo!r}") from None
    if not (tempo > 0 and math.isfinite(tempo)):
        raise ConfigError(f"tempo must be a positive number of BPM, got {tempo}")
    return "bpm", float(tempo)


def plan_performance(score: Score, scene: Scene, press_model: PressModel | None = None, tempo: "str | float" = "score",
                     strict: bool = False, scaling: bool = True, rehearse: bool | None = None) -> Plan:
    """Plan ``score`` on ``scene`` (see :class:`Planner`)."""
    return Planner(scene, press_model, rehearse=rehearse).plan(score, tempo=tempo, strict=strict, scaling=scaling)
