"""Training the press models, saving them safely, and the :class:`PressModel` facade.

One model per finger (an MDN and a duration regressor each): the thumb presses with one
joint (J4) and the fingers with two (J2, J3), so their parameter spaces differ, and each
finger's hover pose and lever differ; separate models also let a finger be retrained
alone. All of a hand's models live in one file.
"""

from __future__ import annotations

import io
import math
import os
import time
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch

from pianohand.errors import ConfigError
from pianohand.fileio import atomic_open, read_input
from pianohand.hand.fingers import FINGERS, parse_finger
from pianohand.keyboard.layout import KeyDimensions
from pianohand.keyboard.sensing import VelocitySensing
from pianohand.press.calibration import FLOOR, choose, played_range, release_delays, table
from pianohand.press.checksum import contents_digest
from pianohand.press.data import PressData
from pianohand.press.duration import DurationMLP
from pianohand.press.mdn import MDN, most_likely, nll
from pianohand.press.params import PressParams
from pianohand.version import __version__

FORMAT = "pianohand-press-model"
FORMAT_VERSION = 2  # 2: the duration regressor predicts delay / time_from_start
MIN_SOUNDED = 40  # rows a finger needs before it gets a model
HUBER_DELTA = 0.5  # of the delay regressors' Huber loss, in standard deviations of the delay fraction


def key_model() -> dict:
    """What a press model depends on besides the hand: the keys' mechanics and sensing."""
    dims, sensing = asdict(KeyDimensions()), asdict(VelocitySensing())
    return {"dimensions": {k: float(v) for k, v in dims.items()}, "sensing": _plain(sensing)}


def _plain(obj):
    if isinstance(obj, dict):
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    return float(obj) if isinstance(obj, (int, float)) and not isinstance(obj, bool) else obj


@dataclass(frozen=True)
class TrainSettings:
    components: int = 5
    hidden: int = 64
    layers: int = 2
    epochs: int = 400
    patience: int = 40
    batch: int = 256
    lr: float = 3e-3
    validation: float = 0.15  # of each finger's sounded presses: early stopping
    test: float = 0.15  # held out from training and stopping alike: the metrics
    seed: int = 0
    duration_ensemble: int = 5  # duration MLPs averaged


@dataclass(frozen=True)
class FingerMetrics:
    finger: str
    rows: int
    sounded: int
    velocity_range: tuple[int, int]
    test_nll: float  # the MDN's, on the test presses
    velocity_mae: float  # of most-likely presses for the test targets, judged by a forward model of the data
    duration_median_ms: float  # test presses above the sensor floor
    duration_p95_ms: float
    epochs: int
    duration_all_median_ms: float = math.nan  # every test press
    duration_all_p95_ms: float = math.nan


def _norm(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    m, s = a.mean(axis=0), a.std(axis=0)
    return m, np.where(s > 1e-9, s, 1.0)


def _fit(
    model: torch.nn.Module,
    loss_fn,
    x: torch.Tensor,
    y: torch.Tensor,
    xv: torch.Tensor,
    yv: torch.Tensor,
    st: TrainSettings,
    gen: torch.Generator,
    decay: bool = False,
) -> tuple[float, int]:
    """Adam with minibatches and early stopping on the validation loss; keeps the best
    weights. ``decay`` halves the learning rate when the validation loss stalls."""
    opt = torch.optim.Adam(model.parameters(), lr=st.lr)
    sched = torch.optim.lr_scheduler.ReduceLROnPlateau(opt, factor=0.5, patience=20) if decay else None
    best, best_state, since, epoch = math.inf, None, 0, 0
    for epoch in range(1, st.epochs + 1):
        perm = torch.randperm(x.shape[0], generator=gen)
        for k in range(0, x.shape[0], st.batch):
            idx = perm[k : k + st.batch]
            opt.zero_grad()
            loss = loss_fn(model, x[idx], y[idx])
            loss.backward()
            opt.step()
        with torch.no_grad():
            val = float(loss_fn(model, xv, yv))
        if sched is not None:
            sched.step(val)
        if val < best - 1e-5:
            best, since = val, 0
            best_state = {k: v.detach().clone() for k, v in model.state_dict().items()}
        else:
            since += 1
            if since >= st.patience:
                break
    if best_state is not None:
        model.load_state_dict(best_state)
    return best, epoch


def train(
    data: PressData, settings: TrainSettings = TrainSettings(), fingers: list[str] | None = None
) -> tuple[dict, list[FingerMetrics]]:
    """Train an MDN and a duration regressor per finger; the model-file contents and metrics."""
    torch.manual_seed(settings.seed)
    codes = [parse_finger(f).code for f in (fingers or sorted(set(data.finger), key=lambda c: parse_finger(c).number))]
    out_fingers, metrics = {}, []
    for code in codes:
        m = data.finger == code
        sounded = m & (data.velocity > 0)
        n = int(sounded.sum())
        if n < MIN_SOUNDED:
            raise ConfigError(
                f"finger {code} has {n} sounded presses in the data; it needs at least {MIN_SOUNDED}: collect more"
            )
        params = data.params(code)[(data.velocity[m] > 0)]
        vel = data.velocity[sounded].astype(float)[:, None]
        dur = data.duration[sounded]
        # The regressor predicts the delay as a fraction of time_from_start: the key is
        # reached at a point of the quintic that the joint targets decide, a far smoother
        # function of the parameters than the delay itself.
        frac = dur / params[:, -1]
        rng = np.random.default_rng([settings.seed, parse_finger(code).number])
        order = rng.permutation(n)
        n_test = max(8, int(round(settings.test * n)))
        n_val = max(8, int(round(settings.validation * n)))
        test, val, tr = order[:n_test], order[n_test : n_test + n_val], order[n_test + n_val :]
        xm, xs = _norm(vel[tr])
        ym, ys = _norm(params[tr])
        dm, ds = _norm(frac[tr][:, None])
        t = lambda a: torch.tensor(a, dtype=torch.float32)  # noqa: E731
        X, Y = t((vel - xm) / xs), t((params - ym) / ys)
        D = t(((frac[:, None] - dm) / ds)[:, 0])
        gen = torch.Generator().manual_seed(settings.seed * 7919 + parse_finger(code).number)
        mdn = MDN(1, params.shape[1], settings.hidden, settings.components, settings.layers)
        _, ep = _fit(mdn, lambda mod, a, b: nll(mod(a), b), X[tr], Y[tr], X[val], Y[val], settings, gen)
        # The delay: an ensemble of the thesis' MLP, averaged (it halves the spread of
        # single fits); Huber loss, so the few presses that creep through the switches do
        # not pull the fit for all the others.
        # Presses at the sensor's floor (velocity 1) crept through the switches: their
        # note-on is a matter of servo settling. The regressor learns from every press (it
        # must not extrapolate wildly for them); the metrics give the presses above the
        # floor and all of them.
        above = vel[:, 0] > FLOOR
        dur_nets = []
        for k in range(settings.duration_ensemble):
            torch.manual_seed(settings.seed * 104729 + 31 * parse_finger(code).number + k)
            net = DurationMLP(params.shape[1])
            _fit(
                net,
                lambda mod, a, b: torch.nn.functional.huber_loss(mod(a), b, delta=HUBER_DELTA),
                Y[tr],
                D[tr],
                Y[val],
                D[val],
                settings,
                gen,
                decay=True,
            )
            dur_nets.append(net.eval())
        # A forward model (parameters -> velocity) judges the MDN's presses on held-out targets.
        fwd = DurationMLP(params.shape[1])
        V = t(((vel - xm) / xs)[:, 0])
        _fit(fwd, lambda mod, a, b: ((mod(a) - b) ** 2).mean(), Y[tr], V[tr], Y[val], V[val], settings, gen)
        with torch.no_grad():
            test_nll = float(nll(mdn(X[test]), Y[test]))
            ml = most_likely(mdn(X[test]))
            v_hat = fwd(ml).numpy() * xs[0] + xm[0]
            d_hat = (torch.stack([net(Y[test]) for net in dur_nets]).mean(0).numpy() * ds[0] + dm[0]) * params[test, -1]
        err_all = np.abs(d_hat - dur[test]) * 1e3
        err_ms = err_all[above[test]]
        lo, hi = (int(round(v)) for v in np.percentile(vel[:, 0], [1, 99]))
        metrics.append(
            FingerMetrics(
                code,
                int(m.sum()),
                n,
                (lo, hi),
                test_nll,
                float(np.mean(np.abs(v_hat - vel[test, 0]))),
                float(np.median(err_ms)),
                float(np.percentile(err_ms, 95)),
                ep,
                float(np.median(err_all)),
                float(np.percentile(err_all, 95)),
            )
        )
        out_fingers[code] = {
            "params": ["j4", "time_from_start"] if parse_finger(code).is_thumb else ["j2", "j3", "time_from_start"],
            "mdn_config": mdn.config(),
            "mdn_state": mdn.state_dict(),
            "duration_config": dur_nets[0].config(),
            "duration_states": [net.state_dict() for net in dur_nets],
            "x_norm": [float(xm[0]), float(xs[0])],
            "y_norm": [ym.tolist(), ys.tolist()],
            "d_norm": [float(dm[0]), float(ds[0])],
            "velocity_range": [lo, hi],
            "rows": int(m.sum()),
            "sounded": n,
        }
    contents = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "package": __version__,
        "hand": data.header.get("hand", "builtin"),
        "keyboard": data.header.get("keyboard", "full"),
        "key_model": key_model(),
        "data_sha256": data.sha256,
        "data_header": dict(data.header),
        "train_settings": asdict(settings),
        "fingers": out_fingers,
        "metrics": [asdict(mm) | {"velocity_range": list(mm.velocity_range)} for mm in metrics],
        "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    return contents, metrics


def save(contents: dict, path: str | Path) -> None:
    """Write a model file atomically, with the digest of all its fields."""
    with atomic_open(path, "wb") as fh:
        torch.save({**contents, "contents_sha256": contents_digest(contents)}, fh)


class PressModel:
    """Press parameters for a target velocity, and the delay until a press sounds."""

    def __init__(self, contents: dict, source: str = "<memory>"):
        self.source = source
        self.contents = contents
        self.hand = contents["hand"]
        self._mdn, self._dur = {}, {}
        for code, f in contents["fingers"].items():
            mdn = MDN(**f["mdn_config"])
            mdn.load_state_dict(f["mdn_state"])
            nets = []
            for state in f["duration_states"]:
                net = DurationMLP(**f["duration_config"])
                net.load_state_dict(state)
                nets.append(net.eval())
            self._mdn[code], self._dur[code] = mdn.eval(), nets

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
        if contents.get("format_version") != FORMAT_VERSION:
            raise ConfigError(
                f"{path} has model format {contents.get('format_version')}, this pianohand reads "
                f"{FORMAT_VERSION}: retrain it"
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

    def _finger(self, finger) -> tuple[str, dict]:
        code = parse_finger(finger).code
        if code not in self.contents["fingers"]:
            raise ConfigError(f"the press model has no finger {code} (it has {', '.join(self.fingers)})")
        return code, self.contents["fingers"][code]

    @property
    def calibration(self) -> dict | None:
        """What the most-likely presses played in simulation (see :mod:`pianohand.press.calibrate`)."""
        return self.contents.get("calibration")

    def velocity_range(self, finger, calibrated: bool = True, black: bool = False) -> tuple[int, int]:
        """The velocities this finger plays on keys of one colour: those its calibrated
        presses played, or without a calibration the 1st-99th percentile of the training data."""
        code, f = self._finger(finger)
        if calibrated and self.calibration:
            r = played_range(self.calibration, code, black)
            if r is not None:
                return r
        lo, hi = f["velocity_range"]
        return int(lo), int(hi)

    def _most_likely(self, code: str, f: dict, v: float) -> dict[str, float]:
        xm, xs = f["x_norm"]
        with torch.no_grad():
            y = most_likely(self._mdn[code](torch.tensor([[(v - xm) / xs]], dtype=torch.float32)))[0].numpy()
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
        p["time_from_start"] = max(p["time_from_start"], 0.05)
        return p

    def press_params(self, finger, velocity: float, calibrated: bool = True, black: bool = False) -> PressParams:
        """The press for ``velocity`` on a key of one colour (clamped to the finger's range
        there): with a calibration, the most likely press of the MDN input whose press
        played closest to it over such a key, with that press's measured delays; otherwise
        the MDN's most likely press for ``velocity``."""
        code, f = self._finger(finger)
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
                }
        p = self._most_likely(code, f, v_in)
        return PressParams(
            code,
            float(p.get("j2", 0.0)),
            float(p.get("j3", 0.0)),
            float(p.get("j4", 0.0)),
            float(p["time_from_start"]),
            int(round(v)),
            v != velocity,
            **extra,
        )

    def press_delay(self, finger, params: PressParams) -> float:
        """The press delay its duration regressor predicts: seconds from the press's start
        until the key sounds."""
        code, f = self._finger(finger)
        x = np.array([getattr(params, k) for k in f["params"]])
        ym, ys = (np.asarray(a) for a in f["y_norm"])
        with torch.no_grad():
            xt = torch.tensor(((x - ym) / ys)[None], dtype=torch.float32)
            d = float(torch.stack([net(xt) for net in self._dur[code]]).mean())
        dm, ds = f["d_norm"]
        return float((d * ds + dm) * params.time_from_start)

    def expected_delay(self, params: PressParams) -> float:
        """The press delay of ``params``: the one measured (calibration or rehearsal) if
        any, else the regressor's."""
        return params.press_delay if math.isfinite(params.press_delay) else self.press_delay(params.finger, params)


def default_model_path(hand: str = "builtin") -> Path:
    base = os.environ.get("PIANOHAND_MODELS")
    folder = Path(base) if base else Path(__file__).resolve().parents[3] / "assets" / "models"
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
