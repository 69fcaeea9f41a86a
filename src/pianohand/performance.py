"""Playing a file end to end: load, plan, simulate, evaluate, write the results.

:func:`play` is what ``pianohand play`` runs; notebooks may call it too, or the stages it
chains (``load_score``, :class:`~pianohand.plan.Planner`, :func:`~pianohand.sim.simulate`,
:func:`~pianohand.evaluation.evaluate`).
"""

from __future__ import annotations

import json
import math
import os
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import matplotlib
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from pianohand.assets import asset
from pianohand.errors import ConfigError
from pianohand.evaluation import Report, evaluate
from pianohand.fileio import atomic_open
from pianohand.hand.fingers import reference_span
from pianohand.hand.rail import SIDES
from pianohand.keyboard.notes import is_black, note_name
from pianohand.live import play_live
from pianohand.options import PlayOptions, check_options, load_model
from pianohand.outputs import Outputs
from pianohand.plan import Plan, Planner
from pianohand.plan.two_hands import TwoHandPlanner
from pianohand.practice import Practice, practise
from pianohand.progress import advance
from pianohand.render import render_audio, render_video
from pianohand.scene import Scene, build_scene
from pianohand.score.hands import hands_needed
from pianohand.score.load import load_score
from pianohand.score.score import Score, fit_to_range
from pianohand.sim import Recording
from pianohand.version import __version__

DEFAULT_SONG = asset("songs", "alle_meine_entchen.mid")
KEYBOARD_MARGIN = 7  # semitones simulated beyond a piece's lowest and highest notes (the hand's reach past its key)
LOWEST, HIGHEST = 21, 108  # the 88-key piano


@dataclass
class Performance:
    score: Score
    plan: Plan
    recording: Recording
    report: Report
    files: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)


def _sides(side: str) -> tuple[str, ...]:
    return ("right", "left") if side == "both" else (side,)


def keyboard_for(score: Score, margin: int = KEYBOARD_MARGIN, sides: tuple[str, ...] = ("right",)) -> str:
    """The key range to simulate for ``score``: its notes and ``margin`` semitones either
    side, and the keys the press poses of the hands ``sides`` are solved over (every pose
    of the plan is one of them, slid along the keyboard), widened to white keys (a
    keyboard starts and ends on one), within the 88 keys (keys the hand cannot come near
    need no simulating)."""
    pitches = [n.pitch for n in score.notes if LOWEST <= n.pitch <= HIGHEST]
    if not pitches:
        return f"{LOWEST}-{HIGHEST}"
    spans = [reference_span(s) for s in sides]
    first, last = min(a for a, _ in spans), max(b for _, b in spans)
    low = max(LOWEST, min(min(pitches) - margin, first))
    high = min(HIGHEST, max(max(pitches) + margin, last))
    while is_black(low):
        low -= 1
    while is_black(high):
        high += 1
    return f"{low}-{high}"


def default_out(song: Path) -> Path:
    return Path("pianohand-out") / song.stem


def play(
    song: str | Path | None = None, out: str | Path | None = None, options: PlayOptions = PlayOptions(), progress=None
) -> Performance:
    """Play ``song`` (default: the bundled Alle meine Entchen) and write ``played.mid``
    and ``report.json`` (and the piano roll, audio and video, if asked) into ``out``.
    The outputs appear together when the run ends, or not at all (:class:`Outputs`);
    existing ones are refused unless ``options.force``. ``progress`` is told of each stage
    as it goes: preparing, planning, simulating, rendering (:mod:`pianohand.progress`)."""
    check_options(options)
    if options.view:
        _need_display()
    song = Path(song) if song is not None else DEFAULT_SONG
    out = Path(out) if out is not None else default_out(song)
    targets = {"midi": out / "played.mid", "report": out / "report.json"}
    names = {"midi": "--out's played.mid", "report": "--out's report.json"}
    for key in ("plot", "audio", "video"):
        if getattr(options, key):
            targets[key], names[key] = Path(getattr(options, key)), f"--{key}"
    inputs = [Path(p) for p in (song, options.fingering, options.model) if p]
    with Outputs(targets, names, inputs, options.force) as outputs:
        perf, scene = _perform(song, options, progress, outputs)
    perf.files = targets
    if options.view:  # after the outputs are in place: closing the viewer loses nothing
        view(scene, perf.recording)
    return perf


def _perform(song: Path, options: PlayOptions, progress, outputs: Outputs) -> tuple[Performance, Scene]:
    """Load, plan, simulate, evaluate; write every output to its staging path."""
    prepared = advance(progress, "preparing", 3)  # the score read, the scene built, the planner made
    score = load_score(
        song, track=options.track, channel=options.channel, transpose=options.transpose, fingering=options.fingering
    )
    prepared()
    if options.fit:
        score = fit_to_range(score, LOWEST, HIGHEST, fit=True)
    side = hands_needed(score) if options.hands == "auto" else options.hands
    if side not in SIDES:
        raise ConfigError(f"unknown --hands {options.hands!r}: choose auto, {', '.join(SIDES)}")
    keyboard = keyboard_for(score, sides=_sides(side)) if options.keyboard == "auto" else options.keyboard
    scene = build_scene(keyboard=keyboard, hand=options.hand, side=side)
    prepared()
    model = load_model(options)
    if side == "both":
        planner = TwoHandPlanner(scene, model, rehearse=options.rehearse)
    else:  # one hand plays what it can of every note
        planner = Planner(scene, model, rehearse=options.rehearse)
    prepared()
    frames = options.video_fps if options.video else (60.0 if options.view else None)
    practice = practise(
        planner,
        score,
        runs=options.practice,
        frame_rate=frames,  # None with --port: play() refuses it beside --video and --view
        progress=progress,
        tempo=options.tempo,
        strict=options.strict,
        uniform=options.uniform,
    )
    plan, recording = practice.plan, practice.recording
    if options.port:
        recording = play_live(plan, scene, options.port)
    report = evaluate(plan, recording)
    perf = Performance(score, plan, recording, report, info={"practice": practice})
    recording.save_midi(outputs.path("midi"))
    write_report(perf, outputs.path("report"), song, options, keyboard)
    if options.plot:
        plot_roll(plan, recording, outputs.path("plot"))
    if options.audio:
        perf.info["audio"] = render_audio(recording, outputs.path("audio"))
    if options.video and "qpos" in recording.info:
        written = {ei for _, ei, _, _ in report.matches}
        render_video(
            scene,
            recording.info["qpos"],
            recording.info["frame_rate"],
            outputs.path("video"),
            progress=progress("rendering", len(recording.info["qpos"])) if progress else None,
            sounding=[(a, b, p, k in written) for k, (a, b, p, _) in enumerate(recording.notes_played())],
        )
    return perf, scene


def _need_display() -> None:
    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        raise ConfigError("--view needs a display (none found): use --video out.mp4 instead")


def view(scene, recording) -> None:
    """Replay a recording's frames in MuJoCo's interactive viewer, in real time."""
    _need_display()
    import mujoco.viewer  # noqa: PLC0415  (needs a display: loaded only for --view)

    data = mujoco.MjData(scene.model)
    qpos, rate = recording.info.get("qpos"), recording.info.get("frame_rate", 60.0)
    if qpos is None:
        raise ConfigError("the recording has no frames to show")
    with mujoco.viewer.launch_passive(scene.model, data) as v:
        t0 = time.perf_counter()
        for k, q in enumerate(qpos):
            if not v.is_running():
                break
            data.qpos[:] = q
            mujoco.mj_forward(scene.model, data)
            v.sync()
            time.sleep(max(0.0, t0 + k / rate - time.perf_counter()))


def _clean(x):
    if isinstance(x, float):
        return None if not math.isfinite(x) else round(x, 6)
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    return x


def write_report(perf: Performance, path: Path, song: Path, options: PlayOptions, keyboard: str) -> None:
    """``report.json``: the metrics, the settings, every planned and played note, and the
    notes the file gave no length or no end, as they were played (:attr:`Score.repaired`)."""
    plan, rec = perf.plan, perf.recording
    data = {
        "song": str(song),
        "pianohand": __version__,
        "keyboard": keyboard,
        "hand": options.hand,
        "hands": sorted(plan.sides),  # the hands that played, whatever the score's labels
        "tempo_mode": plan.tempo_mode,
        "strict": options.strict,
        "uniform": options.uniform,
        "tempo_factor": plan.tempo_factor,
        "metrics": perf.report.to_dict(),
        "practice": _practice(perf.info.get("practice")),
        "planned": [
            {
                "onset": n.onset,
                "offset": n.offset,
                "pitch": n.note.pitch,
                "name": note_name(n.note.pitch),
                "finger": n.note.finger,
                "velocity": n.note.velocity,
                "press_start": n.press_start,
                "time_from_start": n.params.time_from_start,
                "shortened": n.shortened,
            }
            for n in plan.notes
        ],
        "played": [{"onset": a, "offset": b, "pitch": p, "velocity": v} for a, b, p, v in rec.notes_played()],
        "repaired": [
            {
                "onset": r.note.onset,
                "offset": r.note.offset,
                "pitch": r.note.pitch,
                "name": note_name(r.note.pitch),
                "kind": r.kind,
                "reason": r.reason,
            }
            for r in perf.score.repaired
        ],
        "pedal": {"planned": [list(iv) for iv in plan.pedal], "played": [list(iv) for iv in rec.pedal()]},
    }
    data["metrics"].pop("matches", None)
    with atomic_open(path, "w") as fh:
        json.dump(_clean(data), fh, indent=1)
        fh.write("\n")


def _practice(practice: Practice | None) -> dict | None:
    """The practice's runs for the report: which was performed, and what each played."""
    if practice is None:
        return None
    return {
        "runs": len(practice.runs),
        "performed": practice.chosen + 1,
        "planning_seconds": practice.planning_seconds,
        "simulation_seconds": practice.simulation_seconds,
        "by_run": [asdict(r) for r in practice.runs],
    }


def plot_roll(plan: Plan, recording: Recording, path: str | Path) -> None:
    """Target (outlined) and played (filled, shaded by velocity) piano roll, as thesis
    Fig. 4.13-4.15; the sustain pedal played shaded behind the notes."""
    fig = Figure(figsize=(10, 4))
    ax = fig.subplots()
    cmap = matplotlib.colormaps["viridis"]
    for a, b in recording.pedal():
        ax.axvspan(a, b, color="0.92", zorder=0)
    for on, off, p, v in plan.expected():
        ax.add_patch(Rectangle((on, p - 0.45), off - on, 0.9, fill=False, edgecolor="0.3", lw=1.0))
    for on, off, p, v in recording.notes_played():
        ax.add_patch(Rectangle((on, p - 0.3), off - on, 0.6, color=cmap(v / 127), alpha=0.85))
    pitches = [p for _, _, p, _ in plan.expected()] + [p for _, _, p, _ in recording.notes_played()]
    ax.set_xlim(0, max(plan.duration, recording.duration))
    ax.set_ylim(min(pitches) - 2, max(pitches) + 2)
    ax.set_yticks(sorted(set(pitches)), [note_name(p) for p in sorted(set(pitches))])
    ax.set_xlabel("time (s)")
    ax.set_title(
        f"{plan.score_name}: planned (outline) and played (fill, colour = velocity) at {plan.played_tempo:.0f} BPM",
        fontsize=9,
    )
    sm = ScalarMappable(cmap=cmap, norm=Normalize(0, 127))
    fig.colorbar(sm, ax=ax, label="MIDI velocity")
    fig.tight_layout()
    with atomic_open(path, "wb") as fh:
        fig.savefig(fh, format="png", dpi=110)
