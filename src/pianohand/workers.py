"""Where the pieces of a repertoire are played: local worker processes, or a Ray cluster.

Local workers are processes of their own (spawned: nothing of the parent's state is shared),
each playing one piece at a time; one that outlives the piece's timeout is stopped and a new
one started. With Ray (an optional extra, ``pip install 'pianohand[ray]'``) every piece is a
task of one CPU, as many in flight as the cluster has CPUs, a task past its timeout
cancelled. Either way each result is handed to ``report`` as it comes, and a SIGINT (or a
SIGTERM, which the command turns into one) stops the workers and leaves the rows reported
so far. A worker stopped in a piece (its timeout, the run interrupted) is sent SIGTERM, on
which it discards the piece's unfinished outputs; whatever a worker killed outright left
behind is swept from the piece's folder after it.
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
from pianohand.interrupts import terminate_as_interrupt
from pianohand.performance import PlayOptions
from pianohand.repertoire import Piece, failed, play_piece, sweep, timed_out
from pianohand.rows import Result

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
    workers share the cores); SIGTERM stops it, its piece's unfinished outputs discarded."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides what an interrupt stops
    torch.set_num_threads(1)
    try:
        with terminate_as_interrupt():
            conn.send(READY)  # imported: a piece's time starts now
            while (task := conn.recv()) is not None:
                conn.send(play_piece(*task))
    except (KeyboardInterrupt, EOFError, BrokenPipeError):  # stopped by the parent, or the parent is gone
        pass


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

    def stop(self, out: str | None = None) -> None:
        """End the process (SIGTERM, then SIGKILL after 5 s); with ``out``, sweep its piece's folder."""
        self.process.terminate()
        self.process.join(5)
        if self.process.is_alive():
            self.process.kill()
            self.process.join(5)
        if out is not None and self.piece is not None:
            sweep(out, self.piece)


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
                    message = failed(w.piece, "error", "its worker process died") if w.piece else None
                    pool[pool.index(w)] = _replace(w, context, out)
                if message == READY:
                    w.ready = True
                elif message is not None:
                    report(message)
                    w.piece = None
            for k, w in enumerate(pool):
                if w.piece is not None and timeout and time.monotonic() - w.started > timeout:
                    piece = w.piece
                    pool[k] = _replace(w, context, out)
                    report(timed_out(piece, timeout))
            for w in pool:
                if w.ready and w.piece is None and queue:
                    w.give(queue.popleft(), out, options)
    finally:
        for w in pool:
            if w.piece is None and w.ready and w.process.is_alive():
                w.conn.send(None)
                w.process.join(5)
            w.stop(out)


def _replace(worker: _Worker, context, out: str) -> _Worker:
    worker.stop(out)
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
        try:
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
                        report(failed(piece, "error", str(exc).splitlines()[0]))
                for ref, (piece, started) in list(pending.items()):
                    if timeout and time.monotonic() - started > timeout:
                        _cancel(ray, ref, piece, out)
                        pending.pop(ref)
                        report(timed_out(piece, timeout))
        finally:
            for ref, (piece, _) in pending.items():
                _cancel(ray, ref, piece, out)


def _cancel(ray, ref, piece: Piece, out: str) -> None:
    """Cancel a piece's task (its worker killed) and sweep what it left in the piece's folder."""
    ray.cancel(ref, force=True)
    try:
        ray.wait([ref], timeout=5)
    except Exception:  # a cancelled task's wait may raise: it is gone either way
        pass
    sweep(out, piece)


def _ray_piece(piece: Piece, out: str, options: PlayOptions) -> Result:
    """:func:`~pianohand.repertoire.play_piece` in a Ray task, on one thread."""
    torch.set_num_threads(1)
    return play_piece(piece, out, options)
