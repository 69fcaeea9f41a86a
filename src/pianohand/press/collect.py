"""Simulated press data (thesis §3.7.1): random single-waypoint presses and what they sounded.

Each attempt starts from the finger's hover pose over its key, at rest, with every servo
holding: the IK hover pose over the finger's reference key (fingers extended, the thumb
angled), slid along the keyboard by the mount, so every key of a colour is pressed from
the same pose relative to it. One waypoint is sent to the press joints — J3 and J2 for a finger (J1
follows J2 through the coupling, so the J0 tendon target is 2·J2), J4 for the thumb —
to be reached ``time_from_start`` seconds later. As a joint-trajectory controller with a
single waypoint does, the reference goes from the current position at rest to the
waypoint at rest along a quintic (α(s) = 6s⁵ − 15s⁴ + 10s³, thesis eq. 3.4); the servos
then hold it. Recorded: the MIDI velocity of the target key (0 when it did not sound)
and ``duration_to_signal``, the time from the command to its note-on.

Attempt ``i`` of a collection with seed ``S`` draws its parameters from
``numpy.random.default_rng([S, i])``, so a resumed or parallel collection gives the same
rows as one run straight through.
"""

from __future__ import annotations

import csv
import math
import multiprocessing
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable, Iterator, Sequence

import mujoco
import numpy as np

from pianohand.bounds import MAX_PRESS_SECONDS
from pianohand.cluster import ordered, ray_session
from pianohand.errors import ConfigError
from pianohand.fileio import read_text
from pianohand.hand.fingers import REFERENCE_KEYS, Finger, parse_finger
from pianohand.hand.shadow import LINKS
from pianohand.ik import HandIK, HoverSpec
from pianohand.ik.poses import PressPoses
from pianohand.press.profile import (
    FREEZE_AFTER,
    HOLD_EASE,
    HOLD_PUSH,
    ease_phase,
    hold_reference,
    lift_phase,
    press_phase,
)
from pianohand.scene import Scene, build_scene
from pianohand.sim import Simulator
from pianohand.values import integer, pair
from pianohand.version import __version__

FIX = "give a collection CSV written by `pianohand collect`"
COLUMNS = ("attempt", "finger", "key", "j2", "j3", "j4", "time_from_start", "velocity", "duration_to_signal", "others")
HOLD_AFTER = 0.15  # s simulated after the waypoint is reached, for a late note-on
CHUNK = 0.1  # s simulated between checks for the target's note-on
CONTROL_DT = 0.002
#: Collection settings that place the hover pose (a planner must hover as the data was collected).
HOVER_FIELDS = ("height", "thumb_height", "white_depth", "black_depth")


def _joint_range(*names: str) -> tuple[float, float]:
    """The range (rad) that spans the E3M5 joints ``names``."""
    ranges = [link.joint.range for link in LINKS if link.joint is not None and link.joint.name in names]
    return min(lo for lo, _ in ranges), max(hi for _, hi in ranges)


#: The joint each press column commands and its range (rad) on the E3M5 hand — both hand
#: models: the built-in one is generated from the Menagerie numbers. J2 and J3 have the same
#: range on fingers 2-5; the servos' control ranges are the joints' (a target beyond is never
#: reached). The columns a row's finger does not use are written as 0, inside them too.
PRESS_JOINTS: dict[str, tuple[str, tuple[float, float]]] = {
    "j2": ("the J2 of fingers 2-5", _joint_range("FFJ2", "MFJ2", "RFJ2", "LFJ2")),
    "j3": ("the J3 of fingers 2-5", _joint_range("FFJ3", "MFJ3", "RFJ3", "LFJ3")),
    "j4": ("the thumb's THJ4", _joint_range("THJ4")),
}
JOINT_TOLERANCE = 1e-3  # rad a joint target may lie past its joint's limit (rounding of π/2 and the like)
DELAY_TOLERANCE = 0.01  # s a note-on may come after the watch ends (the chunks' rounding to physics steps)
#: The CollectSettings ranges and the press column each draws.
RANGE_COLUMNS = {"j2_range": "j2", "j3_range": "j3", "j4_range": "j4", "time_range": "time_from_start"}


def outside(column: str, x: float, time_from_start: float = math.nan) -> str | None:
    """The physical range of a collection's ``column`` as text when ``x`` lies outside it
    (NaN does), else None: a joint target within its joint's range, a ``time_from_start``
    in (0, MAX_PRESS_SECONDS], a ``duration_to_signal`` from 0 to the end of the watch over
    the press (``time_from_start`` + HOLD_AFTER: :meth:`Presser.press` watches no longer)."""
    if column in PRESS_JOINTS:
        joint, (lo, hi) = PRESS_JOINTS[column]
        ok = lo - JOINT_TOLERANCE <= x <= hi + JOINT_TOLERANCE
        text = f"{lo:g}..{hi:g} rad (the range of {joint})"
    elif column == "time_from_start":
        ok = 0 < x <= MAX_PRESS_SECONDS
        text = f"(0, {MAX_PRESS_SECONDS:g}] s (the longest press a collection draws)"
    elif column == "duration_to_signal":
        end = time_from_start + HOLD_AFTER
        ok = 0 <= x <= end + DELAY_TOLERANCE
        text = f"0..{end:.6g} s (time_from_start + {HOLD_AFTER:g} s: a press is watched no longer)"
    else:
        raise KeyError(column)
    return None if ok else text


def check_range(name: str, lo: float, hi: float, what: str | None = None) -> None:
    """A ConfigError unless ``(lo, hi)``, the CollectSettings range ``name`` (called
    ``what`` in the message), is finite, ordered and within its column's physical range
    (:func:`outside`)."""
    what = what or name
    if not (lo <= hi) or not (math.isfinite(lo) and math.isfinite(hi)):
        raise ConfigError(f"{what} must be (low, high) with low ≤ high, got {(lo, hi)}")
    column = RANGE_COLUMNS[name]
    if outside(column, lo) is None and outside(column, hi) is None:
        return
    if column == "time_from_start":
        raise ConfigError(
            f"{what} must lie in (0, {MAX_PRESS_SECONDS:g}] s (a press's time_from_start), got {(lo, hi)}"
        )
    joint, (jlo, jhi) = PRESS_JOINTS[column]
    raise ConfigError(
        f"{what} must lie within {jlo:g}..{jhi:g} rad, the range of {joint} (its servo goes no further), got {(lo, hi)}"
    )


def header_ranges(header: dict[str, str]) -> dict[str, tuple[float, float]]:
    """The CollectSettings ranges a collection's header gives, each checked by
    :func:`check_range`: a ConfigError naming the first that is not ``LOW,HIGH`` within it."""
    out = {}
    for name in RANGE_COLUMNS:
        if name in header:
            what = f"the header's {name}"
            lo, hi = pair(header[name], what)
            check_range(name, lo, hi, what)
            out[name] = (lo, hi)
    return out


@dataclass(frozen=True)
class CollectSettings:
    """What a collection varies and how (angles in radians, times in seconds)."""

    fingers: tuple[str, ...] = ("th", "ff", "mf", "rf", "lf")
    keys: tuple[int, ...] = (60, 62, 64, 65, 67)
    j2_range: tuple[float, float] = (0.0, math.pi / 2)
    j3_range: tuple[float, float] = (0.0, math.pi / 2)
    # The thumb's THJ4 from its angled hover posture (0.55) to the joint limit: smaller
    # values lift the thumb instead of pressing.
    j4_range: tuple[float, float] = (0.55, 1.22173)
    time_range: tuple[float, float] = (0.2, 1.75)
    seed: int = 0
    hand: str = "builtin"
    keyboard: str = "full"
    # Where the fingertip hovers: far enough back along the key that a flexing finger,
    # whose tip sweeps toward the player, presses the key before it slides off its front.
    white_depth: float = 0.05
    black_depth: float = 0.06
    height: float = 0.015
    # The thumb hovers lower: its J4 has little travel left once it reaches the key, and
    # from 15 mm most thumb presses only creep through the velocity switches.
    thumb_height: float = 0.008

    def __post_init__(self) -> None:
        object.__setattr__(self, "fingers", tuple(parse_finger(f).code for f in self.fingers))
        if not self.fingers or not self.keys:
            raise ConfigError("a collection needs at least one finger and one key")
        for name in RANGE_COLUMNS:
            check_range(name, *getattr(self, name))

    def hover_spec(self) -> HoverSpec:
        """The :class:`~pianohand.ik.HoverSpec` these presses hover by."""
        return HoverSpec(**{k: getattr(self, k) for k in HOVER_FIELDS})

    def header(self) -> dict[str, str]:
        d = {k: (",".join(map(str, v)) if isinstance(v, tuple) else str(v)) for k, v in asdict(self).items()}
        d["reference_keys"] = ",".join(f"{parse_finger(f).code}:{w}/{b}" for f, (w, b) in REFERENCE_KEYS.items())
        d["reference_poses"] = "fingers 2-5 shared over white keys"
        d["pianohand"] = __version__
        return d


@dataclass(frozen=True)
class PressAttempt:
    attempt: int
    finger: str
    key: int
    j2: float
    j3: float
    j4: float
    time_from_start: float
    velocity: int = 0
    duration_to_signal: float = float("nan")
    others: int = 0  # other keys that sounded

    def row(self) -> list:
        return [
            self.attempt,
            self.finger,
            self.key,
            f"{self.j2:.6f}",
            f"{self.j3:.6f}",
            f"{self.j4:.6f}",
            f"{self.time_from_start:.6f}",
            self.velocity,
            "" if math.isnan(self.duration_to_signal) else f"{self.duration_to_signal:.6f}",
            self.others,
        ]


def draw(settings: CollectSettings, attempt: int) -> PressAttempt:
    """The parameters of attempt ``attempt`` (seeded by (seed, attempt))."""
    rng = np.random.default_rng([settings.seed, attempt])
    finger = settings.fingers[int(rng.integers(len(settings.fingers)))]
    key = int(settings.keys[int(rng.integers(len(settings.keys)))])
    j2, j3, j4, t = (
        float(rng.uniform(*r)) for r in (settings.j2_range, settings.j3_range, settings.j4_range, settings.time_range)
    )
    if parse_finger(finger).is_thumb:
        j2 = j3 = 0.0
    else:
        j4 = 0.0
    return PressAttempt(attempt, finger, key, j2, j3, j4, t)


@dataclass
class Presser:
    """Runs press attempts in one scene, from cached hover states: each finger's press pose
    over the attempt's key, or — ``pose`` given — that one hover pose for every attempt
    (e.g. a hand position's, to measure what presses from it play)."""

    scene: Scene
    settings: "CollectSettings" = field(default_factory=lambda: CollectSettings())
    pose: np.ndarray | None = None
    _states: dict = field(default_factory=dict, init=False)

    def __post_init__(self) -> None:
        self.ik = HandIK(self.scene, self.settings.hover_spec())
        self.poses = PressPoses(self.ik)
        self._state_size = mujoco.mj_stateSize(self.scene.model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        self.data = mujoco.MjData(self.scene.model)

    def hover_state(self, finger: Finger, key: int) -> tuple[np.ndarray, np.ndarray]:
        """Physics state and holding controls with ``finger`` hovering over ``key`` at rest."""
        if (finger, key) not in self._states:
            q = self.poses.pose(finger, key) if self.pose is None else np.array(self.pose, dtype=float)
            d = self.scene.make_data()
            self.ik.to_scene_qpos(q, d)
            mujoco.mj_forward(self.scene.model, d)
            ctrl = self.scene.hold_ctrl(d)
            d.ctrl[:] = ctrl
            # Let the servos take the load before the first press.
            sim = Simulator(self.scene, d)
            sim.track(np.array([0.0, 0.3]), np.tile(ctrl, (2, 1)))
            d.time = 0.0
            state = np.empty(self._state_size)
            mujoco.mj_getState(self.scene.model, d, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
            self._states[(finger, key)] = (state, self.scene.hold_ctrl(d))
        return self._states[(finger, key)]

    def _start(self, attempt: PressAttempt) -> tuple[np.ndarray, list[int], np.ndarray]:
        """Reset to the attempt's hover state; its holding controls, press actuators and goals."""
        scene, m, d = self.scene, self.scene.model, self.data
        finger = parse_finger(attempt.finger)
        state, ctrl0 = self.hover_state(finger, attempt.key)
        mujoco.mj_setState(m, d, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        d.ctrl[:] = ctrl0
        mujoco.mj_forward(m, d)
        acts = [scene.actuator_id(a) for a in scene.hand.finger(finger).press_actuators]
        goal = np.array([attempt.j4] if finger.is_thumb else [attempt.j3, 2.0 * attempt.j2])
        return ctrl0, acts, goal

    @staticmethod
    def _reference(
        ctrl0: np.ndarray, acts: list[int], end: float, phase: Callable[[np.ndarray], np.ndarray]
    ) -> tuple[np.ndarray, np.ndarray]:
        """Control-rate reference over ``end`` s: the holding controls ``ctrl0`` with the
        press actuators ``acts`` at their hover values plus ``phase(times)``
        (:mod:`pianohand.press.profile`)."""
        times = np.arange(0.0, end + CONTROL_DT / 2, CONTROL_DT)
        if times[-1] < end:
            times = np.append(times, end)
        ctrl = np.tile(ctrl0, (times.size, 1))
        ctrl[:, acts] = ctrl0[acts] + phase(times)
        return times, ctrl

    def press_cycle(
        self,
        attempt: PressAttempt,
        hold: float,
        lift: float,
        first: PressAttempt | None = None,
        push: float = HOLD_PUSH,
    ) -> tuple[PressAttempt, float, np.ndarray]:
        """Press, hold, lift — as a performance plays a note. The press runs as in
        :meth:`press` until its note-on (found by a first :meth:`press`); the reference
        then eases in HOLD_EASE s to where the press joints are, pushed ``push`` rad further
        along the press — a gentle hold, for a deep reference would slide the fingertip
        along the key and off its front —, holds ``hold`` s, and lifts back to the hover
        pose along the quintic in ``lift`` s. Returns the attempt (velocity and delay
        filled in; velocity 0 if the key did not stay down through the hold), the time from
        the lift's start to the note-off (NaN: none), and the hold reference (press
        actuators). ``first``: that first press's result, when already simulated."""
        first = first if first is not None else self.press(attempt)
        if first.velocity == 0:
            return first, float("nan"), np.zeros(0)
        ctrl0, acts, goal = self._start(attempt)
        T = attempt.time_from_start
        hover = ctrl0[acts]
        sim = Simulator(self.scene, self.data)
        start = float(self.data.time)
        stop = min(first.duration_to_signal + FREEZE_AFTER, T)
        times, ctrl = self._reference(ctrl0, acts, stop, lambda t: press_phase(t, T, hover, goal))
        events = list(sim.track(times, ctrl).events)
        held_at = hold_reference(self.data.actuator_length[acts], hover, goal, push)
        stopped = ctrl[-1, acts]
        times, ctrl = self._reference(ctrl0, acts, HOLD_EASE, lambda t: ease_phase(t, hover, stopped, held_at))
        events += sim.track(times, ctrl, duration=HOLD_EASE + hold).events
        lift_start = float(self.data.time)
        times, ctrl = self._reference(ctrl0, acts, lift, lambda t: lift_phase(t, lift, hover, held_at))
        events += sim.track(times, ctrl, duration=lift + HOLD_AFTER).events
        mine = [e for e in events if e.note == attempt.key]
        others = len({e.note for e in events if e.on and e.note != attempt.key})
        held = (
            len(mine) >= 2
            and mine[0].on
            and not mine[1].on
            and mine[1].time >= lift_start
            and not any(e.on for e in mine[1:])
        )
        if not held:
            return PressAttempt(**{**asdict(attempt), "others": others}), float("nan"), held_at
        done = PressAttempt(
            **{
                **asdict(attempt),
                "velocity": int(mine[0].velocity),
                "duration_to_signal": float(mine[0].time - start),
                "others": others,
            }
        )
        return done, float(mine[1].time - lift_start), held_at

    def press(self, attempt: PressAttempt) -> PressAttempt:
        """Simulate one attempt; the attempt with its velocity, delay and stray notes filled in."""
        ctrl0, acts, goal = self._start(attempt)
        T, hover = attempt.time_from_start, ctrl0[acts]
        times, ctrl = self._reference(ctrl0, acts, T, lambda t: press_phase(t, T, hover, goal))
        sim = Simulator(self.scene, self.data)
        start = float(self.data.time)
        ons = []
        # In chunks, stopping once the target key has sounded (the rest cannot change it).
        step = int(round(CHUNK / CONTROL_DT))
        for k in range(0, times.size - 1, step):
            seg = slice(k, min(k + step, times.size - 1) + 1)
            ons += sim.track(times[seg] - times[seg][0], ctrl[seg]).note_ons()
            if any(e.note == attempt.key for e in ons):
                break
        else:
            ons += sim.track(np.array([0.0, HOLD_AFTER]), np.tile(ctrl[-1], (2, 1))).note_ons()
        target = [e for e in ons if e.note == attempt.key]
        others = len({e.note for e in ons if e.note != attempt.key})
        if not target:
            return PressAttempt(
                **{**asdict(attempt), "velocity": 0, "duration_to_signal": float("nan"), "others": others}
            )
        first = target[0]
        return PressAttempt(
            **{
                **asdict(attempt),
                "velocity": int(first.velocity),
                "duration_to_signal": float(first.time - start),
                "others": others,
            }
        )


def _worker(args: tuple) -> list[list]:
    settings, indices = args
    presser = Presser(build_scene(keyboard=settings.keyboard, hand=settings.hand), settings)
    return [presser.press(draw(settings, i)).row() for i in indices]


def hover_settings(header: dict[str, str]) -> dict[str, float]:
    """The hover-pose settings a collection's header gives (keyword arguments for
    :class:`CollectSettings` or :class:`~pianohand.ik.HoverSpec`)."""
    return {k: float(header[k]) for k in HOVER_FIELDS if k in header}


def read_header(path: str | Path) -> dict[str, str]:
    """The ``# key: value`` settings lines at the top of a collection file."""
    out = {}
    for line in read_text(path, "collection", FIX).splitlines():
        if not line.startswith("#"):
            break
        k, _, v = line[1:].partition(":")
        out[k.strip()] = v.strip()
    return out


def torn_row(text: str) -> int | None:
    """Where the torn last row of a collection's text starts — a row after the column header
    without its newline, as an interrupted write leaves it (even one that looks whole may
    be cut mid-number) — or None."""
    if not text or text.endswith("\n"):
        return None
    cut = text.rfind("\n") + 1
    if text.startswith("#", cut):
        return None
    above = (ln for ln in text[:cut].splitlines() if ln and not ln.startswith("#"))
    return cut if next(above, None) is not None else None


def existing_attempts(path: str | Path) -> set[int]:
    """The attempt numbers a collection file already holds: its whole rows (a torn last row
    is none; :func:`collect` drops it when it resumes)."""
    text = read_text(path, "collection", FIX)
    cut = torn_row(text)
    text = text if cut is None else text[:cut]
    rows = csv.reader(line for line in text.splitlines() if not line.startswith("#"))
    header = next(rows, None)
    if header is None or tuple(header) != COLUMNS:
        raise ConfigError(f"{path} is not a pianohand collection (expected columns {', '.join(COLUMNS)})")
    done = set()
    for n, r in enumerate((r for r in rows if r), start=1):
        if len(r) != len(COLUMNS):
            raise ConfigError(
                f"{path}: row {n} has {len(r)} field(s), not the {len(COLUMNS)} of a collection row; fix or remove it"
            )
        try:
            done.add(integer(r[0], "attempt", 0))
        except ConfigError as exc:
            raise ConfigError(f"{path}: row {n}: {exc}; fix or remove it") from None
    return done


def _mend_tail(path: Path) -> None:
    """Make a collection file end where a row may be appended: a torn last row
    (:func:`torn_row`) is cut off — truncated, in one call, back to the newline
    before it: its attempt is made again, the same — and a last comment or column header
    without its newline gets one."""
    raw = path.read_bytes()
    if not raw or raw.endswith(b"\n"):
        return
    try:
        torn = torn_row(raw.decode("utf-8")) is not None
    except UnicodeDecodeError:
        raise ConfigError(f"{path} is not UTF-8 text: {FIX}") from None
    with open(path, "r+b") as fh:
        if fh.seek(0, os.SEEK_END) != len(raw):
            raise ConfigError(f"{path} changed while it was being read: is another collection writing it?")
        if torn:
            fh.truncate(raw.rfind(b"\n") + 1)
        else:
            fh.write(b"\n")


def collect(
    path: str | Path,
    settings: CollectSettings,
    count: int,
    workers: int = 1,
    resume: bool = False,
    chunk: int = 32,
    ray: bool = False,
    ray_address: str | None = None,
) -> Iterator[int]:
    """Append ``count`` attempts to the CSV at ``path``, yielding after each written row
    (for a progress bar). Rows are flushed as they are made, so an interruption loses at
    most the attempts in flight; ``resume`` continues a file made with the same settings.

    With ``workers > 1`` the attempts run in spawned processes: call it from a script's
    ``if __name__ == "__main__":`` block (as for any multiprocessing code). With ``ray`` (or
    ``ray_address``) they run as Ray tasks of ``chunk`` attempts (:mod:`~pianohand.cluster`;
    a local Ray has ``workers`` CPUs). Attempt i draws from (seed, i) wherever it runs, and
    the rows are written in the attempts' order: the same file either way."""
    path = Path(path)
    if count < 1:
        raise ConfigError(f"count must be ≥ 1, got {count}")
    if workers < 1:
        raise ConfigError(f"workers must be ≥ 1, got {workers}")
    done: set[int] = set()
    if path.exists() and path.stat().st_size > 0:
        if not resume:
            raise ConfigError(f"{path} exists: pass --resume to continue it, or choose another file")
        theirs = read_header(path)
        mine = settings.header()
        differ = [k for k in mine if k != "pianohand" and theirs.get(k) != mine[k]]
        if differ:
            raise ConfigError(
                f"{path} was collected with other settings ({differ[0]}: {theirs.get(differ[0])!r} "
                f"vs {mine[differ[0]]!r}): resume with the same settings"
            )
        done = existing_attempts(path)
        _mend_tail(path)
    else:
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "w", newline="") as fh:
            for k, v in settings.header().items():
                fh.write(f"# {k}: {v}\n")
            csv.writer(fh).writerow(COLUMNS)
    todo = [i for i in range(count) if i not in done]
    with open(path, "a", newline="") as fh:
        writer = csv.writer(fh)

        def emit(rows: Sequence[list]) -> Iterator[int]:
            for row in rows:
                writer.writerow(row)
                fh.flush()
                yield 1

        batches = [(settings, todo[k : k + chunk]) for k in range(0, len(todo), chunk)]
        if ray or ray_address:
            with ray_session(ray_address, workers) as session:
                for rows in ordered(session, _worker, [(b,) for b in batches]):
                    yield from emit(rows)
        elif workers == 1 or len(todo) < 2 * chunk:
            presser = Presser(build_scene(keyboard=settings.keyboard, hand=settings.hand), settings)
            for i in todo:
                yield from emit([presser.press(draw(settings, i)).row()])
        else:
            ctx = multiprocessing.get_context("spawn")
            with ctx.Pool(workers) as pool:
                for rows in pool.imap(_worker, batches):
                    yield from emit(rows)
