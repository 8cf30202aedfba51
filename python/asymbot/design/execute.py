"""Where chunks of designs are evaluated: on all local cores (a thread pool; the core releases
the GIL) or on a Dask cluster (``dask.distributed``), with a progress bar and a clean Ctrl-C.

Each chunk is a list of ``Params`` evaluated by :func:`asymbot.design.metrics.evaluate_params`;
the results come back in chunk order whatever the order of completion, so the same designs give
the same table locally and on a cluster.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import pickle
import signal
import sys
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, ThreadPoolExecutor, wait
from typing import Any

import numpy as np

from ..params import Params
from .metrics import evaluate_params
from .task import Task

__all__ = [
    "DEFAULT_TIMEOUT", "KINDS", "DaskExecutor", "Interrupted", "LocalExecutor", "SchedulerError", "connect", "executor",
]

#: Seconds to wait for a Dask scheduler before giving up.
DEFAULT_TIMEOUT = 10.0

Chunk = Sequence[Params]
Columns = dict[str, np.ndarray]


class SchedulerError(ConnectionError):
    """The Dask scheduler cannot be reached (or the cluster fails)."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a sweep: the pending chunks were cancelled and the partial results
    discarded; ``done`` of ``total`` designs had been evaluated."""

    def __init__(self, done: int, total: int) -> None:
        super().__init__(f"interrupted after {done} of {total} designs")
        self.done, self.total = done, total


def _window(workers: int) -> int:
    """Chunks in flight at once: enough to keep every worker busy while the caller assembles
    the next chunks, few enough to bound memory."""
    return 4 * max(workers, 1)


def _ignore_sigint() -> None:
    """Worker processes leave Ctrl-C to the parent, which cancels the sweep."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


#: Kinds of local pool: threads (the default of the Python API: the core releases the GIL in its
#: batched calls, the rest of an evaluation holds it) or processes (each evaluates its chunk
#: without the GIL; they start fresh interpreters, so a script needs the
#: ``if __name__ == "__main__":`` guard; the command line uses them). docs/design.md compares them.
KINDS = ("threads", "processes")


class LocalExecutor:
    """Chunks on ``workers`` local processes or threads (``kind``; all cores by default);
    ``workers=1`` evaluates in the calling thread."""

    def __init__(self, workers: int | None = None, kind: str = "threads") -> None:
        if kind not in KINDS:
            raise ValueError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
        if workers is not None and not (isinstance(workers, int) and workers >= 1):
            raise ValueError(f"workers must be a positive integer, got {workers!r}")
        self.workers = workers or os.cpu_count() or 1
        self.kind = kind
        self._pool: Executor | None = None

    def __repr__(self) -> str:
        return f"LocalExecutor(workers={self.workers}, kind={self.kind!r})"

    def __enter__(self) -> LocalExecutor:
        if self.workers > 1 and self.kind == "processes":
            ctx = multiprocessing.get_context("forkserver" if sys.platform != "win32" else "spawn")
            self._pool = ProcessPoolExecutor(self.workers, mp_context=ctx, initializer=_ignore_sigint)
        elif self.workers > 1:
            self._pool = ThreadPoolExecutor(self.workers, thread_name_prefix="asymbot-design")
        return self

    def __exit__(self, *exc: object) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)  # running chunks finish (milliseconds)
            self._pool = None

    def map(self, chunks: Iterable[Chunk], task: Task, on_done: Callable[[int], None]) -> list[Columns]:
        """The columns of every chunk, in order; ``chunks`` is consumed as the workers take them;
        ``on_done(n)`` after each chunk of n designs."""
        if self._pool is None:
            out_inline = []
            for c in chunks:
                out_inline.append(evaluate_params(c, task))
                on_done(len(c))
            return out_inline
        out: dict[int, Columns] = {}
        sizes: dict[Future, tuple[int, int]] = {}
        try:
            for i, c in enumerate(chunks):
                while len(sizes) >= _window(self.workers):
                    self._collect(sizes, out, on_done)
                sizes[self._pool.submit(evaluate_params, c, task)] = (i, len(c))
            while sizes:
                self._collect(sizes, out, on_done)
        except BaseException:  # Ctrl-C or an error: drop the chunks not started
            for f in sizes:
                f.cancel()
            raise
        return [out[i] for i in range(len(out))]

    @staticmethod
    def _collect(sizes: dict[Future, tuple[int, int]], out: dict[int, Columns], on_done: Callable[[int], None]) -> None:
        done, _ = wait(sizes, return_when=FIRST_COMPLETED)
        for f in done:
            i, n = sizes.pop(f)
            out[i] = f.result()
            on_done(n)


class DaskExecutor:
    """Chunks as tasks of a ``dask.distributed.Client``: the task is scattered to the workers
    once, each chunk of ``Params`` is one Dask task."""

    def __init__(self, client: Any) -> None:
        self.client = client
        self._shared: tuple[Task, Any] | None = None  # the task scattered, and its future

    def _scatter(self, task: Task) -> Any:
        """The task on every worker, scattered once for all the batches of a run (CMA-ES sends
        one a generation)."""
        if self._shared is None or self._shared[0] is not task:
            self._shared = (task, self.client.scatter(task, broadcast=True, hash=False))
        return self._shared[1]

    def __repr__(self) -> str:
        return f"DaskExecutor({self.client!r})"

    def map(self, chunks: Iterable[Chunk], task: Task, on_done: Callable[[int], None]) -> list[Columns]:
        """As :meth:`LocalExecutor.map`, on the cluster."""
        from dask.distributed import as_completed

        out: dict[int, Columns] = {}
        live: dict[str, tuple[int, int]] = {}
        running = as_completed()
        try:
            shared = self._scatter(task)
            window = _window(self._workers())
            for i, c in enumerate(chunks):
                f = self.client.submit(evaluate_params, list(c), shared, pure=False)
                live[f.key] = (i, len(c))
                running.add(f)
                while running.count() >= window:
                    self._collect(next(running), live, out, on_done)
            for f in running:
                self._collect(f, live, out, on_done)
        except KeyboardInterrupt:
            self.client.cancel(list(running.futures))
            raise
        except OSError as exc:
            raise SchedulerError(f"the Dask cluster failed during the sweep: {exc}") from exc
        return [out[i] for i in range(len(out))]

    def _workers(self) -> int:
        return sum(w.get("nthreads", 1) for w in self.client.scheduler_info().get("workers", {}).values()) or 1

    @staticmethod
    def _collect(f: Any, live: dict[str, tuple[int, int]], out: dict[int, Columns],
                 on_done: Callable[[int], None]) -> None:
        i, n = live.pop(f.key)
        out[i] = f.result()
        on_done(n)


def connect(address: str, timeout: float = DEFAULT_TIMEOUT) -> Any:
    """A ``dask.distributed.Client`` on the scheduler at ``address`` (e.g. tcp://HOST:8786);
    :class:`SchedulerError` if it does not answer within ``timeout`` s."""
    try:
        from dask.distributed import Client
    except ImportError as exc:
        raise ImportError("a Dask cluster needs dask.distributed: pip install 'asymbot[dask]'") from exc
    try:
        return Client(address, timeout=timeout)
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
            yield DaskExecutor(c)
        finally:
            c.close()
    else:
        yield DaskExecutor(client)
