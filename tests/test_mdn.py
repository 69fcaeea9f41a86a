"""MDN: exact likelihood, multivalued inverse problems, sampling."""

import math

import numpy as np
import pytest
import torch

from pianohand.press import MDN, DurationMLP, Mixture, most_likely, nll, sample


def test_nll_equals_a_hand_computed_value():
    # Two components in one dimension, one target.
    log_pi = torch.log(torch.tensor([[0.3, 0.7]]))
    mu = torch.tensor([[[0.0], [2.0]]])
    sigma = torch.tensor([[[0.5], [1.5]]])
    y = torch.tensor([[1.0]])
    got = nll(Mixture(log_pi, mu, sigma.log()), y).item()

    def normal(x, m, s):
        return math.exp(-0.5 * ((x - m) / s) ** 2) / (s * math.sqrt(2 * math.pi))

    want = -math.log(0.3 * normal(1.0, 0.0, 0.5) + 0.7 * normal(1.0, 2.0, 1.5))
    assert got == pytest.approx(want, rel=1e-6)


def test_nll_is_stable_far_from_every_component():
    mix = Mixture(torch.log(torch.tensor([[0.5, 0.5]])), torch.zeros(1, 2, 3), torch.full((1, 2, 3), -10.0))
    value = nll(mix, torch.full((1, 3), 1.0)).item()
    assert math.isfinite(value) and value > 1e8  # huge, not inf or nan


def test_mdn_recovers_a_two_branch_inverse_where_a_regressor_returns_the_mean():
    # The inverse of x = t²: every x has two answers, t = ±√x (cf. thesis Fig. 2.13-2.14).
    rng = np.random.default_rng(0)
    t = rng.uniform(-1.0, 1.0, 1000)
    x = t * t + rng.normal(0.0, 0.01, t.size)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # one summation order on this machine (another CPU may train otherwise)
    X = torch.tensor(x[:, None], dtype=torch.float32)
    T = torch.tensor(t[:, None], dtype=torch.float32)

    def train(model, loss_fn):
        opt = torch.optim.Adam(model.parameters(), lr=1e-2)
        for _ in range(1200):
            opt.zero_grad()
            loss = loss_fn(model)
            loss.backward()
            opt.step()
        with torch.no_grad():
            return float(loss_fn(model))

    # A mixture's likelihood has poor local optima (a component on the mean): the best of
    # three seeded restarts, as one trains mixtures. Which seed wins depends on the CPU's
    # floating-point kernels; that the best one splits the branches does not.
    mdns = []
    for seed in range(3):
        torch.manual_seed(seed)
        mdn = MDN(n_in=1, n_out=1, hidden=24, components=3, layers=2)
        mdns.append((train(mdn, lambda m: nll(m(X), T)), seed, mdn))
    mdn = min(mdns, key=lambda r: (r[0], r[1]))[2]
    torch.manual_seed(0)
    reg = torch.nn.Sequential(
        torch.nn.Linear(1, 24), torch.nn.Tanh(), torch.nn.Linear(24, 24), torch.nn.Tanh(), torch.nn.Linear(24, 1)
    )
    train(reg, lambda m: ((m(X) - T) ** 2).mean())
    torch.set_num_threads(threads)
    xs = np.linspace(0.2, 0.8, 13)
    branch = np.sqrt(xs)
    with torch.no_grad():
        q = torch.tensor(xs[:, None], dtype=torch.float32)
        ml = most_likely(mdn(q)).numpy().ravel()
        mean = reg(q).numpy().ravel()
        draws = sample(mdn(q.repeat(50, 1)), torch.Generator().manual_seed(1), threshold=0.05).numpy().reshape(50, -1)
    # The MDN's press is on one of the two branches; the regressor's is their mean, on neither.
    assert np.all(np.abs(np.abs(ml) - branch) < 0.05)
    assert np.all(np.abs(mean) < 0.25) and np.all(np.abs(np.abs(mean) - branch) > 0.2)
    # Its samples come from both branches, each about half the time.
    assert np.median(np.abs(np.abs(draws) - branch)) < 0.05
    assert 0.3 < np.mean(draws > 0) < 0.7


def test_sampling_is_seeded_and_temperature_zero_gives_means():
    torch.manual_seed(0)
    mdn = MDN(n_in=1, n_out=3, components=3)
    with torch.no_grad():
        mix = mdn(torch.rand(5, 1))
        a = sample(mix, torch.Generator().manual_seed(3))
        b = sample(mix, torch.Generator().manual_seed(3))
        assert torch.equal(a, b)
        cold = sample(mix, torch.Generator().manual_seed(3), temperature=0.0, threshold=0.999)
        assert torch.allclose(cold, most_likely(mix))


def test_duration_regressor_shape():
    net = DurationMLP(3)
    assert net(torch.zeros(7, 3)).shape == (7,)
    assert [m.out_features for m in net.net if isinstance(m, torch.nn.Linear)] == [64, 64, 1]
