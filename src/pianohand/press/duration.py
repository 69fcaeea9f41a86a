"""Duration regressor (thesis §3.7.5): press parameters → time from command to note-on."""

from __future__ import annotations

from torch import nn

from pianohand.errors import ConfigError


class DurationMLP(nn.Module):
    """An MLP with two hidden layers of 64 ReLU units (the thesis' architecture):
    (time_from_start, J2, J3) — or (time_from_start, J4) for the thumb — → seconds."""

    def __init__(self, n_in: int = 3, hidden: int = 64):
        super().__init__()
        if n_in < 1 or hidden < 1:
            raise ConfigError("duration regressor sizes must be ≥ 1")
        self.n_in, self.hidden = n_in, hidden
        self.net = nn.Sequential(
            nn.Linear(n_in, hidden), nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU(), nn.Linear(hidden, 1)
        )

    def config(self) -> dict:
        return {"n_in": self.n_in, "hidden": self.hidden}

    def forward(self, x):
        return self.net(x).squeeze(-1)
