"""The ``pianohand`` command line: thin wrappers over the library."""

from __future__ import annotations

import sys
from typing import Optional

import typer
from rich.console import Console
from rich.table import Table
from rich.text import Text

from pianohand import __version__
from pianohand.errors import PianohandError

app = typer.Typer(add_completion=False, no_args_is_help=True, help="A simulated Shadow Hand that plays the piano.")
console = Console()
err_console = Console(stderr=True)


def _fail(error: Exception) -> None:
    err_console.print(Text("error: ", style="bold red") + Text(str(error)), highlight=False, soft_wrap=True)
    raise typer.Exit(code=2)


def _version(value: bool) -> None:
    if value:
        console.print(f"pianohand {__version__}")
        raise typer.Exit()


@app.callback()
def main(
    version: Optional[bool] = typer.Option(None, "--version", callback=_version, is_eager=True, help="Print the version and exit."),
) -> None:
    """A simulated Shadow Dexterous Hand that plays the piano in MuJoCo."""


@app.command()
def info(
    keyboard: str = typer.Option("full", help="Keyboard preset (full, pc-200, 61, 76, 49, 88) or range like 36-84 or C2-C6."),
    hand: str = typer.Option("builtin", help="Hand model: builtin or menagerie."),
) -> None:
    """Print the scene: keyboard range, key count, hand, mount, DoF, actuators, timestep."""
    try:
        from pianohand.scene import build_scene

        facts = build_scene(keyboard=keyboard, hand=hand).describe()
    except PianohandError as exc:
        _fail(exc)
    table = Table(title="pianohand scene", show_header=False)
    for k, v in facts.items():
        table.add_row(k, str(v))
    console.print(table)


@app.command()
def localize(
    seed: int = typer.Option(0, help="Seed of the hidden keyboard pose."),
    keys: str = typer.Option("C3,C4,C5,C6", help="Keys to locate, comma-separated (at least 2)."),
    finger: str = typer.Option("ff", help="Finger that probes (1-5 or th, ff, mf, rf, lf)."),
    max_offset: float = typer.Option(0.05, help="Largest hidden offset of the keyboard (m)."),
    max_yaw_deg: float = typer.Option(10.0, help="Largest hidden yaw of the keyboard (degrees)."),
    keyboard: str = typer.Option("full", help="Keyboard preset or range."),
    hand: str = typer.Option("builtin", help="Hand model: builtin or menagerie."),
) -> None:
    """Find a keyboard hidden at a random pose by pressing keys, and print estimated vs true pose."""
    try:
        from pianohand.hand.fingers import parse_finger
        from pianohand.keyboard.notes import parse_note
        from pianohand.probe import localize_hidden_keyboard

        notes = [parse_note(k) for k in keys.split(",") if k.strip()]
        result = localize_hidden_keyboard(
            seed=seed, notes=notes, finger=parse_finger(finger), max_offset=max_offset,
            max_yaw=max_yaw_deg * 3.141592653589793 / 180, keyboard=keyboard, hand=hand,
        )
    except PianohandError as exc:
        _fail(exc)
    table = Table(title=f"keyboard localization (seed {seed})")
    for col in ("method", "x (mm)", "y (mm)", "yaw (deg)", "position error (mm)", "yaw error (deg)"):
        table.add_column(col, justify="right")
    t = result.true_pose
    table.add_row("true", f"{t.x * 1e3:.2f}", f"{t.y * 1e3:.2f}", f"{t.yaw * 180 / 3.141592653589793:.3f}", "", "")
    for name, est in (("two-key", result.two_key), (f"{len(result.located)}-key", result.n_key)):
        table.add_row(
            name, f"{est.x * 1e3:.2f}", f"{est.y * 1e3:.2f}", f"{est.yaw * 180 / 3.141592653589793:.3f}",
            f"{result.position_error(est) * 1e3:.3f}", f"{result.yaw_error(est) * 180 / 3.141592653589793:.4f}",
        )
    console.print(table)
    console.print(f"{result.presses} presses, {result.sim_time:.1f} s simulated")


def run() -> None:  # pragma: no cover - entry point helper
    app()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(app())
