"""Triads in every key: the 12 major and 12 minor root-position triads on C4..B4 and their
two inversions, each chord 1.5 s (at 80 BPM, held 1.2 s), played on a C3-F6 keyboard with
rehearsal, as `pianohand play` would. Prints note F1 per family and overall, velocity
error, how many chords the hand pressed, and every chord that did not sound cleanly.

Usage: python scripts/play_chords.py [--velocity 60] [--no-rehearse]
"""

from __future__ import annotations

import argparse
import time

from pianohand.evaluation import evaluate
from pianohand.keyboard.notes import note_name
from pianohand.plan import Planner
from pianohand.scene import build_scene
from pianohand.score import Note, Score
from pianohand.sim import simulate


def triads() -> dict[str, list[tuple[int, ...]]]:
    out: dict[str, list[tuple[int, ...]]] = {}
    for quality, third in (("major", 4), ("minor", 3)):
        for inversion in range(3):
            chords = []
            for root in range(60, 72):
                notes = [root, root + third, root + 7]
                for _ in range(inversion):
                    notes = notes[1:] + [notes[0] + 12]
                chords.append(tuple(notes))
            out[f"{quality} {('root position', 'first inversion', 'second inversion')[inversion]}"] = chords
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--velocity", type=int, default=60)
    ap.add_argument("--no-rehearse", action="store_true")
    args = ap.parse_args()
    planner = Planner(build_scene(keyboard="48-89"), rehearse=not args.no_rehearse)
    total_ok = total = hand = 0
    wall = 0.0
    for family, chords in triads().items():
        notes = tuple(Note(1.5 * k, 1.5 * k + 1.2, p, args.velocity) for k, c in enumerate(chords) for p in c)
        t0 = time.perf_counter()
        plan = planner.plan(Score(notes, name=family, tempi=(80.0,)))
        rec = simulate(plan, planner.scene)
        wall += time.perf_counter() - t0
        report = evaluate(plan, rec)
        played = rec.notes_played()
        by_hand = sum(a.kind == "hand press" for a in plan.adjustments)
        hand += by_hand
        missed = []
        for k, c in enumerate(chords):
            onset = next((pn.onset for pn in plan.notes if abs(pn.note.onset - 1.5 * k) < 1e-6), None)
            if onset is None:
                why = next((s.reason for s in plan.skipped if abs(s.note.onset - 1.5 * k) < 1e-6), "?")
                missed.append("-".join(note_name(p) for p in c) + f" (skipped: {why})")
                continue
            got = {p for t, _, p, _ in played if abs(t - onset) < 0.05}
            if got != set(c):
                missed.append(
                    "-".join(note_name(p) for p in c)
                    + f" (played {'-'.join(note_name(p) for p in sorted(got)) or 'nothing'})"
                )
        ok = len(chords) - len(missed)
        total_ok += ok
        total += len(chords)
        f1 = report.note_f1_50ms
        print(
            f"{family:24} F1 {f1.f1:.3f} (precision {f1.precision:.3f}, recall {f1.recall:.3f})  chords as written {ok}/{len(chords)}  by hand {by_hand}  "
            f"velocity MAE {report.velocity_mae:.2f}  tempo {plan.played_tempo:.1f}/80 BPM"
        )
        for m in missed:
            print(f"  {m}")
    print(
        f"all: {total_ok}/{total} chords played as written, {hand} pressed by the hand; "
        f"planning and simulation {wall:.1f} s"
    )


if __name__ == "__main__":
    main()
