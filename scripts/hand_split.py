"""How well the computed hand split agrees with the tracks of two-hand pieces.

Each MIDI file of the folders given (default: ../shared/repertoire/two-hand beside the
project) is read with its tracks' hands (`pianohand.score.hands.track_hands`), merged into
one track (every hand forgotten), split again by `pianohand.score.hands.split`, and
compared note by note with its tracks; beside it, the split at middle C (notes from C4 up
to the right hand). Printed per piece and pooled over the notes.

Usage: python scripts/hand_split.py [FOLDER ...]
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

from pianohand.errors import PianohandError
from pianohand.score import load_score
from pianohand.score.hands import MIDDLE, agreement, split

DEFAULT = Path(__file__).resolve().parents[2] / "shared" / "repertoire" / "two-hand"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="*", type=Path, default=[DEFAULT])
    args = ap.parse_args()
    files = sorted(f for d in args.folders for f in (d.rglob("*.mid") if d.is_dir() else [d]))
    if not files:
        ap.error(f"no MIDI files in {', '.join(map(str, args.folders))}")
    print("| piece | notes | split agrees | middle C agrees |\n|---|---|---|---|")
    pooled, middle, total = 0.0, 0.0, 0
    for path in files:
        try:
            score = load_score(path)
        except PianohandError as exc:
            print(f"| {path.stem} | | error: {exc} | |")
            continue
        if any(n.hand is None for n in score.notes):
            print(f"| {path.stem} | {len(score.notes)} | no track says which hand | |")
            continue
        merged = replace(score, notes=tuple(replace(n, hand=None) for n in score.notes))
        a = agreement(split(merged), score)
        c = agreement(
            replace(
                score, notes=tuple(replace(n, hand="right" if n.pitch >= MIDDLE else "left") for n in merged.notes)
            ),
            score,
        )
        n = len(score.notes)
        pooled, middle, total = pooled + a * n, middle + c * n, total + n
        print(f"| {path.stem} | {n} | {a:.3f} | {c:.3f} |")
    if total:
        print(f"| pooled | {total} | {pooled / total:.3f} | {middle / total:.3f} |")


if __name__ == "__main__":
    main()
