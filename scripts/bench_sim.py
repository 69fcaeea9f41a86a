"""Physics speed of the full 88-key scene with the hand pressing keys.

Prints steps per second and the real-time factor at the default timestep, on one core
(MuJoCo runs single-threaded here). Usage: python scripts/bench_sim.py [--presses N]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import mujoco

from pianohand.scene import build_scene
from pianohand.scripted import press_reference
from pianohand.sim import Simulator


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--presses", type=int, default=12)
    ap.add_argument("--hand", default="builtin")
    args = ap.parse_args()
    scene = build_scene(hand=args.hand)
    sim = Simulator(scene)
    fingers = ["ff", "mf", "rf", "lf"]
    notes = [60, 62, 64, 65, 67, 69, 71, 72]
    simulated = 0.0
    sounded = 0
    wall = 0.0
    rest = scene.make_data()
    for i in range(args.presses):
        # Each press starts from rest (hand home, keys up); only the physics is timed.
        mujoco.mj_copyData(sim.data, scene.model, rest)
        sim.sensor.reset(sim.data.time, scene.key_angles(sim.data))
        times, ctrl, _ = press_reference(
            scene, fingers[i % 4], notes[i % len(notes)], ramp=0.03 + 0.05 * (i % 5), data=rest
        )
        t0 = time.perf_counter()
        rec = sim.track(times, ctrl)
        wall += time.perf_counter() - t0
        simulated += float(times[-1])
        sounded += len(rec.note_ons())
    steps = simulated / scene.timestep
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    )
    print(
        f"scene: {scene.keyboard.describe()}, hand {args.hand}, nv {scene.model.nv}, timestep {scene.timestep * 1e3:.1f} ms"
    )
    print(f"presses: {args.presses}, notes sounded: {sounded}")
    print(f"simulated {simulated:.2f} s in {wall:.2f} s wall")
    print(f"physics steps per second: {steps / wall:,.0f}")
    print(f"real-time factor: {simulated / wall:.1f}x")


if __name__ == "__main__":
    main()
