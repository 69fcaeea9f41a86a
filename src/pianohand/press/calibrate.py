"""Calibrating a press model in simulation: what its most-likely presses really play.

For each finger, key colour and a grid of MDN input velocities, the most likely press is
simulated from the finger's press pose for that colour as the planner plays it — press to
the note-on, a gentle hold, lift back — and the played velocity, the delay to the note-on,
the delay from the lift to the note-off and the hold reference are recorded. The release is measured after
short holds too: a key may linger under a finger lifting soon after a fast press, so a
staccato note's lift must start earlier than a held one's. :meth:`PressModel.press_params`
then picks the input whose press played closest to the velocity asked for, and reports
that press's measured delays (:mod:`pianohand.press.calibration`), so a performance's
velocities and note times rest on simulated presses rather than on the networks'
interpolation alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

from pianohand.hand.fingers import REFERENCE_KEYS, parse_finger
from pianohand.keyboard.notes import is_black
from pianohand.press.collect import CollectSettings, PressAttempt, Presser, hover_settings
from pianohand.press.model import PressModel
from pianohand.press.profile import HOLD_PUSHES, LIFT_TIME
from pianohand.scene import build_scene

HOLD = 0.6  # s a calibrated press holds its key before the lift (it must stay down)
SHORT_HOLDS = (0.03, 0.15)  # s: shorter holds the release is measured after as well
INPUT_STEP = 2  # MIDI velocity between calibrated MDN inputs


@dataclass(frozen=True)
class CalibrationSettings:
    step: int = INPUT_STEP
    hold: float = HOLD
    lift_time: float = LIFT_TIME
    short_holds: tuple[float, ...] = SHORT_HOLDS


def calibrate(
    model: PressModel,
    presser: Presser,
    fingers: Sequence[str] | None = None,
    settings: CalibrationSettings = CalibrationSettings(),
    progress: Callable[[], None] | None = None,
) -> dict:
    """Per finger: the MDN inputs tried, and for each the velocity played, the delay to
    the note-on, the delay from the lift to the note-off (NaN: no note or not held), the
    hold reference of the press actuators and the push it needed (the first of
    HOLD_PUSHES that keeps the key down through every hold), measured over the finger's white reference
    key (``fingers``) and over its black one (``black``); and the release after each of
    ``settings.short_holds`` (NaN: the key did not stay down). Returned as plain lists for
    the model file."""
    out = {
        "hold": settings.hold,
        "lift": settings.lift_time,
        "short_holds": [float(h) for h in settings.short_holds],
        "fingers": {},
        "black": {},
    }
    for code in fingers or model.fingers:
        f = parse_finger(code)
        white, black = REFERENCE_KEYS[f.number]
        out["fingers"][f.code] = _measure(model, presser, f.code, white, settings, progress)
        out["black"][f.code] = _measure(model, presser, f.code, black, settings, progress)
    return out


def _measure(
    model: PressModel,
    presser: Presser,
    code: str,
    key: int,
    settings: CalibrationSettings,
    progress: Callable[[], None] | None,
) -> dict:
    """One finger's calibrated presses over ``key``, every ``settings.step`` MDN inputs."""
    black = is_black(key)
    lo, hi = model.velocity_range(code, calibrated=False, black=black)
    inputs = list(range(lo, hi + 1, settings.step))
    if inputs[-1] != hi:
        inputs.append(hi)
    rows = {"input": [], "played": [], "delay": [], "release": [], "hold": [], "release_short": [], "push": []}
    for v in inputs:
        p = model.press_params(code, v, calibrated=False, black=black)
        attempt = PressAttempt(0, code, key, p.j2, p.j3, p.j4, p.time_from_start)
        first = presser.press(attempt)
        # The gentlest hold that keeps the key down through the long hold and the short ones.
        for push in HOLD_PUSHES:
            a, release, held_at = presser.press_cycle(attempt, settings.hold, settings.lift_time, first, push)
            short = [
                float(presser.press_cycle(attempt, h, settings.lift_time, first, push)[1]) for h in settings.short_holds
            ]
            if first.velocity == 0 or (a.velocity > 0 and all(math.isfinite(r) for r in short)):
                break
        rows["release_short"].append(short)
        rows["push"].append(float(push))
        rows["input"].append(int(v))
        rows["played"].append(int(a.velocity))
        rows["delay"].append(float(a.duration_to_signal))
        rows["release"].append(float(release))
        rows["hold"].append([float(x) for x in held_at])
        if progress:
            progress()
    return rows


def calibrate_contents(
    contents: dict, settings: CalibrationSettings = CalibrationSettings(), progress: Callable[[], None] | None = None
) -> dict:
    """A model file's contents with a ``calibration`` measured in the scene its data was
    collected in (hand, keyboard and hover pose from the collection's header)."""
    head = contents.get("data_header", {})
    collect = CollectSettings(
        hand=head.get("hand", "builtin"), keyboard=head.get("keyboard", "53-72"), **hover_settings(head)
    )
    presser = Presser(build_scene(keyboard=collect.keyboard, hand=collect.hand), collect)
    model = PressModel({k: v for k, v in contents.items() if k != "calibration"})
    return {**contents, "calibration": calibrate(model, presser, settings=settings, progress=progress)}
