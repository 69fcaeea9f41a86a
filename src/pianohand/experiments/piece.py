"""A piece (thesis §4.4, Fig. 4.13-4.15): Alle meine Entchen, in three fingerings —

* ``thumb``: the thumb on the first note, the angled index finger on the second, then
  the extended fingers 2-5 (the thesis' first variant);
* ``thumb_extended``: the thumb on the first note, then the extended fingers (the press
  model learned extended fingers only; its presses do not sound from the angled pose);
* ``no_thumb``: fingers 2-5 only (the thesis' second variant) —

each at the fastest tempo that keeps note F1 = 1.0 (from the hand's fastest plan down in
5 BPM steps) and at the written 120 BPM (slowed by trajectory scaling where the hand
needs it), and the thumb variants once more without scaling (each note as soon as the
hand gets there, Fig. 4.15).
"""

from __future__ import annotations

import math
from dataclasses import replace

from pianohand.assets import asset
from pianohand.experiments.base import Experiment, Settings, Stage, figure, save, select
from pianohand.score.fingering import assign_fingers
from pianohand.score.load import load_score
from pianohand.score.score import Score

SONG = asset("songs", "alle_meine_entchen.mid")
BPM_STEP = 5.0
THESIS = {"no_thumb_bpm": 85, "thumb": "about half the no-thumb tempo (the piece takes almost twice as long)"}
SLOWEST = 30.0  # BPM: a variant that misses notes even this slowly has no tempo with F1 = 1.0
RUNS = (
    ("thumb", "fastest"),
    ("thumb", "120"),
    ("thumb", "unscaled"),
    ("thumb_extended", "fastest"),
    ("thumb_extended", "120"),
    ("thumb_extended", "unscaled"),
    ("no_thumb", "fastest"),
    ("no_thumb", "120"),
)


def fingered(variant: str, spans) -> Score:
    """The song with the variant's fingering."""
    song = load_score(SONG)
    if variant == "no_thumb":
        return assign_fingers(song, spans, fingers=(2, 3, 4, 5))
    if variant == "thumb_extended":
        first, *rest = song.notes
        return song.with_notes(
            [replace(first, finger=1), *assign_fingers(song.with_notes(rest), spans, fingers=(2, 3, 4, 5)).notes]
        )
    first, second, *rest = song.notes
    rest = assign_fingers(song.with_notes(rest), spans, fingers=(2, 3, 4, 5)).notes
    return song.with_notes([replace(first, finger=1), replace(second, finger=2, angled=True), *rest])


def _fastest(stage: Stage, score: Score):
    """The fastest performance with F1 = 1.0, or — when even SLOWEST BPM misses notes —
    the hand's fastest one: (plan, recording, report)."""
    fastest = stage.perform(score, 0, tempo="max")
    if (
        fastest[2].note_f1_50ms.f1 == 1.0
        or stage.perform(score, 0, tempo=SLOWEST, uniform=True)[2].note_f1_50ms.f1 < 1.0
    ):
        return fastest
    bpm = fastest[0].played_tempo - BPM_STEP
    while True:
        plan, rec, report = stage.perform(score, 0, tempo=bpm, uniform=True)
        if report.note_f1_50ms.f1 == 1.0 or bpm <= SLOWEST:
            return plan, rec, report
        bpm -= BPM_STEP


def _rows(settings: Settings, progress):
    stage = Stage(settings.seed)
    spans = stage.planner(0).spans
    for variant, run in RUNS:
        if settings.quick and run == "fastest":
            continue
        score = fingered(variant, spans)
        if run == "fastest":
            plan, rec, report = _fastest(stage, score)
        else:
            plan, rec, report = stage.perform(score, 0, tempo=120.0, scaling=run != "unscaled", uniform=True)
        played = rec.notes_played()
        match = {ei: ri for ri, ei, _, _ in report.matches}
        common = {
            "variant": variant,
            "run": run,
            "played_tempo_bpm": plan.played_tempo,
            "f1": report.note_f1_50ms.f1,
            "piece_s": (max(p[1] for p in played) - min(p[0] for p in played)) if played else math.nan,
        }
        for ei, (on, off, pitch, vel) in enumerate(played):
            pn = plan.notes[match[ei]] if ei in match else None
            yield {
                **common,
                "pitch": pitch,
                "onset_s": on,
                "offset_s": off,
                "velocity": vel,
                "finger": pn.note.finger if pn else math.nan,
                "planned_onset_s": pn.onset if pn else math.nan,
                "planned_offset_s": pn.offset if pn else math.nan,
            }
        progress(1)


def _summary(rows: list[dict], settings: Settings) -> dict:
    out = {}
    for variant, run in RUNS:
        sel = select(rows, variant=variant, run=run if run == "fastest" or run == "unscaled" else float(run))
        if sel:
            out[f"{variant}/{run}"] = {
                "played_tempo_bpm": sel[0]["played_tempo_bpm"],
                "f1": sel[0]["f1"],
                "piece_s": sel[0]["piece_s"],
                "notes_played": len(sel),
            }
    a, b = out.get("thumb/fastest"), out.get("no_thumb/fastest")
    if a and b:
        out["thumb_over_no_thumb_tempo"] = a["played_tempo_bpm"] / b["played_tempo_bpm"]
    return out


def _plot(rows: list[dict], summary: dict, path) -> None:
    runs = [k for k in summary["results"] if "/" in k]
    fig, axes = figure(len(runs), 1, (10, 2.2 * len(runs)))
    for ax, key in zip(axes[:, 0], runs):
        variant, run = key.split("/")
        sel = select(rows, variant=variant, run=run if run in ("fastest", "unscaled") else float(run))
        for r in sel:
            ax.barh(r["pitch"], r["offset_s"] - r["onset_s"], left=r["onset_s"], height=0.8, color="tab:blue")
            if math.isfinite(r["planned_onset_s"]):
                ax.barh(
                    r["pitch"],
                    r["planned_offset_s"] - r["planned_onset_s"],
                    left=r["planned_onset_s"],
                    height=0.8,
                    fill=False,
                    edgecolor="k",
                    lw=0.6,
                )
        s = summary["results"][key]
        ax.set_title(
            f"{variant.replace('_', ' ')}, {run}: {s['played_tempo_bpm']:.0f} BPM, F1 {s['f1']:.3f}", fontsize=9
        )
        ax.set_ylabel("MIDI note")
    axes[-1, 0].set_xlabel("time (s) — filled: played (note-on to note-off), outline: planned")
    save(fig, path)


EXPERIMENT = Experiment(
    "piece",
    "Alle meine Entchen with and without the thumb",
    (
        "variant",
        "run",
        "played_tempo_bpm",
        "f1",
        "piece_s",
        "pitch",
        "onset_s",
        "offset_s",
        "velocity",
        "finger",
        "planned_onset_s",
        "planned_offset_s",
    ),
    _rows,
    _summary,
    _plot,
    steps=lambda s: sum(1 for _, run in RUNS if not (s.quick and run == "fastest")),
    thesis=THESIS,
)
