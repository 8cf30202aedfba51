"""Design exploration: choose link lengths and motors for a task, on all local cores or on a
Dask cluster.

>>> from asymbot import design
>>> task = design.Task.default()                    # or design.Task.from_toml("task.toml")
>>> design.evaluate(asymbot.Params.paper(), task)   # one design: a dict of metrics
>>> result = design.run(task, method="lhs", n=2000, seed=1)
>>> result.best, result.pareto("peak_tau2", "gci"), result.write("designs.parquet")

The pieces: :mod:`~asymbot.design.task` (Task, Box, Cylinder, AdeptCycle, the mass model and
the task file), :mod:`~asymbot.design.metrics` (the evaluation, all in the batched core),
:mod:`~asymbot.design.search` (sampling, CMA-ES, Result), :mod:`~asymbot.design.execute`
(local threads, processes or Dask) and :mod:`~asymbot.design.store` (the run directory that
keeps what is done, so that a run resumes). docs/design.md has the task file format, the
worked example and the throughput.
"""

from .execute import DEFAULT_TIMEOUT, EvaluationError, Interrupted, SchedulerError, WorkerLost, connect
from .metrics import CONSTRAINTS, evaluate, evaluate_many, metric_functions
from .search import METHODS, InfeasibleTaskError, Result, run, sample
from .store import RunDirError
from .task import VARIABLES, AdeptCycle, Box, Cylinder, LinearDensity, Task

__all__ = [
    "CONSTRAINTS",
    "DEFAULT_TIMEOUT",
    "METHODS",
    "VARIABLES",
    "AdeptCycle",
    "Box",
    "Cylinder",
    "EvaluationError",
    "InfeasibleTaskError",
    "Interrupted",
    "LinearDensity",
    "Result",
    "RunDirError",
    "SchedulerError",
    "Task",
    "WorkerLost",
    "connect",
    "evaluate",
    "evaluate_many",
    "metric_functions",
    "run",
    "sample",
]
