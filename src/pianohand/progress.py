"""Progress of long work as it goes: planning, simulating, rendering.

A *progress* (:data:`Progress`) is a function ``progress(description, total)`` called as a
stage begins; it returns the function to call as each of the stage's ``total`` steps is done
(a chord placed or moved into, a second simulated, a frame rendered). None reports nothing.
:class:`Stages` shows one as rich progress bars.
"""

from __future__ import annotations

from typing import Callable

Advance = Callable[[], None]
Progress = Callable[[str, int], Advance]


def nothing() -> None:
    """An advance that reports nothing."""


def advance(progress: Progress | None, description: str, total: int) -> Advance:
    """The stage ``description`` of ``total`` steps begun on ``progress``: the function to
    call at each step (one that does nothing when ``progress`` is None)."""
    return progress(description, total) if progress is not None else nothing


def labelled(progress: Progress | None, label: str) -> Progress | None:
    """``progress`` with ``label`` added to each stage's description: "planning (right hand)",
    then "planning (right hand, run 2 of 3)"."""
    if progress is None:
        return None
    return lambda description, total: progress(_label(description, label), total)


def _label(description: str, label: str) -> str:
    return f"{description[:-1]}, {label})" if description.endswith(")") else f"{description} ({label})"


class Stages:
    """A :data:`Progress` shown on ``bar`` (a ``rich.progress.Progress``) when its console
    is a terminal: a bar per stage, a stage begun again (a planner builds a piece anew)
    refilling its bar. Elsewhere (a pipe, a log file) nothing, as a bar cannot redraw there:
    the output of a run that fails is its one error line."""

    def __init__(self, bar):
        self.bar = bar
        self._tasks: dict[str, int] = {}

    def __call__(self, description: str, total: int) -> Advance:
        if not self.bar.console.is_terminal:
            return nothing
        task = self._tasks.get(description)
        if task is None:
            task = self._tasks[description] = self.bar.add_task(description, total=total)
        else:
            self.bar.reset(task, total=total)
        return lambda: self.bar.advance(task)
