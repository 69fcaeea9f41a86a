"""Keyboard localization: the keyboard hidden at seeded random poses (up to 5 cm and 10°
off its nominal place), found by pressing C3, C4, C5 and C6 with the index finger; the
two-key (thesis §3.2) and the N-key least-squares estimates against the true pose."""

from __future__ import annotations

import math

from pianohand.errors import PianohandError
from pianohand.experiments.base import Experiment, Settings, boxplot, figure, save, select, stats
from pianohand.probe import calibrate_probe, localize_hidden_keyboard

NOTES = (48, 60, 72, 84)
THESIS = {"method": "two keys pressed by hand at the keyboard's ends (no error reported)"}


def _rows(settings: Settings, progress):
    cal = calibrate_probe("ff", keyboard="full")
    notes = list(NOTES[::2] if settings.quick else NOTES)  # a quick run checks the outputs: two keys do
    for k in range(settings.count(50)):
        try:
            r = localize_hidden_keyboard(seed=settings.seed + k, notes=notes, finger="ff", calibration=cal)
        except PianohandError as exc:  # a key the search did not find: a failed trial, recorded
            yield {"trial": k, "seed": settings.seed + k, "method": "failed", "error": str(exc)}
            progress(1)
            continue
        t = r.true_pose
        for method, est in (("two_key", r.two_key), ("n_key", r.n_key)):
            yield {
                "trial": k,
                "seed": settings.seed + k,
                "method": method,
                "true_x_m": t.x,
                "true_y_m": t.y,
                "true_yaw_deg": math.degrees(t.yaw),
                "est_x_m": est.x,
                "est_y_m": est.y,
                "est_yaw_deg": math.degrees(est.yaw),
                "position_error_mm": r.position_error(est) * 1e3,
                "yaw_error_deg": math.degrees(r.yaw_error(est)),
                "presses": r.presses,
            }
        progress(1)


def _summary(rows: list[dict], settings: Settings) -> dict:
    out = {
        m: {
            "position_error_mm": stats([r["position_error_mm"] for r in select(rows, method=m)]),
            "yaw_error_deg": stats([r["yaw_error_deg"] for r in select(rows, method=m)]),
            "presses_per_trial": stats([r["presses"] for r in select(rows, method=m)]).get("mean", math.nan),
        }
        for m in ("two_key", "n_key")
    }
    failed = select(rows, method="failed")
    out["trials"] = len({r["trial"] for r in rows})
    out["failed"] = {"count": len(failed), "errors": [f"seed {r['seed']:.0f}: {r['error']}" for r in failed]}
    return out


def _plot(rows: list[dict], summary: dict, path) -> None:
    fig, axes = figure(1, 2, (9, 3.6))
    labels = ["two keys", f"{len(NOTES)} keys"]
    boxplot(
        axes[0, 0], [[r["position_error_mm"] for r in select(rows, method=m)] for m in ("two_key", "n_key")], labels
    )
    axes[0, 0].set_ylabel("position error (mm)")
    boxplot(axes[0, 1], [[r["yaw_error_deg"] for r in select(rows, method=m)] for m in ("two_key", "n_key")], labels)
    axes[0, 1].set_ylabel("yaw error (deg)")
    fig.suptitle("keyboard localization from key presses", fontsize=9)
    save(fig, path)


EXPERIMENT = Experiment(
    "localize",
    "Keyboard localization",
    (
        "trial",
        "seed",
        "method",
        "true_x_m",
        "true_y_m",
        "true_yaw_deg",
        "est_x_m",
        "est_y_m",
        "est_yaw_deg",
        "position_error_mm",
        "yaw_error_deg",
        "presses",
        "error",
    ),
    _rows,
    _summary,
    _plot,
    steps=lambda s: s.count(50),
    thesis=THESIS,
)
