"""Per-joint velocity and acceleration limits."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pianohand.errors import ConfigError


@dataclass(frozen=True)
class JointLimits:
    """Velocity, acceleration and deceleration limits of named joints (all > 0).

    ``deceleration`` defaults to ``acceleration``. Units are the joints' own per second
    (rad/s for hinges, m/s for slides).
    """

    names: tuple[str, ...]
    velocity: np.ndarray
    acceleration: np.ndarray
    deceleration: np.ndarray | None = None

    def __post_init__(self) -> None:
        names = tuple(self.names)
        if len(set(names)) != len(names):
            raise ConfigError("joint names in limits must be distinct")
        object.__setattr__(self, "names", names)
        dec = self.acceleration if self.deceleration is None else self.deceleration
        for field, value in (("velocity", self.velocity), ("acceleration", self.acceleration), ("deceleration", dec)):
            arr = np.array(value, dtype=float).reshape(-1)
            if arr.shape != (len(names),):
                raise ConfigError(f"{field} limits: expected {len(names)} values, got {arr.size}")
            if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
                bad = names[int(np.flatnonzero(~np.isfinite(arr) | (arr <= 0))[0])]
                raise ConfigError(f"{field} limit of {bad} must be a positive number")
            arr.setflags(write=False)
            object.__setattr__(self, field, arr)

    @classmethod
    def uniform(
        cls,
        names: "tuple[str, ...] | list[str]",
        velocity: float,
        acceleration: float,
        deceleration: float | None = None,
    ) -> "JointLimits":
        """The same limits for every joint."""
        n = len(names)
        return cls(
            tuple(names),
            np.full(n, velocity),
            np.full(n, acceleration),
            None if deceleration is None else np.full(n, deceleration),
        )

    def scaled(self, velocity_scaling: float = 1.0, acceleration_scaling: float = 1.0) -> "JointLimits":
        """Limits multiplied by scaling factors in (0, 1]."""
        for name, f in (("velocity", velocity_scaling), ("acceleration", acceleration_scaling)):
            if not (0.0 < f <= 1.0):
                raise ConfigError(f"{name} scaling must be in (0, 1], got {f}")
        if velocity_scaling == 1.0 and acceleration_scaling == 1.0:
            return self
        return JointLimits(
            self.names,
            self.velocity * velocity_scaling,
            self.acceleration * acceleration_scaling,
            self.deceleration * acceleration_scaling,
        )

    def subset(self, names: "tuple[str, ...] | list[str]") -> "JointLimits":
        """The limits of ``names``, in that order."""
        if tuple(names) == self.names:
            return self
        index = {n: i for i, n in enumerate(self.names)}
        missing = [n for n in names if n not in index]
        if missing:
            raise ConfigError(f"no limits for joint {missing[0]}")
        idx = [index[n] for n in names]
        return JointLimits(tuple(names), self.velocity[idx], self.acceleration[idx], self.deceleration[idx])
