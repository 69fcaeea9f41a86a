"""The settings an evaluation's rows were played with, kept beside them (``run.json``) so
that a resume plays the rest exactly as the first run played its part, or says why not.

They are the play options, the press model's bytes (its SHA-256: the file given, or the
shipped one for the hand) and pianohand's version: whatever changes what a piece plays.
How the pieces are run (workers, Ray, the timeout) may change between runs.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import asdict
from pathlib import Path

from pianohand.errors import ConfigError
from pianohand.fileio import atomic_open, read_text
from pianohand.options import PlayOptions
from pianohand.press.model import default_model_path
from pianohand.version import __version__

RUN = "run.json"
#: The option that sets each field, where it is not --<field>.
FLAGS = {"plot": "--rolls"}


def settings(options: PlayOptions) -> dict:
    """What plays the pieces under ``options``, as plain JSON values."""
    model = Path(options.model) if options.model else default_model_path(options.hand)
    data = {k: v for k, v in asdict(options).items() if k != "model"}
    data["model"] = {"path": os.path.realpath(model), "sha256": hashlib.sha256(model.read_bytes()).hexdigest()}
    return {"pianohand": __version__, "options": data}


def record(out: Path, options: PlayOptions) -> None:
    """Write ``out/run.json`` for a run that starts now."""
    with atomic_open(out / RUN, "w") as fh:
        json.dump(settings(options), fh, indent=1, sort_keys=True)
        fh.write("\n")


def check_same(out: Path, options: PlayOptions) -> None:
    """A ConfigError unless the run in ``out`` was played with these settings, naming the
    first that differs."""
    path = out / RUN
    fix = "resume with the options the run was started with, or choose another --out"
    try:
        kept = json.loads(read_text(path, "run record", fix))
    except json.JSONDecodeError:
        raise ConfigError(f"{path} is damaged (not JSON): {fix}") from None
    now = settings(options)
    if not isinstance(kept, dict) or not isinstance(kept.get("options"), dict):
        raise ConfigError(f"{path} is not the record of a pianohand evaluate run: {fix}")
    if kept.get("pianohand") != now["pianohand"]:
        raise ConfigError(f"{out} was played by pianohand {kept.get('pianohand')}, this is {now['pianohand']}: {fix}")
    for key, value in now["options"].items():
        was = kept["options"].get(key)
        if was != value:
            flag = FLAGS.get(key, f"--{key.replace('_', '-')}")
            if key == "model":
                was = was.get("path") if isinstance(was, dict) else was
                raise ConfigError(f"{out} was played with another press model ({was}) than {value['path']}: {fix}")
            raise ConfigError(f"{out} was played with {flag} {_text(was)}, not {_text(value)}: {fix}")


def _text(value) -> str:
    return "(none)" if value is None else str(value)
