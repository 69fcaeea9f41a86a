"""Memory of `pianohand play` against the written length and against the notes.

``--seconds 1,60,600``: one note held 1 s, 1 min, 10 min. ``--notes 1000,5000,20000``: a
one-hand melody of that many notes (eighths at 120 BPM, stepping about C4-A4 in one hand
position, velocities 50-90; seeded, so every run plays the same file).

Each piece is played by a fresh `pianohand play` process (so no run inherits another's
memory); prints its peak resident memory (its own ru_maxrss, from wait4) and the wall
time, and for the notes the memory per 1,000 notes (over the 1-s note's, the fixed cost)
and how long until the first progress bar showed on stderr (a pseudo-terminal). Usage:
python scripts/bench_memory.py [--seconds 1,60,600] [--notes 1000,5000,20000 [--practice 1]]
"""

from __future__ import annotations

import argparse
import io
import os
import pty
import random
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import mido

TICKS = 96  # per beat, at 120 BPM
STAGES = (b"preparing", b"planning", b"simulating")  # the progress bars' descriptions
WHITE = (60, 62, 64, 65, 67, 69)  # C4 D4 E4 F4 G4 A4: one hand position


def one_note(seconds: float) -> bytes:
    """A MIDI file of C4 held ``seconds`` at 120 BPM, 96 ticks per beat."""
    mf = mido.MidiFile(ticks_per_beat=TICKS)
    track = mido.MidiTrack()
    mf.tracks.append(track)
    track.append(mido.Message("note_on", note=60, velocity=64, time=0))
    track.append(mido.Message("note_off", note=60, velocity=0, time=int(round(seconds * 2 * TICKS))))
    return _bytes(mf)


def melody(notes: int, seed: int = 0) -> bytes:
    """A MIDI file of ``notes`` eighths at 120 BPM (4 a second), each held 90 % of its
    length, a seeded walk by steps of one or two keys over WHITE, velocities 50-90."""
    rng = random.Random(seed)
    mf = mido.MidiFile(ticks_per_beat=TICKS)
    track = mido.MidiTrack()
    mf.tracks.append(track)
    step, held = TICKS // 2, TICKS * 9 // 20
    k = 0
    for _ in range(notes):
        k = min(max(k + rng.choice((-2, -1, 1, 2)), 0), len(WHITE) - 1)
        pitch = WHITE[k]
        track.append(mido.Message("note_on", note=pitch, velocity=rng.randint(50, 90), time=step - held))
        track.append(mido.Message("note_off", note=pitch, velocity=0, time=held))
    track[0] = track[0].copy(time=0)
    return _bytes(mf)


def _bytes(mf: mido.MidiFile) -> bytes:
    buf = io.BytesIO()
    mf.save(file=buf)
    return buf.getvalue()


def peak(song: Path, folder: Path, extra: list[str] = ()) -> tuple[float, float, float]:
    """(peak RSS in MB, wall seconds, seconds until stderr first shows a stage's progress
    bar: nan if never) of playing ``song`` in a fresh process, its stderr a terminal (a
    pseudo-terminal read here), as a person running it sees it."""
    cmd = [sys.executable, "-m", "pianohand.cli", "play", str(song), "--out", str(folder / song.stem), *extra]
    env = {**os.environ, "MUJOCO_GL": "egl", "COLUMNS": "120"}
    master, slave = pty.openpty()
    t0 = time.perf_counter()
    child = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=slave, stdin=subprocess.DEVNULL, env=env)
    os.close(slave)
    first, seen = [], bytearray()

    def read() -> None:
        while True:
            try:
                chunk = os.read(master, 65536)
            except OSError:  # the child closed its end
                return
            if not chunk:
                return
            seen.extend(chunk)
            if not first and any(stage in seen for stage in STAGES):
                first.append(time.perf_counter() - t0)
            del seen[: max(0, len(seen) - 4096)]

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - t0
    reader.join(timeout=5)
    os.close(master)
    child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode:
        said = bytes(seen[-500:]).decode(errors="replace").strip()
        raise RuntimeError(f"{' '.join(cmd)} exited with {child.returncode}: {said}")
    return usage.ru_maxrss / 1024, wall, first[0] if first else float("nan")


def by_seconds(lengths: list[float], folder: Path) -> None:
    rows = []
    for s in lengths:
        song = folder / f"held_{s:g}s.mid"
        song.write_bytes(one_note(s))
        rows.append((s, *peak(song, folder)[:2]))
    base = rows[0][1]
    print(f"{'held (s)':>9} {'peak RSS (MB)':>14} {'vs shortest':>12} {'wall (s)':>9}")
    for s, mb, wall in rows:
        print(f"{s:9g} {mb:14.1f} {mb / base:11.3f}x {wall:9.1f}")


def by_notes(counts: list[int], folder: Path, practice: int) -> None:
    extra = ["--practice", str(practice)]
    song = folder / "held_1s.mid"
    song.write_bytes(one_note(1.0))
    base = peak(song, folder, extra)[0]
    rows = []
    for n in counts:
        song = folder / f"melody_{n}.mid"
        song.write_bytes(melody(n))
        rows.append((n, *peak(song, folder, extra)))
        print(f"  {n:,} notes: {rows[-1][1]:.1f} MB, {rows[-1][2]:.1f} s", file=sys.stderr, flush=True)
    print(f"fixed cost (one 1-s note, --practice {practice}): {base:.1f} MB")
    print(f"{'notes':>7} {'peak RSS (MB)':>14} {'MB / 1,000 notes':>17} {'wall (s)':>9} {'first progress (s)':>19}")
    for n, mb, wall, first in rows:
        print(f"{n:7,} {mb:14.1f} {(mb - base) / n * 1000:17.1f} {wall:9.1f} {first:19.2f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", default=None, help="Lengths of the held note (s), comma-separated (default 1,60,600).")
    ap.add_argument("--notes", default=None, help="Notes of the melodies, comma-separated (e.g. 1000,5000,20000).")
    ap.add_argument("--practice", type=int, default=1, help="--practice of each `pianohand play` of --notes.")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        if args.notes:
            by_notes([int(s) for s in args.notes.split(",")], Path(tmp), args.practice)
        if args.seconds or not args.notes:
            by_seconds([float(s) for s in (args.seconds or "1,60,600").split(",")], Path(tmp))


if __name__ == "__main__":
    main()
