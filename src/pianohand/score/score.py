"""Scores: the notes to play, read from MIDI (pretty_midi) or from thesis-style PressGoals.

A :class:`Score` holds notes in seconds (onset, offset, pitch, velocity, optional finger),
the tempo map, and the notes that were dropped on loading together with the reason —
nothing is ever dropped silently.
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Sequence

import mido
import numpy as np
import pretty_midi

from pianohand.errors import ConfigError
from pianohand.hand.fingers import parse_finger
from pianohand.keyboard.notes import note_name, parse_note

#: The kinds of reason a note is skipped for.
SKIP_KINDS = ("outside the keyboard", "more notes than fingers", "span too wide", "duplicate", "unreachable", "other")

#: Notes whose onsets lie closer than this are one chord (s).
CHORD_TOLERANCE = 0.03


@dataclass(frozen=True)
class Note:
    """One note: ``onset`` and ``offset`` in seconds, MIDI ``pitch`` and ``velocity``;
    ``finger`` (1-5) when the score gives one."""

    onset: float
    offset: float
    pitch: int
    velocity: int
    finger: int | None = None
    angled: bool = False  # press with the finger angled (thesis Fig. 3.18) instead of extended

    @property
    def duration(self) -> float:
        return self.offset - self.onset


@dataclass(frozen=True)
class Skip:
    """A note that will not be played, why (for a person), and the kind of reason (for
    counting: one of SKIP_KINDS)."""

    note: Note
    reason: str
    kind: str = "other"


@dataclass(frozen=True)
class Score:
    """Notes sorted by (onset, pitch), with the tempo map and what loading skipped."""

    notes: tuple[Note, ...]
    name: str = "score"
    tempo_times: tuple[float, ...] = (0.0,)
    tempi: tuple[float, ...] = (120.0,)  # BPM from each of ``tempo_times``
    skipped: tuple[Skip, ...] = ()
    source: str = ""
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        notes = tuple(sorted(self.notes, key=lambda n: (n.onset, n.pitch)))
        object.__setattr__(self, "notes", notes)

    @property
    def tempo(self) -> float:
        """The written tempo at the start (BPM)."""
        return float(self.tempi[0])

    @property
    def duration(self) -> float:
        return max((n.offset for n in self.notes), default=0.0)

    def __len__(self) -> int:
        return len(self.notes)

    def chords(self, tolerance: float = CHORD_TOLERANCE) -> list[tuple[Note, ...]]:
        """Notes grouped by onset: a new group starts when an onset is more than
        ``tolerance`` after the group's first onset. Within a group, by pitch."""
        groups: list[list[Note]] = []
        for n in self.notes:
            if groups and n.onset - groups[-1][0].onset <= tolerance:
                groups[-1].append(n)
            else:
                groups.append([n])
        return [tuple(sorted(g, key=lambda n: n.pitch)) for g in groups]

    def with_notes(self, notes: Sequence[Note], skipped: Sequence[Skip] = ()) -> "Score":
        return replace(self, notes=tuple(notes), skipped=self.skipped + tuple(skipped))

    def transposed(self, semitones: int) -> "Score":
        return self.with_notes([replace(n, pitch=n.pitch + semitones) for n in self.notes])


def _read_midi(path: Path) -> pretty_midi.PrettyMIDI:
    if not path.is_file():
        raise ConfigError(f"{path} does not exist: give a MIDI file (.mid)")
    raw = path.read_bytes()
    if not raw:
        raise ConfigError(f"{path} is empty: give a MIDI file (.mid)")
    if raw[:4] != b"MThd":
        raise ConfigError(f"{path} is not a MIDI file (no MThd header): give a standard MIDI file (.mid)")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # pretty_midi warns about odd meta events
            return pretty_midi.PrettyMIDI(str(path))
    except Exception as exc:  # mido raises EOFError, OSError, KeyError, ValueError... on damage
        detail = str(exc).splitlines()[0][:100] if str(exc) else type(exc).__name__
        raise ConfigError(f"{path} is a damaged or truncated MIDI file ({detail}): re-export it") from None


def _channel_notes(path: Path, channel: int) -> list[Note]:
    """Notes of one MIDI channel (pretty_midi does not keep channels; mido does), in
    seconds through the file's tempo map. Channel 9 (drums in General MIDI) is allowed
    here: asking for it by number is deliberate."""
    open_: dict[int, tuple[float, int]] = {}
    notes, t = [], 0.0
    for msg in mido.MidiFile(str(path)):
        t += msg.time
        if getattr(msg, "channel", None) != channel or msg.type not in ("note_on", "note_off"):
            continue
        if msg.type == "note_on" and msg.velocity > 0:
            open_[msg.note] = (t, msg.velocity)
        elif msg.note in open_:
            on, vel = open_.pop(msg.note)
            notes.append(Note(on, t, msg.note, vel))
    return notes


def load_midi(path: str | Path, track: "int | str | None" = None, channel: int | None = None) -> Score:
    """Notes of a MIDI file, drums ignored. ``track`` picks an instrument by index or name
    (default: all non-drum instruments), ``channel`` a MIDI channel (0-15)."""
    path = Path(path)
    pm = _read_midi(path)
    instruments = [i for i in pm.instruments if not i.is_drum]
    if track is not None:
        names = [i.name for i in instruments]
        if isinstance(track, int) or (isinstance(track, str) and track.isdigit()):
            k = int(track)
            if not 0 <= k < len(instruments):
                raise ConfigError(
                    f"{path} has {len(instruments)} non-drum track(s); track {k} does not exist "
                    f"(choose 0..{len(instruments) - 1})"
                )
            instruments = [instruments[k]]
        else:
            if track not in names:
                raise ConfigError(
                    f"{path} has no track named {track!r} (it has {', '.join(map(repr, names)) or 'none'})"
                )
            instruments = [i for i in instruments if i.name == track]
    if channel is not None and not 0 <= channel <= 15:
        raise ConfigError(f"MIDI channel must be 0..15, got {channel}")
    if channel is not None:
        notes = _channel_notes(path, channel)
    else:
        notes = [
            Note(float(n.start), float(n.end), int(n.pitch), int(n.velocity))
            for inst in instruments
            for n in inst.notes
        ]
    if not notes:
        raise ConfigError(
            f"{path} has no notes to play{' in that track' if track is not None else ''} (drum tracks are ignored)"
        )
    times, tempi = pm.get_tempo_changes()
    if len(tempi) == 0:
        times, tempi = np.zeros(1), np.array([120.0])
    notes = [n for n in notes if n.offset > n.onset]
    return Score(
        tuple(notes),
        name=path.stem,
        tempo_times=tuple(float(t) for t in times),
        tempi=tuple(float(t) for t in tempi),
        source=str(path),
    )


def fit_to_range(score: Score, low: int, high: int, fit: bool = False) -> Score:
    """Skip (with a reason) notes outside ``low..high``; with ``fit``, first shift the whole
    score by the octaves that put the most notes inside."""
    if fit and score.notes:
        pitches = np.array([n.pitch for n in score.notes])
        best = max(
            range(-6, 7), key=lambda k: (int(np.sum((pitches + 12 * k >= low) & (pitches + 12 * k <= high))), -abs(k))
        )
        if best:
            score = score.transposed(12 * best)
    keep, skip = [], []
    for n in score.notes:
        if low <= n.pitch <= high:
            keep.append(n)
        else:
            name = note_name(n.pitch) if 0 <= n.pitch <= 127 else str(n.pitch)
            skip.append(
                Skip(n, f"{name} is outside the keyboard ({note_name(low)}-{note_name(high)})", "outside the keyboard")
            )
    return score.with_notes(keep, skip)


def read_fingering(path: str | Path, score: Score) -> Score:
    """Fingers from a PIG-style text file (``id onset offset pitch onvel offvel channel
    finger`` per line; fingers 1-5, negative for the left hand, ``1_2`` finger changes take
    the first), matched to the score's notes by pitch and onset (within 20 ms)."""
    path = Path(path)
    entries = []
    for k, line in enumerate(path.read_text(errors="replace").splitlines(), start=1):
        parts = line.split()
        if not parts or parts[0].startswith("//") or parts[0].startswith("#"):
            continue
        if len(parts) < 8:
            raise ConfigError(
                f"{path}:{k}: a fingering line needs 8 fields (id onset offset pitch onvel offvel "
                f"channel finger), got {len(parts)}"
            )
        try:
            onset, pitch = float(parts[1]), parse_note(parts[3])
            finger = abs(int(parts[7].split("_")[0]))
        except (ValueError, ConfigError) as exc:
            raise ConfigError(f"{path}:{k}: cannot read this fingering line ({exc})") from None
        if not 1 <= finger <= 5:
            raise ConfigError(f"{path}:{k}: finger must be 1-5, got {parts[7]}")
        entries.append((onset, pitch, finger))
    out = []
    for n in score.notes:
        match = [e for e in entries if e[1] == n.pitch and abs(e[0] - n.onset) <= 0.02]
        out.append(replace(n, finger=match[0][2]) if match else n)
    return replace(score, notes=tuple(out), info={**score.info, "fingering": str(path)})


# ---------------------------------------------------------------------- PressGoals
@dataclass(frozen=True)
class PressGoal:
    """One segment of a performance in the thesis' format (§3.9): keys pressed together
    with their fingers and target velocities, how long each is held (``press_time``, s),
    which fingers are angled, and the note value (``note_divisor``: 4 = quarter)."""

    target_keys: tuple[int, ...]
    fingers: tuple[int, ...]
    target_velocities: tuple[int, ...]
    press_time: tuple[float, ...]
    angled_fingers: tuple[int, ...] = ()
    note_divisor: float = 4.0

    def __post_init__(self) -> None:
        n = len(self.target_keys)
        if n == 0:
            raise ConfigError("a PressGoal needs at least one target key")
        for name in ("fingers", "target_velocities", "press_time"):
            if len(getattr(self, name)) != n:
                raise ConfigError(
                    f"a PressGoal's {name} must list one value per target key ({n}), got {len(getattr(self, name))}"
                )
        if not (self.note_divisor > 0 and math.isfinite(self.note_divisor)):
            raise ConfigError(f"note_divisor must be positive, got {self.note_divisor}")
        if any(not 1 <= v <= 127 for v in self.target_velocities):
            raise ConfigError(f"target velocities must be 1..127, got {list(self.target_velocities)}")
        if any(not (t > 0 and math.isfinite(t)) for t in self.press_time):
            raise ConfigError(f"press_time must be positive seconds, got {list(self.press_time)}")


def _finger_number(value) -> int:
    return parse_finger(value).number


def load_press_goals(path: str | Path, tempo: float = 120.0) -> tuple[list[PressGoal], Score]:
    """Read a JSON list of PressGoals (fields as in the thesis; keys as names or numbers,
    fingers as 1-5 or th..lf) and the score they describe at ``tempo`` BPM: goals follow
    each other, each lasting its note value (a whole note is four beats)."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path} does not exist")
    try:
        raw = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path} is not valid JSON ({exc}): give a list of PressGoals") from None
    if isinstance(raw, dict):
        raw = raw.get("press_goals", raw.get("goals"))
    if not isinstance(raw, list) or not raw:
        raise ConfigError(f"{path} must hold a non-empty JSON list of PressGoals")
    goals = []
    for k, g in enumerate(raw):
        if not isinstance(g, dict):
            raise ConfigError(f"{path}: goal {k} is not an object")
        try:
            keys = tuple(parse_note(x) for x in g["target_keys"])
            goals.append(
                PressGoal(
                    keys,
                    tuple(_finger_number(f) for f in g["fingers"]),
                    tuple(int(v) for v in g.get("target_velocities", [64] * len(keys))),
                    tuple(float(t) for t in g["press_time"]),
                    tuple(_finger_number(f) for f in g.get("angled_fingers", [])),
                    float(g.get("note_divisor", 4)),
                )
            )
        except KeyError as exc:
            raise ConfigError(f"{path}: goal {k} lacks the field {exc.args[0]!r}") from None
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"{path}: goal {k}: {str(exc).splitlines()[0]}") from None
    if tempo <= 0:
        raise ConfigError(f"tempo must be positive BPM, got {tempo}")
    whole = 4 * 60.0 / tempo
    notes, t = [], 0.0
    for g in goals:
        for key, finger, vel, held in zip(g.target_keys, g.fingers, g.target_velocities, g.press_time):
            notes.append(Note(t, t + held, key, vel, finger, finger in g.angled_fingers))
        t += whole / g.note_divisor
    return goals, Score(tuple(notes), name=path.stem, tempi=(float(tempo),), source=str(path))


def load_score(
    path: str | Path,
    track: "int | str | None" = None,
    channel: int | None = None,
    transpose: int = 0,
    fingering: "str | Path | None" = None,
    tempo: float = 120.0,
) -> Score:
    """A score from a MIDI file or a JSON list of PressGoals (``.json``, played at
    ``tempo`` BPM), transposed by ``transpose`` semitones. Fingers come from
    ``fingering`` or, when it exists, a PIG-style file beside the MIDI (``song.txt`` or
    ``song_fingering.txt``)."""
    path = Path(path)
    if path.suffix.lower() == ".json":
        _, score = load_press_goals(path, tempo)
    else:
        score = load_midi(path, track=track, channel=channel)
        if fingering is None:
            for cand in (path.with_suffix(".txt"), path.with_name(path.stem + "_fingering.txt")):
                if cand.is_file():
                    fingering = cand
                    break
        if fingering is not None:
            score = read_fingering(fingering, score)
    if transpose:
        score = score.transposed(int(transpose))
    return score
