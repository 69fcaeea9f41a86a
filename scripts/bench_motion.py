"""Speed of the motion layer, with ruckig (time-optimal, jerk-limited) as the reference.

For a 30-joint robot and 1,000 random segments (seeded): µs per PTP and per blend, samples
per second of ``JointTrajectory.sample``; then the same start/goal states and limits
through ruckig with a high jerk limit: our duration / ruckig's and our compute time /
ruckig's.

Usage: python scripts/bench_motion.py [--joints 30] [--segments 1000] [--seed 0]
"""

from __future__ import annotations

import argparse
import os
import platform
import time
import warnings

import numpy as np

from pianohand.motion import BlendWarning, JointLimits, blend, ptp

REPEATS = 3


def _ruckig_durations(starts: np.ndarray, goals: np.ndarray, lim: JointLimits, jerk: float) -> tuple[np.ndarray, float]:
    from ruckig import InputParameter, Result, Ruckig, Trajectory  # noqa: PLC0415  (dev extra only: the comparison)

    n = starts.shape[1]
    otg = Ruckig(n)
    inp = InputParameter(n)
    inp.max_velocity = list(lim.velocity)
    inp.max_acceleration = list(lim.acceleration)
    inp.max_jerk = [jerk] * n
    traj = Trajectory(n)
    out = np.empty(len(starts))
    best = float("inf")
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        for i, (a, b) in enumerate(zip(starts, goals)):
            inp.current_position, inp.target_position = list(a), list(b)
            inp.current_velocity = inp.current_acceleration = [0.0] * n
            inp.target_velocity = inp.target_acceleration = [0.0] * n
            if otg.calculate(inp, traj) not in (Result.Working, Result.Finished):
                raise RuntimeError("ruckig failed on a segment")
            out[i] = traj.duration
        best = min(best, time.perf_counter() - t0)
    return out, best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--joints", type=int, default=30)
    ap.add_argument("--segments", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jerk", type=float, default=1e6, help="ruckig's jerk limit (high: near-trapezoidal)")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    n, m = args.joints, args.segments
    names = tuple(f"j{i}" for i in range(n))
    lim = JointLimits(names, rng.uniform(0.5, 3.0, n), rng.uniform(2.0, 20.0, n))
    points = rng.uniform(-1.0, 1.0, (m + 1, n))
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    print(f"{n} joints, {m} segments, seed {args.seed}")

    t_ptp = float("inf")
    for _ in range(REPEATS):  # best of a few runs, as for ruckig below
        t0 = time.perf_counter()
        motions = [ptp(points[i], points[i + 1], lim) for i in range(m)]
        t_ptp = min(t_ptp, time.perf_counter() - t0)
    print(f"PTP: {t_ptp / m * 1e6:.1f} µs per segment (best of {REPEATS})")

    # Blends need slack to save time: plan at half speed, blend within the full limits.
    slow = [ptp(points[i], points[i + 1], lim, 0.5, 0.5) for i in range(m)]
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", BlendWarning)
        blended = blend(slow, 1.0, lim)
    t_blend = time.perf_counter() - t0
    print(
        f"blend (50 % speed motions, radius 1.0): {t_blend / (m - 1) * 1e6:.0f} µs per junction; "
        f"saved {blended.saved:.2f} s of {blended.stop_and_go_duration:.2f} s "
        f"({100 * blended.saved / blended.stop_and_go_duration:.1f} %), "
        f"{sum(j.overlap > 0 for j in blended.junctions)} of {m - 1} junctions blended"
    )

    traj = blended.trajectory
    tq = np.linspace(traj.start_time, traj.end_time, 200_000)
    t0 = time.perf_counter()
    traj.sample(tq)
    t_sample = time.perf_counter() - t0
    print(f"JointTrajectory.sample: {tq.size / t_sample:,.0f} samples/s ({n} joints, {traj.times.size} knots)")

    try:
        ours = np.array([mo.duration for mo in motions])
        theirs, t_ruckig = _ruckig_durations(points[:-1], points[1:], lim, args.jerk)
    except ImportError:
        print("ruckig not installed (pip install ruckig): no reference")
        return
    ratio = ours / theirs
    print(
        f"ruckig (jerk {args.jerk:g}): {t_ruckig / m * 1e6:.1f} µs per segment (best of {REPEATS}, "
        "Python bindings, including setting its inputs)"
    )
    print(
        f"duration ours / ruckig: mean {ratio.mean():.6f}, median {np.median(ratio):.6f}, "
        f"worst {ratio.max():.6f}, best {ratio.min():.6f}"
    )
    print(f"compute time ours / ruckig: {t_ptp / t_ruckig:.2f}")


if __name__ == "__main__":
    main()
