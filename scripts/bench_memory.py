"""Memory of `pianohand play` against the written length: one note held 1 s, 1 min, 10 min.

Each length is played by a fresh `pianohand play` process (so no run inherits another's
memory); prints its peak resident memory (its own ru_maxrss, from wait4), the ratio to the
shortest, and the wall time. Usage: python scripts/bench_memory.py [--seconds 1,60,600]
"""

from __future__ import annotations

import argparse
import io
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mido


def one_note(seconds: float) -> bytes:
    """A MIDI file of C4 held ``seconds`` at 120 BPM, 96 ticks per beat."""
    mf = mido.MidiFile(ticks_per_beat=96)
    track = mido.MidiTrack()
    mf.tracks.append(track)
    track.append(mido.Message("note_on", note=60, velocity=64, time=0))
    track.append(mido.Message("note_off", note=60, velocity=0, time=int(round(seconds * 2 * 96))))
    buf = io.BytesIO()
    mf.save(file=buf)
    return buf.getvalue()


def peak(seconds: float, folder: Path) -> tuple[float, float]:
    """(peak RSS in MB, wall seconds) of playing one note held ``seconds``."""
    song = folder / f"held_{seconds:g}s.mid"
    song.write_bytes(one_note(seconds))
    t0 = time.perf_counter()
    cmd = [sys.executable, "-m", "pianohand.cli", "play", str(song), "--out", str(folder / song.stem)]
    env = {**os.environ, "MUJOCO_GL": "egl"}
    child = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    _, status, usage = os.wait4(child.pid, 0)
    child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode:
        raise RuntimeError(f"{' '.join(cmd)} exited with {child.returncode}")
    return usage.ru_maxrss / 1024, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seconds", default="1,60,600", help="Lengths of the held note (s), comma-separated.")
    args = ap.parse_args()
    lengths = [float(s) for s in args.seconds.split(",")]
    with tempfile.TemporaryDirectory() as tmp:
        rows = [(s, *peak(s, Path(tmp))) for s in lengths]
    base = rows[0][1]
    print(f"{'held (s)':>9} {'peak RSS (MB)':>14} {'vs shortest':>12} {'wall (s)':>9}")
    for s, mb, wall in rows:
        print(f"{s:9g} {mb:14.1f} {mb / base:11.3f}x {wall:9.1f}")


if __name__ == "__main__":
    main()
