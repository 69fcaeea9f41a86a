"""Reading MIDI files: every way a file can be wrong becomes one line naming it and the fix.

The bytes are read once (:func:`~pianohand.fileio.read_input`) and checked before
pretty_midi sees them: the header (format, SMPTE timing, ticks per beat), the chunks
(mido), every tempo, the last tick, the length in seconds and the number of notes
(:mod:`pianohand.bounds`). pretty_midi then pairs the notes and reads the tempo map —
after the notes it would lose are ended (:mod:`~pianohand.score.pairing`): a note whose
note-off falls on its note-on's tick (after it or just before it) sounds SHORTEST_NOTE (or
until its key's next note-on, if sooner), a note-on never ended sounds until its key's next
note-on in its track, or else to the end of the file; the score lists each
(:attr:`Score.repaired`). The sustain pedal is
read from every track and channel (pretty_midi keeps it only where there are notes): see
:func:`load_midi`.
"""

from __future__ import annotations

import io
import struct
import warnings
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import mido
import numpy as np
import pretty_midi

from pianohand.bounds import MAX_NOTES, MAX_SECONDS, MAX_TICKS, length_text
from pianohand.errors import ConfigError
from pianohand.fileio import read_input
from pianohand.keyboard.notes import note_name
from pianohand.score.hands import track_hands
from pianohand.score.pairing import NEVER_ENDED, NEXT, SHORTEST, Scan, repair, scan
from pianohand.score.pedal import SUSTAIN_CC, pedal_intervals
from pianohand.score.score import SHORTEST_NOTE, Note, Repair, Score
from pianohand.values import integer

FIX = "give a standard MIDI file (.mid)"
DRUMS = 9  # the General MIDI drum channel: its notes and pedal are not the piano's


@dataclass(frozen=True)
class MidiFile:
    """A checked MIDI file, its lost notes ended: mido's parse of it, pretty_midi's notes and
    tempo map, what :func:`~pianohand.score.pairing.scan` found in it, and the notes repaired
    (as :func:`~pianohand.score.pairing.repair` gives them)."""

    path: Path
    mido: mido.MidiFile
    pretty: pretty_midi.PrettyMIDI
    scan: Scan
    repairs: dict = field(default_factory=dict)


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
            found, repairs = scan(mf), {}
            if found.lost:  # the notes pretty_midi would lose, ended in the file it reads
                mf, fixed, repairs = repair(mf, found, lambda tick: _shortest(pm, tick))
                pm = pretty_midi.PrettyMIDI(io.BytesIO(fixed))
                found = scan(mf)
    except ConfigError:
        raise
    except Exception as exc:  # mido raises EOFError, OSError, KeyError, ValueError... on damage
        detail = str(exc).splitlines()[0][:100] if str(exc) else type(exc).__name__
        raise ConfigError(f"{path} is a damaged or truncated MIDI file ({detail}): re-export it") from None
    return MidiFile(path, mf, pm, found, repairs)


def _shortest(pm: pretty_midi.PrettyMIDI, tick: int) -> int:
    """The first tick SHORTEST_NOTE or more after ``tick`` (on pretty_midi's tempo map), within
    the ticks a file may have (a note on ticks finer than that ends at the last one)."""
    start, last = pm.tick_to_time(tick), MAX_TICKS - 1
    end = max(tick + 1, min(int(pm.time_to_tick(start + SHORTEST_NOTE)), last))
    while end < last and pm.tick_to_time(end) - start < SHORTEST_NOTE - 1e-9:
        end += 1
    return end


def _channel_pedal(mf: mido.MidiFile, path: Path, channels: set[int]) -> list[tuple[float, int]]:
    """The sustain pedal's changes (s, value) on ``channels``, every track's."""
    return [
        (t, msg.value)
        for messages in _timelines(mf)
        for _, t, msg in _timeline(messages, mf.ticks_per_beat, path)
        if msg.type == "control_change" and msg.channel in channels and msg.control == SUSTAIN_CC
    ]


def _channel_notes(mf: mido.MidiFile, path: Path, channel: int) -> list[tuple[Note, int, int]]:
    """Notes of one MIDI channel (pretty_midi does not keep channels), in seconds, each with
    the ticks of its note-on and its end: a note sounding again before its note-off ends where
    the new one begins; as pretty_midi reads them, a note-off on a note's own tick does not end it."""
    notes = []
    for messages in _timelines(mf):
        open_: dict[int, list[tuple[float, int, int]]] = {}
        for tick, t, msg in _timeline(messages, mf.ticks_per_beat, path):
            if getattr(msg, "channel", None) != channel or msg.type not in ("note_on", "note_off"):
                continue
            begun = open_.get(msg.note, [])
            if begun and begun[0][1] != tick:
                notes += [(Note(on, t, msg.note, vel), at, tick) for on, at, vel in open_.pop(msg.note)]
            if msg.type == "note_on" and msg.velocity > 0:
                open_.setdefault(msg.note, []).append((t, tick, msg.velocity))
    return notes


def _instruments(midi: MidiFile, track: "int | str | None") -> list[int]:
    """The indices of the non-drum instruments ``track`` picks (None: all of them)."""
    pm, path = midi.pretty, midi.path
    instruments = [k for k, i in enumerate(pm.instruments) if not i.is_drum]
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
    names = [pm.instruments[k].name for k in instruments]
    if track not in names:
        raise ConfigError(f"{path} has no track named {track!r} (it has {', '.join(map(repr, names)) or 'none'})")
    return [k for k in instruments if pm.instruments[k].name == track]


def _track_pedal(midi: MidiFile, chosen: list[int] | None) -> list[tuple[float, int]]:
    """The sustain pedal's changes (s, value) for the instruments ``chosen`` (None: every
    track): see :func:`load_midi`."""
    found = midi.scan
    changes = [(i, c, tick, v) for i, c, tick, v in found.pedal if c != DRUMS]
    if chosen is not None:
        tracks = {found.instruments[k][2] for k in chosen}
        mine = [e for e in changes if e[0] in tracks]
        changes = mine or [e for e in changes if e[0] not in found.noted_tracks]
    return [(midi.pretty.tick_to_time(tick), v) for _, _, tick, v in changes]


def _repaired(keyed: list[tuple[Note, tuple, int]], repairs: dict) -> list[Repair]:
    """The notes of ``keyed`` (each with its note-on's key in ``repairs`` and its end tick)
    that ``repairs`` ended, each with the reason (of the notes on one key, those ending
    nearest the repair's end)."""
    out, candidates = [], defaultdict(list)
    for note, key, off in keyed:
        if key in repairs:
            candidates[key].append((note, off))
    for key, mine in candidates.items():
        for kind, until, end in repairs[key][: len(mine)]:
            note, off = mine.pop(min(range(len(mine)), key=lambda j: 0 if end is None else abs(mine[j][1] - end)))
            out.append(Repair(note, _reason(note, kind, until), kind))
    return sorted(out, key=lambda r: (r.note.onset, r.note.pitch))


def _reason(note: Note, kind: str, until: str) -> str:
    at = f"{note_name(note.pitch)} at {note.onset:.3f} s"
    if kind == NEVER_ENDED:
        why = "when its key is struck again" if until == NEXT else "the end of the piece"
        return f"{at} is never ended: held to {note.offset:.3f} s, {why}"
    why = {SHORTEST: "the shortest note played", NEXT: "until its key is struck again"}.get(
        until, "as the note struck with it on its tick"
    )
    return f"{at} ends where it begins: played {note.duration * 1e3:.0f} ms, {why}"


def load_midi(path: str | Path, track: "int | str | None" = None, channel: int | None = None) -> Score:
    """Notes of a MIDI file, drums ignored. ``track`` picks an instrument by index or name
    (default: all non-drum instruments), ``channel`` a MIDI channel (0-15; 9 is allowed:
    asking for the drums by number is deliberate); not both. With every track, the notes
    get the hand their track stands for (:func:`~pianohand.score.hands.track_hands`). A note
    the file ends where it begins, or never ends, is played as the module doc says and listed
    in :attr:`Score.repaired`.

    The sustain pedal (CC64) is the piano's, wherever the file sends it: with every track,
    every track's and channel's (the drum channel's excepted); with ``track``, that MIDI
    track's (on any of its channels), or — when it has none — the pedal of the tracks with
    no notes (a pedal track is the whole piece's; another track's is its own instrument's);
    with ``channel``, that channel's (any track's), or — when it has none — the pedal of the
    channels with no notes."""
    if track is not None and channel is not None:
        raise ConfigError("--track and --channel both choose the notes to play: give one of them")
    if channel is not None:
        integer(channel, "MIDI channel", 0, 15)
    midi = read_midi(path)
    path = midi.path
    if channel is not None:
        keyed = [(n, (channel, on, n.pitch), off) for n, on, off in _channel_notes(midi.mido, path, channel)]
        repairs = defaultdict(list)
        for (_, c, on, p), entries in midi.repairs.items():
            repairs[(c, on, p)] += entries
        changes = _channel_pedal(midi.mido, path, {channel})
        if not changes:
            unnoted = set(range(16)) - set(midi.scan.noted_channels) - {DRUMS}
            changes = _channel_pedal(midi.mido, path, unnoted)
    else:
        chosen = [k for k in _instruments(midi, track) if midi.pretty.instruments[k].notes]
        instruments = [midi.pretty.instruments[k] for k in chosen]
        hands = track_hands(
            [i.name for i in instruments], [float(np.mean([n.pitch for n in i.notes])) for i in instruments]
        )
        keys = [midi.scan.instruments[k] for k in chosen]  # (program, channel, track)
        tick = midi.pretty.time_to_tick
        keyed = [
            (
                Note(float(n.start), float(n.end), int(n.pitch), int(n.velocity), hand=hand),
                (key[2], key[1], int(tick(n.start)), int(n.pitch)),
                int(tick(n.end)),
            )
            for inst, hand, key in zip(instruments, hands, keys)
            for n in inst.notes
        ]
        repairs = midi.repairs
        changes = _track_pedal(midi, None if track is None else chosen)
    notes = [n for n, _, _ in keyed]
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
        pedal=pedal_intervals(changes, max(n.offset for n in notes)),
        repaired=tuple(_repaired(keyed, repairs)),
    )
