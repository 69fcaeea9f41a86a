"""Training press models: an MDN and a duration regressor per finger and key colour.

One model per finger: the thumb presses with one joint (J4) and the fingers with two (J2,
J3), so their parameter spaces differ, and each finger's hover pose and lever differ. Per
key colour too, where the data has presses on black keys: a black key is pressed from its
own pose, nearer its front and 12 mm higher, and plays otherwise (the thumb's white-key
presses creep through a black key's switches). Separate models also let a finger or a
colour be trained alone and merged into a model file (:func:`merged`).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass

import numpy as np
import torch

from pianohand.errors import ConfigError
from pianohand.hand.fingers import parse_finger
from pianohand.keyboard.notes import is_black
from pianohand.press.calibration import FLOOR
from pianohand.press.collect import HOVER_FIELDS
from pianohand.press.data import PressData
from pianohand.press.duration import DurationMLP
from pianohand.press.format import FORMAT, FORMAT_VERSION, key_model
from pianohand.press.mdn import MDN, most_likely, nll
from pianohand.version import __version__

MIN_SOUNDED = 40  # rows a finger needs on keys of one colour before it gets a model there
HUBER_DELTA = 0.5  # of the delay regressors' Huber loss, in standard deviations of the delay fraction
BLACK_SALT = 10  # added to a finger's number in the seeds of its black-key networks
#: Collection settings two model files must share to be merged: where the fingers hover and
#: the ranges the presses were drawn from (a planner reads them from the model file).
SHARED = (*HOVER_FIELDS, "j2_range", "j3_range", "j4_range", "time_range", "hand", "keyboard")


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
    black: bool = False  # trained on black keys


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
    """Train an MDN and a duration regressor per finger, on each key colour the data
    presses it on; the model-file contents (white-key networks under ``fingers``, black
    under ``black``) and the metrics."""
    torch.manual_seed(settings.seed)
    codes = [parse_finger(f).code for f in (fingers or sorted(set(data.finger), key=lambda c: parse_finger(c).number))]
    black_keys = np.array([is_black(int(k)) for k in data.key], dtype=bool)
    nets: dict[str, dict] = {"fingers": {}, "black": {}}
    metrics = []
    for code in codes:
        for black in (False, True):
            rows = (data.finger == code) & (black_keys == black)
            if not rows.any():
                continue
            entry, m = _train_one(data, code, black, rows, settings)
            nets["black" if black else "fingers"][code] = entry
            metrics.append(m)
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
        "fingers": nets["fingers"],
        "metrics": [_plain_metrics(mm) for mm in metrics],
        "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    if nets["black"]:
        contents["black"] = nets["black"]
    return contents, metrics


def _plain_metrics(m: FingerMetrics) -> dict:
    return asdict(m) | {"velocity_range": list(m.velocity_range)}


def _train_one(
    data: PressData, code: str, black: bool, rows: np.ndarray, settings: TrainSettings
) -> tuple[dict, FingerMetrics]:
    """The networks of one finger on keys of one colour, from the data's ``rows``."""
    sounded = rows & (data.velocity > 0)
    n = int(sounded.sum())
    if n < MIN_SOUNDED:
        where = "black" if black else "white"
        raise ConfigError(
            f"finger {code} has {n} sounded presses on {where} keys in the data; it needs at least "
            f"{MIN_SOUNDED}: collect more"
        )
    params = data.params(code, rows)[data.velocity[rows] > 0]
    vel = data.velocity[sounded].astype(float)[:, None]
    dur = data.duration[sounded]
    # The regressor predicts the delay as a fraction of time_from_start: the key is reached
    # at a point of the quintic that the joint targets decide, a far smoother function of
    # the parameters than the delay itself.
    frac = dur / params[:, -1]
    salt = parse_finger(code).number + (BLACK_SALT if black else 0)
    rng = np.random.default_rng([settings.seed, salt])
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
    gen = torch.Generator().manual_seed(settings.seed * 7919 + salt)
    mdn = MDN(1, params.shape[1], settings.hidden, settings.components, settings.layers)
    _, ep = _fit(mdn, lambda mod, a, b: nll(mod(a), b), X[tr], Y[tr], X[val], Y[val], settings, gen)
    # The delay: an ensemble of the thesis' MLP, averaged (it halves the spread of single
    # fits); Huber loss, so the few presses that creep through the switches (velocity 1:
    # their note-on is a matter of servo settling) do not pull the fit for all the others.
    # The regressor learns from every press (it must not extrapolate wildly for them); the
    # metrics give the presses above the floor and all of them.
    above = vel[:, 0] > FLOOR
    dur_nets = []
    for k in range(settings.duration_ensemble):
        torch.manual_seed(settings.seed * 104729 + 31 * salt + k)
        net = DurationMLP(params.shape[1])
        huber = lambda mod, a, b: torch.nn.functional.huber_loss(mod(a), b, delta=HUBER_DELTA)  # noqa: E731
        _fit(net, huber, Y[tr], D[tr], Y[val], D[val], settings, gen, decay=True)
        dur_nets.append(net.eval())
    # A forward model (parameters -> velocity) judges the MDN's presses on held-out targets.
    fwd = DurationMLP(params.shape[1])
    V = t(((vel - xm) / xs)[:, 0])
    _fit(fwd, lambda mod, a, b: ((mod(a) - b) ** 2).mean(), Y[tr], V[tr], Y[val], V[val], settings, gen)
    with torch.no_grad():
        test_nll = float(nll(mdn(X[test]), Y[test]))
        v_hat = fwd(most_likely(mdn(X[test]))).numpy() * xs[0] + xm[0]
        d_hat = (torch.stack([net(Y[test]) for net in dur_nets]).mean(0).numpy() * ds[0] + dm[0]) * params[test, -1]
    err_all = np.abs(d_hat - dur[test]) * 1e3
    err_ms = err_all[above[test]]
    lo, hi = (int(round(v)) for v in np.percentile(vel[:, 0], [1, 99]))
    metrics = FingerMetrics(
        code,
        int(rows.sum()),
        n,
        (lo, hi),
        test_nll,
        float(np.mean(np.abs(v_hat - vel[test, 0]))),
        float(np.median(err_ms)),
        float(np.percentile(err_ms, 95)),
        ep,
        float(np.median(err_all)),
        float(np.percentile(err_all, 95)),
        black,
    )
    entry = {
        "params": ["j4", "time_from_start"] if parse_finger(code).is_thumb else ["j2", "j3", "time_from_start"],
        "mdn_config": mdn.config(),
        "mdn_state": mdn.state_dict(),
        "duration_config": dur_nets[0].config(),
        "duration_states": [net.state_dict() for net in dur_nets],
        "x_norm": [float(xm[0]), float(xs[0])],
        "y_norm": [ym.tolist(), ys.tolist()],
        "d_norm": [float(dm[0]), float(ds[0])],
        "velocity_range": [lo, hi],
        "rows": int(rows.sum()),
        "sounded": n,
        "data_sha256": data.sha256,
    }
    return entry, metrics


def check_alike(base: dict, header: dict) -> None:
    """A ConfigError unless a collection with settings ``header`` was collected as the data
    of ``base`` (a model file's contents) were (:data:`SHARED`), so that its networks may be
    merged into it: checked before training, and again by :func:`merged`."""
    a = base.get("data_header", {})
    differ = [k for k in SHARED if a.get(k) != header.get(k)]
    if differ:
        k = differ[0]
        raise ConfigError(
            f"the base model's data was collected with {k} {a.get(k)!r}, the new data with {header.get(k)!r}: "
            "collect with the same settings"
        )


def merged(base: dict, new: dict) -> dict:
    """``base`` (a model file's contents) with the networks ``new`` trained put in place of
    its own for the same finger and colour; its calibration dropped (calibrate again). A
    ConfigError unless both were collected alike (:func:`check_alike`) for one hand and keys."""
    b = new.get("data_header", {})
    check_alike(base, b)
    if base.get("key_model") != new.get("key_model") or base.get("hand") != new.get("hand"):
        raise ConfigError("the base model was made for another hand or other keys: train on data of this one")
    out = {k: v for k, v in base.items() if k not in ("calibration", "contents_sha256", "weights_sha256")}
    replaced = {(m["finger"], bool(m.get("black"))) for m in new["metrics"]}
    out["fingers"] = {**base["fingers"], **new["fingers"]}
    black = {**base.get("black", {}), **new.get("black", {})}
    if black:
        out["black"] = black
    kept = [m for m in base.get("metrics", []) if (m["finger"], bool(m.get("black"))) not in replaced]
    out["metrics"] = kept + new["metrics"]
    out["merged"] = [*base.get("merged", []), {"data_sha256": new["data_sha256"], "data_header": b}]
    out["format_version"] = FORMAT_VERSION
    out["created"] = new["created"]
    return out
