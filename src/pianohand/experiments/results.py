"""``docs/results.md`` from the experiments' JSON summaries: every number in it is read
from a summary file, none is typed in; the figures are copied beside it."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path
from typing import Callable

from pianohand.errors import ConfigError
from pianohand.fileio import atomic_open

Row = tuple[str, str, str, str]  # metric, thesis (real robot), pianohand (simulated), JND / human reference


def _f(x, digits: int = 1, unit: str = "") -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    return f"{x:.{digits}f}{unit}"


def _velocity(r: dict, t: dict) -> list[Row]:
    rows = []
    for f, v in r["fingers"].items():
        rows.append(
            (
                f"{f}: reachable range / MAE in range (MIDI)",
                f"{t['missed']}; highest {t['highest']}",
                f"{v['range'][0]}–{v['range'][1]} / {_f(v['mae_in_range'], 2)}",
                "goal ≤ 8 (thumb), ≤ 4 (fingers)",
            )
        )
    for b, v in r["mae_per_bin_in_range"].items():
        rows.append((f"MAE, targets {b}", "", _f(v, 2), ""))
    return rows


def _timing(r: dict, t: dict) -> list[Row]:
    return [
        (
            "mean interval error with scaling",
            f"{t['mean_error_scaled_s']} s",
            _f(r["scaled"]["mean_abs_error_ms"], 2, " ms"),
            f"JND {r['jnd_ms']:.0f} ms (short notes)",
        ),
        (
            "mean interval error without scaling",
            f"{t['mean_error_unscaled_s']} s",
            _f(r["unscaled"]["mean_abs_error_ms"], 1, " ms"),
            "",
        ),
        ("interval median with scaling", "1.0–1.4 s", _f(r["scaled"]["interval_ms"].get("median"), 0, " ms"), ""),
        (
            "lowest note F1 (scaled / unscaled)",
            "",
            f"{_f(r['scaled']['min_f1'], 3)} / {_f(r['unscaled']['min_f1'], 3)}",
            "",
        ),
    ]


def _note_values(r: dict, t: dict) -> list[Row]:
    return [
        (
            f"{v} note: mean error",
            f"≈ {t['mean_error_s']} s",
            f"{_f(r[v]['abs_error_ms'].get('mean'), 2, ' ms')} ({_f(r[v]['mean_abs_error_percent'], 2, ' %')})",
            f"JND {r['jnd_percent']:.0f} % of the duration",
        )
        for v in ("half", "whole")
    ] + [
        ("played quarter (median)", "", _f(r["quarter_played_s"].get("median"), 3, " s"), ""),
        ("lowest note F1", "", _f(r["min_f1"], 3), ""),
    ]


def _trill(r: dict, t: dict) -> list[Row]:
    rows = []
    for mode, v in r.items():
        if not isinstance(v, dict):
            continue
        label = "as fast as possible" if mode == "max" else f"asked {float(mode) * 1e3:.0f} ms"
        rows.append(
            (
                f"inter-onset interval, {label}: median (lowest F1)",
                f"median ≈ {t['median_ioi_s']} s" if mode == "max" else "",
                f"{_f(v['ioi_ms'].get('median'), 1, ' ms')} ({_f(v['min_f1'], 3)})"
                + (f", {v['too_fast_rounds']} rounds too fast" if v["too_fast_rounds"] else ""),
                "",
            )
        )
    rows.append(
        ("fastest median interval with F1 = 1.0", "", _f(r["fastest_clean_median_ioi_ms"], 1, " ms"), "goal ≤ 150 ms")
    )
    return rows


def _piece(r: dict, t: dict) -> list[Row]:
    rows = []
    for key, v in r.items():
        if isinstance(v, dict):
            ref = (
                f"~{t['no_thumb_bpm']} BPM"
                if key == "no_thumb/fastest"
                else (t["thumb"] if key == "thumb/fastest" else "")
            )
            rows.append(
                (
                    f"{key.replace('_', ' ')}: tempo, F1, length",
                    ref,
                    f"{_f(v['played_tempo_bpm'], 1, ' BPM')}, F1 {_f(v['f1'], 3)}, {_f(v['piece_s'], 1, ' s')}",
                    "",
                )
            )
    if "thumb_over_no_thumb_tempo" in r:
        rows.append(("thumb / no-thumb fastest tempo", "≈ 0.5", _f(r["thumb_over_no_thumb_tempo"], 2), ""))
    return rows


def _localize(r: dict, t: dict) -> list[Row]:
    methods = {m: r[m] for m in ("two_key", "n_key")}
    return (
        [
            (
                f"{m.replace('_', '-')}: position error mean / worst",
                t["method"] if m == "two_key" else "",
                f"{_f(v['position_error_mm'].get('mean'), 3, ' mm')} / {_f(v['position_error_mm'].get('max'), 3, ' mm')}",
                "",
            )
            for m, v in methods.items()
        ]
        + [
            (
                f"{m.replace('_', '-')}: yaw error mean / worst",
                "",
                f"{_f(v['yaw_error_deg'].get('mean'), 4, '°')} / {_f(v['yaw_error_deg'].get('max'), 4, '°')}",
                "",
            )
            for m, v in methods.items()
        ]
        + [
            (
                "trials that did not find every key",
                "",
                f"{r['failed']['count']} of {r['trials']}"
                + (f" ({'; '.join(r['failed']['errors'])})" if r["failed"]["errors"] else ""),
                "",
            )
        ]
    )


def _reach(r: dict, t: dict) -> list[Row]:
    rows = [
        (
            f"fingers {p}: widest white / black / comfortable (semitones)",
            "",
            f"{v['white']:.0f} / {v['black']:.0f} / {v['comfortable']:.0f}",
            "",
        )
        for p, v in r["pairs"].items()
    ]
    rows.append(
        (
            "widest span",
            t["span"],
            f"{r['widest_span_semitones']:.0f} semitones",
            "human hands: an octave (12) to a tenth (16)",
        )
    )
    rows += [
        (f"finger {c}", t["crossing"], f"{v:.0f} semitones below the thumb", "") for c, v in r["crossings"].items()
    ]
    rows.append(("chords held", "", f"{r['chords_reached']} of {r['chords']}", ""))
    return rows


TABLES: dict[str, Callable[[dict, dict], list[Row]]] = {
    "velocity": _velocity,
    "timing": _timing,
    "note-values": _note_values,
    "trill": _trill,
    "piece": _piece,
    "localize": _localize,
    "reach": _reach,
}


def write_results(out: str | Path, docs: str | Path = "docs/results.md") -> Path:
    """Write ``docs`` from the summaries in ``out`` (figures copied to ``<docs dir>/results/``)."""
    out, docs = Path(out), Path(docs)
    summaries = []
    for name in TABLES:
        path = out / f"{name}.json"
        if path.exists():
            summaries.append(json.loads(path.read_text()))
    if not summaries:
        raise ConfigError(f"no experiment summaries in {out}: run `pianohand experiment all --out {out}` first")
    figures = docs.parent / "results"
    figures.mkdir(parents=True, exist_ok=True)
    lines = [
        "# Results: the thesis' chapter 4 in simulation",
        "",
        "Generated by `pianohand experiment all` from the experiments' JSON summaries (each computed from its "
        "CSV of raw results); do not edit by hand. Thesis numbers are from Scholz (2019), on the real Shadow "
        "Dexterous Hand; ours are simulated. Each repetition of an experiment meets the keyboard at another "
        "seeded random placement (up to 1 cm, 5 mm and 1° off).",
        "",
        f"Wall time of these runs: {sum(s['wall_seconds'] for s in summaries):.0f} s in all "
        f"({', '.join(s['experiment'] + ' ' + format(s['wall_seconds'], '.0f') + ' s' for s in summaries)}).",
        "",
    ]
    for s in summaries:
        png = out / s["files"]["png"]
        if png.exists():
            shutil.copyfile(png, figures / png.name)
        lines += [
            f"## {s['title']}",
            "",
            f"`{s['command']}` — {s['rows']} result rows, {s['wall_seconds']:.0f} s on {s['machine']}, "
            f"pianohand {s['pianohand']}, {s['date']}"
            + (" (**quick run: reduced repetitions**)" if s["quick"] else ""),
            "",
            f"![{s['title']}](results/{png.name})",
            "",
            "| metric | thesis (real robot) | pianohand (simulated) | JND / reference |",
            "|---|---|---|---|",
        ]
        lines += [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in TABLES[s["experiment"]](s["results"], s["thesis"])]
        lines.append("")
    with atomic_open(docs, "w") as fh:
        fh.write("\n".join(lines))
    return docs
