"""Run the speed benchmarks of scripts/ and write docs/benchmarks.md with the machine they ran on.

Each benchmark runs as its own process (so one's warm caches do not flatter another)
with its default arguments; its printed figures go into the page verbatim, with the
command and its wall time. Training the default models (scripts/train_default_models.sh,
about 18 minutes) is not rerun here.

Usage: python scripts/bench.py [--out docs/benchmarks.md] [--only ik,sim]
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import mujoco
import torch

HERE = Path(__file__).resolve().parent
#: (script, what it measures, goal from the issues)
BENCHMARKS = (
    (
        "bench_motion.py",
        "PTP planning, blending and sampling, against ruckig",
        "duration within 5 % of ruckig's, compute time ≤ 10× ruckig's",
    ),
    ("bench_ik.py", "multi-target IK with five fingertips", "≤ 5 ms per warm solve"),
    ("bench_sim.py", "physics of the 88-key scene", "≥ 20× real time on one core"),
    ("bench_collect.py", "press collection", "≥ 20 presses per second per core"),
    ("bench_fingering.py", "Viterbi fingering", "≥ 10,000 notes per second"),
    ("bench_play.py", "a 500-note piece: planning and simulation", "≤ 20 ms per note; ≥ 10× real time"),
    (
        "bench_memory.py",
        "memory of `pianohand play` against the written length: one note held 1 s, 1 min, 10 min",
        "10 min ≤ 2× the memory of 1 s",
    ),
    (
        "bench_scaling.py",
        "cost against the piece's length: 100, 1,000 and 10,000 notes",
        "planning per note and real-time factor each within 1.5× of their value at 100 notes",
    ),
)


def machine() -> list[str]:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return [
        f"- CPU: {cpu}, {os.cpu_count()} cores",
        f"- OS: {platform.platform()}",
        f"- Python {platform.python_version()}, MuJoCo {mujoco.__version__}, torch {torch.__version__}",
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(HERE.parent / "docs" / "benchmarks.md"))
    ap.add_argument("--only", default="", help="Comma-separated names (e.g. ik,sim) to run a subset.")
    args = ap.parse_args()
    only = {f"bench_{x.strip()}.py" for x in args.only.split(",") if x.strip()}
    lines = [
        "# Benchmarks",
        "",
        f"Written by `python scripts/bench.py` on {time.strftime('%Y-%m-%d')}; do not edit by hand.",
        "",
        "Machine:",
        *machine(),
        "",
    ]
    for script, what, goal in BENCHMARKS:
        if only and script not in only:
            continue
        t0 = time.perf_counter()
        done = subprocess.run([sys.executable, str(HERE / script)], capture_output=True, text=True)
        wall = time.perf_counter() - t0
        output = (
            done.stdout.strip()
            if done.returncode == 0
            else f"FAILED ({done.returncode}):\n{done.stderr.strip()[-2000:]}"
        )
        print(f"== {script} ({wall:.0f} s)\n{output}", flush=True)
        lines += [
            f"## {what}",
            "",
            f"`python scripts/{script}` — {wall:.0f} s wall; goal: {goal}",
            "",
            "```",
            output,
            "```",
            "",
        ]
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(out.suffix + ".tmp")
    tmp.write_text("\n".join(lines))
    tmp.replace(out)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
