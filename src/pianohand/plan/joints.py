"""Where planning finds each joint it moves: the mount's slides, each finger's joints, the
joints a press moves, and the map from joints to the scene's actuators."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pianohand.hand.fingers import parse_finger
from pianohand.plan.controls import Controls
from pianohand.press.params import PressParams
from pianohand.scene import Scene


@dataclass(frozen=True, eq=False)
class JointMap:
    """Indices into a kinematic configuration (``names``, the IK model's joints)."""

    names: tuple[str, ...]
    mount_xy: list[int]  # the mount's slides along and across the keyboard
    mount_z: int  # its vertical slide
    fingers: dict[int, list[int]]  # each finger's joints (1-5)
    abduction: dict[int, int]  # each long finger's abduction joint (J4)
    abduction_range: dict[int, tuple[float, float]]
    press: dict[int, list[int]]  # the joints a press moves: THJ4; J3, J2, J1

    @classmethod
    def of(cls, scene: Scene, names: tuple[str, ...], ranges: np.ndarray) -> JointMap:
        """The map for ``scene``'s hand with the joints ``names`` ranging over ``ranges`` (n, 2)."""
        hand, p = scene.hand, scene.hand.prefix
        press = {1: [names.index(f"{p}THJ4")]}
        abduction = {}
        for f in range(2, 6):
            c = parse_finger(f).code.upper()
            press[f] = [names.index(f"{p}{c}J3"), names.index(f"{p}{c}J2"), names.index(f"{p}{c}J1")]
            abduction[f] = names.index(f"{p}{c}J4")
        return cls(
            names=names,
            mount_xy=[names.index(j) for j in hand.mount_joints[:2]],
            mount_z=names.index(hand.mount_joints[2]),
            fingers={f: [names.index(j) for j in hand.finger(f).joints] for f in range(1, 6)},
            abduction=abduction,
            abduction_range={f: (float(ranges[i][0]), float(ranges[i][1])) for f, i in abduction.items()},
            press=press,
        )

    def press_goal(self, finger: int, params: PressParams) -> np.ndarray:
        """The press joints' waypoint from the finger's press pose: (J4,) or (J3, J2, J1 = J2)."""
        if parse_finger(finger).is_thumb:
            return np.array([params.j4])
        return np.array([params.j3, params.j2, params.j2])


def joints_of(actuators: tuple[float, ...]) -> np.ndarray:
    """Press-actuator values (J3, J0) or (J4,) as the joints a press moves (J3, J2, J1 = J0/2)."""
    return np.array([actuators[0], actuators[1] / 2, actuators[1] / 2]) if len(actuators) == 2 else np.array(actuators)


def actuators_of(joints: np.ndarray) -> np.ndarray:
    """The joints a press moves (J3, J2, J1) or (J4,) as press-actuator values (J3, J0 = J1 + J2)."""
    return joints if len(joints) == 1 else np.array([joints[0], joints[1] + joints[2]])


@dataclass(frozen=True, eq=False)
class ActuatorMap:
    """Every position servo's reference ``matrix @ q + offset`` for a kinematic configuration."""

    matrix: np.ndarray
    offset: np.ndarray

    @classmethod
    def of(cls, scene: Scene, names: tuple[str, ...]) -> ActuatorMap:
        return cls(*scene.actuator_map(names))

    def ctrl(self, q: np.ndarray) -> np.ndarray:
        """Actuator references (T, nu) for joint references ``q`` (T, nq)."""
        return q @ self.matrix.T + self.offset

    def controls(self, q: np.ndarray) -> Controls:
        """:meth:`ctrl` of ``q``, made from ``q`` as it is read (:mod:`~pianohand.plan.controls`)."""
        return Controls(q, self.matrix, self.offset)
