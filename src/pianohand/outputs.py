"""A run's output files, which appear together or not at all.

:class:`Outputs` checks the paths before any work is done (no two outputs on one path, none
on an input, none existing unless forced, every folder writable), hands out staging paths
in hidden folders beside the targets, and on :meth:`~Outputs.commit` moves them all into
place with SIGINT and SIGTERM held back; a run that fails or is interrupted leaves nothing.
"""

from __future__ import annotations

import os
import shutil
import signal
import tempfile
from pathlib import Path
from typing import Iterable

from pianohand.errors import ConfigError
from pianohand.fileio import same_file

STAGING = ".pianohand-"  # the prefix of the hidden folders outputs are written in until they are moved
#: The signals held back while the outputs are moved into place: none lands alone.
HELD = {signal.SIGINT, signal.SIGTERM}


class Outputs:
    """Output files by name (e.g. ``{"midi": out/played.mid}``), each with the option
    that names it (for messages)."""

    def __init__(
        self, targets: dict[str, Path], options: dict[str, str], inputs: Iterable[Path] = (), force: bool = False
    ):
        self.targets = {k: Path(p) for k, p in targets.items()}
        self.options = options
        names = list(self.targets)
        for i, a in enumerate(names):
            for b in names[i + 1 :]:
                if same_file(self.targets[a], self.targets[b]):
                    raise ConfigError(
                        f"{options[a]} and {options[b]} both name {self.targets[a]}: give each output its own path"
                    )
            for src in inputs:
                if src is not None and same_file(self.targets[a], Path(src)):
                    raise ConfigError(f"{options[a]} names the input {src}: write the outputs elsewhere")
            if self.targets[a].is_dir():
                raise ConfigError(f"{options[a]} names the folder {self.targets[a]}: give a file path")
        existing = [p for p in self.targets.values() if p.exists()]
        if existing and not force:
            raise ConfigError(f"{existing[0]} exists: pass --force to overwrite it, or choose another --out")
        self._stages: dict[Path, Path] = {}
        self._made: list[Path] = []

    def __enter__(self) -> "Outputs":
        try:
            for key, target in self.targets.items():
                self._stage(key, target.parent)
        except BaseException:
            self.discard()
            raise
        return self

    def __exit__(self, kind, value, tb) -> None:
        if kind is None:
            self.commit()
        else:
            self.discard()

    def _stage(self, key: str, folder: Path) -> None:
        if folder in self._stages:
            return
        missing = [p for p in (folder, *folder.parents) if not p.exists()]
        try:
            folder.mkdir(parents=True, exist_ok=True)
            self._made += reversed(missing)  # made from the top down; removed bottom up
            self._stages[folder] = Path(tempfile.mkdtemp(prefix=STAGING, dir=folder))
        except OSError as exc:
            raise ConfigError(
                f"cannot write {self.options[key]} {self.targets[key]} ({exc.strerror}): choose another path"
            ) from None

    def path(self, key: str) -> Path:
        """Where to write output ``key`` now (it moves to its target on commit)."""
        target = self.targets[key]
        return self._stages[target.parent] / target.name

    def commit(self) -> None:
        """Move every written output to its target, SIGINT and SIGTERM held back until all are moved."""
        blocked = hasattr(signal, "pthread_sigmask")
        if blocked:
            old = signal.pthread_sigmask(signal.SIG_BLOCK, HELD)
        try:
            for key, target in self.targets.items():
                staged = self.path(key)
                if staged.exists():
                    os.replace(staged, target)
        finally:
            self._clean()
            if blocked:
                signal.pthread_sigmask(signal.SIG_SETMASK, old)

    def discard(self) -> None:
        """Remove what was written and the folders made for it."""
        self._clean()
        for folder in reversed(self._made):
            try:
                folder.rmdir()
            except OSError:
                pass

    def _clean(self) -> None:
        for stage in self._stages.values():
            shutil.rmtree(stage, ignore_errors=True)
        self._stages.clear()
