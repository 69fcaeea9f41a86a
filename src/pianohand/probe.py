"""Find a keyboard hidden at an unknown pose by pressing keys and listening to the MIDI.

The hand starts from the nominal keyboard pose as a rough guess. For each key to locate it
(1) presses at the guess and walks along the keyboard until that key sounds, (2) walks
toward the player until nothing sounds and bisects the key's front edge, (3) bisects
where the key starts and stops sounding across its width. The two side boundaries are
symmetric, so their midpoint lies on the key's centre line whatever the fingertip's width;
the front edge is found with the fingertip's edge offset measured once on a keyboard of
known pose (:func:`calibrate_edge_offset`). The thesis' two-key formula and a least-squares
fit over all keys then give the pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pianohand.errors import ConfigError
from pianohand.hand.fingers import Finger, parse_finger
from pianohand.keyboard.localize import LineObservation, PlanarPose, fit_pose, two_key_origin
from pianohand.keyboard.notes import is_black, note_name
from pianohand.motion import smoothstep5
from pianohand.keyboard.layout import Keyboard
from pianohand.scene import KeyboardPose, Scene, build_scene
from pianohand.sim import Simulator

HOVER = 0.012  # fingertip skin above the white tops between presses (m)
DESCENT = 0.025  # how far a press goes down (m)
DESCENT_SPEED = 0.12  # m/s
TOLERANCE = 2e-5  # bisection stops below this interval (m)
SETTLE = 0.15  # hold still after a move before pressing (s)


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
        where the fingertip was (measured) when it started down."""
        target = np.asarray(xy, dtype=float) - self._tip0[:2]
        dist = float(np.linalg.norm(target - self._mount_now()[:2]))
        self._goto(target, self._z_hover, max(0.06, 0.25 * math.sqrt(dist / 0.05)))
        self._goto(target, self._z_hover, SETTLE)
        at = self.tip_xy()
        notes = self._goto(target, self._z_hover - DESCENT, DESCENT / DESCENT_SPEED)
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
    a_at, b_at = a, b
    while np.linalg.norm(b - a) > TOLERANCE:
        mid = (a + b) / 2
        notes, at = prober.press_at(mid)
        if note in notes:
            a, a_at = mid, at
        else:
            b, b_at = mid, at
    return (a_at + b_at) / 2


@dataclass(frozen=True)
class LocatedKey:
    note: int
    center: np.ndarray  # world xy on the key's centre line
    edge: np.ndarray  # world xy on the front edge (offset by the fingertip's edge offset)
    site: np.ndarray  # estimated world xy of the key's frame (front edge, centred)


def locate_key(prober: Prober, note: int, guess: PlanarPose, edge_offset: float, depth: float = 0.02) -> LocatedKey:
    """Find one white key's centre line and front edge by pressing around it."""
    kb = prober.scene.keyboard
    key = kb.key(note)
    if is_black(note):
        raise ConfigError(f"{note_name(note)} is black: locate white keys, whose front edges are free")
    c, s = math.cos(guess.yaw), math.sin(guess.yaw)
    along, toward = np.array([c, s]), np.array([-s, c])  # keyboard x and y axes (guess)
    pitch = kb.dims.white_pitch
    point = guess.to_world(np.array([key.site[0], depth]))
    # Walk along the keyboard until the key sounds.
    for _ in range(40):
        notes, _ = prober.press_at(point)
        whites = sorted(n for n in notes if not is_black(n))
        if note in notes:
            break
        if whites:
            steps = sum(1 for n in kb.notes if not is_black(n) and min(whites[0], note) <= n < max(whites[0], note))
            point = point + along * pitch * steps * (1 if whites[0] < note else -1)
        elif any(is_black(n) for n in notes):
            point = point - toward * 0.01  # on the black keys: come forward
        else:
            point = point + toward * 0.01  # in front of the keyboard: go in
    else:
        raise ConfigError(f"could not find {note_name(note)} by pressing around the expected place")
    # Front edge: step toward the player until the key no longer sounds, then bisect.
    outside = point
    for _ in range(20):
        outside = outside - toward * 0.01
        notes, _ = prober.press_at(outside)
        if note not in notes:
            break
    edge_raw = _bisect(prober, outside + toward * 0.01, outside, note)
    # Side boundaries at a fixed depth behind the edge.
    probe = edge_raw + toward * depth
    inside_ok, _ = prober.press_at(probe)
    if note not in inside_ok:
        raise ConfigError(f"{note_name(note)} did not sound {depth * 1e3:.0f} mm behind its front edge")
    left = _bisect(prober, probe, probe - along * pitch, note)
    right = _bisect(prober, probe, probe + along * pitch, note)
    center = (left + right) / 2
    # The key's direction is not observable from one key: use the guess (the caller refines it).
    return LocatedKey(note=note, center=center, edge=edge_raw, site=_site(center, edge_raw, toward, edge_offset))


def _site(center: np.ndarray, edge_raw: np.ndarray, toward: np.ndarray, edge_offset: float) -> np.ndarray:
    """Where a key's centre line meets its front edge; ``toward`` is the keyboard's y axis."""
    edge = edge_raw + toward * edge_offset
    return center - toward * float(np.dot(center - edge, toward))


def calibrate_edge_offset(finger: "Finger | int | str" = "ff", note: int = 60, hand: str = "builtin",
                          keyboard: str = "full") -> float:
    """How far in front of a key's real front edge the fingertip centre is when a press
    stops sounding it, measured on a keyboard at its known nominal pose."""
    scene = build_scene(keyboard=keyboard, hand=hand)
    prober = Prober(scene, parse_finger(finger))
    truth = _planar(scene.keyboard_pose, scene.keyboard)
    located = locate_key(prober, note, truth, edge_offset=0.0)
    return float(truth.to_keyboard(located.edge)[1] * -1.0)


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


def localize(scene: Scene, notes: list[int], finger: Finger, edge_offset: float) -> tuple[PlanarPose, PlanarPose, list[LocatedKey], int, float]:
    """Locate ``notes`` on the scene's keyboard starting from its nominal pose as a guess;
    return the two-key and the N-key poses of the keyboard frame."""
    if len(notes) < 2:
        raise ConfigError("localization needs at least two keys")
    kb = scene.keyboard
    notes = sorted(set(notes))
    for n in notes:
        kb.key(n)
    prober = Prober(scene, finger)
    guess = _planar(KeyboardPose(), kb)
    located = [locate_key(prober, n, guess, edge_offset) for n in notes]
    obs = []
    for k in located:
        obs.append(LineObservation(tuple(k.center), 0, kb.key(k.note).site[0]))
        obs.append(LineObservation(tuple(k.edge), 1, -edge_offset))
    n_key = fit_pose(obs, guess)
    # Two-key: the outermost keys' sites, with the front-edge direction from their centres.
    first, last = located[0], located[-1]
    axis = (last.center - first.center) / np.linalg.norm(last.center - first.center)
    toward = np.array([-axis[1], axis[0]])
    sites = [_site(k.center, k.edge, toward, edge_offset) for k in (first, last)]
    two = two_key_origin(sites[0], sites[1], np.array(kb.key(first.note).site[:2]), np.array(kb.key(last.note).site[:2]))
    return two, n_key, located, prober.presses, float(prober.sim.data.time)


def localize_hidden_keyboard(seed: int = 0, notes: list[int] | None = None, finger: "Finger | int | str" = "ff",
                             max_offset: float = 0.05, max_yaw: float = math.radians(10), keyboard: str = "full",
                             hand: str = "builtin", edge_offset: float | None = None) -> LocalizationResult:
    """Hide the keyboard at a seeded random pose, find it by pressing keys, and compare."""
    if max_offset < 0 or max_yaw < 0:
        raise ConfigError("max_offset and max_yaw must not be negative")
    finger = parse_finger(finger)
    rng = np.random.default_rng(seed)
    dx, dy = rng.uniform(-max_offset, max_offset, 2)
    yaw = float(rng.uniform(-max_yaw, max_yaw))
    hidden = KeyboardPose(float(dx), float(dy), 0.0, yaw)
    if edge_offset is None:
        edge_offset = calibrate_edge_offset(finger, hand=hand, keyboard=keyboard)
    scene = build_scene(keyboard=keyboard, hand=hand, keyboard_pose=hidden)
    notes = notes or [48, 60, 72, 84]
    two, n_key, located, presses, t = localize(scene, notes, finger, edge_offset)
    width = scene.keyboard.width
    return LocalizationResult(
        true_pose=hidden, two_key=_front_center(two, width), n_key=_front_center(n_key, width),
        located=tuple(located), presses=presses, sim_time=t,
    )
