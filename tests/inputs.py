"""Builders of hostile and strange input files, shared by the reliability and fuzz tests."""

import io
import json
import struct

import mido


def midi_bytes(notes, ticks_per_beat=96, tempo=500_000, kind=1, channel=0, tracks=1) -> bytes:
    """A MIDI file of ``notes`` ((start tick, length in ticks, pitch)), copied into ``tracks``
    tracks (type 2: each its own piece)."""
    mf = mido.MidiFile(type=kind, ticks_per_beat=ticks_per_beat)
    for _ in range(tracks):
        events = []
        for start, length, pitch in notes:
            events.append((start, mido.Message("note_on", note=pitch, velocity=64, channel=channel)))
            events.append((start + length, mido.Message("note_off", note=pitch, velocity=0, channel=channel)))
        track = mido.MidiTrack([mido.MetaMessage("set_tempo", tempo=tempo, time=0)])
        last = 0
        for tick, msg in sorted(events, key=lambda e: e[0]):
            track.append(msg.copy(time=tick - last))
            last = tick
        mf.tracks.append(track)
    buf = io.BytesIO()
    mf.save(file=buf)
    return buf.getvalue()


def smpte(raw: bytes) -> bytes:
    """The same file, its division rewritten as SMPTE (25 fps, 40 ticks per frame)."""
    return raw[:12] + struct.pack(">bB", -25, 40) + raw[14:]


def goals_json(**fields) -> str:
    """One PressGoal (C4, finger 2, velocity 64, held 0.4 s), fields replaced by ``fields``."""
    goal = {"target_keys": ["C4"], "fingers": [2], "target_velocities": [64], "press_time": [0.4]}
    goal.update(fields)
    return json.dumps([goal])
