"""Reading MIDI files: every way a file can be wrong becomes one line naming it and the fix.

The bytes are read once (:func:`~pianohand.fileio.read_input`) and checked before
pretty_midi sees them: the header (format, SMPTE timing, ticks per beat), the chunks
(mido), every tempo, the last tick, the length in seconds and the number of notes
(:mod:`pianohand.bounds`). pretty_midi then pairs the notes and reads the tempo map.
"""

from __future__ import annotations

import io
import struct
import warnings
from dataclasses import dataclass
from pathlib import Path

import mido
import numpy as np
import pretty_midi

from pianohand.bounds import MAX_NOTES, MAX_SECONDS, MAX_TICKS, length_text
from pianohand.errors import ConfigError
from pianohand.fileio import read_input
from pianohand.score.hands import track_hands
from pianohand.score.pedal import SUSTAIN_CC, Intervals, pedal_intervals
from pianohand.score.score import Note, Score
from pianohand.values import integer

FIX = "give a standard MIDI file (.mid)"


@dataclass(frozen=True)
class MidiFile:
    """A checked MIDI file: mido's parse of it and pretty_midi's notes and tempo map."""

    path: Path
    mido: mido.MidiFile
    pretty: pretty_midi.PrettyMIDI


def _timeline(messages, ticks_per_beat: int, path: Path):
    """(tick, seconds, message) along one track's (or the merged tracks') messages; a
    ConfigError at a tempo that is not positive."""
    tick, seconds, tempo = 0, 0.0, 500_000
    for msg in messages:
        tick += msg.time
        seconds += msg.time * tempo / (1e6 * ticks_per_beat)
        if msg.type == "set_tempo":
            if msg.tempo <= 0:
                raise ConfigError(
                    f"{path} sets a tempo of {msg.tempo} µs per beat at tick {tick}: a tempo must be positive; "
                    "fix that tempo event or re-export the file"
                )
            tempo = msg.tempo
        yield tick, seconds, msg


def _timelines(mf: mido.MidiFile) -> list:
    """The tracks as they sound: merged (types 0 and 1) or each on its own (type 2)."""
    return [mido.merge_tracks(mf.tracks)] if mf.type != 2 else list(mf.tracks)


def _header(raw: bytes, path: Path) -> None:
    if not raw:
        raise ConfigError(f"{path} is empty: {FIX}")
    if raw[:4] != b"MThd":
        raise ConfigError(f"{path} is not a MIDI file (no MThd header): {FIX}")
    if len(raw) < 14:
        raise ConfigError(f"{path} is a truncated MIDI file (its header is cut short): re-export it")
    kind, _, division = struct.unpack(">HHh", raw[8:14])
    if kind > 2:
        raise ConfigError(f"{path} has MIDI format {kind}: only formats 0, 1 and 2 exist; re-export it")
    if division < 0:
        raise ConfigError(
            f"{path} counts time in SMPTE frames, which pianohand does not read: re-export it with ticks per beat"
        )
    if division == 0:
        raise ConfigError(f"{path} has 0 ticks per beat: re-export it")


def _check(mf: mido.MidiFile, path: Path) -> None:
    """Every tempo positive; the last tick, the length and the note count within bounds."""
    notes, last_tick, last_second = 0, 0, 0.0
    for messages in _timelines(mf):
        for tick, seconds, msg in _timeline(messages, mf.ticks_per_beat, path):
            last_tick, last_second = max(last_tick, tick), max(last_second, seconds)
            notes += msg.type == "note_on" and msg.velocity > 0
    if last_second > MAX_SECONDS:
        raise ConfigError(
            f"{path} lasts {length_text(last_second)}: pianohand plays pieces of at most {length_text(MAX_SECONDS)}; "
            "shorten it (or fix a note held too long)"
        )
    if last_tick > MAX_TICKS:
        raise ConfigError(
            f"{path}'s last event is at tick {last_tick:,}: pianohand reads MIDI files up to {MAX_TICKS:,} ticks; "
            "shorten it or re-export it"
        )
    if notes > MAX_NOTES:
        raise ConfigError(f"{path} has {notes:,} notes: pianohand plays at most {MAX_NOTES:,}; split the piece")


def read_midi(path: str | Path) -> MidiFile:
    """A MIDI file, checked (see the module doc), or a ConfigError naming the problem."""
    path = Path(path)
    raw = read_input(path, "MIDI file", FIX)
    _header(raw, path)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # mido and pretty_midi warn about odd meta events
            mf = mido.MidiFile(file=io.BytesIO(raw))
            _check(mf, path)
            pm = pretty_midi.PrettyMIDI(io.BytesIO(raw))
    except ConfigError:
        raise
    except Exception as exc:  # mido raises EOFError, OSError, KeyError, ValueError... on damage
        detail = str(exc).splitlines()[0][:100] if str(exc) else type(exc).__name__
        raise ConfigError(f"{path} is a damaged or truncated MIDI file ({detail}): re-export it") from None
    return MidiFile(path, mf, pm)


def _channel_pedal(mf: mido.MidiFile, path: Path, channel: int, end: float) -> Intervals:
    """The sustain pedal of one MIDI channel."""
    changes = [
        (t, msg.value)
        for messages in _timelines(mf)
        for _, t, msg in _timeline(messages, mf.ticks_per_beat, path)
        if msg.type == "control_change" and msg.channel == channel and msg.control == SUSTAIN_CC
    ]
    return pedal_intervals(changes, end)


def _channel_notes(mf: mido.MidiFile, path: Path, channel: int) -> list[Note]:
    """Notes of one MIDI channel (pretty_midi does not keep channels), in seconds: a note
    sounding again before its note-off ends where the new one begins."""
    notes = []
    for messages in _timelines(mf):
        open_: dict[int, tuple[float, int]] = {}
        for _, t, msg in _timeline(messages, mf.ticks_per_beat, path):
            if getattr(msg, "channel", None) != channel or msg.type not in ("note_on", "note_off"):
                continue
            if msg.note in open_:
                on, vel = open_.pop(msg.note)
                notes.append(Note(on, t, msg.note, vel))
            if msg.type == "note_on" and msg.velocity > 0:
                open_[msg.note] = (t, msg.velocity)
    return notes


def _instruments(pm: pretty_midi.PrettyMIDI, path: Path, track: "int | str | None") -> list:
    instruments = [i for i in pm.instruments if not i.is_drum]
    if track is None:
        return instruments
    if not instruments:
        raise ConfigError(f"{path} has only drum tracks: choose its drum channel with --channel 9")
    if isinstance(track, int):
        if not 0 <= track < len(instruments):
            raise ConfigError(
                f"{path} has {len(instruments)} non-drum track(s); track {track} does not exist "
                f"(choose 0..{len(instruments) - 1})"
            )
        return [instruments[track]]
    names = [i.name for i in instruments]
    if track not in names:
        raise ConfigError(f"{path} has no track named {track!r} (it has {', '.join(map(repr, names)) or 'none'})")
    return [i for i in instruments if i.name == track]


def load_midi(path: str | Path, track: "int | str | None" = None, channel: int | None = None) -> Score:
    """Notes of a MIDI file, drums ignored. ``track`` picks an instrument by index or name
    (default: all non-drum instruments), ``channel`` a MIDI channel (0-15; 9 is allowed:
    asking for the drums by number is deliberate); not both. With every track, the notes
    get the hand their track stands for (:func:`~pianohand.score.hands.track_hands`). The
    sustain pedal (CC64) comes with the notes: the chosen tracks' or channel's."""
    if track is not None and channel is not None:
        raise ConfigError("--track and --channel both choose the notes to play: give one of them")
    if channel is not None:
        integer(channel, "MIDI channel", 0, 15)
    midi = read_midi(path)
    path = midi.path
    if channel is not None:
        notes = _channel_notes(midi.mido, path, channel)
        end = max((n.offset for n in notes), default=0.0)
        pedal = _channel_pedal(midi.mido, path, channel, end)
    else:
        chosen = _instruments(midi.pretty, path, track)
        instruments = [i for i in chosen if i.notes]
        hands = track_hands(
            [i.name for i in instruments], [float(np.mean([n.pitch for n in i.notes])) for i in instruments]
        )
        notes = [
            Note(float(n.start), float(n.end), int(n.pitch), int(n.velocity), hand=hand)
            for inst, hand in zip(instruments, hands)
            for n in inst.notes
        ]
        # The pedal of the tracks played: one piano's, whichever track carries it.
        end = max((n.offset for n in notes), default=0.0)
        changes = [(c.time, c.value) for i in chosen for c in i.control_changes if c.number == SUSTAIN_CC]
        pedal = pedal_intervals(changes, end)
    notes = [n for n in notes if n.offset > n.onset]
    if not notes:
        where = " in that track" if track is not None else f" on channel {channel}" if channel is not None else ""
        raise ConfigError(f"{path} has no notes to play{where} (drum tracks are ignored; --channel 9 plays them)")
    times, tempi = midi.pretty.get_tempo_changes()
    if len(tempi) == 0:
        times, tempi = np.zeros(1), np.array([120.0])
    return Score(
        tuple(notes),
        name=path.stem,
        tempo_times=tuple(float(t) for t in times),
        tempi=tuple(float(t) for t in tempi),
        source=str(path),
        pedal=pedal,
    )
