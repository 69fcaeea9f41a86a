"""What a performance sounded: the keyboard's MIDI events (notes and the pedal) and its key angles."""

from __future__ import annotations

from dataclasses import dataclass, field

import mido
import numpy as np

from pianohand.fileio import atomic_open
from pianohand.keyboard.pedal import SUSTAIN, ControlEvent
from pianohand.keyboard.sensing import NoteEvent
from pianohand.score.pedal import Intervals, pedal_intervals, sustained

MIDI_TICKS_PER_BEAT = 960
MIDI_TEMPO = 500_000  # µs per beat (120 BPM): one tick is 1/1920 s


@dataclass
class Recording:
    """What the keyboard emitted, and the key angles: sampled at the control rate, a
    sample kept where some key has moved 1e-6 rad since the one before (and the last)."""

    events: list[NoteEvent]
    notes: tuple[int, ...]
    times: np.ndarray  # (T,) control-rate sample times at which the key angles changed
    key_angles: np.ndarray  # (T, n_keys) float32, radians
    duration: float
    timestep: float
    info: dict = field(default_factory=dict)
    controls: list[ControlEvent] = field(default_factory=list)  # the pedal's CC64 changes

    def note_ons(self) -> list[NoteEvent]:
        return [e for e in self.events if e.on]

    def notes_played(self) -> list[tuple[float, float, int, int]]:
        """(onset, offset, note, velocity) of every sounded note, in onset order."""
        open_: dict[int, NoteEvent] = {}
        out = []
        for e in self.events:
            if e.on:
                open_[e.note] = e
            elif e.note in open_:
                on = open_.pop(e.note)
                out.append((on.time, e.time, on.note, on.velocity))
        for on in open_.values():
            out.append((on.time, self.duration, on.note, on.velocity))
        return sorted(out)

    def pedal(self) -> Intervals:
        """(down, up) times of the sustain pedal."""
        changes = [(c.time, c.value) for c in self.controls if c.control == SUSTAIN]
        return pedal_intervals(changes, self.duration)

    def sounding(self) -> list[tuple[float, float, int, int]]:
        """:meth:`notes_played` as they sounded: held on under the pedal as MIDI holds them."""
        return sustained(self.notes_played(), self.pedal())

    def to_midi(self, channel: int = 0) -> mido.MidiFile:
        """A type-0 MIDI file of the events, the pedal's as control changes (120 BPM, 1920
        ticks per second)."""
        mid = mido.MidiFile(type=0, ticks_per_beat=MIDI_TICKS_PER_BEAT)
        track = mido.MidiTrack()
        mid.tracks.append(track)
        track.append(mido.MetaMessage("set_tempo", tempo=MIDI_TEMPO, time=0))
        ticks_per_second = MIDI_TICKS_PER_BEAT * 1_000_000 / MIDI_TEMPO
        last = 0
        # At one tick: note-offs, then the pedal, then note-ons.
        messages = [(e.time, 2 if e.on else 0, e) for e in self.events] + [(c.time, 1, c) for c in self.controls]
        for time, _, e in sorted(messages, key=lambda m: (m[0], m[1])):
            tick = int(round(time * ticks_per_second))
            if isinstance(e, ControlEvent):
                msg = mido.Message("control_change", control=e.control, value=e.value, channel=channel)
            else:
                kind = "note_on" if e.on else "note_off"
                msg = mido.Message(kind, note=e.note, velocity=e.velocity, channel=channel)
            track.append(msg.copy(time=tick - last))
            last = tick
        end = int(round(self.duration * ticks_per_second))
        track.append(mido.MetaMessage("end_of_track", time=max(end - last, 0)))
        return mid

    def save_midi(self, path) -> None:
        """Write the events to ``path`` atomically."""
        mid = self.to_midi()
        with atomic_open(path, "wb") as fh:
            mid.save(file=fh)


class KeyAngles:
    """Key angles kept as they come: a sample only when some key has moved a quantum since
    the sample before (and the last one), so a still keyboard costs no memory."""

    QUANTUM = 1e-6  # rad

    def __init__(self, n_keys: int):
        self.times: list[np.ndarray] = []
        self.angles: list[np.ndarray] = []
        self.n_keys = n_keys
        self._last: np.ndarray | None = None
        self._tail: tuple[float, np.ndarray] | None = None

    def add(self, t: np.ndarray, angles: np.ndarray) -> None:
        if not t.size:
            return
        level = np.round(angles / self.QUANTUM)
        moved = np.ones(t.size, bool)
        moved[1:] = np.any(level[1:] != level[:-1], axis=1)
        if self._last is not None:
            moved[0] = bool(np.any(level[0] != self._last))
        self.times.append(t[moved].copy())  # copies: a view would keep the whole chunk alive
        self.angles.append(angles[moved].copy())
        self._last = level[-1]
        self._tail = None if moved[-1] else (float(t[-1]), angles[-1].copy())

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        times, angles = list(self.times), list(self.angles)
        if self._tail is not None:
            times.append(np.array([self._tail[0]]))
            angles.append(self._tail[1][None])
        if not times:
            return np.zeros(0), np.zeros((0, self.n_keys))
        return np.concatenate(times), np.vstack(angles)
