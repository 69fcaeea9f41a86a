"""PressGoals: the thesis' JSON format (§3.9) of a performance, read and checked."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

from pianohand.bounds import MAX_NOTES, MAX_SECONDS, length_text
from pianohand.errors import ConfigError
from pianohand.fileio import read_text
from pianohand.hand.fingers import parse_finger
from pianohand.keyboard.notes import note_name, parse_note
from pianohand.score.score import Note, Score
from pianohand.values import number

FIX = "give a JSON list of PressGoals"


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
        for f in set(self.fingers):
            keys = [note_name(k) for k, g in zip(self.target_keys, self.fingers) if g == f]
            if len(keys) > 1:
                raise ConfigError(f"finger {f} is given {' and '.join(keys)}: give each key its own finger")
        if not (self.note_divisor > 0 and math.isfinite(self.note_divisor)):
            raise ConfigError(f"note_divisor must be positive, got {self.note_divisor}")
        if any(isinstance(v, bool) or not 1 <= v <= 127 for v in self.target_velocities):
            raise ConfigError(f"target velocities must be 1..127, got {list(self.target_velocities)}")
        if any(not (0 < t <= MAX_SECONDS) for t in self.press_time):
            raise ConfigError(
                f"press_time must be seconds in (0, {MAX_SECONDS:g}] ({length_text(MAX_SECONDS)}), got {list(self.press_time)}"
            )


def _velocity(value) -> int:
    """A MIDI velocity 1..127: a whole number (64 or 64.0), not a bool or a string."""
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if not ok or value != int(value) or not 1 <= value <= 127:
        text = repr(value) if len(repr(value)) <= 24 else repr(value)[:21] + "..."
        raise ConfigError(f"target velocities must be whole numbers 1..127, got {text}")
    return int(value)


def _refuse_constant(name: str):
    raise ConfigError(f"it holds {name}, which is not a number: give finite numbers")


def _parse(path: Path) -> list:
    text = read_text(path, "PressGoal file", FIX)
    try:
        data = json.loads(text, parse_constant=_refuse_constant)
    except json.JSONDecodeError as exc:
        raise ConfigError(f"{path} is not valid JSON ({exc}): {FIX}") from None
    except RecursionError:
        raise ConfigError(f"{path} nests its JSON too deeply to be PressGoals: {FIX}") from None
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None
    if isinstance(data, dict):
        data = data.get("press_goals", data.get("goals"))
    if not isinstance(data, list) or not data:
        raise ConfigError(f"{path} must hold a non-empty JSON list of PressGoals")
    if len(data) > MAX_NOTES:
        raise ConfigError(f"{path} has {len(data):,} goals: pianohand plays at most {MAX_NOTES:,} notes")
    return data


def _goal(g: dict) -> PressGoal:
    keys = tuple(parse_note(x) for x in _list(g["target_keys"], "target_keys"))
    return PressGoal(
        keys,
        tuple(parse_finger(f).number for f in _list(g["fingers"], "fingers")),
        tuple(_velocity(v) for v in _list(g.get("target_velocities", [64] * len(keys)), "target_velocities")),
        tuple(number(t, "press_time") for t in _list(g["press_time"], "press_time")),
        tuple(parse_finger(f).number for f in _list(g.get("angled_fingers", []), "angled_fingers")),
        number(g.get("note_divisor", 4), "note_divisor"),
    )


def _list(value, name: str) -> list:
    if not isinstance(value, list):
        raise ConfigError(f"{name} must be a list, got {type(value).__name__}")
    return value


def load_press_goals(path: str | Path, tempo: float = 120.0) -> tuple[list[PressGoal], Score]:
    """Read a JSON list of PressGoals (fields as in the thesis; keys as names or numbers,
    fingers as 1-5 or th..lf) and the score they describe at ``tempo`` BPM: goals follow
    each other, each lasting its note value (a whole note is four beats)."""
    path = Path(path)
    if not (tempo > 0 and math.isfinite(tempo)):
        raise ConfigError(f"tempo must be positive BPM, got {tempo}")
    goals = []
    for k, g in enumerate(_parse(path)):
        if not isinstance(g, dict):
            raise ConfigError(f"{path}: goal {k} is not an object")
        try:
            goals.append(_goal(g))
        except KeyError as exc:
            raise ConfigError(f"{path}: goal {k} lacks the field {exc.args[0]!r}") from None
        except ConfigError as exc:
            raise ConfigError(f"{path}: goal {k}: {exc}") from None
    whole = 4 * 60.0 / tempo
    notes, t = [], 0.0
    for g in goals:
        for key, finger, vel, held in zip(g.target_keys, g.fingers, g.target_velocities, g.press_time):
            notes.append(Note(t, t + held, key, vel, finger, finger in g.angled_fingers))
        t += whole / g.note_divisor
        if t > MAX_SECONDS:
            raise ConfigError(
                f"{path} lasts more than {length_text(MAX_SECONDS)} at {tempo:g} BPM (note_divisor too small?): "
                f"pianohand plays pieces of at most {length_text(MAX_SECONDS)}"
            )
    end = max(n.offset for n in notes)
    if end > MAX_SECONDS:
        raise ConfigError(
            f"{path} holds a note until {length_text(end)}: pianohand plays pieces of at most {length_text(MAX_SECONDS)}"
        )
    return goals, Score(tuple(notes), name=path.stem, tempi=(float(tempo),), source=str(path))
