"""How pretty_midi pairs a MIDI file's note-ons with its note-offs, replayed on mido's tracks.

pretty_midi keeps a note only when a note-off ends it on a later tick: a note-off on its
note-on's own tick (a zero-length note, written after its note-on or just before it, as
music21 writes grace notes) and a note-on no note-off ends lose the note without a word, and
it keeps a controller only for a track and channel that has notes. :func:`scan`
finds what it would lose, the instruments it makes (in its order) and every sustain-pedal
change; :func:`repair` rewrites the file so that every note-on sounds: a zero-length note
lasts the shortest note (or until its key's next note-on, if sooner; struck again on its own
tick, it sounds with that note), a note-on never ended until its key's next note-on in its
track, or else to the end of the file (the shortest note at least).
"""

from __future__ import annotations

import io
from bisect import bisect_right
from collections import defaultdict
from dataclasses import dataclass
from typing import Callable

import mido

from pianohand.score.pedal import SUSTAIN_CC

ZERO_LENGTH, NEVER_ENDED = "zero length", "never ended"  # the kinds of note repaired
#: Where a repaired note ends: the shortest note, its key's next note-on, the end of the file,
#: or with the note struck again on its own tick.
SHORTEST, NEXT, END, WITH = "shortest", "next", "end", "with"


@dataclass(frozen=True)
class Lost:
    """Note-ons of one key that pretty_midi loses: all begun on ``ticks`` (a key struck again
    before it ends has several), in ``track`` and ``channel``; ``off``: the index in the
    track of the note-off after them on their own tick (zero length; None: never ended, or
    zero length with its note-off just before it)."""

    track: int
    channel: int
    pitch: int
    ticks: tuple[int, ...]
    kind: str
    off: int | None = None


@dataclass(frozen=True)
class Scan:
    """A file as pretty_midi reads it: its instruments' (program, channel, track) in its
    order, the notes it loses, every CC64 change (track, channel, tick, value), the tracks and
    channels that have notes, and the file's last tick."""

    instruments: tuple[tuple[int, int, int], ...]
    lost: tuple[Lost, ...]
    pedal: tuple[tuple[int, int, int, int], ...]
    noted_tracks: frozenset[int]
    noted_channels: frozenset[int]
    last_tick: int


def _is_off(msg) -> bool:
    return msg.type == "note_off" or (msg.type == "note_on" and msg.velocity == 0)


def scan(mf: mido.MidiFile) -> Scan:
    """What pretty_midi makes of ``mf`` (see :class:`Scan`), track by track as it reads them."""
    instruments: dict[tuple[int, int, int], None] = {}
    lost, pedal, tracks, channels, last = [], [], set(), set(), 0
    for i, track in enumerate(mf.tracks):
        tick, program, open_, stray = 0, [0] * 16, defaultdict(list), set()
        for k, msg in enumerate(track):
            tick += msg.time
            if msg.type == "program_change":
                program[msg.channel] = msg.program
            elif msg.type == "note_on" and msg.velocity > 0:
                open_[(msg.channel, msg.note)].append(tick)
                tracks.add(i)
                channels.add(msg.channel)
            elif _is_off(msg) and (msg.channel, msg.note) in open_:
                key = (msg.channel, msg.note)
                closed = [s for s in open_[key] if s != tick]
                kept = [s for s in open_[key] if s == tick]  # a note-on on the note-off's tick
                if closed:
                    instruments.setdefault((int(program[msg.channel]), msg.channel, i))
                if closed and kept:
                    open_[key] = kept
                else:
                    del open_[key]
                    if not closed:
                        lost.append(Lost(i, msg.channel, msg.note, tuple(kept), ZERO_LENGTH, k))
            elif _is_off(msg):  # ends nothing: a zero-length note's, written before its note-on?
                stray.add((msg.channel, msg.note, tick))
            elif msg.type == "control_change" and msg.control == SUSTAIN_CC:
                pedal.append((i, msg.channel, tick, msg.value))
        last = max(last, tick)
        for (c, p), starts in open_.items():
            # A note-off just before its note-on, on its tick, ends a zero-length note (music21
            # writes grace notes so); the note-ons of the key that no note-off followed never end.
            lost += [Lost(i, c, p, (s,), ZERO_LENGTH) for s in starts if (c, p, s) in stray]
            rest = tuple(s for s in starts if (c, p, s) not in stray)
            lost += [Lost(i, c, p, rest, NEVER_ENDED)] if rest else []
    return Scan(tuple(instruments), tuple(lost), tuple(pedal), frozenset(tracks), frozenset(channels), last)


def _events(mf: mido.MidiFile) -> dict[tuple[int, int, int], list[tuple[int, int, bool]]]:
    """Per (track, channel, pitch), its note events in order: (tick, index in the track, struck)."""
    out: dict[tuple[int, int, int], list[tuple[int, int, bool]]] = defaultdict(list)
    for i, track in enumerate(mf.tracks):
        tick = 0
        for k, msg in enumerate(track):
            tick += msg.time
            if msg.type in ("note_on", "note_off"):
                out[(i, msg.channel, msg.note)].append((tick, k, msg.type == "note_on" and msg.velocity > 0))
    return out


def _after(events: list[tuple[int, int, bool]], tick: int, off: int | None) -> list[tuple[int, bool]]:
    """The events (index, struck) of a key on ``tick`` after its note-off at index ``off``, up
    to its first note-on (none when the note-off came before the note-on: ``off`` None)."""
    if off is None:
        return []
    at, out = bisect_right(events, (tick, off, True)), []
    while at < len(events) and events[at][0] == tick and not (out and out[-1][1]):
        out.append(events[at][1:])
        at += 1
    return out


def _next_struck(events: list[tuple[int, int, bool]], tick: int) -> int | None:
    """The first tick after ``tick`` on which the key is struck (None: it is not)."""
    at = bisect_right(events, (tick, float("inf"), True))
    return next((t for t, _, struck in events[at:] if struck), None)


def _ends(mf: mido.MidiFile, found: Scan, shortest: Callable[[int], int]) -> tuple[dict, dict, dict]:
    """Per track, the note-offs (tick, channel, pitch) that end its lost notes and the indices
    of the note-offs to remove; per repaired note-on (track, channel, tick, pitch), for each
    note repaired there its kind, where it ends and the tick it ends on (None: with the note
    struck again on its tick, as that one ends)."""
    events = _events(mf)
    added: dict[int, list[tuple[int, int, int]]] = defaultdict(list)
    removed: dict[int, set[int]] = defaultdict(set)
    repairs: dict[tuple[int, int, int, int], list[tuple[str, str, int | None]]] = defaultdict(list)
    for lost in found.lost:
        mine = events[(lost.track, lost.channel, lost.pitch)]
        if lost.kind == ZERO_LENGTH:
            on = lost.ticks[0]
            after = _after(mine, on, lost.off)
            if after and after[-1][1]:  # struck again on its tick: it sounds with that note
                end, until = None, WITH
            else:
                nxt = _next_struck(mine, on)
                end, until = (nxt, NEXT) if nxt is not None and nxt < shortest(on) else (shortest(on), SHORTEST)
                added[lost.track].append((end, lost.channel, lost.pitch))
            if lost.off is not None:  # its note-off goes, and the tick's others after it: they ended nothing either
                removed[lost.track].update([lost.off] + [k for k, struck in after if not struck])
            repairs[(lost.track, lost.channel, on, lost.pitch)] += [(ZERO_LENGTH, until, end)] * len(lost.ticks)
            continue
        for on in sorted(set(lost.ticks)):
            nxt = _next_struck(mine, on)
            end, until = (nxt, NEXT) if nxt is not None else (max(found.last_tick, shortest(on)), END)
            added[lost.track].append((end, lost.channel, lost.pitch))
            repairs[(lost.track, lost.channel, on, lost.pitch)] += [(NEVER_ENDED, until, end)] * lost.ticks.count(on)
    return added, removed, dict(repairs)


def _at(msg, delta: int):
    """A copy of ``msg`` ``delta`` ticks after the message before it (a tick count needs no check)."""
    out = msg.copy()
    vars(out)["time"] = delta
    return out


def repair(mf: mido.MidiFile, found: Scan, shortest: Callable[[int], int]) -> tuple[mido.MidiFile, bytes, dict]:
    """``mf`` (scanned as ``found``) with every lost note ended (see the module doc;
    ``shortest(tick)``: the earliest tick a note begun on ``tick`` may end), and as the bytes
    of a MIDI file; per repaired note-on (track, channel, tick, pitch), the notes repaired
    there (kind, where it ends: SHORTEST, NEXT, END or WITH, and its end tick). A note-off
    added on a tick comes before the tick's own events."""
    added, removed, repairs = _ends(mf, found, shortest)
    out = mido.MidiFile(type=mf.type, ticks_per_beat=mf.ticks_per_beat, charset=mf.charset)
    for i, track in enumerate(mf.tracks):
        if not added[i] and not removed[i]:
            out.tracks.append(track)
            continue
        events, tick = [], 0
        for k, msg in enumerate(track):
            tick += msg.time
            if k not in removed[i]:
                events.append((tick, 1, k, msg))
        for j, (tick, channel, pitch) in enumerate(added[i]):
            events.append((tick, 0, j, mido.Message("note_off", channel=channel, note=pitch, velocity=0)))
        events.sort(key=lambda e: e[:3])
        rebuilt, last = mido.MidiTrack(), 0
        for tick, _, _, msg in events:
            rebuilt.append(_at(msg, tick - last))
            last = tick
        out.tracks.append(rebuilt)
    buf = io.BytesIO()
    out.save(file=buf)
    return out, buf.getvalue(), repairs
