"""Figure for docs/motion.md: a synchronized PTP, a blend and a scaled trajectory
(position, velocity and acceleration of a few joints).

Usage: python scripts/plot_motion.py [--out docs/img/motion.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from pianohand.fileio import atomic_open
from pianohand.motion import JointLimits, blend, densify, ptp, scale_to_duration


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="docs/img/motion.png")
    args = ap.parse_args()
    names = ("mount_x", "FFJ3", "FFJ0")
    lim = JointLimits(names, [1.5, 2.0, 2.0], [15.0, 20.0, 20.0], [15.0, 30.0, 30.0])
    a, b, c = np.array([0.0, 0.2, 0.4]), np.array([0.12, 0.9, 0.6]), np.array([0.30, 0.3, 0.2])
    first = ptp(a, b, lim)
    slow = [ptp(a, b, lim, 0.5, 0.5), ptp(b, c, lim, 0.5, 0.5)]
    blended = blend(slow, 0.15, lim)
    stop_and_go = slow[0].duration + slow[1].duration
    scaled = densify(scale_to_duration(first, 2.0 * first.duration))

    cases = [
        (
            f"PTP a→b ({first.duration * 1e3:.0f} ms; leader: {names[int(np.argmax(np.abs(b - a) / lim.velocity))]})",
            first,
        ),
        (
            f"blend of two 50 % PTPs: {blended.trajectory.duration * 1e3:.0f} ms vs {stop_and_go * 1e3:.0f} ms stop-and-go",
            blended.trajectory,
        ),
        (f"PTP a→b scaled to {scaled.duration * 1e3:.0f} ms (eq. 3.6), re-densified", scaled),
    ]
    fig = Figure(figsize=(13, 8))
    axes = fig.subplots(3, 3, sharex="col")
    for col, (title, traj) in enumerate(cases):
        t = np.linspace(traj.start_time, traj.end_time, 1200)
        st = traj.sample(t)
        for row, (values, label) in enumerate(
            ((st.positions, "position"), (st.velocities, "velocity"), (st.accelerations, "acceleration"))
        ):
            ax = axes[row, col]
            for j, name in enumerate(names):
                ax.plot(t - traj.start_time, values[:, j], label=name)
            ax.grid(alpha=0.3)
            if col == 0:
                ax.set_ylabel(f"{label} (/s^{row})" if row else f"{label} (m, rad)")
            if row == 0:
                ax.set_title(title, fontsize=9)
        axes[2, col].set_xlabel("time (s)")
    if blended.junctions and blended.junctions[0].overlap > 0:
        j = blended.junctions[0]
        start = slow[0].duration - j.tail
        for ax in axes[:, 1]:
            ax.axvspan(start, start + j.tail + j.head - j.overlap, color="0.85", zorder=0)
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    out = Path(args.out)
    with atomic_open(out, "wb") as fh:
        fig.savefig(fh, format="png", dpi=110)
    print(f"wrote {out}")
    print(
        f"PTP {first.duration:.4f} s; blend {blended.trajectory.duration:.4f} s vs stop-and-go {stop_and_go:.4f} s "
        f"(saved {blended.saved:.4f} s); scaled {scaled.duration:.4f} s, {scaled.times.size} knots"
    )


if __name__ == "__main__":
    main()
