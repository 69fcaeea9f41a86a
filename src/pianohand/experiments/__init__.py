"""The thesis' chapter 4 in simulation: one experiment per section, each writing a CSV of
raw results, a JSON summary computed from that CSV and a PNG in the style of the
thesis' figure (``pianohand experiment NAME``); :mod:`.results` turns the summaries into
``docs/results.md``."""

from __future__ import annotations

from pianohand.errors import ConfigError
from pianohand.experiments import localize, note_values, piece, reach, timing, trill, velocity
from pianohand.experiments.base import Experiment, Settings, run

EXPERIMENTS: dict[str, Experiment] = {
    e.name: e
    for e in (
        velocity.EXPERIMENT,
        timing.EXPERIMENT,
        note_values.EXPERIMENT,
        trill.EXPERIMENT,
        piece.EXPERIMENT,
        localize.EXPERIMENT,
        reach.EXPERIMENT,
    )
}


def experiment(name: str) -> Experiment:
    """The experiment called ``name``; a ConfigError listing the names otherwise."""
    try:
        return EXPERIMENTS[name]
    except KeyError:
        raise ConfigError(f"no experiment {name!r}: choose one of {', '.join(EXPERIMENTS)} or all") from None


__all__ = ["EXPERIMENTS", "Experiment", "Settings", "experiment", "run"]
