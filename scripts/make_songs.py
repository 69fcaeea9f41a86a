"""Write the bundled songs to assets/songs/ (MIDI, with PIG-style fingering files where a
study fixes its fingers):

* alle_meine_entchen.mid — the German children's song (traditional, public domain), 120 BPM;
* c_major_scale.mid — C4 to C5 and back, quarter notes at 100 BPM;
* chord_study.mid — triads in and around the C position (root positions and two
  inversions spanning a sixth), 80 BPM;
* triads.mid — root-position triads I ii iii IV V I of the C position, 80 BPM;
* trill.mid (+ trill.txt: fingers 2 and 3) — D4-E4, 36 notes, eighths at 80 BPM;
* legato_staccato.mid — D4-G4 legato (each note overlapping the next by 40 ms), then
  G4-D4 staccato (each note held a third of its value), 90 BPM, fingers 2-5
  (legato_staccato.txt);
* two_hands.mid — the Minuet in G of the Notebook for Anna Magdalena Bach (attributed to
  Christian Petzold, public domain), bars 1-8: its melody in a right-hand track, a bass
  line of one note a bar (the harmony's roots, written here) in a left-hand track,
  BPM in TWO_HANDS_BPM.

Usage: python scripts/make_songs.py [--out assets/songs]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pretty_midi

from pianohand.fileio import atomic_open
from pianohand.keyboard.notes import note_name

C4, D4, E4, F4, G4, A4, B4, C5, D5 = 60, 62, 64, 65, 67, 69, 71, 72, 74
TWO_HANDS_BPM = 100.0


def _song(notes: list[tuple[float, float, int, int]], bpm: float, tracks: dict | None = None) -> pretty_midi.PrettyMIDI:
    """One piano track of ``notes``, or — ``tracks`` {name: notes} — one track each."""
    pm = pretty_midi.PrettyMIDI(initial_tempo=bpm)
    for name, mine in (tracks or {"piano": notes}).items():
        piano = pretty_midi.Instrument(program=0, name=name)
        piano.notes = [pretty_midi.Note(velocity=v, pitch=p, start=on, end=off) for on, off, p, v in mine]
        pm.instruments.append(piano)
    return pm


def _sequence(
    melody: list[tuple[int, float]], bpm: float, velocity: int = 64, hold: float = 0.9
) -> list[tuple[float, float, int, int]]:
    """(pitch, beats) → notes, each held ``hold`` of its value."""
    beat = 60.0 / bpm
    t, out = 0.0, []
    for pitch, beats in melody:
        out.append((t, t + hold * beats * beat, pitch, velocity))
        t += beats * beat
    return out


def alle_meine_entchen() -> tuple[list, float]:
    q, h, w = 1.0, 2.0, 4.0
    melody = (
        [(C4, q), (D4, q), (E4, q), (F4, q), (G4, h), (G4, h)]
        + [(A4, q)] * 4
        + [(G4, w)]
        + [(A4, q)] * 4
        + [(G4, w)]
        + [(F4, q)] * 4
        + [(E4, h), (E4, h)]
        + [(D4, q)] * 4
        + [(C4, w)]
    )
    return _sequence(melody, 120.0), 120.0


def c_major_scale() -> tuple[list, float]:
    up = [C4, D4, E4, F4, G4, A4, B4, C5]
    return _sequence([(p, 1.0) for p in up + up[-2::-1]], 100.0), 100.0


def _chords(chords: list[tuple[tuple[int, ...], float]], bpm: float = 80.0) -> tuple[list, float]:
    beat = 60.0 / bpm
    t, out = 0.0, []
    for pitches, beats in chords:
        out += [(t, t + 0.9 * beats * beat, p, 60) for p in pitches]
        t += beats * beat
    return out, bpm


def chord_study() -> tuple[list, float]:
    return _chords(
        [
            ((C4, E4, G4), 2.0),
            ((D4, F4, A4), 2.0),
            ((E4, G4, B4), 2.0),
            ((C4, F4, A4), 2.0),
            ((D4, G4, B4), 2.0),
            ((C4, E4, G4), 4.0),
        ]
    )


def triads() -> tuple[list, float]:
    """Root-position triads on the C position's degrees: I ii iii IV V I."""
    return _chords(
        [
            ((C4, E4, G4), 2.0),
            ((D4, F4, A4), 2.0),
            ((E4, G4, B4), 2.0),
            ((F4, A4, C5), 2.0),
            ((G4, B4, D5), 2.0),
            ((C4, E4, G4), 4.0),
        ]
    )


def trill() -> tuple[list, float]:
    return _sequence([(D4 if k % 2 == 0 else E4, 0.5) for k in range(36)], 80.0, hold=0.8), 80.0


def legato_staccato() -> tuple[list, float]:
    beat = 60.0 / 90.0
    out = [(k * beat, (k + 1) * beat + 0.04, p, 60) for k, p in enumerate((D4, E4, F4, G4))]
    t0 = 5 * beat
    out += [(t0 + k * beat, t0 + k * beat + beat / 3, p, 60) for k, p in enumerate((G4, F4, E4, D4))]
    return out, 90.0


def two_hands() -> tuple[dict, float]:
    """The minuet's melody (right hand) over a bass of the bars' roots (left hand)."""
    fs5, e5, g5 = 78, 76, 79
    fs4 = 66
    e, q, dh = 0.5, 1.0, 3.0
    melody = (
        [(D5, q), (G4, e), (A4, e), (B4, e), (C5, e), (D5, q), (G4, q), (G4, q)]
        + [(e5, q), (C5, e), (D5, e), (e5, e), (fs5, e), (g5, q), (G4, q), (G4, q)]
        + [(C5, q), (D5, e), (C5, e), (B4, e), (A4, e), (B4, q), (C5, e), (B4, e), (A4, e), (G4, e)]
        + [(fs4, q), (G4, e), (A4, e), (B4, e), (G4, e), (A4, dh)]
    )
    g2, a2, b2, c3, d3, d2 = 43, 45, 47, 48, 50, 38
    bass = [(p, dh) for p in (g2, b2, c3, b2, a2, g2, d3, d2)]
    bpm = TWO_HANDS_BPM
    return {"Right hand": _sequence(melody, bpm, 72), "Left hand": _sequence(bass, bpm, 56, hold=0.95)}, bpm


FINGERS = {
    "trill": lambda notes: [2 if p == D4 else 3 for _, _, p, _ in notes],
    "legato_staccato": lambda notes: [{D4: 2, E4: 3, F4: 4, G4: 5}[p] for _, _, p, _ in notes],
}
SONGS = {
    "alle_meine_entchen": alle_meine_entchen,
    "c_major_scale": c_major_scale,
    "chord_study": chord_study,
    "triads": triads,
    "trill": trill,
    "legato_staccato": legato_staccato,
    "two_hands": two_hands,
}


def write_fingering(path: Path, notes: list, fingers: list[int]) -> None:
    """PIG format: id onset offset pitch onvel offvel channel finger."""
    with atomic_open(path, "w") as fh:
        fh.write("//Version: PianoFingering_v170101\n")
        for k, ((on, off, p, v), f) in enumerate(zip(notes, fingers)):
            fh.write(f"{k}\t{on:.6f}\t{off:.6f}\t{note_name(p)}\t{v}\t80\t0\t{f}\n")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "assets" / "songs"))
    args = ap.parse_args()
    out = Path(args.out)
    for name, make in SONGS.items():
        notes, bpm = make()
        tracks = notes if isinstance(notes, dict) else None
        notes = [n for track in tracks.values() for n in track] if tracks else notes
        with atomic_open(out / f"{name}.mid", "wb") as fh:
            _song(notes, bpm, tracks).write(fh)
        if name in FINGERS:
            write_fingering(out / f"{name}.txt", notes, FINGERS[name](notes))
        print(f"{out / name}.mid: {len(notes)} notes at {bpm:g} BPM")


if __name__ == "__main__":
    main()
