"""Mixture density network (thesis §2.7, eq. 2.14-2.19): target MIDI velocity → a mixture
of K Gaussians over press parameters.

The mapping from velocity to press parameters is one-to-many (a fast shallow press and a
slow deep one can sound equally loud), which a plain regressor averages into a press that
is neither; an MDN keeps the branches apart. Weights are a softmax (eq. 2.15), scales the
exponential of their activations (eq. 2.17; one per component and output dimension, a
diagonal generalisation of the thesis' one scale per component), means the activations
themselves (eq. 2.18); the loss is the negative log-likelihood (eq. 2.19) computed with
``logsumexp``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
from torch import nn

from pianohand.errors import ConfigError

LOG_2PI = math.log(2.0 * math.pi)


@dataclass(frozen=True)
class Mixture:
    """Mixture parameters for a batch: log weights (B, K), means and log scales (B, K, D)."""

    log_pi: torch.Tensor
    mu: torch.Tensor
    log_sigma: torch.Tensor


class MDN(nn.Module):
    """``n_in`` inputs → ``components`` Gaussians over ``n_out`` outputs, through
    ``layers`` hidden tanh layers of ``hidden`` units."""

    def __init__(self, n_in: int = 1, n_out: int = 3, hidden: int = 64, components: int = 5, layers: int = 2):
        super().__init__()
        if min(n_in, n_out, hidden, components, layers) < 1:
            raise ConfigError("MDN sizes (inputs, outputs, hidden width, components, layers) must be ≥ 1")
        self.n_in, self.n_out, self.hidden, self.components, self.layers = n_in, n_out, hidden, components, layers
        body: list[nn.Module] = []
        width = n_in
        for _ in range(layers):
            body += [nn.Linear(width, hidden), nn.Tanh()]
            width = hidden
        self.body = nn.Sequential(*body)
        self.pi = nn.Linear(hidden, components)
        self.mu = nn.Linear(hidden, components * n_out)
        self.sigma = nn.Linear(hidden, components * n_out)

    def config(self) -> dict:
        return {
            "n_in": self.n_in,
            "n_out": self.n_out,
            "hidden": self.hidden,
            "components": self.components,
            "layers": self.layers,
        }

    def forward(self, x: torch.Tensor) -> Mixture:
        h = self.body(x)
        b = x.shape[0]
        log_pi = torch.log_softmax(self.pi(h), dim=-1)  # eq. 2.15, in log space
        mu = self.mu(h).view(b, self.components, self.n_out)  # eq. 2.18
        log_sigma = self.sigma(h).view(b, self.components, self.n_out).clamp(-12.0, 6.0)  # eq. 2.17: σ = exp(·)
        return Mixture(log_pi, mu, log_sigma)


def nll(mix: Mixture, y: torch.Tensor) -> torch.Tensor:
    """Mean negative log-likelihood of targets ``y`` (B, D) under the mixtures (eq. 2.19)."""
    z = (y[:, None, :] - mix.mu) * torch.exp(-mix.log_sigma)
    log_normal = -0.5 * (z * z).sum(-1) - mix.log_sigma.sum(-1) - 0.5 * y.shape[-1] * LOG_2PI
    return -torch.logsumexp(mix.log_pi + log_normal, dim=-1).mean()


def most_likely(mix: Mixture) -> torch.Tensor:
    """The mean of the heaviest component, per row (B, D): the press used for playing."""
    k = mix.log_pi.argmax(dim=-1)
    return mix.mu[torch.arange(mix.mu.shape[0]), k]


def sample(mix: Mixture, generator: torch.Generator, temperature: float = 1.0, threshold: float = 0.0) -> torch.Tensor:
    """One draw per row (B, D). ``temperature`` scales the spread of each component (0:
    its mean); components with weight below ``threshold`` are never chosen (weights are
    renormalised; the heaviest always stays)."""
    if temperature < 0 or not (0.0 <= threshold < 1.0):
        raise ConfigError("temperature must be ≥ 0 and threshold in [0, 1)")
    pi = mix.log_pi.exp()
    keep = (pi >= threshold) | (pi == pi.max(dim=-1, keepdim=True).values)
    pi = torch.where(keep, pi, torch.zeros_like(pi))
    k = torch.multinomial(pi / pi.sum(-1, keepdim=True), 1, generator=generator).squeeze(-1)
    rows = torch.arange(pi.shape[0])
    mu, sigma = mix.mu[rows, k], mix.log_sigma[rows, k].exp()
    noise = torch.randn(mu.shape, generator=generator, dtype=mu.dtype)
    return mu + temperature * sigma * noise
