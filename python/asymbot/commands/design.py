"""``asymbot design``: search link lengths for a task, on all local cores or a Dask cluster."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from typing import Any


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "design",
        help="choose link lengths for a task (workspace, motions, payload, motors), locally or on Dask",
        description="Evaluate designs of a task (a TOML file, see docs/design.md; the default task "
        "without one) by sampling or CMA-ES, on all local cores or a Dask cluster. Writes the "
        "table (Parquet or CSV), best.toml (a parameter file for every --params) and the Pareto "
        "front of two metrics into --out.",
    )
    parser.add_argument("--task", metavar="FILE.toml", help="the task (default: the benchmark task)")
    parser.add_argument("--example", action="store_true",
                        help="run the worked example of docs/design.md (a survey, CMA-ES, figures)")
    parser.add_argument("--method", choices=("lhs", "random", "grid", "cmaes"), default="lhs",
                        help="how designs are chosen (default lhs)")
    parser.add_argument("-n", type=int, default=2000, help="number of designs (default 2000)")
    parser.add_argument("--seed", type=int, help="seed of the sampling (default 0; the example's: 1)")
    parser.add_argument("--scheduler", metavar="tcp://HOST:8786", help="run on this Dask scheduler")
    parser.add_argument("--timeout", type=float, default=10.0,
                        help="seconds to wait for the scheduler (default 10)")
    parser.add_argument("--workers", type=int, help="local workers (default: all cores)")
    parser.add_argument("--local", choices=("processes", "threads"), default="processes",
                        help="kind of local workers (default processes)")
    parser.add_argument("--chunk-size", type=int, help="designs per chunk (default 64 locally, 256 on Dask)")
    parser.add_argument("--out", default="design", metavar="DIR", help="output directory (default ./design)")
    parser.add_argument("--format", choices=("parquet", "csv"), default="parquet", help="table format")
    parser.add_argument("--pareto", default="peak_tau2,gci", metavar="X,Y",
                        help="two metrics of the Pareto front (default peak_tau2,gci)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.set_defaults(func=run)


def _fmt(v: Any) -> str:
    return f"{v:.5g}" if isinstance(v, float) else str(v)


def run(args: argparse.Namespace) -> int:
    from ..design import InfeasibleTaskError, Interrupted, SchedulerError, Task, evaluate
    from ..design import run as sweep

    options: dict[str, Any] = dict(workers=args.workers, local=args.local, chunk_size=args.chunk_size,
                                   progress=False if args.no_progress else None, timeout=args.timeout)
    client = args.scheduler
    try:
        if args.example:
            return _example(args, client, options)
        task = Task.from_toml(args.task) if args.task else Task.default()
        x, y = _pair(args.pareto)
        t0 = time.perf_counter()
        result = sweep(task, args.method, args.n, 0 if args.seed is None else args.seed, client, **options)
        elapsed = time.perf_counter() - t0
        os.makedirs(args.out, exist_ok=True)
        table = os.path.join(args.out, f"designs.{args.format}")
        result.write(table)
        summary: dict[str, Any] = {
            "designs": len(result.table), "feasible": int(result.table["feasible"].sum()),
            "seconds": elapsed, "designs_per_minute": 60.0 * len(result.table) / elapsed, "table": table,
            "failures": {k: int(v) for k, v in result.failures().items()},
        }
        try:
            result.write_best(os.path.join(args.out, "best.toml"))
        except InfeasibleTaskError as exc:
            _print(args, summary)
            print(f"asymbot design: error: {exc} (the table is in {table})", file=sys.stderr)
            return 2
        from ..plots import save

        ref = evaluate(task.reference(), task)
        save(result.plot_pareto(x, y, reference=ref), os.path.join(args.out, "pareto.png"))
        row = result.table.loc[result.best_index]
        summary["best"] = {k: float(row[k]) for k in task.names}
        summary["objective"] = {task.objective: float(row[task.objective]), "reference": ref[task.objective]}
        summary["pareto"] = {"x": x, "y": y, "designs": len(result.pareto(x, y))}
        _print(args, summary)
        return 0
    except SchedulerError as exc:
        print(f"asymbot design: error: {exc}", file=sys.stderr)
        return 2
    except Interrupted as exc:
        print(f"asymbot design: interrupted after {exc.done} of {exc.total} designs; partial results "
              "discarded, nothing written", file=sys.stderr)
        return 130


def _pair(text: str) -> tuple[str, str]:
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 2 or not all(parts):
        raise ValueError(f"--pareto takes two metrics X,Y, got {text!r}")
    return parts[0], parts[1]


def _print(args: argparse.Namespace, summary: dict[str, Any]) -> None:
    if args.json:
        print(json.dumps(summary, indent=2))
        return
    for k, v in summary.items():
        if isinstance(v, dict):
            v = ", ".join(f"{a} = {_fmt(b)}" for a, b in v.items())
        print(f"{k:>20}: {_fmt(v)}")


def _example(args: argparse.Namespace, client: Any, options: dict[str, Any]) -> int:
    from ..design.example import worked_example

    summary = worked_example(args.out, seed=1 if args.seed is None else args.seed, client=client, **options)
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    print(f"task: {summary['task']}")
    counts = summary["designs"].items()
    print("designs: " + ", ".join(f"{k} {v} ({summary['feasible'][k]} feasible)" for k, v in counts))
    print("best design [m]: " + ", ".join(f"{k} = {v:.4f}" for k, v in summary["best"].items()))
    print(f"{'metric':>16} {'Table 1':>10} {'best':>10} {'saving':>8}")
    ref, best = summary["metrics"]["table1"], summary["metrics"]["best"]
    for k in ref:
        saving = f"{100 * summary['saving'][k]:.1f}%" if k in summary["saving"] else ""
        print(f"{k:>16} {ref[k]:>10.4g} {best[k]:>10.4g} {saving:>8}")
    print(f"figures and best.toml in {args.out}")
    return 0
