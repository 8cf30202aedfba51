"""Searching the design space: grid, random and Latin-hypercube sampling, CMA-ES on a
constrained scalar objective, and the :class:`Result` table (best design, Pareto fronts,
Parquet / CSV, ``best.toml``).

Sampling happens in the calling process from ``numpy.random.default_rng(seed)``, and every
design's metrics depend on that design alone, so a seeded run gives the same table on local
threads and on a Dask cluster, whatever the number of workers or the chunk size.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..params import Params
from .execute import DEFAULT_TIMEOUT, Interrupted, executor
from .metrics import CONSTRAINTS, assemble, evaluate_params, merge
from .task import Task

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

__all__ = ["METHODS", "SENSES", "InfeasibleTaskError", "Result", "run", "sample"]

#: Search methods of :func:`run`.
METHODS = ("random", "grid", "lhs", "cmaes")

#: Metrics where larger is better (for Pareto fronts); every other metric is minimised.
SENSES = {k: "max" for k in ("gci", "workspace_fraction", "motion_fraction", "min_det_jx", "min_jq", "min_sin_theta_h")}

#: Designs per chunk (one task of a worker), locally and on Dask: large enough that the
#: per-chunk overhead is small against the evaluations (a Dask task costs milliseconds to
#: schedule and ship; see docs/design.md), small enough for a smooth progress bar and a quick
#: Ctrl-C. The table does not depend on it.
CHUNK = {"local": 64, "dask": 256}


class InfeasibleTaskError(ValueError):
    """No evaluated design satisfies the task; the message says which constraints fail most."""


def sample(task: Task, method: str, n: int, seed: int | None = 0) -> np.ndarray:
    """``n`` designs (n, k) of the task's k variables within their bounds: ``random`` (uniform),
    ``lhs`` (Latin hypercube: one design in each of n equal slices of every variable) or
    ``grid`` (m points per variable, m = ⌊n^(1/k)⌋ ≥ 2, so mᵏ ≤ n designs, the bounds included)."""
    k = len(task.names)
    if k == 0:
        raise ValueError("the task has no design variables: give variables={name: (lo, hi), ...}")
    if not (isinstance(n, int | np.integer) and n >= 1):
        raise ValueError(f"n must be a positive integer, got {n!r}")
    lo, hi = (np.array([task.variables[v][j] for v in task.names]) for j in (0, 1))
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


def _scalar(cols: dict[str, np.ndarray], task: Task) -> np.ndarray:
    """The objective to minimise, +inf where it is not finite."""
    v = cols[task.objective].astype(float) * (-1.0 if task.maximize else 1.0)
    return np.where(np.isfinite(v), v, np.inf)


def run(task: Task, method: str = "lhs", n: int = 1000, seed: int | None = 0, client: Any = None, *,
        workers: int | None = None, chunk_size: int | None = None, progress: bool | None = None,
        popsize: int | None = None, timeout: float = DEFAULT_TIMEOUT, local: str = "threads") -> Result:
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
    multiprocessing pool that starts fresh interpreters); a
    ``dask.distributed.Client`` or a scheduler address (``"tcp://HOST:8786"``, connected within
    ``timeout`` s, else :class:`~asymbot.design.SchedulerError`) runs the chunks of
    ``chunk_size`` designs on the cluster (chunks: 64 designs locally, 256 on Dask by default).
    ``progress``: a tqdm bar (``None``: only on a terminal). Ctrl-C cancels the chunks not yet
    started, discards the partial results and raises :class:`~asymbot.design.Interrupted` (a
    KeyboardInterrupt).
    """
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r} (expected one of {', '.join(METHODS)})")
    if chunk_size is None:
        chunk_size = CHUNK["local" if client is None else "dask"]
    if not (isinstance(chunk_size, int) and chunk_size >= 1):
        raise ValueError(f"chunk_size must be a positive integer, got {chunk_size!r}")
    columns = evaluate_params([], task)  # no design: checks the objective and the require bounds first
    if task.objective not in columns:
        raise ValueError(f"objective {task.objective!r} is not a metric (metrics: {', '.join(sorted(columns))})")
    from tqdm.auto import tqdm

    bar = tqdm(total=n, disable=None if progress is None else not progress, unit="design", desc="asymbot design",
               smoothing=0.1)
    done = 0

    def tick(k: int) -> None:
        nonlocal done
        done += k
        bar.update(k)

    try:
        with executor(task, client, workers, timeout, local) as ex:

            def evaluate_batch(values: np.ndarray) -> dict[str, np.ndarray]:
                assembled = np.zeros(len(values), dtype=bool)
                gap = np.empty(len(values))

                def chunks() -> Iterator[list[Params]]:  # assembled as the workers take them
                    for s in range(0, len(values), chunk_size):
                        params, gap[s:s + chunk_size] = assemble(task, values[s:s + chunk_size])
                        good = [p for p in params if p is not None]
                        assembled[s:s + len(params)] = [p is not None for p in params]
                        tick(len(params) - len(good))
                        if good:
                            yield good

                parts = ex.map(chunks(), task, tick)
                if not parts:  # nothing assembled: the columns, empty
                    parts = [columns]
                cols = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
                return merge(values, task.names, assembled, gap, cols)

            if method == "cmaes":
                values, cols = _cmaes(task, n, seed, popsize, evaluate_batch)
            else:
                values = sample(task, method, n, seed)
                bar.total = len(values)
                cols = evaluate_batch(values)
    except KeyboardInterrupt:
        raise Interrupted(done, int(bar.total or n)) from None
    finally:
        bar.close()
    return Result(task, _table(cols), method, seed)


def _cmaes(task: Task, n: int, seed: int | None, popsize: int | None,
           evaluate_batch: Callable[[np.ndarray], dict[str, np.ndarray]]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    from cmaes import CMA

    k = len(task.names)
    if k < 2:
        raise ValueError("CMA-ES needs at least two design variables; use method='grid' for one")
    lo, hi = (np.array([task.variables[v][j] for v in task.names]) for j in (0, 1))
    opt = CMA(mean=np.full(k, 0.5), sigma=0.25, bounds=np.tile([0.0, 1.0], (k, 1)), seed=seed,
              population_size=popsize)
    values: list[np.ndarray] = []
    parts: list[dict[str, np.ndarray]] = []
    evaluated = 0
    while evaluated < n and not opt.should_stop():
        u = np.array([opt.ask() for _ in range(opt.population_size)])
        x = lo + (hi - lo) * u
        cols = evaluate_batch(x)
        f = _scalar(cols, task)
        order = np.lexsort((f, cols["violation"]))  # by violation, then objective
        rank = np.empty(len(order))
        rank[order] = np.arange(len(order))
        opt.tell(list(zip(u, rank)))  # CMA-ES uses only the ranking
        values.append(x)
        parts.append(cols)
        evaluated += len(x)
    return np.concatenate(values), {c: np.concatenate([p[c] for p in parts]) for c in parts[0]}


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
    variables, the metrics, the constraints), the ``task``, the ``method`` and ``seed``."""

    task: Task
    table: pd.DataFrame
    method: str
    seed: int | None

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
        from ..plots import design_pareto

        return design_pareto(self.table, self.pareto(x, y, sense), x, y, reference)

    def write(self, path: str) -> None:
        """Write the table: Parquet for a ``.parquet`` name (needs pyarrow), CSV otherwise."""
        if str(path).endswith(".parquet"):
            try:
                self.table.to_parquet(path)
            except ImportError as exc:
                raise ImportError("writing Parquet needs pyarrow: pip install 'asymbot[design]'") from exc
        else:
            self.table.to_csv(path)

    def write_best(self, path: str) -> Params:
        """Write the best design as a parameter file that every ``--params`` option reads
        (``Params.to_toml``, after a comment line naming the run) and return it."""
        i = self.best_index
        p = self.params(i)
        row = self.table.loc[i]
        note = (f"best of {len(self.table)} designs ({self.method}, seed {self.seed}) for the task {self.task.name!r}: "
                f"{self.task.objective} = {row[self.task.objective]:.6g}")
        with open(path, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(f"# {note}\n" + p.to_toml())
        return p
