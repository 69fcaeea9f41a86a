"""Ray, the optional distributed engine (``pip install 'pianohand[ray]'``): a session, tasks in order.

A session joins the cluster at ``address`` (or ``RAY_ADDRESS``), else starts a local Ray of
``cpus`` CPUs; its workers compute on one thread each (ONE_THREAD: they share the cores)
and get the driver's ``MENAGERIE_ROOT`` and ``PIANOHAND_MODELS``.
"""

from __future__ import annotations

import os
from collections import deque
from contextlib import contextmanager
from typing import Callable, Iterable, Iterator

from pianohand.errors import ConfigError

#: Every worker computes on one thread: they share the cores (two workers of two threads
#: each on two cores ran the one-hand repertoire 1.35x faster than one worker, not 2x).
ONE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}

#: The driver's settings that choose what a task loads (the Menagerie hand's folder, the
#: press models' folder), passed on to every worker: the paths must exist on every node.
FORWARDED = ("MENAGERIE_ROOT", "PIANOHAND_MODELS")


def worker_env() -> dict[str, str]:
    """The environment every Ray worker gets: one thread, and the driver's FORWARDED settings."""
    return {**ONE_THREAD, **{k: os.environ[k] for k in FORWARDED if os.environ.get(k)}}


def require_ray():
    """The ray module, or a one-line ConfigError naming the extra that installs it."""
    try:
        import ray  # noqa: PLC0415  (optional: pianohand[ray])
    except ImportError:
        raise ConfigError("--ray needs Ray, which is not installed: pip install 'pianohand[ray]'") from None
    return ray


@contextmanager
def ray_session(address: str | None, cpus: int | None):
    """Ray, initialized for the block (see the module doc), shut down after it."""
    ray = require_ray()
    local = not (address or os.environ.get("RAY_ADDRESS"))
    ray.init(
        address=address,
        num_cpus=cpus if local else None,
        include_dashboard=False,
        log_to_driver=False,
        runtime_env={"env_vars": worker_env()},
    )
    try:
        yield ray
    finally:
        ray.shutdown()


def capacity(ray) -> int:
    """The CPUs of the cluster ``ray`` is connected to (at least 1)."""
    return max(1, int(ray.cluster_resources().get("CPU", 1)))


def ordered(ray, fn: Callable, items: Iterable[tuple]) -> Iterator:
    """``fn(*item)`` of every item as Ray tasks of one CPU, as many in flight as the cluster
    has CPUs, the results yielded in the items' order as soon as each is ready."""
    task = ray.remote(num_cpus=1)(fn)
    cpus = capacity(ray)
    queue, pending = deque(items), deque()
    while queue or pending:
        while queue and len(pending) < 2 * cpus:
            pending.append(task.remote(*queue.popleft()))
        yield ray.get(pending.popleft())
