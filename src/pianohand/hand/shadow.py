"""The built-in Shadow Dexterous Hand E3M5, generated from a parameter table.

Kinematics, joint limits, masses, inertias, actuator gains and force ranges are the facts of
the E3M5 hand as published by Shadow Robot (Apache-2.0 description, MuJoCo Menagerie
numbers). Collision geometry is primitives only; the fingertips, a mesh in the reference
model, are capsules here. The forearm frame: +z from the wrist toward the fingers, -y the
palm normal, +x the thumb side of a right hand.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import mujoco

from pianohand import collision
from pianohand.errors import ConfigError

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]

# Joint defaults of the reference model.
JOINT_DAMPING = 0.05
JOINT_ARMATURE = 0.0002
JOINT_FRICTIONLOSS = 0.01
WRIST_DAMPING = 0.5
# Hardened plastic contacts.
PLASTIC_SOLIMP = (0.5, 0.99, 0.0001)
PLASTIC_SOLREF = (0.005, 1.0)


@dataclass(frozen=True)
class JointSpec:
    name: str  # without the hand prefix, e.g. "FFJ3"
    axis: Vec3
    range: tuple[float, float]
    damping: float = JOINT_DAMPING


@dataclass(frozen=True)
class ActuatorSpec:
    """A position servo on a joint or a fixed tendon (names without the hand prefix)."""

    name: str
    target: str
    kp: float
    ctrlrange: tuple[float, float]
    forcerange: tuple[float, float]
    tendon: bool = False


@dataclass(frozen=True)
class GeomSpec:
    type: str  # "box" | "capsule" | "cylinder" | "sphere"
    size: tuple[float, ...]
    pos: Vec3 = (0.0, 0.0, 0.0)
    quat: Quat = (1.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class LinkSpec:
    """A body: its pose in the parent, inertia, joint and collision primitives."""

    name: str
    parent: str | None
    pos: Vec3
    mass: float
    ipos: Vec3
    diaginertia: Vec3
    iquat: Quat = (1.0, 0.0, 0.0, 0.0)
    quat: Quat = (1.0, 0.0, 0.0, 0.0)
    joint: JointSpec | None = None
    geoms: tuple[GeomSpec, ...] = field(default_factory=tuple)


# Fingertip sites: the centre of each distal phalanx's rounded end (distal body frame),
# and the radius of the skin around it. Shared with the Menagerie loader.
FINGER_TIP = (0.0, 0.0, 0.024)
THUMB_TIP = (0.0, 0.0, 0.0255)
FINGER_TIP_RADIUS = 0.008
THUMB_TIP_RADIUS = 0.0095

_KNUCKLE_INERTIA = dict(
    mass=0.008, ipos=(0.0, 0.0, 0.0), iquat=(0.5, 0.5, -0.5, 0.5), diaginertia=(3.2e-07, 2.6e-07, 2.6e-07)
)
_Z90 = (1.0, 0.0, 0.0, 1.0)  # 90 degrees about z (normalised by MuJoCo)


def _finger(code: str, parent: str, knuckle_pos: Vec3, j4_axis: Vec3) -> list[LinkSpec]:
    c = code.upper()
    return [
        LinkSpec(
            f"{code}knuckle",
            parent,
            knuckle_pos,
            **_KNUCKLE_INERTIA,
            joint=JointSpec(f"{c}J4", j4_axis, (-0.349066, 0.349066)),
            geoms=(GeomSpec("cylinder", (0.009, 0.009), quat=(1.0, 0.0, 1.0, 0.0)),),
        ),
        LinkSpec(
            f"{code}proximal",
            f"{code}knuckle",
            (0.0, 0.0, 0.0),
            0.03,
            (0.0, 0.0, 0.0225),
            (1e-05, 9.8e-06, 1.8e-06),
            iquat=_Z90,
            joint=JointSpec(f"{c}J3", (1.0, 0.0, 0.0), (-0.261799, 1.5708)),
            geoms=(GeomSpec("capsule", (0.009, 0.02), pos=(0.0, 0.0, 0.025)),),
        ),
        LinkSpec(
            f"{code}middle",
            f"{code}proximal",
            (0.0, 0.0, 0.045),
            0.017,
            (0.0, 0.0, 0.0125),
            (2.7e-06, 2.6e-06, 8.7e-07),
            iquat=_Z90,
            joint=JointSpec(f"{c}J2", (1.0, 0.0, 0.0), (0.0, 1.5708)),
            geoms=(GeomSpec("capsule", (0.009, 0.0125), pos=(0.0, 0.0, 0.0125)),),
        ),
        LinkSpec(
            f"{code}distal",
            f"{code}middle",
            (0.0, 0.0, 0.025),
            0.013,
            (0.0, 0.0, 0.0130769),
            (1.28092e-06, 1.12092e-06, 5.3e-07),
            iquat=_Z90,
            joint=JointSpec(f"{c}J1", (1.0, 0.0, 0.0), (0.0, 1.5708)),
            geoms=(GeomSpec("capsule", (FINGER_TIP_RADIUS, 0.008), pos=(0.0, 0.0, 0.016)),),
        ),
    ]


def _links() -> list[LinkSpec]:
    links = [
        LinkSpec(
            "forearm",
            None,
            (0.0, 0.0, 0.0),
            3.0,
            (0.0, 0.0, 0.09),
            (0.0138, 0.0138, 0.00744),
            geoms=(
                GeomSpec("cylinder", (0.07, 0.0914), pos=(0.0, 0.0, 0.0914)),
                GeomSpec("box", (0.035, 0.035, 0.035), pos=(0.0, -0.01, 0.181), quat=(0.924909, 0.0, 0.380188, 0.0)),
            ),
        ),
        LinkSpec(
            "wrist",
            "forearm",
            (0.0, -0.01, 0.21301),
            0.1,
            (0.0, 0.0, 0.029),
            (6.4e-05, 4.38e-05, 3.5e-05),
            iquat=(0.5, 0.5, 0.5, 0.5),
            joint=JointSpec("WRJ2", (0.0, 1.0, 0.0), (-0.523599, 0.174533), WRIST_DAMPING),
            geoms=(
                GeomSpec("cylinder", (0.0135, 0.015), quat=(0.499998, 0.5, 0.5, -0.500002)),
                GeomSpec("cylinder", (0.011, 0.005), pos=(-0.026, 0.0, 0.034), quat=(1.0, 0.0, 1.0, 0.0)),
                GeomSpec("cylinder", (0.011, 0.005), pos=(0.031, 0.0, 0.034), quat=(1.0, 0.0, 1.0, 0.0)),
                GeomSpec("box", (0.0135, 0.009, 0.005), pos=(-0.021, 0.0, 0.011), quat=(0.923879, 0.0, 0.382684, 0.0)),
                GeomSpec("box", (0.0135, 0.009, 0.005), pos=(0.026, 0.0, 0.01), quat=(0.923879, 0.0, -0.382684, 0.0)),
            ),
        ),
        LinkSpec(
            "palm",
            "wrist",
            (0.0, 0.0, 0.034),
            0.3,
            (0.0, 0.0, 0.035),
            (0.0005287, 0.0003581, 0.000191),
            iquat=_Z90,
            joint=JointSpec("WRJ1", (1.0, 0.0, 0.0), (-0.698132, 0.488692), WRIST_DAMPING),
            geoms=(
                GeomSpec("box", (0.031, 0.0035, 0.049), pos=(0.011, 0.0085, 0.038)),
                GeomSpec("box", (0.018, 0.0085, 0.049), pos=(-0.002, -0.0035, 0.038)),
                GeomSpec("box", (0.013, 0.0085, 0.005), pos=(0.029, -0.0035, 0.082)),
                GeomSpec(
                    "box",
                    (0.013, 0.007, 0.009),
                    pos=(0.0265, -0.001, 0.07),
                    quat=(0.987241, 0.0990545, 0.0124467, 0.124052),
                ),
                GeomSpec("box", (0.0105, 0.0135, 0.012), pos=(0.0315, -0.0085, 0.001)),
                GeomSpec(
                    "box", (0.011, 0.0025, 0.015), pos=(0.0125, -0.015, 0.004), quat=(0.971338, 0.0, 0.0, -0.237703)
                ),
                GeomSpec("box", (0.009, 0.012, 0.002), pos=(0.011, 0.0, 0.089)),
                GeomSpec("box", (0.01, 0.012, 0.02), pos=(-0.03, 0.0, 0.009)),
            ),
        ),
    ]
    links += _finger("ff", "palm", (0.033, 0.0, 0.095), (0.0, -1.0, 0.0))
    links += _finger("mf", "palm", (0.011, 0.0, 0.099), (0.0, -1.0, 0.0))
    links += _finger("rf", "palm", (-0.011, 0.0, 0.095), (0.0, 1.0, 0.0))
    links.append(
        LinkSpec(
            "lfmetacarpal",
            "palm",
            (-0.033, 0.0, 0.02071),
            0.03,
            (0.0, 0.0, 0.04),
            (1.638e-05, 1.45e-05, 4.272e-06),
            iquat=_Z90,
            joint=JointSpec("LFJ5", (0.573576, 0.0, 0.819152), (0.0, 0.785398)),
            geoms=(GeomSpec("box", (0.011, 0.012, 0.025), pos=(0.002, 0.0, 0.033)),),
        )
    )
    links += _finger("lf", "lfmetacarpal", (0.0, 0.0, 0.06579), (0.0, 1.0, 0.0))
    links += [
        LinkSpec(
            "thbase",
            "palm",
            (0.034, -0.00858, 0.029),
            0.01,
            (0.0, 0.0, 0.0),
            (1.6e-07, 1.6e-07, 1.6e-07),
            quat=(0.92388, 0.0, 0.382683, 0.0),
            joint=JointSpec("THJ5", (0.0, 0.0, -1.0), (-1.0472, 1.0472)),
            geoms=(GeomSpec("sphere", (0.013,)),),
        ),
        LinkSpec(
            "thproximal",
            "thbase",
            (0.0, 0.0, 0.0),
            0.04,
            (0.0, 0.0, 0.019),
            (1.36e-05, 1.36e-05, 3.13e-06),
            joint=JointSpec("THJ4", (1.0, 0.0, 0.0), (0.0, 1.22173)),
            geoms=(GeomSpec("capsule", (0.0105, 0.009), pos=(0.0, 0.0, 0.02)),),
        ),
        LinkSpec(
            "thhub",
            "thproximal",
            (0.0, 0.0, 0.038),
            0.005,
            (0.0, 0.0, 0.0),
            (1e-06, 1e-06, 3e-07),
            joint=JointSpec("THJ3", (1.0, 0.0, 0.0), (-0.20944, 0.20944)),
            geoms=(GeomSpec("sphere", (0.011,)),),
        ),
        LinkSpec(
            "thmiddle",
            "thhub",
            (0.0, 0.0, 0.0),
            0.02,
            (0.0, 0.0, 0.016),
            (5.1e-06, 5.1e-06, 1.21e-06),
            joint=JointSpec("THJ2", (0.0, -1.0, 0.0), (-0.698132, 0.698132)),
            geoms=(
                GeomSpec("capsule", (0.009, 0.009), pos=(0.0, 0.0, 0.012)),
                GeomSpec("sphere", (0.01,), pos=(0.0, 0.0, 0.03)),
            ),
        ),
        LinkSpec(
            "thdistal",
            "thmiddle",
            (0.0, 0.0, 0.032),
            0.017,
            (0.0, 0.0, 0.0145588),
            (2.37794e-06, 2.27794e-06, 1e-06),
            quat=(1.0, 0.0, 0.0, -1.0),
            iquat=_Z90,
            joint=JointSpec("THJ1", (1.0, 0.0, 0.0), (-0.261799, 1.5708)),
            geoms=(GeomSpec("capsule", (THUMB_TIP_RADIUS, 0.00675), pos=(0.0, 0.0, 0.01875)),),
        ),
    ]
    return links


LINKS: tuple[LinkSpec, ...] = tuple(_links())

# J1+J2 of each finger are driven together through a fixed tendon (J0).
COUPLED_FINGERS = ("FF", "MF", "RF", "LF")
#: Stiffness (N·m/rad) of a spring on J1 − J2 that shares J0 between the two joints as the
#: real hand's coupling spring does. The reference model has only the J0 tendon, which
#: leaves the split free: repeated presses then ratchet J2 open and J1 closed.
DISTAL_COUPLING_STIFFNESS = 0.1

_MIDDLE_DISTAL = dict(kp=0.5, ctrlrange=(0.0, 3.1415), forcerange=(-1.0, 1.0), tendon=True)


def _actuators() -> list[ActuatorSpec]:
    acts = [
        ActuatorSpec("A_WRJ2", "WRJ2", 10.0, (-0.523599, 0.174533), (-10.0, 10.0)),
        ActuatorSpec("A_WRJ1", "WRJ1", 8.0, (-0.698132, 0.488692), (-5.0, 5.0)),
        ActuatorSpec("A_THJ5", "THJ5", 0.4, (-1.0472, 1.0472), (-3.0, 3.0)),
        ActuatorSpec("A_THJ4", "THJ4", 1.0, (0.0, 1.22173), (-2.0, 2.0)),
        ActuatorSpec("A_THJ3", "THJ3", 0.5, (-0.20944, 0.20944), (-1.0, 1.0)),
        ActuatorSpec("A_THJ2", "THJ2", 1.5, (-0.698132, 0.698132), (-1.0, 1.0)),
        ActuatorSpec("A_THJ1", "THJ1", 1.0, (-0.261799, 1.5708), (-1.0, 1.0)),
    ]
    for f in COUPLED_FINGERS:
        if f == "LF":
            acts.append(ActuatorSpec("A_LFJ5", "LFJ5", 1.0, (0.0, 0.785398), (-1.0, 1.0)))
        acts += [
            ActuatorSpec(f"A_{f}J4", f"{f}J4", 1.0, (-0.349066, 0.349066), (-1.0, 1.0)),
            ActuatorSpec(f"A_{f}J3", f"{f}J3", 1.0, (-0.261799, 1.5708), (-1.0, 1.0)),
            ActuatorSpec(f"A_{f}J0", f"{f}J0", **_MIDDLE_DISTAL),
        ]
    return acts


ACTUATORS: tuple[ActuatorSpec, ...] = tuple(_actuators())
CONTACT_EXCLUDES = (("wrist", "forearm"), ("thproximal", "thmiddle"))

_GEOM_TYPES = {
    "box": mujoco.mjtGeom.mjGEOM_BOX,
    "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
    "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
}
HAND_RGBA = (0.25, 0.25, 0.27, 1.0)


def prefix_for(side: str) -> str:
    """Name prefix of a hand's elements: 'rh_' or 'lh_'."""
    if side not in ("right", "left"):
        raise ConfigError(f"unknown hand side {side!r}: use 'right' or 'left'")
    return "rh_" if side == "right" else "lh_"


def add_distal_coupling(spec: mujoco.MjSpec, side: str = "right", stiffness: float = DISTAL_COUPLING_STIFFNESS) -> None:
    """Add, for each coupled finger, a spring tendon ``<prefix><F>J12`` = J1 − J2 at rest
    length 0, so that J1 = J2 when the finger is free and contact can still bend J1."""
    prefix = prefix_for(side)
    for f in COUPLED_FINGERS:
        tendon = spec.add_tendon(name=f"{prefix}{f}J12")
        tendon.wrap_joint(f"{prefix}{f}J1", 1.0)
        tendon.wrap_joint(f"{prefix}{f}J2", -1.0)
        tendon.stiffness = [stiffness, 0.0, 0.0]  # linear spring (higher terms unused)
        tendon.springlength = [0.0, 0.0]


def _mirror_vec(v: Vec3) -> Vec3:
    """A point reflected across the forearm's x = 0 plane (the thumb side to the other side)."""
    return (-v[0], v[1], v[2])


def _mirror_axis(a: Vec3) -> Vec3:
    """A rotation axis under the same reflection (an axial vector: the angle keeps its sign)."""
    return (a[0], -a[1], -a[2])


def _mirror_quat(q: Quat) -> Quat:
    """A rotation under the same reflection, M R M."""
    return (q[0], q[1], -q[2], -q[3])


def mirrored(link: LinkSpec) -> LinkSpec:
    """``link`` of the left hand: the right hand's reflected across the forearm's x = 0 plane,
    frame by frame, so that every joint angle moves the left hand as the mirror image of the
    right hand at the same angle (joint ranges, masses and gains unchanged)."""
    joint = link.joint
    if joint is not None:
        joint = replace(joint, axis=_mirror_axis(joint.axis))
    return replace(
        link,
        pos=_mirror_vec(link.pos),
        quat=_mirror_quat(link.quat),
        ipos=_mirror_vec(link.ipos),
        iquat=_mirror_quat(link.iquat),
        joint=joint,
        geoms=tuple(replace(g, pos=_mirror_vec(g.pos), quat=_mirror_quat(g.quat)) for g in link.geoms),
    )


def links_for(side: str) -> tuple[LinkSpec, ...]:
    """The parameter table of one side's hand: the right hand's, or its mirror image."""
    prefix_for(side)
    return LINKS if side == "right" else tuple(mirrored(link) for link in LINKS)


def build_shadow_hand(side: str = "right") -> mujoco.MjSpec:
    """A fresh MjSpec of the built-in hand, names prefixed as the reference model's
    (``rh_forearm``, ``rh_FFJ3``, ``rh_A_FFJ0``; ``lh_…`` for the left hand, the right one's
    mirror image: :func:`mirrored`); the root body's origin is the forearm frame."""
    prefix = prefix_for(side)
    spec = mujoco.MjSpec()
    spec.modelname = f"{side}_shadow_hand"
    spec.compiler.degree = False
    spec.option.impratio = 10
    bodies: dict[str | None, mujoco.MjsBody] = {None: spec.worldbody}
    for link in links_for(side):
        body = bodies[link.parent].add_body(
            name=prefix + link.name,
            pos=list(link.pos),
            quat=list(link.quat),
            mass=link.mass,
            ipos=list(link.ipos),
            iquat=list(link.iquat),
            inertia=list(link.diaginertia),
            explicitinertial=True,
        )
        bodies[link.name] = body
        if link.joint is not None:
            j = link.joint
            body.add_joint(
                name=prefix + j.name,
                type=mujoco.mjtJoint.mjJNT_HINGE,
                axis=list(j.axis),
                range=list(j.range),
                limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                damping=j.damping,
                armature=JOINT_ARMATURE,
                frictionloss=JOINT_FRICTIONLOSS,
            )
        for i, g in enumerate(link.geoms):
            size = list(g.size) + [0.0] * (3 - len(g.size))
            body.add_geom(
                name=f"{prefix}{link.name}_c{i}",
                type=_GEOM_TYPES[g.type],
                size=size,
                pos=list(g.pos),
                quat=list(g.quat),
                rgba=list(HAND_RGBA),
                solimp=list(PLASTIC_SOLIMP) + [0.5, 2.0],
                solref=list(PLASTIC_SOLREF),
                contype=collision.HAND_CONTYPE,
                conaffinity=collision.HAND_CONAFFINITY,
                density=0.0,
            )
    for b1, b2 in CONTACT_EXCLUDES:
        spec.add_exclude(bodyname1=prefix + b1, bodyname2=prefix + b2)
    for f in COUPLED_FINGERS:
        tendon = spec.add_tendon(name=f"{prefix}{f}J0")
        tendon.wrap_joint(f"{prefix}{f}J2", 1.0)
        tendon.wrap_joint(f"{prefix}{f}J1", 1.0)
    add_distal_coupling(spec, side)
    for a in ACTUATORS:
        act = spec.add_actuator(
            name=prefix + a.name,
            target=prefix + a.target,
            trntype=mujoco.mjtTrn.mjTRN_TENDON if a.tendon else mujoco.mjtTrn.mjTRN_JOINT,
        )
        act.set_to_position(kp=a.kp)
        act.ctrlrange = list(a.ctrlrange)
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = list(a.forcerange)
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    return spec
