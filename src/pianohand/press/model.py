"""The :class:`PressModel` facade: press parameters for a velocity, and when a press sounds.

A model file holds an MDN and a duration regressor per finger (:mod:`pianohand.press.train`)
— for white keys, and for black keys where it was trained on them — and a calibration of
what their most likely presses play in simulation (:mod:`pianohand.press.calibrate`).
"""

from __future__ import annotations

import io
import math
import os
import warnings
from pathlib import Path

import numpy as np
import torch

from pianohand.assets import asset
from pianohand.bounds import MAX_PRESS_SECONDS
from pianohand.errors import ConfigError
from pianohand.fileio import read_input
from pianohand.hand.fingers import FINGERS, parse_finger
from pianohand.press.calibration import choose, played_range, release_delays, table
from pianohand.press.checksum import contents_digest
from pianohand.press.collect import PRESS_JOINTS, header_ranges, outside
from pianohand.press.duration import DurationMLP
from pianohand.press.format import FORMAT, READS, key_model, save
from pianohand.press.mdn import MDN, most_likely
from pianohand.press.params import PressParams
from pianohand.press.profile import HOLD_PUSH
from pianohand.press.train import FingerMetrics, TrainSettings, train

SHORTEST_PRESS = 0.02  # s: a guard for data without a time range (a collection's own range clamps first)


class PressModel:
    """Press parameters for a target velocity, and the delay until a press sounds."""

    def __init__(self, contents: dict, source: str = "<memory>"):
        self.source = source
        self.contents = contents
        self.hand = contents["hand"]
        self._mdn: dict[tuple[str, bool], MDN] = {}
        self._dur: dict[tuple[str, bool], list[DurationMLP]] = {}
        for black, group in ((False, contents["fingers"]), (True, contents.get("black", {}))):
            for code, f in group.items():
                mdn = MDN(**f["mdn_config"])
                mdn.load_state_dict(f["mdn_state"])
                nets = []
                for state in f["duration_states"]:
                    net = DurationMLP(**f["duration_config"])
                    net.load_state_dict(state)
                    nets.append(net.eval())
                self._mdn[(code, black)], self._dur[(code, black)] = mdn.eval(), nets

    # ------------------------------------------------------------------ loading
    @classmethod
    def load(cls, path: str | Path, hand: str | None = None) -> "PressModel":
        """Load a model file (``torch.load(weights_only=True)``: it can never run code);
        refuse one that is not a press model, or was made for another hand or other keys."""
        path = Path(path)
        fix = "train one with `pianohand train-mdn`"
        raw = read_input(path, "press model", fix)
        if raw[:4] != b"PK\x03\x04":
            raise ConfigError(f"{path} is not a press model (not a PyTorch model file): {fix}")
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # torch's notes on foreign pickle protocols
                contents = torch.load(io.BytesIO(raw), map_location="cpu", weights_only=True)
        except Exception as exc:  # pickle errors, zip errors, refused globals
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise ConfigError(f"{path} is not a readable press model ({first[:120]}): {fix}") from None
        if not isinstance(contents, dict) or contents.get("format") != FORMAT:
            raise ConfigError(f"{path} is not a pianohand press model")
        if contents.get("format_version") not in READS:
            raise ConfigError(
                f"{path} has model format {contents.get('format_version')}, this pianohand reads "
                f"{' and '.join(map(str, READS))}: retrain it"
            )
        if hand is not None and contents.get("hand") != hand:
            raise ConfigError(
                f"{path} was trained for the {contents.get('hand')!r} hand, not {hand!r}: train one for this hand"
            )
        if contents.get("key_model") != key_model():
            raise ConfigError(f"{path} was trained on keys with other dimensions or sensing: retrain it for these keys")
        try:
            intact = contents.get("contents_sha256") == contents_digest(contents)
        except (AttributeError, KeyError, TypeError, RuntimeError):
            intact = False
        if not intact:
            raise ConfigError(f"{path} is damaged (its fields do not match their checksum): retrain it")
        problem = _unphysical(contents)
        if problem is not None:
            raise ConfigError(
                f"{path} was trained on data outside the physical ranges ({problem}): "
                "retrain it with `pianohand train-mdn`, which checks them"
            )
        try:
            return cls(contents, str(path))
        except (KeyError, RuntimeError, TypeError, ValueError, AttributeError) as exc:
            raise ConfigError(f"{path} is damaged ({type(exc).__name__}): retrain it") from None

    @classmethod
    def default(cls, hand: str = "builtin") -> "PressModel":
        """The shipped model (``assets/models/press_<hand>.pt``, or ``$PIANOHAND_MODELS``)."""
        return cls.load(default_model_path(hand), hand=hand)

    # ------------------------------------------------------------------ use
    @property
    def fingers(self) -> tuple[str, ...]:
        return tuple(self.contents["fingers"])

    def trained_on(self, finger, black: bool) -> bool:
        """Whether the finger has networks of its own for keys of that colour (else its
        white-key ones serve black keys too)."""
        code = parse_finger(finger).code
        return (code, black) in self._mdn

    def _finger(self, finger, black: bool = False) -> tuple[str, bool, dict]:
        """The finger's code, which colour's networks serve keys of that colour, and their entry."""
        code = parse_finger(finger).code
        if code not in self.contents["fingers"]:
            raise ConfigError(f"the press model has no finger {code} (it has {', '.join(self.fingers)})")
        if black and (code, True) in self._mdn:
            return code, True, self.contents["black"][code]
        return code, False, self.contents["fingers"][code]

    @property
    def calibration(self) -> dict | None:
        """What the most-likely presses played in simulation (see :mod:`pianohand.press.calibrate`)."""
        return self.contents.get("calibration")

    def velocity_range(self, finger, calibrated: bool = True, black: bool = False) -> tuple[int, int]:
        """The velocities this finger plays on keys of one colour: those its calibrated
        presses played, or without a calibration the 1st-99th percentile of the training data."""
        code, _, f = self._finger(finger, black)
        if calibrated and self.calibration:
            r = played_range(self.calibration, code, black)
            if r is not None:
                return r
        lo, hi = f["velocity_range"]
        return int(lo), int(hi)

    def _most_likely(self, net: tuple[str, bool], f: dict, v: float) -> dict[str, float]:
        xm, xs = f["x_norm"]
        with torch.no_grad():
            y = most_likely(self._mdn[net](torch.tensor([[(v - xm) / xs]], dtype=torch.float32)))[0].numpy()
        ym, ys = (np.asarray(a) for a in f["y_norm"])
        p = dict(zip(f["params"], y * ys + ym))
        # Inside the ranges the data was collected over (a mixture mean may stray past them).
        head = self.contents.get("data_header", {})
        for name in ("j2", "j3", "j4", "time_from_start"):
            if name in p:
                key = "time_range" if name == "time_from_start" else f"{name}_range"
                lo_hi = [float(x) for x in head.get(key, "").split(",") if x.strip()]
                if len(lo_hi) == 2:
                    p[name] = min(max(p[name], lo_hi[0]), lo_hi[1])
        p["time_from_start"] = max(p["time_from_start"], SHORTEST_PRESS)
        return p

    def press_params(self, finger, velocity: float, calibrated: bool = True, black: bool = False) -> PressParams:
        """The press for ``velocity`` on a key of one colour (clamped to the finger's range
        there): with a calibration, the most likely press of the MDN input whose press
        played closest to it over such a key, with that press's measured delays; otherwise
        the MDN's most likely press for ``velocity``."""
        code, own, f = self._finger(finger, black)
        lo, hi = self.velocity_range(code, calibrated, black)
        v = float(min(max(velocity, lo), hi))
        extra = {}
        v_in = v
        if calibrated and self.calibration:
            k = choose(self.calibration, code, v, black)
            if k is not None:
                rows = table(self.calibration, code, black)
                v_in = float(rows["input"][k])
                extra = {
                    "press_delay": float(rows["delay"][k]),
                    "release_delay": float(rows["release"][k]),
                    "expected_velocity": int(rows["played"][k]),
                    "hold": tuple(float(x) for x in rows.get("hold", [()] * (k + 1))[k]),
                    "release_delays": release_delays(self.calibration, code, k, black),
                    "hold_push": float(rows.get("push", [HOLD_PUSH] * (k + 1))[k]),
                }
        p = self._most_likely((code, own), f, v_in)
        return PressParams(
            code,
            float(p.get("j2", 0.0)),
            float(p.get("j3", 0.0)),
            float(p.get("j4", 0.0)),
            float(p["time_from_start"]),
            int(round(v)),
            v != velocity,
            **extra,
            black=black,
        )

    def press_delay(self, finger, params: PressParams) -> float:
        """The press delay its duration regressor predicts: seconds from the press's start
        until the key sounds."""
        code, own, f = self._finger(finger, params.black)
        x = np.array([getattr(params, k) for k in f["params"]])
        ym, ys = (np.asarray(a) for a in f["y_norm"])
        with torch.no_grad():
            xt = torch.tensor(((x - ym) / ys)[None], dtype=torch.float32)
            d = float(torch.stack([net(xt) for net in self._dur[(code, own)]]).mean())
        dm, ds = f["d_norm"]
        return float((d * ds + dm) * params.time_from_start)

    def expected_delay(self, params: PressParams) -> float:
        """The press delay of ``params``: the one measured (calibration or rehearsal) if
        any, else the regressor's."""
        return params.press_delay if math.isfinite(params.press_delay) else self.press_delay(params.finger, params)


def _unphysical(contents: dict) -> str | None:
    """What in a model's contents shows data outside the physical ranges
    (:func:`~pianohand.press.collect.outside`), or None: its collections' header ranges,
    and per network the mean and spread of each press parameter (a mean of values within
    a range lies within it) and the finite normalisations. Contents of another shape are
    left to :class:`PressModel`, which calls them damaged."""
    try:
        headers = [contents.get("data_header", {})] + [m.get("data_header", {}) for m in contents.get("merged", [])]
        for head in headers:
            header_ranges(head)
        for colour, group in (("", contents["fingers"]), (" on black keys", contents.get("black", {}))):
            for finger, f in group.items():
                code = f"{finger}{colour}"
                norms = [*f["x_norm"], *f["d_norm"], *f["y_norm"][0], *f["y_norm"][1]]
                if not all(math.isfinite(float(x)) for x in norms):
                    return f"finger {code}: a NaN or infinite normalisation"
                for name, mean, spread in zip(f["params"], *f["y_norm"]):
                    lo, hi = PRESS_JOINTS[name][1] if name in PRESS_JOINTS else (0.0, MAX_PRESS_SECONDS)
                    if outside(name, float(mean)) is not None or not 0 < float(spread) <= max(hi - lo, 1.0):
                        return f"finger {code}: {name} of mean {float(mean):.3g} and spread {float(spread):.3g}"
    except ConfigError as exc:
        return str(exc)
    except (AttributeError, KeyError, TypeError, ValueError, IndexError):
        return None
    return None


def default_model_path(hand: str = "builtin") -> Path:
    base = os.environ.get("PIANOHAND_MODELS")
    folder = Path(base) if base else asset("models")
    return folder / f"press_{hand}.pt"


__all__ = [
    "FINGERS",
    "FingerMetrics",
    "PressModel",
    "PressParams",
    "TrainSettings",
    "contents_digest",
    "default_model_path",
    "key_model",
    "save",
    "train",
]
