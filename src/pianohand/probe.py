"""Find a keyboard hidden at an unknown pose by pressing keys and listening to the MIDI.

The hand starts from the nominal keyboard pose as a rough guess. For each key to locate it
(1) presses at the guess and walks along the keyboard until that key sounds, (2) walks
toward the player until nothing sounds and bisects the key's front edge, (3) bisects
where the key starts and stops sounding across its width. The two side boundaries are
symmetric, so their midpoint lies on the key's centre line whatever the fingertip's width;
the front edge is found with the fingertip's edge offset measured once on a keyboard of
known pose (:func:`calibrate_probe`). The thesis' two-key formula and a least-squares
fit over all keys then give the pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pianohand.errors import ConfigError
from pianohand.hand.fingers import Finger, parse_finger
from pianohand.keyboard.layout import Keyboard
from pianohand.keyboard.localize import LineObservation, PlanarPose, fit_pose, two_key_origin
from pianohand.keyboard.notes import is_black, note_name
from pianohand.motion import smoothstep5
from pianohand.scene import KeyboardPose, Scene, build_scene
from pianohand.sim import Simulator

HOVER = 0.012  # fingertip skin above the white tops between presses (m)
DESCENT = 0.025  # how far a press goes down (m)
DESCENT_SPEED = 0.12  # m/s
TOLERANCE = 2e-5  # bisection stops below this interval (m)
SETTLE = 0.15  # hold still after a move before pressing (s)
APPROACH = 0.001  # measure the fingertip this far above the white tops (m)


@dataclass
class Prober:
    """Moves one fingertip over the keyboard with the mount and presses straight down."""

    scene: Scene
    finger: Finger
    presses: int = 0
    sim: Simulator = field(init=False)

    def __post_init__(self) -> None:
        h = self.scene.hand
        d = self.scene.make_data(fingers={f: "curled" for f in h.fingers if f != self.finger})
        self.sim = Simulator(self.scene, d)
        self._mount_adr = [self.scene.qpos_adr(j) for j in h.mount_joints[:3]]
        self._mount_act = [self.scene.actuator_id(a) for a in h.mount_actuators[:3]]
        parts = h.finger(self.finger)
        self._tip_radius = parts.tip_radius
        # Tip position at mount zero: with yaw fixed the tip moves with the mount's x, y, z.
        self._tip0 = self.scene.fingertip(d, self.finger) - d.qpos[self._mount_adr]
        self._ctrl = self.scene.hold_ctrl(d)
        self._z_hover = self.scene.keyboard_pose.z + HOVER + self._tip_radius - self._tip0[2]
        self._goto(self._mount_now()[:2], self._z_hover, 0.2)

    def _mount_now(self) -> np.ndarray:
        return self._ctrl[self._mount_act].copy()

    def _goto(self, xy: np.ndarray, z: float, duration: float) -> set[int]:
        """Move the mount smoothly (quintic) to (xy, z); return the notes that sounded."""
        start = self._mount_now()
        goal = np.array([xy[0], xy[1], z])
        n = max(2, int(round(duration * self.sim.control_rate)) + 1)
        blend = smoothstep5(np.linspace(0.0, 1.0, n))
        ctrl = np.tile(self._ctrl, (n, 1))
        ctrl[:, self._mount_act] = start + np.outer(blend, goal - start)
        rec = self.sim.track(np.linspace(0.0, duration, n), ctrl)
        self._ctrl = ctrl[-1]
        return {e.note for e in rec.events if e.on}

    def tip_xy(self) -> np.ndarray:
        """Where the fingertip is now (forward kinematics of the actual joints)."""
        return self.scene.fingertip(self.sim.data, self.finger)[:2]

    def press_at(self, xy: np.ndarray) -> tuple[set[int], np.ndarray]:
        """Press straight down with the fingertip at world ``xy``; the notes that sounded and
        where the fingertip was (measured) just before it touched the keys."""
        target = np.asarray(xy, dtype=float) - self._tip0[:2]
        dist = float(np.linalg.norm(target - self._mount_now()[:2]))
        self._goto(target, self._z_hover, max(0.06, 0.25 * math.sqrt(dist / 0.05)))
        self._goto(target, self._z_hover, SETTLE)
        # Come down to just above the white tops, then measure: this is where it will touch.
        z_touch = self._z_hover - HOVER + APPROACH
        notes = self._goto(target, z_touch, (HOVER - APPROACH) / DESCENT_SPEED)
        at = self.tip_xy()
        notes |= self._goto(target, self._z_hover - DESCENT, (DESCENT - HOVER + APPROACH) / DESCENT_SPEED)
        notes |= self._goto(target, self._z_hover, 0.08)
        # Let the keys come back up before the next press.
        notes |= self._goto(target, self._z_hover, 0.08)
        self.presses += 1
        return notes, at


def _bisect(prober: Prober, inside: np.ndarray, outside: np.ndarray, note: int) -> np.ndarray:
    """Point where pressing stops sounding ``note``, between a point that sounds it and one
    that does not. The answer is the midpoint of the measured fingertip positions of the
    last sounding and the last silent press, not of the commanded ones."""
    a, b = np.asarray(inside, float), np.asarray(outside, float)
    a_at = b_at = None
    while np.linalg.norm(b - a) > TOLERANCE:
        mid = (a + b) / 2
        notes, at = prober.press_at(mid)
        if note in notes:
            a, a_at = mid, at
        else:
            b, b_at = mid, at
    if a_at is None:
        _, a_at = prober.press_at(a)
    if b_at is None:
        _, b_at = prober.press_at(b)
    return (a_at + b_at) / 2


def _boundary(prober: Prober, inside: np.ndarray, direction: np.ndarray, note: int, step: float) -> np.ndarray:
    """Walk from ``inside`` (which sounds ``note``) along ``direction`` in ``step``s until the
    note stops sounding, then bisect that last step."""
    last = np.asarray(inside, float)
    for _ in range(12):
        nxt = last + direction * step
        notes, _ = prober.press_at(nxt)
        if note not in notes:
            return _bisect(prober, last, nxt, note)
        last = nxt
    raise ConfigError(
        f"{note_name(note)} kept sounding {12 * step * 1e3:.0f} mm away: is the keyboard where it was guessed?"
    )


@dataclass(frozen=True)
class LocatedKey:
    note: int
    centers: tuple[np.ndarray, ...]  # measured world xy points on the key's centre line
    edge: np.ndarray  # world xy on the front edge (offset by the fingertip's edge offset)

    @property
    def center(self) -> np.ndarray:
        """The centre-line point nearest the front edge."""
        return self.centers[0]


def _find(prober: Prober, note: int, guess: PlanarPose, depth: float) -> np.ndarray:
    """A point (world xy) where pressing sounds ``note``, walking from its expected place."""
    kb = prober.scene.keyboard
    c, s = math.cos(guess.yaw), math.sin(guess.yaw)
    along, toward = np.array([c, s]), np.array([-s, c])
    point = guess.to_world(np.array([kb.key(note).site[0], depth]))
    whites_of = [n for n in kb.notes if not is_black(n)]
    for _ in range(40):
        notes, _ = prober.press_at(point)
        if note in notes:
            return point
        whites = sorted(n for n in notes if not is_black(n))
        if whites:
            hit = whites[0] if whites[0] > note else whites[-1]
            steps = whites_of.index(note) - whites_of.index(hit)
            point = point + along * kb.dims.white_pitch * steps
        elif any(is_black(n) for n in notes):
            point = point - toward * 0.01  # on the black keys: come forward
        else:
            point = point + toward * 0.01  # in front of the keyboard: go in
    raise ConfigError(f"could not find {note_name(note)} by pressing around the expected place")


#: Depths (m) behind the measured front edge at which a key's centre line is measured:
#: both inside the full-width front part of every white key.
CENTRE_DEPTHS = (0.02, 0.04)


def locate_key(prober: Prober, note: int, guess: PlanarPose, depths: tuple[float, ...] = CENTRE_DEPTHS) -> LocatedKey:
    """Find one white key's centre line and front edge by pressing around it.

    From where the key first sounds, the hand centres itself between the key's two side
    boundaries, bisects the front edge along the direction of the current ``guess``, and
    then measures the centre line again at each of ``depths`` behind that edge: the
    midpoint of the two side boundaries lies on the centre line whatever the fingertip's
    width, because both neighbours are the same kind of key.
    """
    if is_black(note):
        raise ConfigError(f"{note_name(note)} is black: locate white keys, whose front edges are free")
    pitch = prober.scene.keyboard.dims.white_pitch
    c, s = math.cos(guess.yaw), math.sin(guess.yaw)
    along, toward = np.array([c, s]), np.array([-s, c])  # keyboard x and y axes (guess)

    def centre_at(point: np.ndarray) -> np.ndarray:
        left = _boundary(prober, point, -along, note, pitch / 4)
        right = _boundary(prober, point, along, note, pitch / 4)
        return (left + right) / 2

    first = centre_at(_find(prober, note, guess, depths[0]))
    edge = _boundary(prober, first, -toward, note, 0.01)
    centres = []
    for depth in depths:
        probe = first + toward * (float(np.dot(edge - first, toward)) + depth)
        notes, _ = prober.press_at(probe)
        if note not in notes:
            raise ConfigError(f"{note_name(note)} did not sound {depth * 1e3:.0f} mm behind its front edge")
        centres.append(centre_at(probe))
    return LocatedKey(note=note, centers=tuple(centres), edge=edge)


def _site(center: np.ndarray, edge_raw: np.ndarray, toward: np.ndarray, edge_offset: float) -> np.ndarray:
    """Where a key's centre line meets its front edge; ``toward`` is the keyboard's y axis."""
    edge = edge_raw + toward * edge_offset
    return center - toward * float(np.dot(center - edge, toward))


@dataclass(frozen=True)
class ProbeCalibration:
    """How one fingertip's presses relate to the keys it finds, measured once on a
    keyboard of known pose (a tool calibration).

    ``edge_offset``: how far in front of a key's real front edge the fingertip centre is
    when a press stops sounding the key (about the fingertip's radius). ``lateral_offset``:
    world-x distance from a key's real centre line to the measured midpoint of its side
    boundaries (the finger leans a little to one side as it presses).
    """

    edge_offset: float
    lateral_offset: float = 0.0


def calibrate_probe(
    finger: "Finger | int | str" = "ff", note: int = 60, hand: str = "builtin", keyboard: str = "full"
) -> ProbeCalibration:
    """Measure a :class:`ProbeCalibration` by locating ``note`` on a keyboard at its nominal pose."""
    scene = build_scene(keyboard=keyboard, hand=hand, sleep=False)
    prober = Prober(scene, parse_finger(finger))
    truth = _planar(scene.keyboard_pose, scene.keyboard)
    located = locate_key(prober, note, truth)
    centre_x = scene.keyboard.key(note).site[0]
    lateral = float(np.mean([truth.to_keyboard(c)[0] - centre_x for c in located.centers]))
    return ProbeCalibration(edge_offset=-float(truth.to_keyboard(located.edge)[1]), lateral_offset=lateral)


def _planar(pose: KeyboardPose, keyboard: Keyboard) -> PlanarPose:
    """The keyboard frame's planar pose for a keyboard placed at ``pose``."""
    o = pose.frame_origin(keyboard)
    return PlanarPose(float(o[0]), float(o[1]), pose.yaw)


@dataclass(frozen=True)
class LocalizationResult:
    true_pose: KeyboardPose
    two_key: KeyboardPose
    n_key: KeyboardPose
    located: tuple[LocatedKey, ...]
    presses: int
    sim_time: float

    def position_error(self, est: KeyboardPose) -> float:
        return math.hypot(est.x - self.true_pose.x, est.y - self.true_pose.y)

    def yaw_error(self, est: KeyboardPose) -> float:
        return abs(math.remainder(est.yaw - self.true_pose.yaw, 2 * math.pi))


def _front_center(pose: PlanarPose, width: float) -> KeyboardPose:
    p = pose.to_world(np.array([width / 2, 0.0]))
    return KeyboardPose(float(p[0]), float(p[1]), 0.0, pose.yaw)


def _centres(k: LocatedKey, cal: ProbeCalibration) -> list[np.ndarray]:
    """A located key's centre-line points with the probe's lateral offset removed."""
    return [c - np.array([cal.lateral_offset, 0.0]) for c in k.centers]


def _observations(located: list[LocatedKey], keyboard: Keyboard, cal: ProbeCalibration) -> list[LineObservation]:
    obs = []
    for k in located:
        x = keyboard.key(k.note).site[0]
        obs += [LineObservation(tuple(c), 0, x) for c in _centres(k, cal)]
        obs.append(LineObservation(tuple(k.edge), 1, -cal.edge_offset))
    return obs


def _refine(guess: PlanarPose, located: list[LocatedKey], keyboard: Keyboard, cal: ProbeCalibration) -> PlanarPose:
    """The pose that best explains the keys found so far: with one key only its position
    is known, so the guess's yaw is kept; with two or more, a least-squares fit."""
    if len(located) >= 2:
        return fit_pose(_observations(located, keyboard, cal), guess)
    k = located[0]
    c, s = math.cos(guess.yaw), math.sin(guess.yaw)
    site = _site(_centres(k, cal)[0], k.edge, np.array([-s, c]), cal.edge_offset)
    model = guess.to_world(np.array(keyboard.key(k.note).site[:2]))
    return PlanarPose(guess.x + float(site[0] - model[0]), guess.y + float(site[1] - model[1]), guess.yaw)


def check_keys(keyboard: Keyboard, notes: list[int]) -> list[int]:
    """The distinct ``notes`` in order, after checking they are two or more white keys of
    ``keyboard``: localization presses the free front edges of white keys."""
    distinct = sorted(set(notes))
    if len(distinct) < 2:
        raise ConfigError("localization needs at least two different keys")
    for n in distinct:
        keyboard.key(n)
        if is_black(n):
            raise ConfigError(f"{note_name(n)} is black: locate white keys, whose front edges are free")
    return distinct


def localize(
    scene: Scene, notes: list[int], finger: Finger, cal: ProbeCalibration
) -> tuple[PlanarPose, PlanarPose, list[LocatedKey], int, float]:
    """Locate ``notes`` on the scene's keyboard starting from its nominal pose as a guess;
    return the two-key and the N-key poses of the keyboard frame.

    Keys are visited nearest-first from where the hand starts, and the guess is refined
    after each key, so a far key is looked for where the keys already found say it is.
    """
    kb = scene.keyboard
    notes = check_keys(kb, notes)
    prober = Prober(scene, finger)
    guess = _planar(KeyboardPose(), kb)
    start_x = float(prober.tip_xy()[0])
    todo = list(notes)
    located: list[LocatedKey] = []
    while todo:
        anchor = (
            [start_x] if not located else [float(guess.to_world(np.array(kb.key(k.note).site[:2]))[0]) for k in located]
        )
        todo.sort(key=lambda n: min(abs(float(guess.to_world(np.array(kb.key(n).site[:2]))[0]) - a) for a in anchor))
        located.append(locate_key(prober, todo.pop(0), guess))
        guess = _refine(guess, located, kb, cal)
    located.sort(key=lambda k: k.note)
    n_key = fit_pose(_observations(located, kb, cal), guess)
    # Two-key: the outermost keys' sites, with the front-edge direction from their centres.
    first, last = (_centres(k, cal)[0] for k in (located[0], located[-1]))
    axis = (last - first) / np.linalg.norm(last - first)
    toward = np.array([-axis[1], axis[0]])
    sites = [_site(c, k.edge, toward, cal.edge_offset) for c, k in ((first, located[0]), (last, located[-1]))]
    two = two_key_origin(
        sites[0], sites[1], np.array(kb.key(located[0].note).site[:2]), np.array(kb.key(located[-1].note).site[:2])
    )
    return two, n_key, located, prober.presses, float(prober.sim.data.time)


def localize_hidden_keyboard(
    seed: int = 0,
    notes: list[int] | None = None,
    finger: "Finger | int | str" = "ff",
    max_offset: float = 0.05,
    max_yaw: float = math.radians(10),
    keyboard: str = "full",
    hand: str = "builtin",
    calibration: ProbeCalibration | None = None,
) -> LocalizationResult:
    """Hide the keyboard at a seeded random pose, find it by pressing keys, and compare."""
    if max_offset < 0 or max_yaw < 0:
        raise ConfigError("max_offset and max_yaw must not be negative")
    finger = parse_finger(finger)
    rng = np.random.default_rng(seed)
    dx, dy = rng.uniform(-max_offset, max_offset, 2)
    yaw = float(rng.uniform(-max_yaw, max_yaw))
    hidden = KeyboardPose(float(dx), float(dy), 0.0, yaw)
    if calibration is None:
        calibration = calibrate_probe(finger, hand=hand, keyboard=keyboard)
    # Without sleeping keys: probing presses near a key's hinge and along its edges, where
    # a key woken by the touch answered differently (measured: 2 of 50 hidden poses were
    # then found 4-9 cm off, against none without sleep).
    scene = build_scene(keyboard=keyboard, hand=hand, keyboard_pose=hidden, sleep=False)
    notes = notes or [48, 60, 72, 84]
    two, n_key, located, presses, t = localize(scene, notes, finger, calibration)
    width = scene.keyboard.width
    return LocalizationResult(
        true_pose=hidden,
        two_key=_front_center(two, width),
        n_key=_front_center(n_key, width),
        located=tuple(located),
        presses=presses,
        sim_time=t,
    )


@dataclass(frozen=True)
class ErrorSummary:
    """Mean and worst of the position (m) and yaw (rad) errors of one method over trials."""

    mean_position: float
    worst_position: float
    mean_yaw: float
    worst_yaw: float


def summarize(results: list[LocalizationResult]) -> dict[str, ErrorSummary]:
    """Errors of the two-key and the N-key estimates over ``results``."""
    if not results:
        raise ConfigError("no localization results to summarize")
    out = {}
    for name in ("two_key", "n_key"):
        pos = np.array([r.position_error(getattr(r, name)) for r in results])
        yaw = np.array([r.yaw_error(getattr(r, name)) for r in results])
        out[name] = ErrorSummary(float(pos.mean()), float(pos.max()), float(yaw.mean()), float(yaw.max()))
    return out
