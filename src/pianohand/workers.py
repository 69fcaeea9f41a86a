"""Where the pieces of a repertoire are played: local worker processes, or a Ray cluster.

Local workers are processes of their own (spawned: nothing of the parent's state is shared),
each playing one piece at a time; one that outlives the piece's timeout is stopped and a new
one started. With Ray (an optional extra, ``pip install 'pianohand[ray]'``) every piece is a
task of one CPU, as many in flight as the cluster has CPUs, a task past its timeout
cancelled. Either way each result is handed to ``report`` as it comes, and a SIGINT stops
the workers and leaves the rows reported so far.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import time
from collections import deque
from contextlib import contextmanager
from multiprocessing.connection import wait
from typing import Callable

import torch

from pianohand.cluster import ONE_THREAD, capacity, ray_session
from pianohand.performance import PlayOptions
from pianohand.repertoire import Piece, Result, play_piece, timed_out

POLL = 0.5  # s between looks at the workers
READY = "ready"


@contextmanager
def _one_thread():
    """The environment a worker starts in: ONE_THREAD (the parent's own restored after)."""
    saved = {k: os.environ.get(k) for k in ONE_THREAD}
    os.environ.update(ONE_THREAD)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _serve(conn) -> None:
    """A local worker: play the pieces it is sent until it is sent None (on one thread: the
    workers share the cores)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides what an interrupt stops
    torch.set_num_threads(1)
    conn.send(READY)  # imported: a piece's time starts now
    while (task := conn.recv()) is not None:
        conn.send(play_piece(*task))


class _Worker:
    def __init__(self, context):
        self.conn, child = context.Pipe()
        self.process = context.Process(target=_serve, args=(child,), daemon=True)
        with _one_thread():
            self.process.start()
        self.piece: Piece | None = None
        self.started = 0.0
        self.ready = False

    def give(self, piece: Piece, out: str, options: PlayOptions) -> None:
        self.piece, self.started = piece, time.monotonic()
        self.conn.send((piece, out, options))

    def stop(self) -> None:
        self.process.terminate()
        self.process.join(5)


def run_local(
    todo: list[Piece], out: str, options: PlayOptions, workers: int, timeout: float | None, report: Callable
) -> None:
    """Play ``todo`` on ``workers`` local processes, each result to ``report``."""
    context = multiprocessing.get_context("spawn")
    pool = [_Worker(context) for _ in range(max(1, min(workers, len(todo))))]
    queue = deque(todo)
    try:
        while queue or any(w.piece is not None for w in pool):
            listening = {w.conn: w for w in pool if w.piece is not None or not w.ready}
            for conn in wait(list(listening), timeout=POLL):
                w = listening[conn]
                try:
                    message = conn.recv()
                except EOFError:  # the worker died (out of memory, a crash in C)
                    message = (
                        Result(w.piece.name, w.piece.path, "error", error="its worker process died")
                        if w.piece
                        else None
                    )
                    pool[pool.index(w)] = _replace(w, context)
                if message == READY:
                    w.ready = True
                elif message is not None:
                    report(message)
                    w.piece = None
            for k, w in enumerate(pool):
                if w.piece is not None and timeout and time.monotonic() - w.started > timeout:
                    report(timed_out(w.piece, timeout))
                    pool[k] = _replace(w, context)
            for w in pool:
                if w.ready and w.piece is None and queue:
                    w.give(queue.popleft(), out, options)
    finally:
        for w in pool:
            if w.process.is_alive():
                if w.piece is None and w.ready:
                    w.conn.send(None)
                    w.process.join(5)
                w.stop()


def _replace(worker: _Worker, context) -> _Worker:
    worker.stop()
    return _Worker(context)


def run_ray(
    todo: list[Piece],
    out: str,
    options: PlayOptions,
    address: str | None,
    cpus: int | None,
    timeout: float | None,
    report: Callable,
) -> None:
    """Play ``todo`` as Ray tasks (``address``: a cluster's, else ``RAY_ADDRESS`` or a local
    Ray of ``cpus`` CPUs), each result to ``report``."""
    with ray_session(address, cpus) as ray:
        task = ray.remote(num_cpus=1)(_ray_piece)
        cpus = capacity(ray)
        queue, pending = deque(todo), {}
        while queue or pending:
            while queue and len(pending) < cpus:
                piece = queue.popleft()
                pending[task.remote(piece, out, options)] = (piece, time.monotonic())
            done, _ = ray.wait(list(pending), num_returns=1, timeout=POLL)
            for ref in done:
                piece, _ = pending.pop(ref)
                try:
                    report(ray.get(ref))
                except Exception as exc:  # the task's worker died
                    report(Result(piece.name, piece.path, "error", error=str(exc).splitlines()[0]))
            for ref, (piece, started) in list(pending.items()):
                if timeout and time.monotonic() - started > timeout:
                    ray.cancel(ref, force=True)
                    pending.pop(ref)
                    report(timed_out(piece, timeout))


def _ray_piece(piece: Piece, out: str, options: PlayOptions) -> Result:
    """:func:`~pianohand.repertoire.play_piece` in a Ray task, on one thread."""
    torch.set_num_threads(1)
    return play_piece(piece, out, options)
