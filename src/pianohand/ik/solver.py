"""Multi-target inverse kinematics with mink: chosen fingertips hover over their keys.

Tasks, from strongest to weakest: held fingertips stay where they are (legato), target
fingertips reach their hover points (position weighted 60:1 above heading, as the
thesis weighted bio_ik's goals), each target finger's distal phalanx points along its key
within a tolerance (free inside it), the coupled J1 = J2 of each finger, a posture task
(thesis Fig. 3.18: angled fingers over white keys, extended over black, the others
lifted), and a minimal-motion task toward the previous solution. Limits: every joint's
range, the mount's included.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import mink
import mujoco
import numpy as np

from pianohand.errors import ConfigError
from pianohand.hand.fingers import FINGERS, Finger, parse_finger
from pianohand.hand.postures import hand_posture
from pianohand.ik.targets import HoverSpec, KeyTarget, key_target
from pianohand.ik.tasks import CouplingTask, HeadingTask, PositionTask
from pianohand.keyboard.notes import is_black, note_name
from pianohand.scene import Scene, build_hand_model

POSITION_COST = 300.0  # per metre
HEADING_COST = POSITION_COST / 60.0  # thesis: position 60 : 1 orientation
HOLD_COST = 1000.0
COUPLING_COST = 10.0
POSTURE_COST = 0.05  # target fingers' posture, per rad
LIFTED_COST = 0.3  # non-target fingers held lifted
MINIMAL_COST = 0.05  # toward the previous solution, per rad (mount: per 10 cm)
TOLERANCE = 1e-3  # success: fingertip within 1 mm of its target
#: Success also needs each distal phalanx within this many heading tolerances of its key's
#: direction: a fingertip on target with the finger lying across the keys would press
#: its neighbours.
HEADING_LIMIT_FACTOR = 2.5
PHASE1_ITERATIONS = 40
FIX_ROUNDING = 1e-6  # rad or m: a fixed value this far outside its joint's range is clipped to it
REFINE_SCALE = 0.003  # weight of the preferences in the refinement phase


@dataclass(frozen=True)
class FingerResult:
    finger: Finger
    note: int | None  # None for a held finger
    target: np.ndarray
    position: np.ndarray
    residual: float  # m, 3-D
    lateral: float  # m, in the horizontal plane
    heading: float  # rad: how far the distal phalanx turns away from the key direction


@dataclass(frozen=True)
class IKResult:
    """A solved configuration (kinematic-model qpos, names in ``joint_names``)."""

    q: np.ndarray
    joint_names: tuple[str, ...]
    fingers: tuple[FingerResult, ...]
    success: bool
    reason: str  # empty on success
    iterations: int
    clearance: dict = field(default_factory=dict)  # lowest point of each idle finger above the keys (m)

    def residual_mm(self) -> dict[str, float]:
        return {r.finger.code: r.residual * 1e3 for r in self.fingers}

    def joint_positions(self) -> dict[str, float]:
        return dict(zip(self.joint_names, map(float, self.q)))


class HandIK:
    """IK for one mounted hand of a :class:`Scene` (keyboard pose from the scene)."""

    def __init__(
        self, scene: Scene, spec: HoverSpec = HoverSpec(), hand: int = 0, fixed: dict[str, float] | None = None
    ):
        """``fixed`` ({joint name without the hand's prefix: value}) holds those joints at
        those values in every solution."""
        self.scene = scene
        self.spec = spec
        self.hand = scene.hands[hand]
        self.model = build_hand_model(self.hand)
        m = self.model
        self._fixed: dict[int, float] = {}  # qpos address: value
        for name, value in (fixed or {}).items():
            j = m.joint(self.hand.prefix + name).id
            lo, hi = m.jnt_range[j]
            if not lo - FIX_ROUNDING <= value <= hi + FIX_ROUNDING:
                raise ConfigError(f"cannot fix {name} at {value}: outside its range [{lo}, {hi}]")
            value = min(max(value, lo), hi)  # a solver's rounding past a limit is clipped, not refused
            m.jnt_range[j] = (value, value)
            self._fixed[int(m.jnt_qposadr[j])] = float(value)
        self.joint_names = tuple(m.joint(i).name for i in range(m.njnt))
        self._dof = {n: int(m.jnt_dofadr[i]) for i, n in enumerate(self.joint_names)}
        self.configuration = mink.Configuration(m)
        self.limits = [mink.ConfigurationLimit(m)]
        self._frame = {
            f: PositionTask(p.site, "site", cost=POSITION_COST, lm_damping=1e-3) for f, p in self.hand.fingers.items()
        }
        self._hold = {
            f: PositionTask(p.site, "site", cost=HOLD_COST, lm_damping=1e-3) for f, p in self.hand.fingers.items()
        }
        self._heading = {
            f: HeadingTask(p.site, "site", cost=HEADING_COST, tolerance=spec.heading_tolerance)
            for f, p in self.hand.fingers.items()
        }
        rows = []
        for f in ("FF", "MF", "RF", "LF"):
            r = np.zeros(m.nv)
            r[self._dof[f"{self.hand.prefix}{f}J1"]], r[self._dof[f"{self.hand.prefix}{f}J2"]] = 1.0, -1.0
            rows.append(r)
        self._coupling = CouplingTask(np.array(rows), cost=COUPLING_COST)
        self._posture = mink.PostureTask(m, cost=np.zeros(m.nv))
        self._lifted = mink.PostureTask(m, cost=np.zeros(m.nv))
        self._minimal = mink.PostureTask(m, cost=np.zeros(m.nv))
        self._mount = np.array([self._dof[j] for j in self.hand.mount_joints])
        self.rest = self.posture_q("hover")
        self._finger_geoms = self._geoms_by_finger()
        self._tip_sites = [m.site(self.hand.finger(f).site).id for f in FINGERS]
        self._tip_data = mujoco.MjData(m)
        self._lo, self._hi = m.jnt_range[:, 0].copy(), m.jnt_range[:, 1].copy()

    # ------------------------------------------------------------------ helpers
    def posture_q(self, posture: str = "hover", fingers: dict | None = None, mount=None) -> np.ndarray:
        """A kinematic-model configuration in a named posture (mount at ``mount`` or zero)."""
        q = np.zeros(self.model.nq)
        values = hand_posture(posture, fingers=fingers)
        for joint, v in values.items():
            q[self.model.jnt_qposadr[self.model.joint(self.hand.prefix + joint).id]] = v
        if mount is not None:
            q[self._mount] = mount
        return q

    def _geoms_by_finger(self) -> dict[Finger, np.ndarray]:
        out = {}
        m = self.model
        for f, parts in self.hand.fingers.items():
            code = "th" if f.is_thumb else f.code
            bodies = [b for b in range(m.nbody) if m.body(b).name.startswith(f"{self.hand.prefix}{code}")]
            out[f] = np.array([g for g in range(m.ngeom) if m.geom_bodyid[g] in bodies and m.geom_contype[g]])
        return out

    def hover_height(self, finger: "Finger | int | str") -> float:
        """The skin's height (m) over its key at ``finger``'s hover point (the thumb's own, if set)."""
        if parse_finger(finger).is_thumb and self.spec.thumb_height is not None:
            return self.spec.thumb_height
        return self.spec.height

    def target(self, finger: "Finger | int | str", note: int, height: float | None = None) -> KeyTarget:
        f = parse_finger(finger)
        height = self.hover_height(f) if height is None else height
        return key_target(
            self.scene.keyboard, self.scene.keyboard_pose, note, self.hand.finger(f).tip_radius, self.spec, height
        )

    def fingertip(self, q: np.ndarray, finger: "Finger | int | str") -> np.ndarray:
        self.configuration.update(q)
        return self.configuration.get_transform_frame_to_world(self.hand.finger(finger).site, "site").translation()

    def fingertips(self, q: np.ndarray) -> np.ndarray:
        """(5, 3) world positions of fingertips 1-5 at ``q`` (kinematics only, in data of its own)."""
        self._tip_data.qpos[:] = q
        mujoco.mj_kinematics(self.model, self._tip_data)
        return self._tip_data.site_xpos[self._tip_sites].copy()

    def slid(self, q: np.ndarray, finger: "Finger | int | str", from_note: int, to_note: int) -> np.ndarray:
        """``q`` with only the mount's x/y slides moved, so that ``finger`` stands over
        ``to_note`` exactly as it stood over ``from_note`` (keys of one colour share their
        shape where a finger hovers): every joint, and so every press from there, is the
        same relative to its key. A ConfigError if the mount cannot slide that far."""
        kb = self.scene.keyboard
        if kb.key(from_note).black != kb.key(to_note).black:
            raise ConfigError(
                f"{note_name(from_note)} and {note_name(to_note)} differ in colour: a hover pose "
                "slides only between keys of one colour"
            )
        shift = self.target(finger, to_note).point - self.target(finger, from_note).point
        out = np.asarray(q, dtype=float).copy()
        for name, d in zip(self.hand.mount_joints[:2], shift[:2]):
            j = self.model.joint(name).id
            a = self.model.jnt_qposadr[j]
            out[a] += d
            lo, hi = self.model.jnt_range[j]
            if not lo - 1e-9 <= out[a] <= hi + 1e-9:
                raise ConfigError(
                    f"the mount cannot slide to put finger {parse_finger(finger).number} over "
                    f"{note_name(to_note)} ({name} {out[a]:.3f} m outside [{lo:.3f}, {hi:.3f}])"
                )
        return out

    def to_scene_qpos(self, q: np.ndarray, data: mujoco.MjData) -> None:
        """Write a kinematic-model configuration into scene data (by joint name)."""
        for name in self.joint_names:
            data.qpos[self.scene.qpos_adr(name)] = q[self.model.jnt_qposadr[self.model.joint(name).id]]

    def clearance(self, q: np.ndarray, idle: list[Finger]) -> dict[str, float]:
        """Lowest point of each idle finger's collision geoms above the black-key tops (m),
        the highest surface of the keyboard."""
        d = self.configuration.data
        self.configuration.update(q)
        out = {}
        top = self.scene.keyboard_pose.z + self.scene.keyboard.dims.black_rise
        m = self.model
        for f in idle:
            low = np.inf
            for g in self._finger_geoms[f]:
                aabb = m.geom_aabb[g]
                rot = d.geom_xmat[g].reshape(3, 3)
                centre = d.geom_xpos[g] + rot @ aabb[:3]
                low = min(low, centre[2] - (np.abs(rot) @ aabb[3:])[2])
            out[f.code] = float(low - top)
        return out

    def self_collision(self, q: np.ndarray, margin: float = 0.0) -> tuple[Finger, Finger, float] | None:
        """The deepest interpenetration between the thumb and a finger, or None."""
        self.configuration.update(q)
        m, d = self.model, self.configuration.data
        thumb = next(f for f in self.hand.fingers if f.is_thumb)
        worst = None
        fromto = np.zeros(6)
        # The thumb against each finger: neighbouring fingers' capsules already touch in
        # the model's neutral posture, and their abduction limits keep them apart.
        for a in (thumb,):
            for b in (f for f in self.hand.fingers if not f.is_thumb):
                for g1 in self._finger_geoms[a]:
                    for g2 in self._finger_geoms[b]:
                        dist = mujoco.mj_geomDistance(m, d, int(g1), int(g2), 0.01, fromto)
                        if dist < -margin and (worst is None or dist < -worst[2]):
                            worst = (a, b, -dist)
        return worst

    def neighbour_overlap(self, q: np.ndarray) -> tuple[Finger, Finger, float] | None:
        """The deepest interpenetration (m) between neighbouring fingers (index–middle,
        middle–ring, ring–little), or None."""
        self.configuration.update(q)
        m, d = self.model, self.configuration.data
        fingers = [f for f in self.hand.fingers if not f.is_thumb]
        worst = None
        fromto = np.zeros(6)
        for a, b in zip(fingers, fingers[1:]):
            for g1 in self._finger_geoms[a]:
                for g2 in self._finger_geoms[b]:
                    dist = mujoco.mj_geomDistance(m, d, int(g1), int(g2), 0.01, fromto)
                    if dist < 0 and (worst is None or dist < -worst[2]):
                        worst = (a, b, -dist)
        return worst

    # ------------------------------------------------------------------ solve
    def solve(
        self,
        targets: dict,
        holds: dict | None = None,
        previous: np.ndarray | None = None,
        minimal_motion: bool = True,
        height: float | None = None,
        max_iterations: int = 120,
        tolerance: float = TOLERANCE,
        postures: dict | None = None,
        offsets: dict | None = None,
    ) -> IKResult:
        """Place each finger of ``targets`` ({finger: note}) over its key; ``holds``
        ({finger: world point}) keeps fingertips where they are. Starts from ``previous``
        (or the rest posture) and, with ``minimal_motion``, stays close to it. ``postures``
        ({finger: posture name}) overrides the default posture of a target finger
        (angled over white keys, extended over black). ``offsets`` ({finger: world vector,
        m}) moves a target finger's hover point."""
        goals = {parse_finger(f): self.scene.keyboard.key(n).note for f, n in targets.items()}
        if len(goals) != len(targets):
            raise ConfigError("a finger is given twice (e.g. as 2 and as ff): give each finger one key")
        held = {parse_finger(f): np.asarray(p, dtype=float) for f, p in (holds or {}).items()}
        if not goals and not held:
            raise ConfigError("nothing to solve: give at least one finger and key")
        both = set(goals) & set(held)
        if both:
            raise ConfigError(f"finger {next(iter(both)).code} is both held and given a new key")
        notes = list(goals.values())
        if len(set(notes)) != len(notes):
            raise ConfigError(
                f"two fingers on one key ({note_name(max(set(notes), key=notes.count))}): give each finger its own key"
            )
        q0 = self.rest.copy() if previous is None else np.asarray(previous, dtype=float).copy()
        if q0.shape != (self.model.nq,):
            raise ConfigError(f"previous configuration needs {self.model.nq} values, got {q0.size}")
        key_targets = {f: self.target(f, n, height) for f, n in goals.items()}
        for f, d in (offsets or {}).items():
            f = parse_finger(f)
            if f not in key_targets:
                raise ConfigError(f"an offset for finger {f.number} ({f.code}), which has no key")
            key_targets[f] = replace(key_targets[f], point=key_targets[f].point + np.asarray(d, dtype=float))
        tasks: list = [self._coupling]
        for f, kt in key_targets.items():
            self._frame[f].set_target(kt.point)
            self._heading[f].set_target(kt.across)
            tasks += [self._frame[f], self._heading[f]]
        for f, p in held.items():
            self._hold[f].set_target(p)
            tasks.append(self._hold[f])
        # Posture: angled fingers over white keys, extended over black; idle fingers lifted.
        chosen = {parse_finger(f): name for f, name in (postures or {}).items()}
        postures = {f: chosen.get(f, "extended" if is_black(n) else "angled") for f, n in goals.items()}
        idle = [f for f in self.hand.fingers if f not in goals and f not in held]
        postures.update({f: "raised" for f in idle})
        posture_target = self.posture_q("hover", postures)
        cost, lifted = np.zeros(self.model.nv), np.zeros(self.model.nv)
        for f in self.hand.fingers:
            dofs = [self._dof[j] for j in self.hand.finger(f).joints]
            if f in idle:
                lifted[dofs] = LIFTED_COST
            elif f in goals:
                cost[dofs] = POSTURE_COST
        wrist = [self._dof[self.hand.prefix + j] for j in ("WRJ2", "WRJ1")]
        cost[wrist] = POSTURE_COST
        self._posture.cost = cost
        self._posture.set_target(posture_target)
        self._lifted.cost = lifted
        self._lifted.set_target(posture_target)
        tasks += [self._posture, self._lifted]
        if minimal_motion:
            mc = np.full(self.model.nv, MINIMAL_COST)
            mc[self._mount] = MINIMAL_COST * 10.0
            self._minimal.cost = mc
            self._minimal.set_target(q0)
            tasks.append(self._minimal)
        q = np.clip(q0, self._lo, self._hi)
        conf = self.configuration
        conf.update(q)
        # Phase 1: every task at its weight. Phase 2: the preferences (heading, posture,
        # minimal motion) at REFINE_SCALE — a near-lexicographic priority, so fingertips land on
        # their targets from the preferred configuration instead of trading millimetres
        # for degrees.
        soft = [t for t in tasks if t not in (self._coupling, self._lifted) and not isinstance(t, PositionTask)]
        saved = [t.cost.copy() for t in soft]
        it = 0
        try:
            # From a configuration that already meets the targets (a warm start), only the
            # refinement runs.
            first = (
                0 if self._worst(conf, key_targets, held) > tolerance else min(PHASE1_ITERATIONS, max_iterations // 2)
            )
            first = min(PHASE1_ITERATIONS, max_iterations // 2) - first
            for phase, budget in ((0, first), (1, max_iterations - first)):
                if phase == 1:
                    for t, c in zip(soft, saved):
                        t.cost = c * REFINE_SCALE
                for _ in range(budget):
                    it += 1
                    v = self._step(conf, tasks)
                    if v is None:  # no QP step at all: report where the iteration got to
                        break
                    conf.integrate_inplace(v, 1.0)
                    step = float(np.max(np.abs(v)))
                    if (
                        step < 1e-6
                        or (phase == 0 and step < 1e-3)
                        or (phase == 1 and step < 1e-4 and self._worst(conf, key_targets, held) < 0.05 * tolerance)
                    ):
                        break
        finally:
            for t, c in zip(soft, saved):
                t.cost = c
        q = conf.q.copy()
        for adr, value in self._fixed.items():  # the QP keeps them within its tolerance; exactly
            q[adr] = value
        return self._result(q, key_targets, held, idle, it, tolerance)

    def _step(self, conf: mink.Configuration, tasks: list) -> np.ndarray | None:
        for damping in (1e-6, 1e-2, 1.0):  # an ill-conditioned step: damp it harder
            try:
                return mink.solve_ik(conf, tasks, 1.0, "daqp", damping=damping, limits=self.limits)
            except mink.NoSolutionFound:
                continue
        return None

    def _worst(self, conf: mink.Configuration, key_targets: dict, held: dict) -> float:
        worst = 0.0
        for f, kt in key_targets.items():
            p = conf.get_transform_frame_to_world(self.hand.finger(f).site, "site").translation()
            worst = max(worst, float(np.linalg.norm(p - kt.point)))
        for f, t in held.items():
            p = conf.get_transform_frame_to_world(self.hand.finger(f).site, "site").translation()
            worst = max(worst, float(np.linalg.norm(p - t)))
        return worst

    def _result(
        self, q: np.ndarray, key_targets: dict, held: dict, idle: list, iterations: int, tolerance: float
    ) -> IKResult:
        conf = self.configuration
        conf.update(q)
        out = []
        for f, kt in key_targets.items():
            site = self.hand.finger(f).site
            tf = conf.get_transform_frame_to_world(site, "site")
            p = tf.translation()
            axis = tf.rotation().as_matrix()[:, 2]
            heading = math.asin(min(1.0, abs(float(axis @ kt.across)) / max(1e-9, float(np.linalg.norm(axis)))))
            err = p - kt.point
            out.append(
                FingerResult(
                    f, kt.note, kt.point, p, float(np.linalg.norm(err)), float(np.linalg.norm(err[:2])), heading
                )
            )
        for f, t in held.items():
            p = conf.get_transform_frame_to_world(self.hand.finger(f).site, "site").translation()
            err = p - t
            out.append(FingerResult(f, None, t, p, float(np.linalg.norm(err)), float(np.linalg.norm(err[:2])), 0.0))
        clear = self.clearance(q, idle)
        bad = [r for r in out if r.residual > tolerance]
        reason = ""
        if bad:
            worst = max(bad, key=lambda r: r.residual)
            reason = self._explain(worst, key_targets, q)
        else:
            low = {c: v for c, v in clear.items() if v < 0.0}
            clash = self.self_collision(q)
            askew = [
                r for r in out if r.note is not None and r.heading > HEADING_LIMIT_FACTOR * self.spec.heading_tolerance
            ]
            if askew:
                r = max(askew, key=lambda r: r.heading)
                reason = (
                    f"finger {r.finger.number} ({r.finger.code}) reaches {note_name(r.note)} only lying across "
                    f"the keys (its distal phalanx {math.degrees(r.heading):.0f}° off the key's direction)"
                )
            elif clash:
                a, b, depth = clash
                crossing = " (a finger-over-thumb crossing)" if a.is_thumb or b.is_thumb else ""
                reason = (
                    f"fingers {a.number} ({a.code}) and {b.number} ({b.code}) would pass through each other "
                    f"by {depth * 1e3:.1f} mm{crossing}"
                )
            elif low:
                code, v = min(low.items(), key=lambda kv: kv[1])
                reason = (
                    f"idle finger {code} reaches {-v * 1e3:.1f} mm below the black-key tops: it could touch other keys"
                )
        return IKResult(q, self.joint_names, tuple(out), not reason, reason, iterations, clear)

    def _explain(self, r: FingerResult, key_targets: dict, q: np.ndarray) -> str:
        what = f"finger {r.finger.number} ({r.finger.code})"
        where = note_name(r.note) if r.note is not None else "its held key"
        head = f"{what} cannot reach {where} ({r.residual * 1e3:.1f} mm off)"
        others = [f"{f.number} on {note_name(kt.note)}" for f, kt in key_targets.items() if f != r.finger]
        with_others = f" with finger {', '.join(others)}" if others else ""
        if others:
            # A chord fails for one of its fingers alone only when that finger's key is out
            # of the mount's range; otherwise the fingers fail together.
            for f, kt in key_targets.items():
                alone = self.solve({f: kt.note})
                if not alone.success and "out of mount range" in alone.reason:
                    return alone.reason
        else:
            mount = q[self._mount]
            lo, hi = self._lo[self._mount], self._hi[self._mount]
            at_limit = [
                self.joint_names[int(np.flatnonzero(self.model.jnt_dofadr == d)[0])]
                for d, v, a, b in zip(self._mount, mount, lo, hi)
                if v <= a + 1e-4 or v >= b - 1e-4
            ]
            if at_limit:
                return f"{head}: out of mount range ({', '.join(at_limit)} at its limit)"
        thumb = next((f for f in key_targets if f.is_thumb), None)
        if thumb is not None:
            crossing = [
                f
                for f, kt in key_targets.items()
                if not f.is_thumb
                and (
                    kt.note < key_targets[thumb].note
                    if self.hand.side == "right"
                    else kt.note > key_targets[thumb].note
                )
            ]
            if crossing:
                f = crossing[0]
                return (
                    f"{head}{with_others}: finger {f.number} over the thumb (a crossing) is not possible for this hand"
                )
        if others:
            span = max(kt.note for kt in key_targets.values()) - min(kt.note for kt in key_targets.values())
            return f"{head}{with_others}: span too wide ({span} semitones)"
        return f"{head}: outside the hand's workspace"
