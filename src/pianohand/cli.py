"""The ``pianohand`` command line: thin wrappers over the library."""

from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from rich.progress import track as track_progress
from rich.table import Table
from rich.text import Text

from pianohand import values
from pianohand.batch import Batch, evaluate_repertoire
from pianohand.bounds import MAX_WORKERS
from pianohand.errors import PianohandError
from pianohand.experiments import EXPERIMENTS, Settings
from pianohand.experiments import experiment as find_experiment
from pianohand.experiments import run as run_experiment
from pianohand.experiments.results import write_results
from pianohand.fileio import same_file
from pianohand.hand.fingers import parse_finger
from pianohand.ik import HandIK
from pianohand.ik.reach import reach_table, write_csv, write_heatmap
from pianohand.interrupts import terminate_as_interrupt
from pianohand.keyboard.layout import Keyboard
from pianohand.keyboard.notes import note_name, parse_note
from pianohand.live import list_ports
from pianohand.outputs import Outputs
from pianohand.performance import DEFAULT_SONG, PlayOptions
from pianohand.performance import play as run_play
from pianohand.practice import MAX_RUNS as MAX_PRACTICE_RUNS
from pianohand.practice import RUNS as PRACTICE_RUNS
from pianohand.press.calibrate import INPUT_STEP, CalibrationSettings, calibrate_contents
from pianohand.press.calibration import calibration_summary
from pianohand.press.collect import CollectSettings, existing_attempts
from pianohand.press.collect import collect as run_collect
from pianohand.press.data import load_press_data
from pianohand.press.format import save
from pianohand.press.model import PressModel
from pianohand.press.train import TrainSettings, check_alike, merged, train
from pianohand.probe import calibrate_probe, check_keys, localize_hidden_keyboard, summarize
from pianohand.progress import Stages
from pianohand.rows import RESULTS, TABLE
from pianohand.scene import build_scene
from pianohand.summary import summary
from pianohand.version import __version__

app = typer.Typer(add_completion=False, no_args_is_help=True, help="A simulated Shadow Hand that plays the piano.")
console = Console()
err_console = Console(stderr=True)


def _fail(error: Exception) -> None:
    err_console.print(Text("error: ", style="bold red") + Text(str(error)), highlight=False, soft_wrap=True)
    raise typer.Exit(code=2)


def _progress():
    """A rich progress bar on stderr (description, bar, count, time left)."""
    return Progress(
        "[progress.description]{task.description}",
        BarColumn(),
        MofNCompleteColumn(),
        TimeRemainingColumn(),
        console=err_console,
    )


def _version(value: bool) -> None:
    if value:
        console.print(f"pianohand {__version__}")
        raise typer.Exit()


@app.callback()
def main(
    ctx: typer.Context,
    version: Optional[bool] = typer.Option(
        None, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    """A simulated Shadow Dexterous Hand that plays the piano in MuJoCo."""
    ctx.with_resource(terminate_as_interrupt())  # SIGTERM cleans up as SIGINT does, in every command


@app.command()
def info(
    keyboard: str = typer.Option(
        "full", help="Keyboard preset (full, pc-200, 61, 76, 49, 88) or range like 36-84 or C2-C6."
    ),
    hand: str = typer.Option("builtin", help="Hand model: builtin or menagerie."),
) -> None:
    """Print the scene: keyboard range, key count, hand, mount, DoF, actuators, timestep."""
    try:
        facts = build_scene(keyboard=keyboard, hand=hand).describe()
    except PianohandError as exc:
        _fail(exc)
    table = Table(title="pianohand scene", show_header=False)
    for k, v in facts.items():
        table.add_row(k, str(v))
    console.print(table)


@app.command()
def localize(
    seed: int = typer.Option(0, min=0, help="Seed of the (first) hidden keyboard pose."),
    seeds: int = typer.Option(1, min=1, max=10_000, help="How many hidden poses to try (seeds seed, seed+1, ...)."),
    keys: str = typer.Option("C3,C4,C5,C6", help="White keys to locate, comma-separated (at least 2)."),
    finger: str = typer.Option("ff", help="Finger that probes (1-5 or th, ff, mf, rf, lf)."),
    max_offset: float = typer.Option(0.05, help="Largest hidden offset of the keyboard (m)."),
    max_yaw_deg: float = typer.Option(10.0, help="Largest hidden yaw of the keyboard (degrees)."),
    keyboard: str = typer.Option("full", help="Keyboard preset or range."),
    hand: str = typer.Option("builtin", help="Hand model: builtin or menagerie."),
) -> None:
    """Find a keyboard hidden at random poses by pressing keys; print estimated vs true pose."""
    try:
        max_offset = values.number(max_offset, "--max-offset", 0.0, 0.2)
        max_yaw_deg = values.number(max_yaw_deg, "--max-yaw-deg", 0.0, 45.0)
        notes = check_keys(Keyboard.parse(keyboard), [parse_note(k) for k in keys.split(",") if k.strip()])
        probe_finger = parse_finger(finger)
        cal = calibrate_probe(probe_finger, hand=hand, keyboard=keyboard)
        results = [
            localize_hidden_keyboard(
                seed=s,
                notes=notes,
                finger=probe_finger,
                max_offset=max_offset,
                max_yaw=math.radians(max_yaw_deg),
                keyboard=keyboard,
                hand=hand,
                calibration=cal,
            )
            for s in track_progress(
                range(seed, seed + seeds),
                description="localizing",
                console=err_console,
                transient=True,
                disable=seeds == 1,
            )
        ]
    except PianohandError as exc:
        _fail(exc)
    except KeyboardInterrupt:
        _fail(PianohandError("interrupted: nothing was written"))
    console.print(
        f"probe calibration: edge offset {cal.edge_offset * 1e3:.2f} mm, lateral offset {cal.lateral_offset * 1e3:.2f} mm"
    )
    table = Table(title="keyboard localization")
    for col in ("seed", "method", "x (mm)", "y (mm)", "yaw (deg)", "position error (mm)", "yaw error (deg)"):
        table.add_column(col, justify="right")
    for s, r in zip(range(seed, seed + seeds), results):
        t = r.true_pose
        table.add_row(str(s), "true", f"{t.x * 1e3:.2f}", f"{t.y * 1e3:.2f}", f"{math.degrees(t.yaw):.3f}", "", "")
        for name, est in (("two-key", r.two_key), (f"{len(r.located)}-key", r.n_key)):
            table.add_row(
                "",
                name,
                f"{est.x * 1e3:.2f}",
                f"{est.y * 1e3:.2f}",
                f"{math.degrees(est.yaw):.3f}",
                f"{r.position_error(est) * 1e3:.3f}",
                f"{math.degrees(r.yaw_error(est)):.4f}",
            )
    console.print(table)
    summary = Table(title=f"errors over {seeds} pose(s)")
    for col in ("method", "mean (mm)", "worst (mm)", "mean (deg)", "worst (deg)"):
        summary.add_column(col, justify="right")
    for name, e in summarize(results).items():
        label = "two-key" if name == "two_key" else f"{len(notes)}-key"
        summary.add_row(
            label,
            f"{e.mean_position * 1e3:.3f}",
            f"{e.worst_position * 1e3:.3f}",
            f"{math.degrees(e.mean_yaw):.4f}",
            f"{math.degrees(e.worst_yaw):.4f}",
        )
    console.print(summary)
    presses = sum(r.presses for r in results)
    sim_time = sum(r.sim_time for r in results)
    console.print(f"{presses} presses, {sim_time:.1f} s simulated")


@app.command()
def reach(
    out: str = typer.Option("pianohand-out/reach", help="Folder for reach.csv and reach.png."),
    base: str = typer.Option("C4", help="Lower key of every finger pair."),
    max_interval: int = typer.Option(24, min=1, max=48, help="Widest interval tried (semitones)."),
    hand: str = typer.Option("builtin", help="Hand model: builtin or menagerie."),
) -> None:
    """Reachability of the hand (thesis §3.8.4): finger-pair spans, chords, crossings."""
    try:
        base_note = parse_note(base)
        folder = Path(out)
        targets = {"csv": folder / "reach.csv", "png": folder / "reach.png"}
        names = {"csv": "--out's reach.csv", "png": "--out's reach.png"}
        with Outputs(targets, names, force=True) as outputs:
            table = reach_table(HandIK(build_scene(hand=hand)), base_note, max_interval)
            write_csv(table, outputs.path("csv"))
            write_heatmap(table, outputs.path("png"))
    except PianohandError as exc:
        _fail(exc)
    except KeyboardInterrupt:
        _fail(
            PianohandError(
                "interrupted: nothing was written (reach.csv and reach.png appear only when the run finishes)"
            )
        )
    except OSError as exc:
        _fail(PianohandError(f"cannot write to {out}: {exc.strerror}; choose another --out folder"))
    t = Table(title=f"finger pairs from {note_name(base_note)}: widest interval (semitones)")
    for col in ("fingers", "to a white key", "to a black key", "comfortably"):
        t.add_column(col, justify="right")
    for p in table.pairs:
        t.add_row(f"{p.low}-{p.high}", str(p.widest_white), str(p.widest_black), str(p.widest_comfortable))
    console.print(t)
    for f, k in table.crossings.items():
        console.print(f"finger {f} over the thumb: " + (f"up to {k} semitones below it" if k else "not possible"))
    for name, (ok, reason) in table.chords.items():
        console.print(f"{name}: " + ("reachable" if ok else f"not reachable — {reason}"))
    console.print(f"wrote {folder / 'reach.csv'} and {folder / 'reach.png'}")


@app.command()
def collect(
    out: str = typer.Argument(..., help="CSV file to write (appended as it goes)."),
    count: int = typer.Option(1000, min=1, max=10_000_000, help="Number of press attempts in the file when done."),
    fingers: str = typer.Option("th,ff,mf,rf,lf", help="Fingers, comma-separated (1-5 or th..lf)."),
    keys: str = typer.Option("C4,D4,E4,F4,G4", help="Keys, comma-separated."),
    seed: int = typer.Option(0, min=0, help="Seed: attempt i draws from (seed, i)."),
    workers: int = typer.Option(
        1, min=1, max=MAX_WORKERS, help="Processes (with --ray and no cluster: a local Ray's CPUs)."
    ),
    resume: bool = typer.Option(False, "--resume", help="Continue an existing file made with the same settings."),
    ray: bool = typer.Option(False, "--ray", help="Press on Ray: RAY_ADDRESS's cluster, else a local Ray."),
    ray_address: Optional[str] = typer.Option(None, help="Press on the Ray cluster at this address."),
    keyboard: str = typer.Option("53-72", help="Keyboard range to simulate (the keys are the same on every preset)."),
    hand: str = typer.Option("builtin", help="Hand model: builtin or menagerie."),
    j2_range: Optional[str] = typer.Option(None, help="J2 targets drawn uniformly from LOW,HIGH (rad; default 0,π/2)."),
    j3_range: Optional[str] = typer.Option(None, help="J3 targets drawn uniformly from LOW,HIGH (rad; default 0,π/2)."),
    j4_range: Optional[str] = typer.Option(None, help="Thumb THJ4 targets from LOW,HIGH (rad; default 0.55,1.22173)."),
    time_range: Optional[str] = typer.Option(None, help="time_from_start from LOW,HIGH (s; default 0.2,1.75)."),
) -> None:
    """Collect random single-waypoint presses and what they sounded (thesis §3.7.1)."""
    try:
        ranges = {
            name: values.pair(value, f"--{name.replace('_', '-')}")
            for name, value in (
                ("j2_range", j2_range),
                ("j3_range", j3_range),
                ("j4_range", j4_range),
                ("time_range", time_range),
            )
            if value is not None
        }
        settings = CollectSettings(
            fingers=tuple(f.strip() for f in fingers.split(",") if f.strip()),
            keys=tuple(parse_note(k) for k in keys.split(",") if k.strip()),
            seed=seed,
            hand=hand,
            keyboard=keyboard,
            **ranges,
        )

        kb = Keyboard.parse(keyboard)
        for k in settings.keys:
            kb.key(k)

        done = len(existing_attempts(out)) if resume and Path(out).is_file() and Path(out).stat().st_size else 0
        with _progress() as bar:
            task = bar.add_task("pressing", total=count, completed=min(done, count))
            for _ in run_collect(
                out, settings, count, workers=workers, resume=resume, ray=ray, ray_address=ray_address
            ):
                bar.advance(task)
    except PianohandError as exc:
        _fail(exc)
    except KeyboardInterrupt:
        _fail(PianohandError(f"interrupted: {out} keeps every finished press; continue with --resume"))
    console.print(f"{out}: {count} attempts")


@app.command()
def play(
    song: Optional[str] = typer.Argument(
        None, help="MIDI file, or a JSON list of PressGoals (default: the bundled Alle meine Entchen)."
    ),
    out: Optional[str] = typer.Option(
        None, "--out", help="Folder for played.mid and report.json (default: pianohand-out/<song name>/)."
    ),
    tempo: str = typer.Option(
        "score",
        help="score (as written; slowed only where the hand needs it, each place reported), "
        "max (as fast as the hand can, uniformly), or a BPM.",
    ),
    strict: bool = typer.Option(
        False,
        "--strict",
        help="Fail at the first place the hand cannot play in time, naming it, instead of slowing down.",
    ),
    uniform: bool = typer.Option(
        False, "--uniform", help="Slow the whole piece by one factor where the hand needs it (the thesis' scaling)."
    ),
    rehearse: Optional[bool] = typer.Option(
        None,
        "--rehearse/--no-rehearse",
        help="Simulate each chord whose fingers "
        "stand off their press poses alone first: measured delays and holds, "
        "another fingering if it does not sound cleanly (default: when a piece "
        "has at most 32 such chords).",
    ),
    practice: int = typer.Option(
        PRACTICE_RUNS,
        "--practice",
        min=1,
        max=MAX_PRACTICE_RUNS,
        help="Runs of practice in simulation: each presses every note louder or softer, earlier or later, by what "
        "the run before played; the best run is the performance (1: play once, uncorrected).",
    ),
    track: Optional[str] = typer.Option(None, help="Play one track: its index or name (default: all but drums)."),
    channel: Optional[int] = typer.Option(None, min=0, max=15, help="Play one MIDI channel."),
    transpose: int = typer.Option(0, min=-127, max=127, help="Semitones to shift every note."),
    fit: bool = typer.Option(False, "--fit", help="Shift by octaves so the most notes fit the keyboard."),
    fingering: Optional[str] = typer.Option(
        None, help="PIG-style fingering file (default: song.txt beside the MIDI, if any; otherwise computed)."
    ),
    model: Optional[str] = typer.Option(None, help="Press model file (default: the shipped one for the hand)."),
    hand: str = typer.Option("builtin", help="Hand model: builtin or menagerie."),
    hands: str = typer.Option(
        "auto",
        help="Which hands play: both, right or left (one hand plays what it can, the rest skipped and listed), or "
        "auto (both where the file gives notes to both or one hand cannot hold its chords, else the right hand).",
    ),
    keyboard: str = typer.Option(
        "auto", help="Keys to simulate: auto (the piece's range and 7 keys either side), a preset or a range."
    ),
    plot: Optional[str] = typer.Option(None, help="Write a planned-vs-played piano roll PNG here."),
    audio: Optional[str] = typer.Option(None, help="Write what the hand played as a WAV file here."),
    video: Optional[str] = typer.Option(None, help="Render an MP4 of the hand here (MUJOCO_GL=egl when headless)."),
    port: Optional[str] = typer.Option(
        None, help="Send the events live to this MIDI output port, paced to real time (`pianohand ports` lists them)."
    ),
    view: bool = typer.Option(False, "--view", help="Replay the performance in MuJoCo's viewer (needs a display)."),
    force: bool = typer.Option(False, "--force", help="Overwrite existing outputs."),
) -> None:
    """Play a MIDI file with the simulated hand; write the MIDI it played and a report."""
    try:
        options = PlayOptions(
            tempo=values.tempo(tempo),
            strict=strict,
            uniform=uniform,
            rehearse=rehearse,
            practice=practice,
            track=values.track(track),
            channel=channel,
            transpose=transpose,
            fit=fit,
            fingering=fingering,
            model=model,
            hand=hand,
            hands=hands,
            keyboard=keyboard,
            force=force,
            plot=plot,
            audio=audio,
            video=video,
            port=port,
            view=view,
        )
        with _progress() as bar:  # a bar for each stage, on a terminal (pianohand.progress)
            perf = run_play(song, out, options, progress=Stages(bar))
    except PianohandError as exc:
        _fail(exc)
    except KeyboardInterrupt:
        _fail(PianohandError("interrupted: nothing was written (a run's outputs appear only when it finishes)"))
    except OSError as exc:
        _fail(PianohandError(f"{exc.filename}: {exc.strerror}; nothing was written"))

    r = perf.report
    t = Table(
        title=f"{Path(song).name if song else DEFAULT_SONG.name}: {r.notes_played} notes played of "
        f"{r.notes_written} written ({r.notes_planned} planned)"
    )
    t.add_column("measure")
    t.add_column("value", justify="right")
    rows = [
        ("note F1 vs the score (onsets ±50 ms)", f"{r.note_f1_50ms.f1:.3f}"),
        ("note F1 vs the score (±10 ms)", f"{r.note_f1_10ms.f1:.3f}"),
        ("note F1 vs the score, onsets and offsets (mir_eval)", f"{r.note_f1_offsets.f1:.3f}"),
        ("note F1 at the written times (unwarped)", f"{r.note_f1_unwarped.f1:.3f}"),
        ("key-press F1 at the written times (RoboPianist's)", f"{r.key_press_f1.f1:.3f}"),
        ("note F1 vs the plan (±50 ms)", f"{r.note_f1_plan_50ms.f1:.3f}"),
        ("frame F1 vs the score / the plan (100 Hz)", f"{r.frame_f1.f1:.3f} / {r.frame_f1_plan.f1:.3f}"),
        (
            "onset error median / p95 / max",
            f"{r.onset_error_ms['median']:.1f} / {r.onset_error_ms['p95']:.1f} / {r.onset_error_ms['max']:.1f} ms",
        ),
        (
            "offset error vs the score / the plan (median)",
            f"{r.offset_error_ms['median']:.1f} / {r.offset_error_plan_ms['median']:.1f} ms",
        ),
        (
            "held / written duration: median, notes under 0.8",
            f"{r.durations['median_ratio']:.2f}, {100 * r.durations['under_0.8']:.0f} %",
        ),
        ("velocity error (MAE)", f"{r.velocity_mae:.2f}"),
        ("tempo factor (played / written length)", f"{r.tempo_factor:.3f}"),
        ("tempo written / played (mean)", f"{r.written_tempo:.1f} / {r.played_tempo:.1f} BPM"),
        ("fastest uniform tempo the hand allows", f"{r.fastest_tempo:.1f} BPM"),
        ("skipped notes", ", ".join(f"{v} {k}" for k, v in r.skipped.items()) or "none"),
        *(
            (
                f"{side} hand: notes played / onset median / velocity MAE",
                f"{h['recall_50ms']:.3f} of {h['written']} / {h['onset_error_ms']['median']:.1f} ms / "
                f"{h['velocity_mae']:.2f}",
            )
            for side, h in (r.by_hand.items() if len(r.by_hand) > 1 else ())
        ),
        *(
            (
                (
                    "sustain pedal: changes played / planned, timing median",
                    f"{r.pedal['matched']} / {r.pedal['planned']} ({r.pedal['played']} sensed), "
                    f"{r.pedal['error_ms']['median']:.1f} ms",
                ),
            )
            if r.pedal
            else ()
        ),
        *(
            (("FAULT: the hands touched", f"{len(r.hands_touched)} times, first at {r.hands_touched[0]:.2f} s"),)
            if r.hands_touched
            else ()
        ),
        (
            "planning / simulation",
            f"{r.planning_seconds:.2f} s / {r.simulation_seconds:.2f} s ({r.realtime_factor:.1f}x real time)",
        ),
    ]
    practice = perf.info.get("practice")
    if practice is not None and len(practice.runs) > 1:
        maes = " → ".join(f"{run.velocity_mae:.1f}" for run in practice.runs)
        rows.append(
            (
                "practice: runs, the one performed",
                f"{len(practice.runs)}, run {practice.chosen + 1} (velocity MAE {maes}; "
                f"{practice.planning_seconds:.1f} s planning, {practice.simulation_seconds:.1f} s simulation in all)",
            )
        )
    for k, v in rows:
        t.add_row(k, v)
    console.print(t)
    for s in perf.plan.skipped:
        console.print(f"skipped: {s.reason} (at {s.note.onset:.2f} s)")
    repaired = perf.score.repaired
    if repaired:
        console.print(
            f"{len(repaired)} notes the file gives no length or no end: played as the shortest note, or held to "
            f"their key's next note-on; the first: {repaired[0].reason} (report.json lists them)"
        )
    refingered = [a for a in perf.plan.adjustments if a.kind == "refingered"]
    if refingered:
        console.print(
            f"{len(refingered)} chords fingered otherwise than given or first chosen; the first: "
            f"{refingered[0].message} (report.json lists them all)"
        )
    slowed = [a for a in perf.plan.adjustments if a.kind == "slowed"]
    if slowed:
        asked = "written" if perf.plan.tempo_mode == "score" else f"at {options.tempo:g} BPM"
        console.print(
            f"{len(slowed)} chords played later than {asked}, where the hand needs the time (tempo factor "
            f"{perf.plan.tempo_factor:.2f}); the first: {slowed[0].message} (report.json lists them all)"
        )
    elif perf.plan.tempo_factor > 1.0 + 1e-9 and perf.plan.tempo_mode in ("score", "bpm"):
        console.print(
            f"slowed down uniformly to {r.played_tempo:.1f} BPM ({perf.plan.tempo_factor:.2f}x the written "
            "durations): the hand cannot play it faster"
        )
    untrained = perf.plan.untrained_chords
    if untrained and not perf.plan.rehearsed:
        console.print(
            f"{untrained} chords stand in poses the press model was not learned in; --rehearse "
            "simulates them first, may finger them otherwise or press them by the hand (slower planning)"
        )
    by_hand = perf.plan.hand_pressed
    if by_hand:
        console.print(f"{by_hand} chords pressed by the hand, the fingers held still (report.json lists them)")
    arm = [a for a in perf.plan.adjustments if a.kind == "arm"]
    if arm:
        console.print(
            f"{len(arm)} loud notes played with the arm; the first: {arm[0].message} (report.json lists them)"
        )
    if "audio" in perf.info:
        console.print(f"audio by the {perf.info['audio']}")
    console.print(f"wrote {', '.join(str(p) for p in perf.files.values())}")


@app.command()
def evaluate(
    paths: list[str] = typer.Argument(..., help="MIDI files and folders of them (searched recursively)."),
    out: str = typer.Option("pianohand-out/evaluate", help="Folder for the results and each piece's outputs."),
    workers: int = typer.Option(
        min(os.cpu_count() or 1, MAX_WORKERS),
        min=1,
        max=MAX_WORKERS,
        help="Local worker processes (default: the cores).",
    ),
    ray: bool = typer.Option(False, "--ray", help="Run on Ray: RAY_ADDRESS's cluster, else a local Ray."),
    ray_address: Optional[str] = typer.Option(None, help="Run on the Ray cluster at this address."),
    timeout: Optional[float] = typer.Option(
        None, help="Seconds a piece may take before it is stopped (its row says so)."
    ),
    resume: bool = typer.Option(False, "--resume", help="Go on with an interrupted run: skip the pieces with rows."),
    tempo: str = typer.Option("score", help="As `pianohand play --tempo`."),
    practice: int = typer.Option(PRACTICE_RUNS, min=1, max=MAX_PRACTICE_RUNS, help="As `pianohand play --practice`."),
    hand: str = typer.Option("builtin", help="Hand model: builtin or menagerie."),
    hands: str = typer.Option("auto", help="As `pianohand play --hands`."),
    keyboard: str = typer.Option("auto", help="As `pianohand play --keyboard`."),
    model: Optional[str] = typer.Option(None, help="Press model file (default: the shipped one for the hand)."),
    rolls: bool = typer.Option(False, "--rolls", help="Write each piece's piano roll (roll.png) too."),
) -> None:
    """Play every MIDI file under PATHS as `pianohand play` would, in parallel; write each
    piece's outputs, results.csv and results.jsonl (a row as each piece ends), and summary.md."""
    try:
        options = PlayOptions(
            tempo=values.tempo(tempo), practice=practice, hand=hand, hands=hands, keyboard=keyboard, model=model
        )
        batch = Batch(workers=workers, ray=ray, ray_address=ray_address, timeout=timeout, resume=resume)
        with Progress(
            "[progress.description]{task.description}",
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[rate]}"),
            TimeRemainingColumn(),
            console=err_console,
        ) as bar:

            def progress(total: int, done: int):
                task = bar.add_task("pieces", total=total, completed=done, rate="")
                t0, notes = time.perf_counter(), [0]

                def tick(result) -> None:
                    notes[0] += result.notes
                    rate = f"{notes[0] / (time.perf_counter() - t0):.0f} notes/s"
                    bar.update(task, advance=1, rate=rate, description=result.piece.split("/")[-1][:24])

                return tick

            done = evaluate_repertoire(
                paths, out, replace(options, plot="roll.png") if rolls else options, batch, progress
            )
    except PianohandError as exc:
        _fail(exc)
    except KeyboardInterrupt:
        _fail(
            PianohandError(
                f"interrupted before the first piece: run the same command again (with --resume if {out} holds rows)"
            )
        )
    except OSError as exc:
        _fail(PianohandError(f"{exc.filename}: {exc.strerror}; the rows written are kept: fix it, then --resume"))
    t = Table(title=f"{len(done.rows)} pieces ({done.skipped} from an earlier run) in {done.wall:.1f} s")
    t.add_column("measure")
    t.add_column("value")
    for k, v in summary(done.rows):
        t.add_row(k, v)
    console.print(t)
    console.print(f"wrote {Path(out) / TABLE}, {Path(out) / RESULTS} and {done.summary}")


@app.command()
def experiment(
    name: str = typer.Argument(..., help="velocity, timing, note-values, trill, piece, localize, reach, or all."),
    reps: Optional[int] = typer.Option(None, min=1, max=10_000, help="Repetitions (default: the thesis' count)."),
    seed: int = typer.Option(
        2019, min=0, help="Seed of the keyboard placements (and the localization's hidden poses)."
    ),
    out: str = typer.Option("pianohand-out/experiments", help="Folder for NAME.csv, NAME.json and NAME.png."),
    quick: bool = typer.Option(
        False, "--quick", help="A small run that checks the outputs (one repetition, fewer targets)."
    ),
    docs: str = typer.Option("docs/results.md", help="With `all`: the results page to regenerate."),
) -> None:
    """Run an experiment of the thesis' chapter 4 (or all, regenerating docs/results.md)."""
    try:
        chosen = list(EXPERIMENTS.values()) if name == "all" else [find_experiment(name)]
        settings = Settings(out=Path(out), reps=reps, seed=seed, quick=quick)
        t0 = time.perf_counter()
        with _progress() as bar:
            for exp in chosen:
                task = bar.add_task(exp.name, total=exp.steps(settings) or None)
                summary = run_experiment(exp, settings, lambda n, task=task: bar.advance(task, n))
                console.print(
                    f"{exp.name}: wrote {Path(out) / summary['files']['csv']}, .json, .png "
                    f"({summary['wall_seconds']:.0f} s)"
                )
        if name == "all":
            page = write_results(out, docs)
            console.print(f"all experiments: {time.perf_counter() - t0:.0f} s; wrote {page}")
    except PianohandError as exc:
        _fail(exc)
    except KeyboardInterrupt:
        _fail(PianohandError("interrupted: each experiment that finished keeps its files; run the others again"))
    except OSError as exc:
        _fail(PianohandError(f"cannot write the outputs: {exc.strerror} ({exc.filename}); choose another --out"))


@app.command()
def ports() -> None:
    """List the MIDI output ports `pianohand play --port` can send to."""
    try:
        names = list_ports()
    except PianohandError as exc:
        _fail(exc)
    console.print("\n".join(names) if names else "no MIDI output ports")


@app.command("train-mdn")
def train_mdn(
    data: str = typer.Argument(..., help="Collection CSV from `pianohand collect`."),
    out: str = typer.Option(..., "--out", help="Model file to write."),
    components: int = typer.Option(5, min=1, max=64, help="Gaussian components of each MDN."),
    hidden: int = typer.Option(64, min=1, max=4096, help="Hidden width of each MDN."),
    epochs: int = typer.Option(400, min=1, max=100_000, help="Most epochs (early stopping usually ends sooner)."),
    seed: int = typer.Option(0, min=0, help="Seed of the split, initialisation and batches."),
    hand: str = typer.Option("builtin", help="Hand the data must come from: builtin or menagerie."),
    calibrate: bool = typer.Option(True, help="Simulate the most likely presses and store what they played."),
    base: Optional[str] = typer.Option(
        None,
        "--base",
        help="A model file whose networks are kept for the fingers and key colours the data does not press "
        "(e.g. black-key networks added to a white-key model); may be --out.",
    ),
) -> None:
    """Train the press models (an MDN and a duration regressor per finger, per key colour the
    data presses) from collected data, then calibrate them in simulation."""
    try:
        t0 = time.perf_counter()
        if same_file(out, data):
            raise PianohandError(f"--out names the data {data}: write the model elsewhere")
        _model_out(out)
        pressed = load_press_data(data)
        if pressed.header.get("hand", "builtin") != hand:
            raise PianohandError(
                f"{data} was collected with the {pressed.header.get('hand')!r} hand, not {hand!r}: "
                "collect data with this hand or pass --hand"
            )
        kept = PressModel.load(base, hand=hand).contents if base else None
        if kept is not None:
            check_alike(kept, pressed.header)  # before the minutes of training, not after
        contents, metrics = train(
            pressed, TrainSettings(components=components, hidden=hidden, epochs=epochs, seed=seed)
        )
        contents = merged(kept, contents) if kept is not None else contents
        alone = sorted(set(contents.get("black", {})) - set(contents["fingers"]))
        if alone:
            raise PianohandError(
                f"{data} presses finger {alone[0]} on black keys only: collect white keys too, "
                "or give --base MODEL to keep a model's white-key networks"
            )
        trained = time.perf_counter() - t0
        if calibrate:
            with _progress() as bar:
                task = bar.add_task("calibrating", total=None)
                contents = calibrate_contents(contents, progress=lambda: bar.advance(task))
        save(contents, out)
    except PianohandError as exc:
        _fail(exc)
    except KeyboardInterrupt:
        _fail(
            PianohandError(
                f"interrupted: {out} was not written (a model appears only when training and calibration finish)"
            )
        )
    except OSError as exc:
        _fail(PianohandError(f"cannot write {out}: {exc.strerror}"))
    table = Table(title=f"press models (trained in {trained:.1f} s, {time.perf_counter() - t0:.1f} s in all)")
    for col in (
        "finger",
        "keys",
        "rows",
        "sounded",
        "velocity range",
        "test NLL",
        "velocity MAE*",
        "delay median (ms)",
        "delay p95 (ms)",
        "all presses: median / p95",
        "epochs",
    ):
        table.add_column(col, justify="right")
    for m in metrics:
        table.add_row(
            m.finger,
            "black" if m.black else "white",
            str(m.rows),
            str(m.sounded),
            f"{m.velocity_range[0]}-{m.velocity_range[1]}",
            f"{m.test_nll:.3f}",
            f"{m.velocity_mae:.2f}",
            f"{m.duration_median_ms:.2f}",
            f"{m.duration_p95_ms:.2f}",
            f"{m.duration_all_median_ms:.1f} / {m.duration_all_p95_ms:.1f}",
            str(m.epochs),
        )
    console.print(table)
    console.print(
        "* on the test presses (held out from training and early stopping), judged by a forward model of the data; "
        "`python scripts/velocity_precision.py` measures it in simulation. Delay: held-out presses above "
        "velocity 1 (the sensor's floor, where keys creep through the switches), and all of them"
    )
    if "calibration" in contents:
        _print_calibration(contents["calibration"])
    console.print(f"wrote {out}")


@app.command("calibrate")
def calibrate_model(
    model: str = typer.Argument(..., help="Press model file (from `pianohand train-mdn`)."),
    out: Optional[str] = typer.Option(None, "--out", help="Model file to write (default: MODEL, replaced whole)."),
    step: int = typer.Option(INPUT_STEP, min=1, max=127, help="MIDI velocity between the MDN inputs calibrated."),
) -> None:
    """Calibrate a press model again in simulation: what its most likely presses play over
    each finger's white and black reference keys (the networks are kept)."""
    try:
        t0 = time.perf_counter()
        _model_out(out or model)
        contents = PressModel.load(model).contents
        with _progress() as bar:
            task = bar.add_task("calibrating", total=None)
            settings = CalibrationSettings(step=step)
            contents = calibrate_contents(contents, settings, progress=lambda: bar.advance(task))
        save(contents, out or model)
    except PianohandError as exc:
        _fail(exc)
    except KeyboardInterrupt:
        _fail(PianohandError(f"interrupted: {out or model} is as it was"))
    except OSError as exc:
        _fail(PianohandError(f"cannot write {out or model}: {exc.strerror}"))
    _print_calibration(contents["calibration"])
    console.print(f"wrote {out or model} (calibrated in {time.perf_counter() - t0:.0f} s)")


def _model_out(out: str) -> None:
    """Refuse a model path that cannot be written, before the work that makes the model."""
    if Path(out).is_dir():
        raise PianohandError(f"--out names the folder {out}: give a model file path")


def _print_calibration(calibration: dict) -> None:
    cal = Table(title="calibration: most likely presses simulated")
    for col in ("finger", "keys", "velocities played", "mean |played - asked| over them"):
        cal.add_column(col, justify="right")
    for black in (False, True):
        if black and "black" not in calibration:
            continue
        for code, r in calibration_summary(calibration, black).items():
            cal.add_row(code, "black" if black else "white", f"{r['low']}-{r['high']}", f"{r['mae']:.2f}")
    console.print(cal)


def run() -> None:  # pragma: no cover - entry point helper
    app()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(app())
