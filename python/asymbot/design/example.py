"""The worked example of docs/design.md (``asymbot design --example``).

The task: a fast Adept cycle along x1 at (−0.1525, 0, 0.32) m (25 mm up in 0.07 s, 305 mm
across in 0.2 s, 25 mm down in 0.07 s, and back: 0.68 s) carrying 0.1 kg, inside the box
x1 ∈ [−0.15, 0.15], x2 ∈ [−0.1, 0.1], x3 ∈ [0.29, 0.35] m with the default singularity margins,
motors of 60 N (the prismatic actuator) and 15 N·m (the two arms), a GCI of at least 0.15;
all five lengths free (L ∈ [0.1, 0.3], l ∈ [0.05, 0.15], a1 ∈ [0.1, 0.3], a2 ∈ [0.2, 0.45],
a5 ∈ [0.1, 0.35] m), the masses by the linear-density model of Table 1; minimise the largest
share of a motor's peak effort, max_i peak|τ_i| / τ_max,i.

A Latin hypercube maps the design space (the Pareto front of peak τ2 against the GCI, what
fails most), then CMA-ES finds the best design, compared with Table 1 on the same task. Each
design's time-optimal Adept cycle under the same motors (``cycle_time``) is computed too and
must exist.
"""

from __future__ import annotations

import math
import os
from typing import Any

from .metrics import evaluate
from .search import run
from .task import AdeptCycle, Box, Task

__all__ = ["RUNS", "TORQUES", "compare", "task", "worked_example"]

#: The efforts compared between the best design and Table 1.
TORQUES = ("peak_tau1", "peak_tau2", "peak_tau3", "rms_tau1", "rms_tau2", "rms_tau3")


def task() -> Task:
    """The worked example's task (see the module docstring)."""
    return Task(
        name="worked example: fast Adept cycle along x1",
        workspace=Box((-0.15, -0.1, 0.29), (0.15, 0.1, 0.35), 10),
        motions=(AdeptCycle((-0.1525, 0.0, 0.32), "x1", lift_time=0.07, traverse_time=0.2),),
        payload=0.1,
        tau_max=(60.0, 15.0, 15.0),
        variables={"L": (0.1, 0.3), "l": (0.05, 0.15), "a1": (0.1, 0.3), "a2": (0.2, 0.45), "a5": (0.1, 0.35)},
        require={"gci": (0.15, math.inf)},
    )


def compare(best: dict[str, Any], reference: dict[str, Any]) -> dict[str, float]:
    """The relative saving 1 − best/reference of each effort in :data:`TORQUES`."""
    return {k: 1.0 - best[k] / reference[k] for k in TORQUES}


#: Where the example's two sweeps keep their run directories, inside its output directory.
RUNS = {"lhs": "survey", "cmaes": "optimum"}


def worked_example(out: str | None = None, n_map: int = 4000, n_opt: int = 1500, seed: int = 1,
                   client: Any = None, *, table: str = "parquet", pareto: tuple[str, str] = ("peak_tau2", "gci"),
                   resume: bool = False, force: bool = False, **run_options: Any) -> dict[str, Any]:
    """Run the example: ``n_map`` Latin-hypercube designs, then CMA-ES over ``n_opt`` designs
    (seeded by ``seed``), on local cores or ``client``. Returns a summary (the best design and
    Table 1 evaluated on the task, the savings, the failure counts); with ``out`` a directory,
    also writes designs.parquet (``table="csv"``: designs.csv), best.toml, workspace.png and the
    Pareto front of the metrics ``pareto`` (pareto.png) there, each sweep's run directory in
    :data:`RUNS` (``resume``, ``force``: as for :func:`~asymbot.design.run`)."""
    t = task()
    kw: dict[str, Any] = dict(run_options, resume=resume, force=force)
    dirs = {m: None if out is None else os.path.join(out, d) for m, d in RUNS.items()}
    survey = run(t, "lhs", n_map, seed, client, out=dirs["lhs"], **kw)
    opt = run(t, "cmaes", n_opt, seed, client, out=dirs["cmaes"], **kw)
    best_p = opt.best
    best = evaluate(best_p, t)
    ref_p = t.reference()
    ref = evaluate(ref_p, t)
    summary: dict[str, Any] = {
        "task": t.name,
        "designs": {"lhs": len(survey.table), "cmaes": len(opt.table)},
        "feasible": {"lhs": int(survey.table["feasible"].sum()), "cmaes": int(opt.table["feasible"].sum())},
        "resumed": {"lhs": survey.resumed, "cmaes": opt.resumed},
        "retried_chunks": {"lhs": survey.retried, "cmaes": opt.retried},
        "failures_lhs": {k: int(v) for k, v in survey.failures().items()},
        "best": {k: getattr(best_p, k) for k in t.names},
        "best_masses": {k: getattr(best_p, k) for k in ("m1", "m2", "m5")},
        "metrics": {
            label: {k: d[k] for k in ("gci", "max_tau_ratio", "min_det_jx", "min_jq", "min_sin_theta_h", "cycle_time")
                    + TORQUES if k in d}
            for label, d in (("best", best), ("table1", ref))
        },
        "table1_feasible": bool(ref["feasible"]),
        "saving": compare(best, ref),
    }
    if out is not None:
        from ..reports.plots import save
        from .figures import design_workspaces

        survey.write(os.path.join(out, f"designs.{table}"))
        opt.write_best(os.path.join(out, "best.toml"))
        save(design_workspaces(t, {"Table 1": ref_p, "best design": best_p}), os.path.join(out, "workspace.png"))
        save(survey.plot_pareto(*pareto, reference=ref), os.path.join(out, "pareto.png"))
    return summary
