"""Compose a keyboard and mounted hand(s) into one MuJoCo model, with names and ids for every stage.

World frame: x along the keyboard, y away from the player, z up; the nominal keyboard is
centred on x = 0 with its front edge on y = 0 and its white-key tops on z = 0.
"""

from __future__ import annotations

import copy
import math
import warnings
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import cached_property

import mujoco
import numpy as np

from pianohand.errors import ConfigError
from pianohand.hand.fingers import FINGERS, Finger, parse_finger
from pianohand.hand.models import load_hand
from pianohand.hand.mount import Mount
from pianohand.hand.postures import hand_posture
from pianohand.hand.rail import SIDES, add_hands_contact, placements
from pianohand.hand.shadow import prefix_for
from pianohand.hand.table import FingerParts, finger_table
from pianohand.keyboard.layout import Keyboard
from pianohand.keyboard.mjcf import add_keyboard, key_joint_name, key_site_name
from pianohand.keyboard.pedal import PEDAL, PEDAL_DROP
from pianohand.keyboard.sensing import VelocitySensing
from pianohand.room import add_room

#: Physics step (s). 1 ms resolves a 2 m/s key stroke across the 5 mm switch gap in
#: 2.5 steps and keeps the stiff key stops and hardened hand contacts stable.
DEFAULT_TIMESTEP = 0.001
SLEEP_TOLERANCE = 1e-5  # rad/s below which a resting key may sleep (MuJoCo: for 10 steps)
#: Forearm origin (mount at zero) relative to the nominal keyboard's front-centre point:
#: puts the hovering index fingertip about 2 cm above the white keys' front part.
DEFAULT_MOUNT_HOME = (0.0, -0.365, 0.095)


@contextmanager
def _quiet_attach():
    """Silence MuJoCo's notice about attaching with an empty prefix: hand names already
    carry their side's prefix (rh_, lh_), which is what the empty prefix keeps."""
    previous = mujoco.get_mju_user_warning()

    def handler(message: str) -> None:
        if "empty prefix" not in message:
            if previous is not None:
                previous(message)
            else:
                warnings.warn(message, RuntimeWarning, stacklevel=3)

    mujoco.set_mju_user_warning(handler)
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=".*empty prefix.*")
            yield
    finally:
        mujoco.set_mju_user_warning(previous)


@dataclass(frozen=True)
class KeyboardPose:
    """World pose of the keyboard's front-centre point (x, y, z) and its yaw about z (rad)."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    yaw: float = 0.0

    def frame_origin(self, keyboard: Keyboard) -> np.ndarray:
        """World position of the keyboard frame's origin (front edge of the lowest key slot)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        half = keyboard.width / 2
        return np.array([self.x - c * half, self.y - s * half, self.z])

    def rotation(self) -> np.ndarray:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def to_world(self, keyboard: Keyboard, points: np.ndarray) -> np.ndarray:
        """Keyboard-frame points (…, 3) in world coordinates."""
        return np.asarray(points) @ self.rotation().T + self.frame_origin(keyboard)


@dataclass(frozen=True)
class MountedHand:
    """One hand in the scene: which model, its name prefix, fingers and mount."""

    side: str
    prefix: str
    model: str
    mount: Mount
    home: tuple[float, float, float]
    fingers: dict[Finger, FingerParts] = field(repr=False)
    menagerie_root: str | None = None

    def finger(self, finger: "Finger | int | str") -> FingerParts:
        return self.fingers[parse_finger(finger)]

    @property
    def mount_joints(self) -> tuple[str, ...]:
        return tuple(Mount.joint_name(self.prefix, a) for a in self.mount.axes)

    @property
    def mount_actuators(self) -> tuple[str, ...]:
        return tuple(Mount.actuator_name(self.prefix, a) for a in self.mount.axes)

    @property
    def mount_velocity_actuators(self) -> tuple[str, ...]:
        return tuple(Mount.velocity_actuator_name(self.prefix, a) for a in self.mount.axes)


class Scene:
    """A compiled model of keyboard + hand(s); every later stage takes this object."""

    def __init__(
        self,
        model: mujoco.MjModel,
        keyboard: Keyboard,
        keyboard_pose: KeyboardPose,
        hands: tuple[MountedHand, ...],
        sensing: VelocitySensing,
    ):
        self.model = model
        self.keyboard = keyboard
        self.keyboard_pose = keyboard_pose
        self.hands = hands
        self.sensing = sensing
        notes = list(keyboard.notes)
        self.key_joint_ids = np.array([self.joint_id(key_joint_name(n)) for n in notes])
        self.key_qpos_adr = model.jnt_qposadr[self.key_joint_ids]
        self.key_site_ids = np.array([self.site_id(key_site_name(n)) for n in notes])
        self.pedal_qpos_adr = self.qpos_adr(PEDAL)
        self.pedal_actuator = self.actuator_id(PEDAL)

    @classmethod
    def default(cls, keyboard: str = "full", hand: str = "builtin") -> "Scene":
        """The standard scene: an 88-key keyboard and the built-in right hand on its mount."""
        return build_scene(keyboard=keyboard, hand=hand)

    # ----------------------------------------------------------------- ids
    def _id(self, kind: mujoco.mjtObj, name: str, what: str) -> int:
        i = mujoco.mj_name2id(self.model, kind, name)
        if i < 0:
            raise ConfigError(f"the scene has no {what} named {name!r}")
        return i

    def joint_id(self, name: str) -> int:
        return self._id(mujoco.mjtObj.mjOBJ_JOINT, name, "joint")

    def actuator_id(self, name: str) -> int:
        return self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, name, "actuator")

    def site_id(self, name: str) -> int:
        return self._id(mujoco.mjtObj.mjOBJ_SITE, name, "site")

    def body_id(self, name: str) -> int:
        return self._id(mujoco.mjtObj.mjOBJ_BODY, name, "body")

    def qpos_adr(self, joint: str) -> int:
        return int(self.model.jnt_qposadr[self.joint_id(joint)])

    @property
    def hand(self) -> MountedHand:
        """The hand planning works on: the only one, or the one :meth:`focus` chose (the
        right hand of two by default)."""
        return self.hands[0]

    def focus(self, side: str) -> "Scene":
        """The same scene (one model, shared) with ``side``'s hand as :attr:`hand`."""
        mine = [h for h in self.hands if h.side == side]
        if not mine:
            raise ConfigError(
                f"the scene has no {side} hand (it has {', '.join(h.side for h in self.hands)}): "
                "build it with side='both'"
            )
        out = copy.copy(self)
        out.hands = (mine[0], *(h for h in self.hands if h.side != side))
        return out

    def parked(self, qpos: np.ndarray, joints: "tuple[str, ...] | list[str]") -> np.ndarray:
        """``qpos`` with every hand none of whose joints are among ``joints`` (a hand no
        plan moves: the other one, while a chord of one hand is rehearsed) at the end of its
        slide along the keyboard on its own side, out of the other hand's way."""
        out = np.array(qpos, dtype=float)
        moved = set(joints)
        if len(self.hands) < 2:
            return out
        for h in self.hands:
            if moved.isdisjoint(h.mount_joints):
                lo, hi = h.mount.axis("x").range
                out[self.qpos_adr(h.mount_joints[0])] = hi if h.side == "right" else lo
        return out

    @cached_property
    def actuator_names(self) -> tuple[str, ...]:
        return tuple(mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(self.model.nu))

    @cached_property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_JOINT, i) for i in range(self.model.njnt))

    @cached_property
    def velocity_actuators(self) -> dict[int, int]:
        """Velocity feed-forward actuator id -> id of the position actuator on the same joint."""
        pairs = {}
        for h in self.hands:
            for v, p in zip(h.mount_velocity_actuators, h.mount_actuators):
                pairs[self.actuator_id(v)] = self.actuator_id(p)
        return pairs

    @cached_property
    def position_actuators(self) -> np.ndarray:
        """Ids of all position servos (every actuator but the velocity feed-forward ones)."""
        vel = set(self.velocity_actuators)
        return np.array([i for i in range(self.model.nu) if i not in vel])

    @property
    def timestep(self) -> float:
        return float(self.model.opt.timestep)

    # --------------------------------------------------------------- state
    def make_data(self, posture: str = "hover", fingers: dict | None = None) -> mujoco.MjData:
        """Data at rest: keys up, mounts at zero, each hand in ``posture`` (``fingers`` maps
        single fingers to other postures, e.g. ``{"mf": "curled"}``), servos holding it."""
        data = mujoco.MjData(self.model)
        for h in self.hands:
            q = hand_posture(posture, fingers=fingers)
            for joint, value in q.items():
                data.qpos[self.qpos_adr(h.prefix + joint)] = value
        mujoco.mj_forward(self.model, data)
        data.ctrl[:] = self.hold_ctrl(data)
        return data

    def hold_ctrl(self, data: mujoco.MjData) -> np.ndarray:
        """Controls that hold every servo where it is (velocity feed-forward zero)."""
        ctrl = np.zeros(self.model.nu)
        pos = self.position_actuators
        ctrl[pos] = data.actuator_length[pos]
        lo, hi = self.model.actuator_ctrlrange[:, 0], self.model.actuator_ctrlrange[:, 1]
        limited = self.model.actuator_ctrllimited.astype(bool)
        ctrl[limited] = np.clip(ctrl[limited], lo[limited], hi[limited])
        return ctrl

    def actuator_map(self, joint_names: "tuple[str, ...] | list[str]") -> tuple[np.ndarray, np.ndarray]:
        """``(A, c)`` with every position servo's length ``A @ q + c`` for ``q`` the named
        joints (the rest at their reference positions, a hand none of them moves
        :meth:`parked`): exact for joint and fixed-tendon
        transmissions, the only kinds the hands and mounts use. Velocity feed-forward rows
        are zero (the simulator fills them from the reference)."""
        m = self.model
        d = mujoco.MjData(m)
        adr = np.array([self.qpos_adr(n) for n in joint_names])

        rest = self.parked(m.qpos0, joint_names)

        def lengths(q: np.ndarray) -> np.ndarray:
            d.qpos[:] = rest
            d.qpos[adr] = q
            mujoco.mj_fwdPosition(m, d)
            return d.actuator_length.copy()

        c = lengths(np.zeros(adr.size))
        A = np.stack([lengths(np.eye(adr.size)[k]) - c for k in range(adr.size)], axis=1)
        vel = list(self.velocity_actuators)
        A[vel], c[vel] = 0.0, 0.0
        return A, c

    def key_angles(self, data: mujoco.MjData) -> np.ndarray:
        return data.qpos[self.key_qpos_adr].copy()

    def key_site(self, data: mujoco.MjData, note: int) -> np.ndarray:
        """World position of a key's site (front edge, centred, top surface)."""
        return data.site_xpos[self.key_site_ids[self.keyboard.key(note).index]].copy()

    def fingertip(self, data: mujoco.MjData, finger: "Finger | int | str", hand: int = 0) -> np.ndarray:
        """World position of a fingertip site."""
        return data.site_xpos[self.site_id(self.hands[hand].finger(finger).site)].copy()

    def describe(self) -> dict[str, object]:
        """Plain facts about the scene, for ``pianohand info``."""
        kb = self.keyboard
        hand_dofs = sum(1 for n in self.joint_names for h in self.hands if n.startswith(h.prefix) and "mount_" not in n)
        mount_dofs = sum(len(h.mount.axes) for h in self.hands)
        return {
            "keyboard": kb.describe(),
            "keys": kb.n_keys,
            "white keys": kb.n_white,
            "black keys": kb.n_keys - kb.n_white,
            "keyboard width (m)": round(kb.width, 4),
            "hands": ", ".join(f"{h.side} ({h.model})" for h in self.hands),
            "mount": ", ".join(
                f"{a.name} {a.range[0]:+.2f}..{a.range[1]:+.2f} {'m' if a.kind == 'slide' else 'rad'}"
                for a in self.hand.mount.axes
            ),
            "hand DoF": hand_dofs,
            "mount DoF": mount_dofs,
            "key DoF": kb.n_keys,
            "model DoF (nv)": self.model.nv,
            "actuators": self.model.nu,
            "timestep (s)": self.timestep,
        }


def build_scene(
    keyboard: "Keyboard | str | None" = None,
    hand: str = "builtin",
    keyboard_pose: KeyboardPose | None = None,
    mount: Mount | None = None,
    timestep: float = DEFAULT_TIMESTEP,
    sensing: VelocitySensing | None = None,
    side: str = "right",
    mount_home: tuple[float, float, float] = DEFAULT_MOUNT_HOME,
    menagerie_root: str | None = None,
    sleep: bool = True,
) -> Scene:
    """Compile keyboard + mounted hand(s) into a :class:`Scene`.

    ``keyboard`` is a :class:`Keyboard`, a preset name or a range ('36-84'); ``hand`` is
    'builtin' or 'menagerie'; ``side`` 'right', 'left' or 'both' (two carriages on one rail
    along the keyboard: :mod:`pianohand.hand.rail`). The mount's home stays put in the world whatever the keyboard pose, so a moved
    keyboard really is somewhere else for the hand. ``sleep``: keys at rest sleep (faster;
    see SLEEP_TOLERANCE).
    """
    if keyboard is None:
        kb = Keyboard()
    elif isinstance(keyboard, Keyboard):
        kb = keyboard
    else:
        kb = Keyboard.parse(str(keyboard))
    if not timestep > 0:
        raise ConfigError(f"timestep must be positive, got {timestep}")
    pose = keyboard_pose or KeyboardPose()
    mount = mount or Mount()
    sensing = sensing or VelocitySensing()
    if side not in SIDES:
        raise ConfigError(f"unknown hand side {side!r}: use one of {', '.join(SIDES)}")
    placed = placements(side, mount, mount_home)

    spec = mujoco.MjSpec()
    spec.modelname = "pianohand"
    spec.compiler.degree = False
    spec.option.timestep = timestep
    spec.option.impratio = 10
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    # Keys at rest sleep (resting on their top stops they would cost a limit constraint
    # each, every step) and wake when a finger touches them. The tolerance is far below
    # MuJoCo's default: with 1e-3 rad/s a key a finger let go of at the bottom of its
    # travel fell asleep before its spring could lift it, and its note stuck on; a
    # released key passes 1e-5 rad/s within a step.
    if sleep:
        spec.option.enableflags |= mujoco.mjtEnableBit.mjENBL_SLEEP
        spec.option.sleep_tolerance = SLEEP_TOLERANCE
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 720
    add_room(spec, floor_z=pose.z - PEDAL_DROP)
    add_keyboard(spec, kb, pos=tuple(pose.frame_origin(kb)), yaw=pose.yaw)

    for one, its_mount, home in placed:
        _add_mounted_hand(spec, hand, one, its_mount, home, menagerie_root)
    if len(placed) == 2:
        add_hands_contact(spec)
    with _quiet_attach():
        model = spec.compile()
    mounted = tuple(
        MountedHand(
            side=one,
            prefix=prefix_for(one),
            model=str(hand).lower(),
            mount=its_mount,
            home=tuple(float(v) for v in home),
            fingers=finger_table(prefix_for(one)),
            menagerie_root=menagerie_root,
        )
        for one, its_mount, home in placed
    )
    return Scene(model, kb, pose, mounted, sensing)


def _add_mounted_hand(
    spec: mujoco.MjSpec,
    hand: str,
    side: str,
    mount: Mount,
    mount_home: tuple[float, float, float],
    menagerie_root: str | None,
) -> None:
    prefix = prefix_for(side)
    hand_spec = load_hand(hand, side, menagerie_root)
    for body in hand_spec.bodies:
        if body.name:
            body.gravcomp = 1.0
    frame = mount.build(spec, prefix, np.asarray(mount_home, dtype=float))
    with _quiet_attach():
        frame.attach_body(hand_spec.body(f"{prefix}forearm"), "", "")


def build_hand_model(hand: MountedHand) -> mujoco.MjModel:
    """The mounted hand alone (no keyboard), with the scene's joint names and world frame:
    the kinematic model inverse kinematics works on."""
    spec = mujoco.MjSpec()
    spec.modelname = f"{hand.prefix}kinematics"
    spec.compiler.degree = False
    spec.option.impratio = 10  # as the hand's own spec, so attaching does not conflict
    _add_mounted_hand(spec, hand.model, hand.side, hand.mount, hand.home, hand.menagerie_root)
    with _quiet_attach():
        return spec.compile()


__all__ = ["DEFAULT_TIMESTEP", "KeyboardPose", "MountedHand", "Scene", "build_hand_model", "build_scene", "FINGERS"]
