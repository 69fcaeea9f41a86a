"""The play issue's measurements on the bundled songs (run scripts/make_songs.py first),
each on the keys `pianohand play` simulates for it (`keyboard_for`):

* Alle meine Entchen at its written tempo (F1, onset and velocity errors) and the
  highest tempo at which F1 stays 1.0 (from --tempo max down in 5 BPM steps);
* the C-major scale, the chord study, the root-position triads and the legato/staccato
  study at their tempi (chords rehearsed when off their press poses), with
  the legato overlaps and the staccato releases measured against the score;
* the D4-E4 trill with fingers 2 and 3: the shortest inter-onset interval at which F1
  stays >= 0.95 (planned strictly, so the interval is the one asked for);
* a C-major scale over two octaves (C4-C6 and back) in sixteenths at 120 BPM, fingered by
  the planner: as written, slowed only where the hand needs it, and the highest uniform
  tempo at which F1 stays 1.0, with the fingering it chose (how often the thumb passes
  under or a finger crosses over it).

Usage: python scripts/play_studies.py
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from pianohand.evaluation import evaluate
from pianohand.performance import keyboard_for
from pianohand.plan import Planner, TempoError
from pianohand.scene import build_scene
from pianohand.score import Note, Score, load_score
from pianohand.sim import simulate

SONGS = Path(__file__).resolve().parents[1] / "assets" / "songs"
WHITE = (0, 2, 4, 5, 7, 9, 11)


def two_octave_scale(bpm: float = 120.0) -> Score:
    """C4-C6 and back in sixteenth notes, each held 90 % of its length, velocity 64."""
    up = [60 + 12 * (i // 7) + WHITE[i % 7] for i in range(15)]
    step = 60.0 / bpm / 4
    notes = [Note(i * step, (i + 0.9) * step, p, 64) for i, p in enumerate(up + up[-2::-1])]
    return Score(tuple(notes), name="two-octave C-major scale", tempi=(bpm,))


def crossings(plan) -> tuple[int, int, int]:
    """Between consecutive notes: (the thumb passing under finger 3 or 4 going up, finger 3
    or 4 crossing over the thumb going down, the little finger's neighbour jumps: 5 to the
    thumb going up or the thumb to 5 going down, where the hand shifts by a whole position)."""
    under = over = shifts = 0
    for a, b in zip(plan.notes, plan.notes[1:]):
        up, f, g = b.note.pitch > a.note.pitch, a.note.finger, b.note.finger
        under += up and f in (3, 4) and g == 1
        over += not up and f == 1 and g in (3, 4)
        shifts += (up and f == 5 and g == 1) or (not up and f == 1 and g == 5)
    return under, over, shifts


def highest(planner, score, start: float) -> tuple[float, object, object, object]:
    """The highest uniform tempo, from ``start`` down in 5 BPM steps, at which F1 is 1.0."""
    bpm = start
    while bpm > 20:
        plan, rec, r = run(planner, score, tempo=bpm, uniform=True)
        if r.note_f1_50ms.f1 == 1.0:
            break
        bpm -= 5.0
    return bpm, plan, rec, r


def run(planner, score, **kw):
    plan = planner.plan(score, **kw)
    rec = simulate(plan, planner.scene)
    return plan, rec, evaluate(plan, rec)


def line(name, plan, r):
    o = r.onset_error_ms
    print(
        f"{name:34} F1 {r.note_f1_50ms.f1:.3f} (10 ms: {r.note_f1_10ms.f1:.3f})  onset err median {o['median']:.1f} "
        f"p95 {o['p95']:.1f} max {o['max']:.1f} ms  velocity MAE {r.velocity_mae:.2f}  "
        f"tempo {plan.played_tempo:.1f}/{plan.written_tempo:.0f} BPM  skipped {len(plan.skipped)}"
    )


def main() -> None:
    planners: dict[str, Planner] = {}

    def planner_for(score):
        """A planner on the keys `pianohand play` simulates for ``score``."""
        keys = keyboard_for(score)
        if keys not in planners:
            planners[keys] = Planner(build_scene(keyboard=keys))
        return planners[keys]

    ame = load_score(SONGS / "alle_meine_entchen.mid")
    planner = planner_for(ame)
    plan, rec, r = run(planner, ame)
    line("Alle meine Entchen (score tempo)", plan, r)
    fastest = planner.plan(ame, tempo="max")
    bpm, plan, rec, r = highest(planner, ame, fastest.played_tempo)
    line(f"Alle meine Entchen at {bpm:.1f} BPM", plan, r)
    print(
        f"  highest tempo with F1 = 1.0: {bpm:.1f} BPM (the hand's fastest plan: {fastest.played_tempo:.1f} BPM; "
        "thesis ~85 BPM)"
    )

    for name in ("c_major_scale", "chord_study", "triads", "legato_staccato"):
        score = load_score(SONGS / f"{name}.mid")
        plan, rec, r = run(planner_for(score), score)
        line(name, plan, r)
        if plan.untrained_chords:
            print(f"  {plan.untrained_chords} chords off their press poses, rehearsed: {plan.rehearsed}")
            for a in plan.adjustments:
                if "rehearsed" in a.message:
                    print(f"  {a}")
        if name == "legato_staccato":
            played = rec.notes_played()
            matched = {ri: ei for ri, ei, _, _ in r.matches}
            ref = plan.notes
            for k in range(3):  # the legato half: each note should reach the next one's onset
                a, b = matched.get(k), matched.get(k + 1)
                if a is not None and b is not None:
                    print(
                        f"  legato {k}->{k + 1}: overlap {(played[a][1] - played[b][0]) * 1e3:+.1f} ms "
                        f"(written {(ref[k].offset - ref[k + 1].onset) * 1e3:+.1f} ms)"
                    )
            errs = [played[matched[k]][1] - ref[k].offset for k in range(4, 8) if k in matched]
            print(f"  staccato releases vs written: {', '.join(f'{e * 1e3:+.1f}' for e in errs)} ms")

    trill = load_score(SONGS / "trill.mid")
    planner = planner_for(trill)
    base = trill.notes[1].onset - trill.notes[0].onset
    best = None
    for ioi in (0.3, 0.25, 0.2, 0.18, 0.16, 0.15, 0.14, 0.13, 0.12, 0.11, 0.1, 0.09, 0.08):
        k = ioi / base
        score = trill.with_notes([replace(n, onset=n.onset * k, offset=n.onset * k + 0.8 * ioi) for n in trill.notes])
        score = replace(score, skipped=())
        try:
            plan, rec, r = run(planner, score, strict=True)
        except TempoError:
            print(f"  trill {ioi * 1e3:.0f} ms: too fast for the plan")
            break
        iois = np.diff([x[0] for x in rec.notes_played()])
        print(
            f"  trill {ioi * 1e3:.0f} ms: F1 {r.note_f1_50ms.f1:.3f}, played IOI median {np.median(iois) * 1e3:.1f} ms"
        )
        if r.note_f1_50ms.f1 >= 0.95:
            best = ioi
        else:
            break
    print(f"  shortest trill interval with F1 >= 0.95: {best * 1e3 if best else float('nan'):.0f} ms (thesis ~300 ms)")

    scale = two_octave_scale()
    planner = planner_for(scale)
    plan, rec, r = run(planner, scale)
    line("two-octave scale, sixteenths", plan, r)
    plan_tempo, scale_f1 = plan.played_tempo, r.note_f1_50ms.f1
    under, over, shifts = crossings(plan)
    fingers = "".join(str(p.note.finger) for p in plan.notes)
    print(f"  fingering {fingers}: thumb under {under}, over the thumb {over}, whole-position shifts {shifts}")
    fastest = planner.plan(scale, tempo="max")
    bpm, plan, rec, r = highest(planner, scale, fastest.played_tempo)
    line(f"two-octave scale at {bpm:.1f} BPM", plan, r)
    print(
        f"  as written it plays at {plan_tempo:.1f} BPM on average with F1 {scale_f1:.3f} "
        f"({plan_tempo / 15:.1f} notes/s; goal 120 BPM, 8 notes/s); uniformly at most {bpm:.1f} BPM with F1 = 1.0"
    )


if __name__ == "__main__":
    main()
