"""How a piece is played (:class:`PlayOptions`), and the check of every option that does not
depend on the piece, made once before any work (:func:`check_options`): ``pianohand play``
makes it before it reads the file, ``pianohand evaluate`` before its first piece."""

from __future__ import annotations

from dataclasses import dataclass

from pianohand import values
from pianohand.errors import ConfigError
from pianohand.fileio import read_input
from pianohand.hand.menagerie import find_menagerie_xml
from pianohand.hand.models import HAND_MODELS
from pianohand.hand.rail import SIDES
from pianohand.keyboard.layout import Keyboard
from pianohand.plan.checks import check_keys
from pianohand.practice import MAX_RUNS, RUNS
from pianohand.press.model import PressModel


@dataclass(frozen=True)
class PlayOptions:
    tempo: "str | float" = "score"
    strict: bool = False
    uniform: bool = False  # slow the whole piece by one factor (the thesis' scaling), not only where needed
    rehearse: bool | None = None  # rehearse chords off their press poses (pianohand.rehearse); None: if few
    practice: int = RUNS  # runs of practice in simulation, the best performed (pianohand.practice); 1: none
    track: "int | str | None" = None
    channel: int | None = None
    transpose: int = 0
    fit: bool = False
    fingering: str | None = None
    model: str | None = None
    hand: str = "builtin"
    hands: str = "auto"  # both, right or left (one hand plays what it can), auto: hands_needed
    keyboard: str = "auto"  # or a preset / range
    force: bool = False
    plot: str | None = None  # piano-roll PNG
    audio: str | None = None  # WAV
    video: str | None = None  # MP4
    port: str | None = None  # live MIDI output port
    view: bool = False  # replay in the interactive viewer
    video_fps: float = 30.0


def check_options(options: PlayOptions) -> None:
    """Every option of ``options`` that does not depend on the piece, checked: the tempo,
    the runs of practice, the hand model (and, for the Menagerie's, that its files are
    there), the hands, an explicit keyboard (its range and the keys the press poses need),
    the model file (that it is one to read: :func:`load_model` loads it); a ConfigError
    naming the first option that is wrong."""
    values.tempo(options.tempo)
    values.integer(options.practice, "--practice", 1, MAX_RUNS)
    if options.hands not in ("auto", *SIDES):
        raise ConfigError(f"unknown --hands {options.hands!r}: choose auto, {', '.join(SIDES)}")
    hand = str(options.hand).strip().lower()
    if hand not in HAND_MODELS:
        raise ConfigError(f"unknown --hand {options.hand!r}: choose one of {', '.join(HAND_MODELS)}")
    sides = (
        ("right", "left") if options.hands == "both" else ("right",) if options.hands == "auto" else (options.hands,)
    )
    if hand == "menagerie":
        for side in sides:
            find_menagerie_xml(side)
    if options.keyboard != "auto":
        keyboard = Keyboard.parse(str(options.keyboard))
        for side in sides:
            check_keys(keyboard, side)
    if options.model:
        read_input(options.model, "press model", "give a model from `pianohand train-mdn`, or leave out --model")
    if options.port and (options.video or options.view):
        raise ConfigError("--port plays live and keeps no frames: render --video or --view in a separate run")


def load_model(options: PlayOptions) -> PressModel:
    """The press model ``options`` play with (``--model``, else the shipped one for the hand),
    loaded and checked for the hand (:meth:`~pianohand.press.model.PressModel.load`)."""
    return PressModel.load(options.model, hand=options.hand) if options.model else PressModel.default(options.hand)
