"""Execute controls in MuJoCo and record the MIDI the keyboard emits.

Only this module steps physics. Two ways to drive the scene:

* :meth:`Simulator.track` follows an actuator-space reference sampled at the control rate.
  It is interpolated linearly to every physics step and run in C through
  ``mujoco.rollout`` in chunks, so long pieces simulate far faster than real time. Mount
  axes get the reference's velocity as feed-forward.
* :meth:`Simulator.run` calls a Python controller at the control rate (slower; for
  closed-loop experiments and probing).

Both return a :class:`Recording`.
"""

from __future__ import annotations

import time
from typing import Callable

import mujoco
import numpy as np
from mujoco import rollout

from pianohand.errors import ConfigError, SimulationError
from pianohand.hand.rail import HANDS_CONTACT
from pianohand.keyboard.pedal import ControlEvent, PedalSensor
from pianohand.keyboard.sensing import KeySensor, NoteEvent
from pianohand.progress import Progress, advance
from pianohand.recording import KeyAngles, Recording
from pianohand.scene import Scene

DEFAULT_CONTROL_RATE = 500.0  # Hz
_STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS
_BLOCK = 8192  # reference rows checked at once
_NOT_FINITE = "reference contains NaN or infinite values"
_BAD_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
)

Controller = Callable[[float, mujoco.MjData], "np.ndarray | None"]


class Simulator:
    """Steps a :class:`Scene` and turns key motion into MIDI events."""

    def __init__(
        self,
        scene: Scene,
        data: mujoco.MjData | None = None,
        control_rate: float = DEFAULT_CONTROL_RATE,
        chunk_seconds: float = 1.0,
    ):
        if control_rate <= 0:
            raise ConfigError(f"control rate must be positive, got {control_rate}")
        self.scene = scene
        self.model = scene.model
        self.data = data if data is not None else scene.make_data()
        self.control_rate = float(control_rate)
        self.chunk_steps = max(1, int(round(chunk_seconds / scene.timestep)))
        self.sensor = KeySensor(scene.keyboard, scene.sensing)
        self.sensor.reset(self.data.time, scene.key_angles(self.data))
        self.pedal = PedalSensor()
        self._nstate = mujoco.mj_stateSize(self.model, _STATE)
        self._qpos0 = 1  # state layout: time, qpos, qvel, ...
        self._vel_pairs = np.array(sorted(scene.velocity_actuators.items()), dtype=int).reshape(-1, 2)
        # Two hands: their contact sensor's slot (None: one hand), and whether they touched at the last step.
        sid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SENSOR, HANDS_CONTACT)
        self._contact = int(self.model.sensor_adr[sid]) if sid >= 0 else None
        self._touching = False

    # ------------------------------------------------------------ helpers
    def _check(self, t: float, qpos: np.ndarray) -> None:
        bad = [w for w in _BAD_WARNINGS if self.data.warning[w].number > 0]
        if bad or not np.all(np.isfinite(qpos)):
            what = ", ".join(mujoco.mjtWarning(w).name for w in bad) or "non-finite state"
            raise SimulationError(
                f"physics became unstable at t={t:.4f} s ({what}): lower the timestep or soften the controls"
            )

    def _touches(self, t: np.ndarray, touching: np.ndarray) -> list[float]:
        """The times (of ``t``) at which the two hands came into contact (a fault)."""
        before = np.concatenate([[self._touching], touching[:-1]])
        if touching.size:
            self._touching = bool(touching[-1])
        return [float(x) for x in t[touching & ~before]]

    def _recording(self, events, times, angles, start: float, controls: list[ControlEvent]) -> Recording:
        return Recording(
            events=events,
            notes=tuple(self.scene.keyboard.notes),
            times=np.asarray(times),
            key_angles=np.asarray(angles, dtype=np.float32),
            duration=float(self.data.time),
            timestep=self.scene.timestep,
            info={"start": start},
            controls=controls,
        )

    def feed_forward(self, times: np.ndarray, ctrl: np.ndarray) -> np.ndarray | None:
        """The reference velocities of the velocity-fed axes at ``times`` (T, pairs), for
        :meth:`step_controls`; None when there are none to feed."""
        if not self._vel_pairs.size or times.size < 2:
            return None
        pos = ctrl[:, self._vel_pairs[:, 1]]
        vel = np.gradient(pos, times, axis=0)
        vel[_still(pos)] = 0.0
        return vel

    def step_controls(
        self, times: np.ndarray, ctrl: np.ndarray, t0: float, nstep: int, velocities: np.ndarray | None = None
    ) -> np.ndarray:
        """Per-physics-step controls (nstep, nu) from a reference: linear interpolation of
        positions, clipping to control ranges, and reference velocities for feed-forward
        (``velocities``: :meth:`feed_forward` of the reference, computed once for a whole
        rollout; made here when not given)."""
        m = self.model
        dt = self.scene.timestep
        ts = t0 + dt * np.arange(nstep)
        if times.size == 1:
            out = np.tile(ctrl[0], (nstep, 1))
            idx, w = np.zeros(nstep, int), np.zeros(nstep)
        else:
            # Linear interpolation of every actuator at once (as np.interp, held at the ends).
            idx = np.clip(np.searchsorted(times, ts, side="right") - 1, 0, times.size - 2)
            w = np.clip((ts - times[idx]) / (times[idx + 1] - times[idx]), 0.0, 1.0)
            out = ctrl[idx] + w[:, None] * (ctrl[idx + 1] - ctrl[idx])
        if self._vel_pairs.size:
            vel = velocities if velocities is not None else self.feed_forward(times, ctrl)
            if vel is not None:
                out[:, self._vel_pairs[:, 0]] = vel[idx] + w[:, None] * (
                    vel[np.minimum(idx + 1, times.size - 1)] - vel[idx]
                )
            else:
                out[:, self._vel_pairs[:, 0]] = 0.0
        limited = m.actuator_ctrllimited.astype(bool)
        lo, hi = m.actuator_ctrlrange[limited, 0], m.actuator_ctrlrange[limited, 1]
        out[:, limited] = np.clip(out[:, limited], lo, hi)
        return out

    # ------------------------------------------------------------- driving
    def track(
        self,
        times: np.ndarray,
        ctrl,
        duration: float | None = None,
        frame_rate: float | None = None,
        angles: bool = True,
        progress: Progress | None = None,
    ) -> Recording:
        """Follow ``ctrl`` (T, nu): an array, or any reference with ``shape`` and
        ``rows(lo, hi)`` (a plan's :class:`~pianohand.plan.controls.Controls`), read a chunk
        at a time), sampled at ``times`` (T,) relative to now, for ``duration`` seconds
        (default: to the last sample plus nothing). Controls hold their last value. With
        ``frame_rate``, the recording's ``info['qpos']`` holds the joint positions at that
        rate (for video); without ``angles`` it keeps no key angles (a performance needs only
        its events); ``progress`` is advanced at each chunk ("simulating")."""
        times = np.asarray(times, dtype=float)
        rows, shape = _rows(ctrl)
        m, d = self.model, self.data
        if len(shape) != 2 or shape[1] != m.nu or shape[0] != times.size or times.size == 0:
            raise ConfigError(f"reference must be (T, {m.nu}) controls with T times, got {shape} and {times.shape}")
        if not _finite(ctrl, rows, times.size) or not np.all(np.isfinite(times)):
            raise ConfigError(_NOT_FINITE)
        if times.size > 1 and np.any(np.diff(times) <= 0):
            raise ConfigError("reference times must be strictly increasing")
        start = float(d.time)
        total = float(times[-1] if duration is None else duration)
        if total < 0:
            raise ConfigError(f"duration must not be negative, got {total}")
        nsteps = int(round(total / self.scene.timestep))
        abs_times = times + start
        events: list[NoteEvent] = []
        changes: list[ControlEvent] = []  # the pedal's
        pedal = self.scene.pedal_qpos_adr + self._qpos0
        touches: list[float] = []
        sample_every = max(1, int(round(1.0 / (self.control_rate * self.scene.timestep))))
        kept, frames = KeyAngles(self.scene.keyboard.n_keys), []
        frame_every = max(1, int(round(1.0 / (frame_rate * self.scene.timestep)))) if frame_rate else 0
        state0 = np.empty((1, self._nstate))
        adr = self.scene.key_qpos_adr + self._qpos0
        spacing = uniform_spacing(abs_times)
        tick = advance(progress, "simulating", -(-nsteps // self.chunk_steps))
        done = 0
        while done < nsteps:
            n = min(self.chunk_steps, nsteps - done)
            controls = self.chunk_controls(abs_times, rows, float(d.time), n, spacing)
            mujoco.mj_getState(m, d, state0[0], _STATE)
            states, sensed = rollout.rollout(m, d, state0, controls[None], nstep=n)
            states = states[0]
            t = states[:, 0]
            expected = start + self.scene.timestep * (done + 1 + np.arange(n))
            if not np.allclose(t, expected, atol=self.scene.timestep * 0.25) or not np.all(np.isfinite(states)):
                bad = np.flatnonzero(
                    ~np.isclose(t, expected, atol=self.scene.timestep * 0.25) | ~np.all(np.isfinite(states), axis=1)
                )
                when = expected[bad[0]] if bad.size else expected[-1]
                raise SimulationError(
                    f"physics became unstable at t={when:.4f} s: lower the timestep or soften the controls"
                )
            mujoco.mj_setState(m, d, states[-1], _STATE)
            d.ctrl[:] = controls[-1]
            self._check(float(t[-1]), d.qpos)
            key_angles = states[:, adr]
            events += self.sensor.feed(t, key_angles)
            changes += self.pedal.feed(t, states[:, pedal])
            if self._contact is not None:
                touches += self._touches(t, sensed[0, :, self._contact] > 0)
            if angles:  # copies: a view would keep the chunk's whole physics state alive (memory grows with it)
                kept.add(t[::sample_every], key_angles[::sample_every])
            if frame_every:
                steps = done + 1 + np.arange(n)
                frames.append(states[steps % frame_every == 0, self._qpos0 : self._qpos0 + m.nq])
            done += n
            tick()
        mujoco.mj_forward(m, d)
        rec = self._recording(events, *kept.arrays(), start, changes)
        if self._contact is not None:
            rec.info["hands_touched"] = touches
        if frame_every:
            rec.info["qpos"] = np.vstack(frames) if frames else np.zeros((0, m.nq))
            rec.info["frame_rate"] = 1.0 / (frame_every * self.scene.timestep)
        return rec

    def chunk_controls(
        self, times: np.ndarray, rows: Callable[[int, int], np.ndarray], t0: float, nstep: int, spacing: float | None
    ) -> np.ndarray:
        """:meth:`step_controls` of a reference (``rows(lo, hi)`` of it, at ``times``) for
        ``nstep`` physics steps from ``t0``, with its :meth:`feed_forward`, made from the rows
        those steps fall between and their neighbours alone (``spacing``:
        :func:`uniform_spacing` of ``times``): the numbers the whole reference gives, in
        memory of the chunk's size (:meth:`track` reads its reference so)."""
        if times.size == 1:
            return self.step_controls(times, rows(0, 1), t0, nstep)
        ts = t0 + self.scene.timestep * np.arange(nstep)  # as step_controls has them
        first, last = np.clip(np.searchsorted(times, ts[[0, -1]], side="right") - 1, 0, times.size - 2)
        lo, hi = int(first), int(last) + 2
        velocities = None
        if self._vel_pairs.size:
            a, b = max(lo - 1, 0), min(hi + 1, times.size)  # and a neighbour either side, for the gradient
            pos = rows(a, b)[:, self._vel_pairs[:, 1]]
            vel = _gradient(pos, times[a:b], spacing)
            vel[_still(pos)] = 0.0
            velocities = vel[lo - a : hi - a]
        return self.step_controls(times[lo:hi], rows(lo, hi), t0, nstep, velocities)

    def run(self, controller: Controller, duration: float) -> Recording:
        """Call ``controller(time, data)`` at the control rate for ``duration`` seconds; it
        returns new controls (nu,) or None to keep the current ones."""
        m, d = self.model, self.data
        if duration < 0:
            raise ConfigError(f"duration must not be negative, got {duration}")
        start = float(d.time)
        dt = self.scene.timestep
        nsteps = int(round(duration / dt))
        every = max(1, int(round(1.0 / (self.control_rate * dt))))
        adr = self.scene.key_qpos_adr
        events: list[NoteEvent] = []
        controls: list[ControlEvent] = []
        kept = KeyAngles(adr.size)
        buf_t = np.empty(every)
        buf_q = np.empty((every, adr.size))
        buf_p = np.empty(every)
        for k in range(nsteps):
            i = k % every
            if i == 0:
                u = controller(float(d.time), d)
                if u is not None:
                    u = np.asarray(u, dtype=float)
                    if u.shape != (m.nu,) or not np.all(np.isfinite(u)):
                        raise ConfigError(f"controller must return {m.nu} finite controls or None")
                    d.ctrl[:] = u
            mujoco.mj_step(m, d)
            buf_t[i] = d.time
            buf_q[i] = d.qpos[adr]
            buf_p[i] = d.qpos[self.scene.pedal_qpos_adr]
            if i == every - 1 or k == nsteps - 1:
                self._check(float(d.time), d.qpos)
                events += self.sensor.feed(buf_t[: i + 1], buf_q[: i + 1])
                controls += self.pedal.feed(buf_t[: i + 1], buf_p[: i + 1])
                kept.add(buf_t[:1], buf_q[:1])
        return self._recording(events, *kept.arrays(), start, controls)

    def finish(self) -> list[NoteEvent]:
        """Note-offs for keys still sounding now (call at the end of a performance; the
        pedal's release: :meth:`finish_pedal`)."""
        return self.sensor.finish(float(self.data.time))

    def finish_pedal(self) -> list[ControlEvent]:
        """The pedal's release now if it is still down (at the end of a performance)."""
        return self.pedal.finish(float(self.data.time))


def _rows(ctrl) -> tuple[Callable[[int, int], np.ndarray], tuple[int, ...]]:
    """``rows(lo, hi)`` of a reference and its shape: an array's slices, or a reference's own
    rows, each block checked finite as it is made (see :func:`_finite`)."""
    if hasattr(ctrl, "rows"):

        def rows(lo: int, hi: int) -> np.ndarray:
            out = ctrl.rows(lo, hi)
            if not np.isfinite(out).all():
                raise ConfigError(_NOT_FINITE)
            return out

        return rows, tuple(ctrl.shape)
    arr = np.asarray(ctrl, dtype=float)
    return (lambda lo, hi: arr[lo:hi]), arr.shape


def _finite(ctrl, rows: Callable[[int, int], np.ndarray], n: int) -> bool:
    """Whether an array reference is finite, a block at a time; a reference made as it is read
    is checked as it is read instead (making it all first would cost what simulating reads,
    and a live performance reads it again at every chunk)."""
    if hasattr(ctrl, "rows"):
        return True
    return all(np.isfinite(rows(lo, min(lo + _BLOCK, n))).all() for lo in range(0, n, _BLOCK))


def uniform_spacing(times: np.ndarray) -> float | None:
    """The sample spacing np.gradient takes for ``times`` where it is uniform (None: it is not)."""
    if times.size < 2:
        return None
    dx = np.diff(times)
    return float(dx[0]) if (dx == dx[0]).all() else None


def _gradient(f: np.ndarray, x: np.ndarray, spacing: float | None) -> np.ndarray:
    """``np.gradient(f, x, axis=0)`` of rows ``f`` (at ``x``, two or more) of a reference,
    with np.gradient's arithmetic for the whole reference (``spacing``: :func:`uniform_spacing` of
    the whole): the same numbers at every row but the first and last of ``f`` — there too
    where they are the whole's first and last."""
    out = np.empty_like(f)
    if spacing is not None:
        out[1:-1] = (f[2:] - f[:-2]) / (2.0 * spacing)
        out[0] = (f[1] - f[0]) / spacing
        out[-1] = (f[-1] - f[-2]) / spacing
        return out
    dx = np.diff(x)
    dx1, dx2 = dx[:-1], dx[1:]
    a = (-(dx2) / (dx1 * (dx1 + dx2)))[:, None]
    b = ((dx2 - dx1) / (dx1 * dx2))[:, None]
    c = (dx1 / (dx2 * (dx1 + dx2)))[:, None]
    out[1:-1] = a * f[:-2] + b * f[1:-1] + c * f[2:]
    out[0] = (f[1] - f[0]) / dx[0]
    out[-1] = (f[-1] - f[-2]) / dx[-1]
    return out


def _still(pos: np.ndarray) -> np.ndarray:
    """Where a position holds on both sides (a sparse reference's still stretches): its
    velocity is exactly zero there."""
    still = np.ones(pos.shape, bool)
    still[1:] &= pos[1:] == pos[:-1]
    still[:-1] &= pos[:-1] == pos[1:]
    return still


def initial_data(plan, scene: Scene) -> mujoco.MjData:
    """Scene data at a plan's first pose, at rest, servos holding it (a hand the plan does
    not move :meth:`~pianohand.scene.Scene.parked`)."""
    data = scene.make_data()
    data.qpos[:] = scene.parked(data.qpos, plan.joint_names)
    for k, name in enumerate(plan.joint_names):
        data.qpos[scene.qpos_adr(name)] = plan.q[0, k]
    mujoco.mj_forward(scene.model, data)
    data.ctrl[:] = plan.ctrl[0]
    for v in scene.velocity_actuators:
        data.ctrl[v] = 0.0
    return data


def simulate(
    plan, scene: Scene, frame_rate: float | None = None, angles: bool = True, progress: Progress | None = None
) -> Recording:
    """Execute a :class:`~pianohand.plan.Plan` in ``scene`` from its first pose at rest;
    the recording holds every event the keyboard emitted, notes still sounding at the end
    closed there. ``info['wall']`` is the wall time it took; with ``frame_rate``,
    ``info['qpos']`` the joint positions at that rate (for video); ``angles`` and
    ``progress`` as :meth:`Simulator.track` has them."""
    sim = Simulator(scene, initial_data(plan, scene))
    t0 = time.perf_counter()
    rec = sim.track(
        plan.times, plan.ctrl, duration=float(plan.times[-1]), frame_rate=frame_rate, angles=angles, progress=progress
    )
    rec.events += sim.finish()
    rec.controls += sim.finish_pedal()
    rec.info["wall"] = time.perf_counter() - t0
    return rec
