"""Reachability analysis like thesis §3.8.4: how far apart two fingers can hover at once,
which chords the hand can hold, and whether a finger can cross over the thumb."""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from pianohand.fileio import atomic_open
from pianohand.hand.fingers import FINGERS
from pianohand.ik.solver import HandIK
from pianohand.keyboard.notes import is_black, note_name, parse_note

#: Chords of 3-5 fingers (piano fingers → notes) checked by :func:`reach_table`.
CHORDS: tuple[tuple[str, dict[int, str]], ...] = (
    ("C major 1-3-5", {1: "C4", 3: "E4", 5: "G4"}),
    ("C major 1-2-3-5", {1: "C4", 2: "E4", 3: "G4", 5: "C5"}),
    ("C major 1-2-4-5", {1: "C4", 2: "E4", 4: "G4", 5: "C5"}),
    ("C7 1-2-3-5", {1: "C4", 2: "E4", 3: "G4", 5: "A#4"}),
    ("F# major 1-3-5 (black)", {1: "F#4", 3: "A#4", 5: "C#5"}),
    ("F# major 2-3-4 (black)", {2: "F#4", 3: "A#4", 4: "C#5"}),
    ("five-finger C-G 1-2-3-4-5", {1: "C4", 2: "D4", 3: "E4", 4: "F4", 5: "G4"}),
    ("octave + fifth 1-2-5", {1: "C4", 2: "G4", 5: "C5"}),
)


@dataclass(frozen=True)
class PairReach:
    low: int  # piano finger on the lower key
    high: int  # piano finger on the higher key
    base: int  # MIDI note of the lower finger
    widest_white: int  # widest interval (semitones) to a white key both hover over at once
    widest_black: int  # the same to a black key
    reached: tuple[int, ...]  # every interval that worked
    comfortable: tuple[int, ...] = ()  # intervals with both phalanges within the heading tolerance

    @property
    def widest_comfortable(self) -> int:
        """Widest interval (white or black) where both fingers point along their keys."""
        return max(self.comfortable, default=0)


@dataclass(frozen=True)
class ReachTable:
    pairs: tuple[PairReach, ...]
    crossings: dict  # finger → widest interval it reaches below the thumb (0: none)
    chords: dict  # chord name → (success, reason)


def pair_reach(ik: HandIK, low: int, high: int, base: int = 60, max_interval: int = 24) -> PairReach:
    """Widest intervals fingers ``low`` (on ``base``) and ``high`` (above it) hover over at once."""
    reached, comfortable = [], []
    for k in range(1, max_interval + 1):
        note = base + k
        if note > ik.scene.keyboard.highest:
            break
        r = ik.solve({low: base, high: note})
        if r.success:
            reached.append(k)
            if all(f.heading <= ik.spec.heading_tolerance for f in r.fingers):
                comfortable.append(k)
    white = max((k for k in reached if not is_black(base + k)), default=0)
    black = max((k for k in reached if is_black(base + k)), default=0)
    return PairReach(low, high, base, white, black, tuple(reached), tuple(comfortable))


def crossing_reach(ik: HandIK, finger: int, base: int = 64, max_interval: int = 12) -> int:
    """Widest interval (semitones) ``finger`` hovers *below* the thumb on ``base`` — a
    finger-over-thumb crossing for a right hand; 0 when no crossing works."""
    widest = 0
    for k in range(1, max_interval + 1):
        if ik.solve({1: base, finger: base - k}).success:
            widest = k
    return widest


def reach_table(ik: HandIK, base: int = 60, max_interval: int = 24) -> ReachTable:
    pairs = tuple(
        pair_reach(ik, a.number, b.number, base, max_interval) for i, a in enumerate(FINGERS) for b in FINGERS[i + 1 :]
    )
    crossings = {
        f.number: crossing_reach(ik, f.number, base + 4, min(max_interval, 12)) for f in FINGERS if not f.is_thumb
    }
    chords = {}
    for name, spec in CHORDS:
        r = ik.solve({f: parse_note(n) for f, n in spec.items()})
        chords[name] = (r.success, r.reason)
    return ReachTable(pairs, crossings, chords)


def write_csv(table: ReachTable, path: str | Path) -> None:
    """Rows: kind, fingers, base note, widest white/black interval or success, detail."""
    with atomic_open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                "kind",
                "fingers",
                "base",
                "widest_white_semitones",
                "widest_black_semitones",
                "widest_comfortable_semitones",
                "success",
                "detail",
            ]
        )
        for p in table.pairs:
            w.writerow(
                [
                    "pair",
                    f"{p.low}-{p.high}",
                    note_name(p.base),
                    p.widest_white,
                    p.widest_black,
                    p.widest_comfortable,
                    "",
                    "reached: " + " ".join(map(str, p.reached)),
                ]
            )
        for f, k in table.crossings.items():
            w.writerow(["crossing", f"{f} over 1", "", k, "", "", k > 0, "semitones below the thumb"])
        for name, (ok, reason) in table.chords.items():
            w.writerow(["chord", name, "", "", "", "", ok, reason])


def draw_heatmap(ax, grid: np.ndarray):
    """A 5 x 5 finger-pair grid (semitones; NaN: none) on ``ax``, each cell labelled, the
    fingers named along both axes; the image, for a colorbar."""
    im = ax.imshow(grid, cmap="viridis")
    for i in range(5):
        for j in range(5):
            if not np.isnan(grid[i, j]):
                ax.text(j, i, f"{int(grid[i, j])}", ha="center", va="center", color="w")
    ax.set_xticks(range(5), [f"{f.number} {f.code}" for f in FINGERS])
    ax.set_yticks(range(5), [f"{f.number} {f.code}" for f in FINGERS])
    return im


def write_heatmap(table: ReachTable, path: str | Path) -> None:
    """A 5 x 5 heatmap of the widest interval per finger pair: to a white key above the
    diagonal, to a black key below it."""
    grid = np.full((5, 5), np.nan)
    for p in table.pairs:
        grid[p.low - 1, p.high - 1] = p.widest_white
        grid[p.high - 1, p.low - 1] = p.widest_black
    fig = Figure(figsize=(5.6, 4.8))
    ax = fig.subplots()
    im = draw_heatmap(ax, grid)
    base = note_name(table.pairs[0].base) if table.pairs else "?"
    ax.set_title(
        f"widest interval (semitones) from {base}:\nupper triangle to a white key, lower to a black key", fontsize=9
    )
    fig.colorbar(im, ax=ax)
    fig.tight_layout()
    with atomic_open(path, "wb") as fh:
        fig.savefig(fh, format="png", dpi=110)
