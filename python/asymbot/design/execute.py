"""Where chunks of designs are evaluated: in the calling thread, on local threads or processes
(the core releases the GIL), or on a Dask cluster (``dask.distributed``).

Each chunk is a list of ``Params`` evaluated by :func:`asymbot.design.metrics.evaluate_params`.
An executor's ``imap`` takes ``(key, chunk)`` jobs as workers free up and yields ``(key,
columns)`` as chunks finish, in any order, or ``(key, exception)`` for a chunk that failed (the
others go on); the caller puts the rows in order, so the same designs give the same table
whatever ran them. A local worker process that dies is replaced and its chunk evaluated again
(:attr:`LocalExecutor.retried` counts them); on Dask the scheduler does the same.
"""

from __future__ import annotations

import collections
import contextlib
import multiprocessing
import os
import pickle
import signal
import sys
import threading
from collections.abc import Callable, Hashable, Iterable, Iterator, Sequence
from concurrent.futures import (
    FIRST_COMPLETED,
    BrokenExecutor,
    CancelledError,
    Executor,
    Future,
    ProcessPoolExecutor,
    ThreadPoolExecutor,
    wait,
)
from typing import Any

import numpy as np

from ..robot.params import Params
from .metrics import evaluate_params
from .task import Task

__all__ = [
    "DEFAULT_TIMEOUT", "KINDS", "MAX_ATTEMPTS", "DaskExecutor", "EvaluationError", "Interrupted", "LocalExecutor",
    "SchedulerError", "WorkerLost", "connect", "distributed", "executor",
]

#: Seconds to wait for a Dask scheduler before giving up.
DEFAULT_TIMEOUT = 10.0

#: Times a chunk may lose its worker process before it is reported as failed (a chunk that kills
#: every process it runs on: out of memory, a crash), as Dask's ``allowed-failures``.
MAX_ATTEMPTS = 3

Chunk = Sequence[Params]
Columns = dict[str, np.ndarray]
Job = tuple[Hashable, Chunk]
Outcome = tuple[Hashable, "Columns | BaseException"]


class SchedulerError(ConnectionError):
    """The Dask scheduler cannot be reached (or the cluster fails)."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a sweep: no new chunk was started and none waited for; ``done`` of
    ``total`` designs had been evaluated, and with ``out`` (the run directory) they are kept
    there for ``resume``; without it they are discarded."""

    def __init__(self, done: int, total: int, out: str | None = None) -> None:
        kept = f"; they are kept in {out}" if out is not None else "; discarded (no out directory)"
        super().__init__(f"interrupted after {done} of {total} designs{kept}")
        self.done, self.total, self.out = done, total, out


class WorkerLost(RuntimeError):
    """A chunk whose worker process died :data:`MAX_ATTEMPTS` times (locally), or that Dask
    gave up on (``KilledWorker``)."""


class EvaluationError(RuntimeError):
    """Chunks failed (a design that breaks the evaluation, a lost worker); raised after every
    other chunk was evaluated (and, with a run directory, written). ``failures``: one line per
    failed chunk, naming its designs and the first design that fails alone."""

    def __init__(self, message: str, failures: Sequence[str]) -> None:
        super().__init__(message)
        self.failures = list(failures)


def _window(workers: int) -> int:
    """Chunks in flight at once: enough to keep every worker busy while the caller assembles
    the next chunks, few enough to bound memory (and what a crash of the caller loses)."""
    return 4 * max(workers, 1)


def _worker_init() -> None:
    """A worker process leaves Ctrl-C to the sweep's process, which stops the sweep, and ends
    with that process (killed, it cannot tell its pool's idle processes, which would wait for
    work forever)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent = multiprocessing.parent_process()
    if parent is not None:
        def watch() -> None:
            parent.join()
            os._exit(1)

        threading.Thread(target=watch, name="asymbot-design-watch", daemon=True).start()


#: Kinds of local pool: threads (the default of the Python API: the core releases the GIL in its
#: batched calls, the rest of an evaluation holds it) or processes (each evaluates its chunk
#: without the GIL; they start fresh interpreters, so a script needs the
#: ``if __name__ == "__main__":`` guard; the command line uses them). docs/design.md compares them.
KINDS = ("threads", "processes")


class _Slot:
    """A pool and the jobs in flight on it, oldest first (a pool of one process runs them in
    that order, so the oldest is the one its process was evaluating)."""

    def __init__(self, make: Callable[[], Executor]) -> None:
        self.make = make
        self.pool = make()
        self.flight: dict[Future, Job] = {}

    def stop(self) -> None:
        """Drop the jobs in flight and the pool at once (its processes killed)."""
        processes = list((getattr(self.pool, "_processes", None) or {}).values())  # the pool has no public kill
        if processes:
            # a process pool fails the jobs in flight itself once its process is killed; a job
            # cancelled here as well races with that (CPython 3.11's pool then raises
            # InvalidStateError in its manager thread, which leaves a queue's feeder thread
            # blocked, and the interpreter waits on it at exit)
            self.pool.shutdown(wait=False)
            for p in processes:
                p.terminate()
        else:
            for f in self.flight:
                f.cancel()
            self.pool.shutdown(wait=False, cancel_futures=True)
        self.flight.clear()


class LocalExecutor:
    """Chunks on ``workers`` local processes or threads (``kind``; all cores by default);
    ``workers=1`` evaluates in the calling thread. Processes run as pools of one, so a process
    that dies costs only its chunk: the pool is replaced and the chunk evaluated again
    (:attr:`retried` counts them), at most :data:`MAX_ATTEMPTS` times."""

    def __init__(self, workers: int | None = None, kind: str = "threads") -> None:
        if kind not in KINDS:
            raise ValueError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
        if workers is not None and not (isinstance(workers, int) and workers >= 1):
            raise ValueError(f"workers must be a positive integer, got {workers!r}")
        self.workers = workers or os.cpu_count() or 1
        self.kind = kind
        self.retried = 0
        self._slots: list[_Slot] = []

    def __repr__(self) -> str:
        return f"LocalExecutor(workers={self.workers}, kind={self.kind!r})"

    def __enter__(self) -> LocalExecutor:
        if self.workers > 1 and self.kind == "processes":
            ctx = multiprocessing.get_context("forkserver" if sys.platform != "win32" else "spawn")
            make: Callable[[], Executor] = lambda: ProcessPoolExecutor(1, mp_context=ctx, initializer=_worker_init)  # noqa: E731
            self._slots = [_Slot(make) for _ in range(self.workers)]
        elif self.workers > 1:
            self._slots = [_Slot(lambda: ThreadPoolExecutor(self.workers, thread_name_prefix="asymbot-design"))]
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        for slot in self._slots:
            if exc_type is None:
                slot.pool.shutdown(wait=True)
            else:  # Ctrl-C or an error: stop taking chunks, wait for none
                slot.stop()
        self._slots = []

    def imap(self, jobs: Iterable[Job], task: Task) -> Iterator[Outcome]:
        """``(key, columns)`` of every job as it finishes (``(key, exception)`` if it fails);
        ``jobs`` is consumed as workers free up."""
        if not self._slots:
            for key, chunk in jobs:
                yield key, evaluate_chunk(chunk, task)
            return
        source: Iterator[Job] | None = iter(jobs)
        queue: collections.deque[Job] = collections.deque()  # chunks to evaluate again, first
        attempts: collections.Counter[Hashable] = collections.Counter()
        per_slot = _window(self.workers) // len(self._slots)
        while True:
            for slot in self._slots:  # every pool its share of the chunks in flight
                while len(slot.flight) < per_slot and (queue or source is not None):
                    job = queue.popleft() if queue else next(source, None)  # type: ignore[arg-type]
                    if job is None:
                        source = None
                        break
                    try:
                        slot.flight[slot.pool.submit(evaluate_params, job[1], task)] = job
                    except BrokenExecutor:  # its process died since the last look
                        queue.appendleft(job)
                        yield from self._replace(slot, queue, attempts)
            flight = [f for slot in self._slots for f in slot.flight]
            if not flight:
                if queue:
                    continue
                return
            wait(flight, return_when=FIRST_COMPLETED)
            for slot in self._slots:
                broken = False
                for f in [f for f in slot.flight if f.done()]:
                    exc = f.exception()
                    if isinstance(exc, BrokenExecutor):
                        broken = True
                        continue
                    key, _ = slot.flight.pop(f)
                    yield key, exc if exc is not None else f.result()
                if broken:
                    yield from self._replace(slot, queue, attempts)

    def _replace(self, slot: _Slot, queue: collections.deque[Job], attempts: collections.Counter[Hashable]
                 ) -> Iterator[Outcome]:
        """The process of ``slot`` died: a new pool; its chunks go back to the queue, the one it
        was evaluating counted as an attempt (reported once it has used them all)."""
        lost = list(slot.flight.values())
        slot.flight.clear()
        slot.pool.shutdown(wait=False)  # the broken pool fails its jobs itself (see _Slot.stop)
        slot.pool = slot.make()
        if not lost:
            return
        (key, chunk), rest = lost[0], lost[1:]
        attempts[key] += 1
        queue.extendleft(reversed(rest))
        if attempts[key] >= MAX_ATTEMPTS:
            yield key, WorkerLost(f"its worker process died {attempts[key]} times (out of memory, or killed?)")
        else:
            self.retried += 1
            queue.appendleft((key, chunk))


def evaluate_chunk(chunk: Chunk, task: Task) -> Columns | BaseException:
    try:
        return evaluate_params(chunk, task)
    except Exception as exc:  # the chunk's own failure: reported after the others
        return exc


class DaskExecutor:
    """Chunks as tasks of a ``dask.distributed.Client``: the task is scattered to the workers
    once, each chunk of ``Params`` is one Dask task. A worker that dies is the scheduler's
    business (it runs the chunk elsewhere); :attr:`retried` stays 0."""

    retried = 0

    def __init__(self, client: Any) -> None:
        self.client = client
        self._shared: tuple[Task, Any] | None = None  # the task scattered, and its future
        self._running: Any = None  # the chunks in flight (an as_completed)

    def __enter__(self) -> DaskExecutor:
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        if exc_type is not None and self._running is not None:  # Ctrl-C or an error: wait for none
            with contextlib.suppress(OSError):
                self.client.cancel(list(self._running.futures))
        self._running = None

    def _scatter(self, task: Task) -> Any:
        """The task on every worker, scattered once for all the batches of a run (CMA-ES sends
        one a generation)."""
        if self._shared is None or self._shared[0] is not task:
            self._shared = (task, self.client.scatter(task, broadcast=True, hash=False))
        return self._shared[1]

    def __repr__(self) -> str:
        return f"DaskExecutor({self.client!r})"

    def imap(self, jobs: Iterable[Job], task: Task) -> Iterator[Outcome]:
        """As :meth:`LocalExecutor.imap`, on the cluster."""
        from dask.distributed import KilledWorker, as_completed

        running = self._running = as_completed()
        keys: dict[str, Hashable] = {}
        try:
            shared = self._scatter(task)
            source = iter(jobs)

            def submit() -> None:
                job = next(source, None)
                if job is not None:
                    f = self.client.submit(evaluate_params, list(job[1]), shared, pure=False)
                    keys[f.key] = job[0]
                    running.add(f)

            for _ in range(_window(self._workers())):
                submit()
            for f in running:
                key = keys.pop(f.key)
                try:
                    outcome: Columns | BaseException = f.result()
                except KilledWorker as exc:
                    outcome = WorkerLost(f"Dask gave up on it: {exc}")
                except (CancelledError, OSError) as exc:  # the cluster lost it, not the chunk's failure
                    raise SchedulerError(f"the Dask cluster lost a chunk: {exc}") from exc
                except Exception as exc:  # the chunk's own failure: reported after the others
                    outcome = exc
                yield key, outcome
                submit()
        except OSError as exc:
            raise SchedulerError(f"the Dask cluster failed during the sweep: {exc}") from exc

    def _workers(self) -> int:
        return sum(w.get("nthreads", 1) for w in self.client.scheduler_info().get("workers", {}).values()) or 1


def distributed() -> Any:
    """The module ``dask.distributed``, or an ImportError that says how to install it."""
    try:
        import dask.distributed
    except ImportError as exc:
        raise ImportError("a Dask cluster needs dask.distributed: pip install 'asymbot[dask]'") from exc
    return dask.distributed


def connect(address: str, timeout: float = DEFAULT_TIMEOUT) -> Any:
    """A ``dask.distributed.Client`` on the scheduler at ``address`` (e.g. tcp://HOST:8786);
    :class:`SchedulerError` if it does not answer within ``timeout`` s."""
    try:
        return distributed().Client(address, timeout=timeout)
    except (OSError, TimeoutError) as exc:  # dask raises OSError("Timed out trying to connect ...")
        raise SchedulerError(
            f"cannot reach the Dask scheduler at {address} within {timeout:g} s ({exc}); is `dask scheduler` "
            "running there and the port open?"
        ) from exc
    except ValueError as exc:  # a malformed address
        raise SchedulerError(f"not a Dask scheduler address: {address!r} ({exc})") from exc


def _check_pickles(task: Task, where: str) -> None:
    try:
        pickle.dumps(task)
    except (pickle.PicklingError, TypeError, AttributeError) as exc:
        raise TypeError(f"{where} needs a task that pickles (a mass model must be a module-level function or "
                        f"a LinearDensity, not a lambda or a closure): {exc}") from exc


@contextlib.contextmanager
def executor(task: Task, client: Any = None, workers: int | None = None, timeout: float = DEFAULT_TIMEOUT,
             kind: str = "threads") -> Iterator[Any]:
    """Yield the executor for ``client``: a :class:`LocalExecutor` for ``None``, Dask for a
    ``dask.distributed.Client`` or a scheduler address (connected here and closed after).
    ``task`` is checked to pickle where it has to travel."""
    if client is not None or (kind == "processes" and (workers or os.cpu_count() or 1) > 1):
        _check_pickles(task, "a Dask cluster" if client is not None else "a local process pool")
    if client is None:
        with LocalExecutor(workers, kind) as local:
            yield local
    elif isinstance(client, str):
        c = connect(client, timeout)
        try:
            with DaskExecutor(c) as dask:
                yield dask
        finally:
            c.close()
    else:
        with DaskExecutor(client) as dask:
            yield dask
