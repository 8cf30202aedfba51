"""Searching the design space: grid, random and Latin-hypercube sampling, CMA-ES on a
constrained scalar objective, and the :class:`Result` table (best design, Pareto fronts,
Parquet / CSV, ``best.toml``).

Sampling happens in the calling process from ``numpy.random.default_rng(seed)``, and every
design's metrics depend on that design alone, so a seeded run gives the same table on local
threads and on a Dask cluster, whatever the number of workers. With a run directory
(``out``, :mod:`~asymbot.design.store`) each finished chunk is written as it comes, and a
resumed run evaluates only what is not there yet.
"""

from __future__ import annotations

import contextlib
import importlib.metadata
import math
import os
import pickle
import signal
import threading
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..robot.params import Params
from .execute import DEFAULT_TIMEOUT, EvaluationError, Interrupted, WorkerLost, distributed, evaluate_chunk, executor
from .metrics import CONSTRAINTS, assemble, evaluate_params, merge
from .store import RunDir, RunDirError, atomic_write, manifest
from .task import Task

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

__all__ = ["CHUNK", "METHODS", "SENSES", "InfeasibleTaskError", "Result", "run", "sample"]

#: Search methods of :func:`run`.
METHODS = ("random", "grid", "lhs", "cmaes")

#: Metrics where larger is better (for Pareto fronts); every other metric is minimised.
SENSES = {k: "max" for k in ("gci", "workspace_fraction", "motion_fraction", "min_det_jx", "min_jq", "min_sin_theta_h")}

#: Designs per chunk (one task of a worker, one file of a run directory), locally and on Dask:
#: large enough that what a chunk costs besides its evaluations (a Dask task takes milliseconds
#: to schedule and ship, a chunk file about as long to write) is small against them (see
#: docs/design.md), small enough for a smooth progress bar. The table does not depend on it.
CHUNK = 256

Columns = dict[str, np.ndarray]
#: A chunk being evaluated: (its end row, which designs assemble, their assembly gaps, their Params).
Pending = tuple[int, np.ndarray, np.ndarray, list[Params]]


class InfeasibleTaskError(ValueError):
    """No evaluated design satisfies the task; the message says which constraints fail most."""


def sample(task: Task, method: str, n: int, seed: int | None = 0) -> np.ndarray:
    """``n`` designs (n, k) of the task's k variables within their bounds: ``random`` (uniform),
    ``lhs`` (Latin hypercube: one design in each of n equal slices of every variable) or
    ``grid`` (m points per variable, m = ⌊n^(1/k)⌋ ≥ 2, so mᵏ ≤ n designs, the bounds included)."""
    k = len(task.names)
    if k == 0:
        raise ValueError("the task has no design variables: give variables={name: (lo, hi), ...}")
    _check_count(n)
    lo, hi = _bounds(task)
    rng = np.random.default_rng(seed)
    if method == "random":
        u = rng.random((n, k))
    elif method == "lhs":
        u = (np.column_stack([rng.permutation(n) for _ in range(k)]) + rng.random((n, k))) / n
    elif method == "grid":
        m = int(math.floor(n ** (1.0 / k) + 1e-9))
        if m < 2:
            raise ValueError(f"a grid over {k} variables needs n >= 2**{k} = {2**k} designs, got {n}")
        axes = np.meshgrid(*[np.linspace(0.0, 1.0, m)] * k, indexing="ij")
        u = np.column_stack([a.reshape(-1) for a in axes])
    else:
        raise ValueError(f"unknown method {method!r} (expected one of {', '.join(METHODS)})")
    return lo + (hi - lo) * u


def _check_count(n: Any) -> None:
    if not (isinstance(n, int | np.integer) and n >= 1):
        raise ValueError(f"n must be a positive integer, got {n!r}")


def _bounds(task: Task) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = (np.array([task.variables[v][j] for v in task.names]) for j in (0, 1))
    return lo, hi


def _scalar(cols: Columns, task: Task) -> np.ndarray:
    """The objective to minimise, +inf where it is not finite."""
    v = cols[task.objective].astype(float) * (-1.0 if task.maximize else 1.0)
    return np.where(np.isfinite(v), v, np.inf)


def run(task: Task, method: str = "lhs", n: int = 1000, seed: int | None = 0, client: Any = None, *,
        workers: int | None = None, chunk_size: int | None = None, progress: bool | None = None,
        popsize: int | None = None, timeout: float = DEFAULT_TIMEOUT, local: str = "threads",
        out: str | os.PathLike[str] | None = None, resume: bool = False, force: bool = False) -> Result:
    """Evaluate ``n`` designs of ``task`` chosen by ``method`` (:data:`METHODS`) and return the
    :class:`Result`.

    ``random``, ``lhs``, ``grid``: :func:`sample` (seeded by ``seed``). ``cmaes``: CMA-ES (the
    ``cmaes`` package) over the variables scaled to [0, 1], ``popsize`` designs a generation
    (its default, 4 + ⌊3 ln k⌋, otherwise), until ``n`` designs have been evaluated (whole
    generations) or it converges; each generation ranks the designs by (violation, objective),
    so a feasible design beats every infeasible one and among the infeasible the smaller
    violation wins.

    Execution: ``client=None`` runs on ``workers`` local threads (all cores; ``workers=1``: in
    the calling thread), or processes with ``local="processes"`` (faster, see docs/design.md; a
    script must then call ``run`` under ``if __name__ == "__main__":``, as for any
    multiprocessing pool that starts fresh interpreters; a process that dies is replaced and
    its chunk evaluated again, :attr:`Result.retried`); a ``dask.distributed.Client`` or a
    scheduler address (``"tcp://HOST:8786"``, connected within ``timeout`` s, else
    :class:`~asymbot.design.SchedulerError`) runs the chunks of ``chunk_size`` designs (256 by
    default) on the cluster. ``progress``: a tqdm bar (``None``: only on a terminal). A chunk
    that fails is reported (:class:`~asymbot.design.EvaluationError`, with the first design that
    fails alone) after the others finish.

    ``out``: a run directory (:mod:`~asymbot.design.store`) where every finished chunk is
    written as it comes (a directory holding another run is refused unless ``force``, which
    overwrites it). ``resume=True`` continues the run there: only the designs not on disk are
    evaluated, and the table is the one an uninterrupted run gives; a run with other arguments
    is refused (:class:`~asymbot.design.RunDirError`); ``seed``, ``chunk_size`` and ``popsize``
    left at ``None`` take the run's. With ``out`` and ``seed=None`` a seed is drawn and
    recorded (:attr:`Result.seed`).

    Ctrl-C starts no further chunk, waits for none, and raises
    :class:`~asymbot.design.Interrupted` (a KeyboardInterrupt) with the designs done; with
    ``out`` they are on disk for ``resume``, without it they are discarded.
    """
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r} (expected one of {', '.join(METHODS)})")
    _check_count(n)
    if out is not None:
        there = RunDir.read_manifest(os.fspath(out)) if resume and not force else None
        if there is not None:  # the run's own where left open
            seed = there.get("seed") if seed is None else seed
            chunk_size = there.get("chunk_size") if chunk_size is None else chunk_size
            popsize = there.get("popsize") if popsize is None else popsize
        elif seed is None:
            seed = int(np.random.SeedSequence().generate_state(1)[0])
    if chunk_size is None:
        chunk_size = CHUNK
    if not (isinstance(chunk_size, int) and chunk_size >= 1):
        raise ValueError(f"chunk_size must be a positive integer, got {chunk_size!r}")
    empty = evaluate_params([], task)  # no design: checks the objective and the require bounds first
    if task.objective not in empty:
        raise ValueError(f"objective {task.objective!r} is not a metric (metrics: {', '.join(sorted(empty))})")
    _imports(method, client)
    from tqdm.auto import tqdm

    store = None
    if out is not None:
        identity = manifest(task, method, n, seed, chunk_size, popsize if method == "cmaes" else None)
        store = RunDir(os.fspath(out), identity, resume=resume, force=force)
    bar = tqdm(total=n, disable=None if progress is None else not progress, unit="design", desc="asymbot design",
               smoothing=0.1)
    sweep = None
    try:
        with _CtrlC() as ctrl_c, executor(task, client, workers, timeout, local) as ex:
            sweep = _Sweep(task, ex, chunk_size, store, bar, empty, ctrl_c)
            if method == "cmaes":
                values, cols = _cmaes(task, n, seed, popsize, sweep)
            else:
                values = sample(task, method, n, seed)
                bar.total = len(values)
                cols, _ = sweep(values)
    except KeyboardInterrupt:
        done = store.done() if store is not None else sweep.done if sweep is not None else 0
        raise Interrupted(done, int(bar.total or n), None if store is None else store.path) from None
    finally:
        bar.close()
    return Result(task, _table(cols), method, seed, retried=ex.retried, resumed=sweep.resumed)


def _imports(method: str, client: Any) -> None:
    """Import the optional modules that the run needs (pandas for the table, tqdm, cmaes for
    CMA-ES, dask.distributed for a scheduler address) before anything is evaluated or written,
    so that a missing one is named first."""
    import pandas  # noqa: F401
    import tqdm  # noqa: F401

    if method == "cmaes":
        import cmaes  # noqa: F401
    if isinstance(client, str):
        distributed()


class _CtrlC:
    """Ctrl-C during a sweep: a KeyboardInterrupt wherever the main thread is, but inside
    :meth:`held` (writing a finished chunk, telling CMA-ES a generation) only at its end, so
    that what is on disk and what the sweep holds stay whole. Only in the main thread, and
    only where Ctrl-C has its default handler."""

    def __init__(self) -> None:
        self.depth, self.pending = 0, False
        self._old: Any = None  # the handler replaced

    def __enter__(self) -> _CtrlC:
        if threading.current_thread() is threading.main_thread() and \
                signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            self._old = signal.signal(signal.SIGINT, self._handler)
        return self

    def __exit__(self, *exc: object) -> None:
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)

    def _handler(self, signum: int, frame: Any) -> None:
        if not self.depth:
            raise KeyboardInterrupt
        self.pending = True

    @contextlib.contextmanager
    def held(self) -> Iterator[None]:
        self.depth += 1
        try:
            yield
        finally:
            self.depth -= 1
            if self.pending and not self.depth:
                self.pending = False
                raise KeyboardInterrupt


class _Sweep:
    """Evaluates batches of designs chunk by chunk on an executor: a chunk that the run
    directory holds is read back, the others are evaluated and, as each finishes, written
    there (or handed back unwritten, for CMA-ES to write a few generations at once)."""

    def __init__(self, task: Task, ex: Any, chunk_size: int, store: RunDir | None, bar: Any, empty: Columns,
                 ctrl_c: _CtrlC) -> None:
        self.task, self.ex, self.chunk_size, self.store, self.bar, self.empty = task, ex, chunk_size, store, bar, empty
        self.held = ctrl_c.held
        k = len(task.names)
        self.columns = list(merge(np.empty((0, k)), task.names, np.zeros(0, dtype=bool), np.empty(0), empty))
        self.done = 0  # designs evaluated or read back
        self.resumed = 0  # designs read back

    def _tick(self, n: int) -> None:
        self.done += n
        self.bar.update(n)

    def stored(self, start: int, stop: int, values: np.ndarray | None = None) -> Columns | None:
        """Rows ``start`` ≤ design < ``stop`` from the run directory, if it holds them with this
        run's columns (and designs ``values``, when given); they count as done."""
        cols = None if self.store is None else self.store.read(start, stop)
        if cols is None or list(cols) != self.columns:
            return None
        if values is not None and not all(np.array_equal(cols[k], values[:, j]) for j, k in enumerate(self.task.names)):
            return None
        self.resumed += stop - start
        self._tick(stop - start)
        return cols

    def __call__(self, values: np.ndarray, offset: int = 0, write: bool = True
                 ) -> tuple[Columns, list[tuple[int, int, Columns]]]:
        """The columns of the designs ``values``, rows ``offset`` on of the run; and, with
        ``write=False``, the chunks evaluated here and not written, (start, stop, columns)."""
        n, size = len(values), self.chunk_size
        parts: dict[int, Columns] = {}
        todo = []
        for a in range(0, n, size):
            b = min(a + size, n)
            cols = self.stored(offset + a, offset + b, values[a:b])
            if cols is None:
                todo.append((a, b))
            else:
                parts[a] = cols
        chunks: dict[int, Pending] = {}
        unwritten: list[tuple[int, int, Columns]] = []

        def finish(a: int, cols: Columns) -> None:
            with self.held():
                b, ok, gap, _ = chunks[a]
                full = merge(values[a:b], self.task.names, ok, gap, cols)
                if self.store is not None and write:
                    self.store.write(offset + a, offset + b, full)
                else:
                    unwritten.append((offset + a, offset + b, full))
                parts[a] = full
                self._tick(b - a)

        def jobs() -> Iterator[tuple[int, list[Params]]]:  # assembled as the workers take them
            for a, b in todo:
                params, gap = assemble(self.task, values[a:b])
                good = [p for p in params if p is not None]
                chunks[a] = (b, np.array([p is not None for p in params], dtype=bool), gap, good)
                if good:
                    yield a, good
                else:  # nothing to evaluate
                    finish(a, self.empty)

        failed: list[tuple[int, BaseException]] = []
        for a, outcome in self.ex.imap(jobs(), self.task):
            if isinstance(outcome, BaseException):
                failed.append((a, outcome))
            else:
                finish(a, outcome)
        if failed:
            raise self._failure(failed, values, offset, chunks, len(todo))
        cols = {k: np.concatenate([parts[a][k] for a in sorted(parts)]) for k in self.columns}
        return cols, unwritten

    def _failure(self, failed: list[tuple[int, BaseException]], values: np.ndarray, offset: int,
                 chunks: dict[int, Pending], evaluated: int) -> EvaluationError:
        """The chunks that failed, each with the first of its designs that fails alone (not
        looked for where the chunk killed its worker: it would kill this process)."""
        lines = []
        for a, exc in sorted(failed, key=lambda f: f[0]):
            b, ok, _, good = chunks[a]
            why = " ".join(str(exc).split())  # one line
            if not isinstance(exc, WorkerLost):
                why = f"{type(exc).__name__}: {why}"
            line = f"designs {offset + a}-{offset + b - 1}: {why}"
            if not isinstance(exc, WorkerLost):
                for row, p in zip(a + np.flatnonzero(ok), good):
                    if isinstance(evaluate_chunk([p], self.task), BaseException):
                        design = ", ".join(f"{k} = {float(v)!r}" for k, v in zip(self.task.names, values[row]))
                        line += f"; the first design that fails alone: design {offset + row} ({design})"
                        break
            lines.append(line)
        kept = ""
        if self.store is not None and len(lines) < evaluated:
            kept = f"; the others are written to {self.store.path}"
        more = f" (and {len(lines) - 1} more)" if len(lines) > 1 else ""
        return EvaluationError(f"{len(lines)} of {evaluated} chunks failed{kept}: {lines[0]}{more}", lines)


def _cmaes(task: Task, n: int, seed: int | None, popsize: int | None, sweep: _Sweep) -> tuple[np.ndarray, Columns]:
    """CMA-ES over the task's variables (see :func:`run`). With a run directory, the optimizer
    is checkpointed once the rows of its generations are on disk: every generation when a
    generation is at least a chunk, otherwise once a chunk's worth of rows is unwritten (and
    on Ctrl-C), so that a resumed run continues from the last one."""
    from cmaes import CMA

    k = len(task.names)
    if k < 2:
        raise ValueError("CMA-ES needs at least two design variables; use method='grid' for one")
    lo, hi = _bounds(task)
    store = sweep.store
    values: list[np.ndarray] = []
    parts: list[Columns] = []
    state = store.load_checkpoint() if store is not None else None
    if state is not None:
        opt = _restore(state, store)  # type: ignore[arg-type]
        done = sweep.stored(0, state["rows"])
        if done is None:
            raise RunDirError(f"{store.path} lacks rows of the CMA-ES generations it checkpointed (designs below "  # type: ignore[union-attr]
                              f"{state['rows']})", "overwrite the run with {force}")
        values.append(np.column_stack([done[v] for v in task.names]))
        parts.append(done)
    else:
        opt = CMA(mean=np.full(k, 0.5), sigma=0.25, bounds=np.tile([0.0, 1.0], (k, 1)), seed=seed,
                  population_size=popsize)
    evaluated = sum(len(v) for v in values)
    whole = opt.population_size >= sweep.chunk_size  # a generation is written chunk by chunk
    pending: tuple[list[tuple[int, int, Columns]], dict[str, Any] | None] = ([], None)  # rows unwritten, checkpoint
    try:
        while evaluated < n and not opt.should_stop():
            u = np.array([opt.ask() for _ in range(opt.population_size)])
            x = lo + (hi - lo) * u
            cols, unwritten = sweep(x, evaluated, write=whole)
            f = _scalar(cols, task)
            order = np.lexsort((f, cols["violation"]))  # by violation, then objective
            rank = np.empty(len(order))
            rank[order] = np.arange(len(order))
            with sweep.held():  # the optimizer, the rows and the checkpoint move together
                opt.tell(list(zip(u, rank)))  # CMA-ES uses only the ranking
                values.append(x)
                parts.append(cols)
                evaluated += len(x)
                if store is not None:
                    pending = (pending[0] + unwritten, _checkpoint(opt, evaluated))
                    if whole or sum(b - a for a, b, _ in pending[0]) >= sweep.chunk_size:
                        _flush(store, pending)
                        pending = ([], None)
        if store is not None:
            _flush(store, pending)
    except (KeyboardInterrupt, Exception):
        if store is not None:  # the generations finished are kept (Ctrl-C, a chunk that failed)
            _flush(store, pending)
        raise
    return np.concatenate(values), {c: np.concatenate([p[c] for p in parts]) for c in parts[0]}


def _cmaes_version() -> str:
    return importlib.metadata.version("cmaes")


def _checkpoint(opt: Any, rows: int) -> dict[str, Any]:
    """The optimizer's whole state after ``rows`` designs: its attributes as they are, the
    random generator included (cmaes's own pickling leaves the generator out and keeps only
    the covariance's upper triangle, so a restored optimizer would draw other designs)."""
    return {"cmaes": _cmaes_version(), "rows": rows, "optimizer": pickle.dumps(dict(vars(opt)))}


def _restore(state: dict[str, Any], store: RunDir) -> Any:
    from cmaes import CMA

    if state.get("cmaes") != _cmaes_version():
        raise RunDirError(f"the CMA-ES checkpoint in {store.path} was written by cmaes {state.get('cmaes')}, this is "
                          f"cmaes {_cmaes_version()}", "resume with that version, or overwrite the run with {force}")
    opt = CMA.__new__(CMA)
    opt.__dict__.update(pickle.loads(state["optimizer"]))
    return opt


def _flush(store: RunDir, pending: tuple[list[tuple[int, int, Columns]], dict[str, Any] | None]) -> None:
    """Write the rows not yet written (each run of consecutive ones as one file), then the
    checkpoint that needs them."""
    rows, state = pending
    run: list[tuple[int, int, Columns]] = []
    for part in [*rows, None]:
        if run and (part is None or part[0] != run[-1][1]):
            store.write(run[0][0], run[-1][1], {c: np.concatenate([p[2][c] for p in run]) for c in run[0][2]})
            run = []
        if part is not None:
            run.append(part)
    if state is not None:
        store.save_checkpoint(state)


def _table(cols: dict[str, np.ndarray]) -> pd.DataFrame:
    import pandas as pd

    table = pd.DataFrame(cols)
    table.index.name = "design"
    return table


# --------------------------------------------------------------------------------------------
# the result


@dataclass(frozen=True, eq=False)
class Result:
    """The outcome of :func:`run`: ``table`` (a pandas DataFrame, one row per design: the
    variables, the metrics, the constraints), the ``task``, the ``method`` and ``seed``;
    ``retried``: chunks evaluated again because their local worker process died; ``resumed``:
    designs read back from the run directory rather than evaluated."""

    task: Task
    table: pd.DataFrame
    method: str
    seed: int | None
    retried: int = 0
    resumed: int = 0

    def __repr__(self) -> str:
        feasible = int(self.table["feasible"].sum())
        return f"Result({len(self.table)} designs, {feasible} feasible, method={self.method!r})"

    @property
    def feasible(self) -> pd.DataFrame:
        """The rows of the designs that satisfy every constraint."""
        return self.table[self.table["feasible"]]

    def failures(self) -> pd.Series:
        """How many designs fail each constraint (a design counts once for every constraint it
        fails; one that does not assemble only for ``assembles``), most frequent first."""
        import pandas as pd

        names = [f for fs in self.table["fails"] for f in fs.split(";") if f]
        counts = pd.Series(names, dtype=object).value_counts()
        order = [CONSTRAINTS.index(k) if k in CONSTRAINTS else len(CONSTRAINTS) for k in counts.index]
        return counts.iloc[np.lexsort((order, -counts.to_numpy()))]  # ties in the order of CONSTRAINTS

    def explain(self) -> str:
        """One line per failing constraint: how many of the designs fail it."""
        n = len(self.table)
        return "; ".join(f"{name}: {count} of {n}" for name, count in self.failures().items())

    @property
    def best_index(self) -> int:
        """The row of the feasible design with the best objective; :class:`InfeasibleTaskError`
        if there is none."""
        feas = self.feasible
        if feas.empty:
            n = len(self.table)
            top = self.failures()
            most = f"{top.index[0]} ({top.iloc[0]} of {n} designs)" if len(top) else "none recorded"
            raise InfeasibleTaskError(
                f"no design out of {n} satisfies the task; the constraint that fails most often: {most}. "
                f"All failures: {self.explain()}"
            )
        v = feas[self.task.objective].astype(float) * (-1.0 if self.task.maximize else 1.0)
        return int(v.where(np.isfinite(v), np.inf).idxmin())

    def params(self, i: int) -> Params:
        """The ``Params`` of the design in row ``i``."""
        row = self.table.loc[i]
        return self.task.design({k: float(row[k]) for k in self.task.names})

    @property
    def best(self) -> Params:
        """The ``Params`` of the best feasible design (see :attr:`best_index`)."""
        return self.params(self.best_index)

    def pareto(self, x: str, y: str, sense: Sequence[str] | None = None) -> pd.DataFrame:
        """The feasible designs that no other feasible design beats in both metrics ``x`` and
        ``y``, sorted by ``x``. ``sense``: ("min" | "max", "min" | "max"), by default
        :data:`SENSES` (``gci`` and the margins maximised, the rest minimised)."""
        s = tuple(sense) if sense is not None else (SENSES.get(x, "min"), SENSES.get(y, "min"))
        for name in (x, y):
            if name not in self.table:
                raise ValueError(f"{name!r} is not a column (columns: {', '.join(self.table.columns)})")
        if any(v not in ("min", "max") for v in s) or len(s) != 2:
            raise ValueError(f"sense must be two of 'min' or 'max', got {sense!r}")
        feas = self.feasible
        a = feas[[x, y]].to_numpy(dtype=float) * np.array([1.0 if v == "min" else -1.0 for v in s])
        keep = np.isfinite(a).all(axis=1)
        a, idx = a[keep], feas.index[keep]
        order = np.lexsort((a[:, 1], a[:, 0]))
        front, best_y = [], np.inf
        for i in order:  # sweep by x: a point is on the front if its y beats every smaller x
            if a[i, 1] < best_y:
                front.append(idx[i])
                best_y = a[i, 1]
        return self.table.loc[front]

    def plot_pareto(self, x: str, y: str, sense: Sequence[str] | None = None,
                    reference: dict[str, Any] | None = None) -> Figure:
        """Every design (grey: infeasible, blue: feasible) and the Pareto front of :meth:`pareto`
        in the plane of ``x`` and ``y``; ``reference`` (an :func:`~asymbot.design.evaluate` dict,
        e.g. Table 1's) is marked."""
        from .figures import design_pareto

        return design_pareto(self.table, self.pareto(x, y, sense), x, y, reference)

    def write(self, path: str | os.PathLike[str]) -> None:
        """Write the table (atomically: a temporary file, then renamed): Parquet for a
        ``.parquet`` name (needs pyarrow), CSV otherwise."""
        path = os.fspath(path)
        if path.endswith(".parquet"):
            try:
                atomic_write(path, self.table.to_parquet)
            except ImportError as exc:
                raise ImportError("writing Parquet needs pyarrow: pip install 'asymbot[design]'") from exc
        else:
            atomic_write(path, self.table.to_csv)

    def write_best(self, path: str | os.PathLike[str]) -> Params:
        """Write the best design as a parameter file that every ``--params`` option reads
        (``Params.to_toml``, after a comment line naming the run) and return it. Its load M is
        the task's payload, so that the file gives the efforts the task was designed for; a
        comment above it says so."""
        i = self.best_index
        p = self.params(i)
        row = self.table.loc[i]
        note = (f"best of {len(self.table)} designs ({self.method}, seed {self.seed}) for the task {self.task.name!r}: "
                f"{self.task.objective} = {row[self.task.objective]:.6g}")
        payload = (f"M is the design task's payload ({self.task.payload:g} kg), what its motions carried: set the load "
                   "you will carry (0, or delete the line, for none)")
        text = f"# {note}\n" + p.to_toml(notes={"M": payload})

        def dump(tmp: str) -> None:
            with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
                fh.write(text)

        atomic_write(os.fspath(path), dump)
        return p
