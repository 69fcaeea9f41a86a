"""A task-space press: the fingertip driven straight down its key's normal from a press-ready
position (:mod:`pianohand.ik.ready`), through the key's travel and past its bed.

A :class:`PressPath` is the finger's joint path along that line, solved once per
(position, finger) by an IK that holds every other joint, and reused for every velocity:
a press is then only a depth profile in time. The contact point is where the hover target
stands: white keys HoverSpec.white_depth behind the front edge, in front of the black keys;
black keys black_depth behind theirs, clear of the fallboard. Where the line leaves the
finger's workspace (only past the key's bed) the path goes on in joint space along its last
direction, within the joints' limits.

A :class:`Stroke` gives the depth in time: a fast approach whose reference reaches the key's
travel, then on at one speed (the loudness knob: the keyboard senses the key's speed between
its switches), a hold past the bed, and a lift back to a given depth (the hover point, or
just above the key for a repeated note). A soft note thus sounds soon after its press
starts, not half a second later.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pianohand.errors import ConfigError
from pianohand.hand.fingers import Finger, parse_finger
from pianohand.ik.ready import Position, pinned
from pianohand.ik.solver import HandIK
from pianohand.motion.quintic import smoothstep5

WAYPOINTS = 31
OVERSHOOT = 0.010  # m past the key's bed
REACH_TOLERANCE = 1.5e-3  # m: a waypoint this far from its line point is beyond the finger's reach
#: Of the key's travel at the contact point: where the approach's reference ends. A finger
#: lags its servo by ~75 ms against the key's spring, so a reference that stops short of the
#: first switch (0.2) made a velocity-27 press sound 167 ms after its start; one that reaches
#: the bed (1.0) within the approach, 134 ms (E4, finger 2 over D4-A4). The thumb, driven
#: that deep that fast, swings into the key below: it stops short (scripts/straight_presses.py).
ENTRY = 1.0
THUMB_ENTRY = 0.2


def entry(finger: "Finger | int | str") -> float:
    """The approach's depth, as a share of the key's travel, that suits ``finger``."""
    return THUMB_ENTRY if parse_finger(finger).is_thumb else ENTRY


@dataclass(frozen=True)
class PressPath:
    """``q[i]`` (kinematic qpos) puts ``finger``'s tip ``depth[i]`` m below its hover point,
    straight down; the skin meets the key's top at ``touch``, the key's bed at ``bed``; the
    finger follows the line to ``reach`` (beyond it, joint space)."""

    finger: Finger
    note: int
    depth: np.ndarray
    q: np.ndarray
    touch: float
    bed: float
    reach: float

    def at(self, depth: "float | np.ndarray") -> np.ndarray:
        """Joint configurations (len(depth), nq) at ``depth`` m below the hover point."""
        d = np.clip(np.atleast_1d(np.asarray(depth, dtype=float)), self.depth[0], self.depth[-1])
        return np.stack([np.interp(d, self.depth, self.q[:, j]) for j in range(self.q.shape[1])], axis=1)


def key_travel(ik: HandIK, note: int) -> float:
    """The drop (m) of ``note``'s top at the contact point, hinge to stop."""
    key = ik.scene.keyboard.key(note)
    return key.travel_at(ik.spec.black_depth if key.black else ik.spec.white_depth)


def press_path(ik: HandIK, position: Position, finger: "Finger | int | str", overshoot: float = OVERSHOOT) -> PressPath:
    """``finger``'s straight-down path in ``position``, to ``overshoot`` m past the key's bed."""
    f = parse_finger(finger)
    if f not in position.targets:
        raise ConfigError(f"finger {f.number} ({f.code}) has no key in the position {position.describe()}")
    if not 0.0 <= overshoot <= 0.03:
        raise ConfigError(f"overshoot must be within 0-30 mm past the key's bed, got {overshoot * 1e3:.1f} mm")
    note = position.targets[f]
    touch = ik.hover_height(f)
    bed = touch + key_travel(ik, note)
    depth = np.linspace(0.0, bed + overshoot, WAYPOINTS)
    alone = pinned(ik, position.q, f)
    nominal = ik.target(f, note).point
    hover = position.hover(ik, f)
    normal = np.array([0.0, 0.0, 1.0])  # the keyboard stands level: its keys press down the world's z
    qs, misses = [], []
    prev = position.q.copy()
    for d in depth:
        point = hover - d * normal
        prev = alone.solve({f: note}, previous=prev, offsets={f: point - nominal}, max_iterations=200).q
        qs.append(prev)
        misses.append(float(np.linalg.norm(ik.fingertip(prev, f) - point)))
    q = np.array(qs)
    beyond = np.flatnonzero(np.array(misses) > REACH_TOLERANCE)
    reach = float(depth[beyond[0] - 1]) if beyond.size else float(depth[-1])
    if beyond.size and beyond[0] < 2 or reach < bed:
        raise ConfigError(
            f"finger {f.number} ({f.code}) reaches only {reach * 1e3:.1f} mm straight down over its key in "
            f"{position.describe()}, short of the key's bed at {bed * 1e3:.1f} mm: choose a press-ready position"
        )
    if beyond.size:
        k = beyond[0]
        step = (q[k - 1] - q[k - 2]) / (depth[k - 1] - depth[k - 2])
        lo, hi = ik.model.jnt_range[:, 0], ik.model.jnt_range[:, 1]
        q[k:] = np.clip(q[k - 1] + (depth[k:, None] - depth[k - 1]) * step, lo, hi)
    return PressPath(f, note, depth, q, touch, bed, reach)


@dataclass(frozen=True)
class Stroke:
    """A press in time: an ``approach`` (s) whose reference reaches ``entry`` of the key's
    travel (None: :func:`entry` of the finger) at ``speed`` (m/s, the loudness knob; the finger, lagging, is then near the key's
    top); the rest of the travel at that speed; on into the overshoot, slowing to rest;
    ``hold`` (s) there; then ``lift`` (s) back up to ``rise_to`` m below the hover point (0:
    the hover point, or a little below it to strike the key again)."""

    speed: float
    approach: float = 0.03
    hold: float = 0.2
    lift: float = 0.08
    rise_to: float = 0.0
    entry: float | None = None

    def __post_init__(self) -> None:
        if self.entry is not None and not 0.0 <= self.entry <= 1.0:
            raise ConfigError(f"stroke entry must be a share 0-1 of the key's travel, got {self.entry}")
        if not 0.005 <= self.speed <= 2.0:
            raise ConfigError(f"stroke speed must be within 0.005-2 m/s, got {self.speed}")
        for name in ("approach", "lift"):
            if not 0.005 <= getattr(self, name) <= 3.0:
                raise ConfigError(f"stroke {name} must be within 5 ms - 3 s, got {getattr(self, name)}")
        if not 0.0 <= self.hold <= 60.0:
            raise ConfigError(f"stroke hold must be within 0-60 s, got {self.hold}")


@dataclass(frozen=True)
class Timing:
    """When a stroke's phases end (s from its start), and the depths (m) they reach."""

    edges: tuple[float, float, float, float, float]  # approach, through the travel, into the overshoot, hold, lift
    depths: tuple[float, float, float]  # the approach's end, the key's bed, the path's end

    @property
    def duration(self) -> float:
        return self.edges[-1]


def timing(path: PressPath, stroke: Stroke) -> Timing:
    """The phases of ``stroke`` along ``path``."""
    share = entry(path.finger) if stroke.entry is None else stroke.entry
    depth = path.touch + share * (path.bed - path.touch)
    end = float(path.depth[-1])
    through = (path.bed - depth) / stroke.speed
    settle = 1.5 * (end - path.bed) / stroke.speed  # a cubic from the speed to rest covers the overshoot
    edges = np.cumsum([stroke.approach, through, settle, stroke.hold, stroke.lift])
    return Timing(tuple(float(e) for e in edges), (depth, path.bed, end))


def depth_profile(path: PressPath, stroke: Stroke, times: np.ndarray, start: float = 0.0) -> np.ndarray:
    """The tip's depth below the hover point at ``times`` (s from the stroke's start), which
    begins ``start`` m down: continuous, never back up until the lift, and C1 where the
    approach has room to reach the stroke's speed."""
    t = np.asarray(times, dtype=float)
    when = timing(path, stroke)
    a, b, c, h, e = when.edges
    into, bed, end = when.depths
    # Arrive at the approach's depth at the stroke's speed, capped so that it never overshoots.
    v = min(stroke.speed, 3.0 * max(into - start, 0.0) / stroke.approach)
    phases = (
        (t < a, _hermite(np.clip(t / a, 0, 1), start, into, 0.0, v * a)),
        ((t >= a) & (t < b), into + stroke.speed * (t - a) if b > a else np.full_like(t, into)),
        ((t >= b) & (t < c), _hermite(np.clip((t - b) / max(c - b, 1e-12), 0, 1), bed, end, stroke.speed * (c - b), 0)),
        ((t >= c) & (t < h), np.full_like(t, end)),
        (t >= h, end + (stroke.rise_to - end) * smoothstep5(np.clip((t - h) / stroke.lift, 0, 1))),
    )
    out = np.empty_like(t)
    for where, value in phases:
        out[where] = value[where]
    return out


def _hermite(s: np.ndarray, p0: float, p1: float, m0: float, m1: float) -> np.ndarray:
    """The cubic from ``p0`` to ``p1`` with slopes ``m0``, ``m1`` (per unit of ``s``)."""
    s2, s3 = s * s, s * s * s
    return (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * m1
