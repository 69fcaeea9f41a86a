"""Live MIDI: the keyboard's events (notes and the pedal) sent to a MIDI output port as the
simulation runs, paced to real time (mido with python-rtmidi: ``pip install 'pianohand[midi]'``)."""

from __future__ import annotations

import time

import mido
import numpy as np

from pianohand.errors import ConfigError, ModelNotFoundError
from pianohand.keyboard.pedal import ControlEvent
from pianohand.keyboard.sensing import NoteEvent
from pianohand.sim import Recording, Simulator, initial_data

CHUNK = 0.05  # s simulated between sends


def _backend():
    try:
        import rtmidi  # noqa: F401, PLC0415  (optional: python-rtmidi, mido's default backend)
    except ImportError:
        raise ModelNotFoundError("live MIDI needs python-rtmidi: pip install 'pianohand[midi]'") from None
    return mido


def list_ports() -> list[str]:
    """Names of the MIDI output ports this machine offers."""
    return list(_backend().get_output_names())


def play_live(plan, scene, port: str, chunk: float = CHUNK):
    """Simulate ``plan`` in chunks of ``chunk`` s, sending each chunk's events to ``port``
    at their times in real time. Returns the recording, as :func:`~pianohand.sim.simulate`."""
    names = list_ports()
    if port not in names:
        raise ConfigError(
            f"no MIDI output port {port!r}: choose one of {', '.join(names) or '(none)'} (`pianohand ports` lists them)"
        )
    sim = Simulator(scene, initial_data(plan, scene))
    events, controls, t, end = [], [], 0.0, float(plan.times[-1])
    with _backend().open_output(port) as out:
        wall0 = time.perf_counter()
        while t < end - 1e-9:
            step = min(chunk, end - t)
            rec = sim.track(plan.times - t, plan.ctrl, duration=step)
            for e in sorted(rec.events + rec.controls, key=lambda e: e.time):
                wait = wall0 + e.time - time.perf_counter()
                if wait > 0:
                    time.sleep(wait)
                out.send(_message(e))
            events += rec.events
            controls += rec.controls
            t += step
        for e in sim.finish():
            out.send(_message(e))
            events.append(e)
        for c in sim.finish_pedal():
            out.send(_message(c))
            controls.append(c)
    return Recording(
        events,
        tuple(scene.keyboard.notes),
        np.zeros(0),
        np.zeros((0, scene.keyboard.n_keys)),
        float(sim.data.time),
        scene.timestep,
        {"wall": time.perf_counter() - wall0},
        controls,
    )


def _message(e: "NoteEvent | ControlEvent") -> mido.Message:
    if isinstance(e, ControlEvent):
        return mido.Message("control_change", control=e.control, value=e.value)
    return mido.Message("note_on" if e.on else "note_off", note=e.note, velocity=e.velocity)
