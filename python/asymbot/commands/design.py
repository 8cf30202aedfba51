"""``asymbot design``: search link lengths for a task, on all local cores or a Dask cluster."""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
import time
from typing import Any

#: The files the command writes into --out besides the sweep's run directory (the table is
#: designs.parquet or designs.csv).
OUTPUTS = ("designs.parquet", "designs.csv", "best.toml", "pareto.png", "workspace.png")


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "design",
        help="choose link lengths for a task (workspace, motions, payload, motors), locally or on Dask",
        description="Evaluate designs of a task (a TOML file, see docs/design.md; the default task "
        "without one) by sampling or CMA-ES, on all local cores or a Dask cluster. Each finished "
        "chunk is written into --out as it comes, so that an interrupted run (Ctrl-C, a crash) "
        "continues with --resume to the table an uninterrupted one gives; at the end the table "
        "(Parquet or CSV), best.toml (a parameter file for every --params) and the Pareto front of "
        "two metrics.",
    )
    parser.add_argument("--task", metavar="FILE.toml", help="the task (default: the benchmark task)")
    parser.add_argument("--example", action="store_true",
                        help="run the worked example of docs/design.md (its own task: a survey of 4000 designs, "
                        "CMA-ES over 1500, figures)")
    parser.add_argument("--method", choices=("lhs", "random", "grid", "cmaes"),
                        help="how designs are chosen (default lhs)")
    parser.add_argument("-n", type=int, help="number of designs (default 2000)")
    parser.add_argument("--seed", type=int, help="seed of the sampling (default 0; the example's: 1)")
    parser.add_argument("--scheduler", metavar="tcp://HOST:8786", help="run on this Dask scheduler")
    parser.add_argument("--timeout", type=float, help="seconds to wait for the scheduler (default 10)")
    parser.add_argument("--workers", type=int, help="local workers (default: all cores)")
    parser.add_argument("--local", choices=("processes", "threads"), help="kind of local workers (default processes)")
    parser.add_argument("--chunk-size", type=int, help="designs per chunk (default 256)")
    parser.add_argument("--out", default="design", metavar="DIR", help="output directory (default ./design)")
    parser.add_argument("--resume", action="store_true",
                        help="continue the run in --out: evaluate only the designs not there yet (the same "
                        "arguments are needed)")
    parser.add_argument("--force", action="store_true", help="overwrite a run that --out holds")
    parser.add_argument("--format", choices=("parquet", "csv"), default="parquet", help="table format")
    parser.add_argument("--pareto", default="peak_tau2,gci", metavar="X,Y",
                        help="two metrics of the Pareto front (default peak_tau2,gci)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.set_defaults(func=run, parser=parser)


def _fmt(v: Any) -> str:
    return f"{v:.5g}" if isinstance(v, float) else str(v)


def _check_options(args: argparse.Namespace) -> None:
    """An option that does nothing in the mode given is an error."""
    unused = []
    if args.example:
        unused += [(o, "--example runs its own task and searches") for o, v in (("--task", args.task),
                   ("--method", args.method), ("-n", args.n)) if v is not None]
    if args.resume and args.force:
        unused.append(("--resume", "--force starts the run again"))
    if args.scheduler is None and args.timeout is not None:
        unused.append(("--timeout", "it is the wait for --scheduler"))
    if args.scheduler is not None:
        unused += [(o, "--scheduler runs the chunks on the cluster") for o, v in (("--workers", args.workers),
                   ("--local", args.local)) if v is not None]
    if unused:
        option, why = unused[0]
        raise ValueError(f"{option} does nothing here: {why}; drop it")


def run(args: argparse.Namespace) -> int:
    from ..design import EvaluationError, InfeasibleTaskError, Interrupted, RunDirError, SchedulerError, Task, evaluate
    from ..design import run as sweep
    from ..design.execute import DEFAULT_TIMEOUT
    from ..design.store import RunDir

    _check_options(args)
    x, y = _pair(args.pareto)
    options: dict[str, Any] = dict(workers=args.workers, local=args.local or "processes", chunk_size=args.chunk_size,
                                   progress=False if args.no_progress else None,
                                   timeout=DEFAULT_TIMEOUT if args.timeout is None else args.timeout,
                                   resume=args.resume, force=args.force)
    client = args.scheduler
    try:
        _claim(args)
        if args.example:
            return _example(args, client, options, (x, y))
        task = Task.from_toml(args.task) if args.task else Task.default()
        if args.resume and RunDir.read_manifest(args.out) is None:
            print(f"asymbot design: no run in {args.out} to resume; starting one", file=sys.stderr)
        t0 = time.perf_counter()
        result = sweep(task, args.method or "lhs", 2000 if args.n is None else args.n,
                       0 if args.seed is None else args.seed, client, out=args.out, **options)
        elapsed = time.perf_counter() - t0
        table = os.path.join(args.out, f"designs.{args.format}")
        result.write(table)
        summary: dict[str, Any] = {
            "designs": len(result.table), "feasible": int(result.table["feasible"].sum()),
            "resumed": result.resumed, "retried_chunks": result.retried, "seconds": elapsed,
            "designs_per_minute": 60.0 * (len(result.table) - result.resumed) / elapsed, "table": table,
            "failures": {k: int(v) for k, v in result.failures().items()},
        }
        try:
            result.write_best(os.path.join(args.out, "best.toml"))
        except InfeasibleTaskError as exc:
            _print(args, summary)
            print(f"asymbot design: error: {exc} (the table is in {table})", file=sys.stderr)
            return 2
        from ..reports.plots import save

        ref = evaluate(task.reference(), task)
        save(result.plot_pareto(x, y, reference=ref), os.path.join(args.out, "pareto.png"))
        row = result.table.loc[result.best_index]
        summary["best"] = {k: float(row[k]) for k in task.names}
        summary["objective"] = {task.objective: float(row[task.objective]), "reference": ref[task.objective]}
        summary["pareto"] = {"x": x, "y": y, "designs": len(result.pareto(x, y))}
        _print(args, summary)
        return 0
    except (SchedulerError, EvaluationError) as exc:
        print(f"asymbot design: error: {exc}", file=sys.stderr)
        return 2
    except RunDirError as exc:
        print(f"asymbot design: error: {exc.message('--resume', '--force')}", file=sys.stderr)
        return 2
    except Interrupted as exc:
        print(f"asymbot design: interrupted after {exc.done} of {exc.total} designs, kept in {exc.out}; resume with: "
              f"{_resume_command(args)}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:  # before the sweep started, or a second Ctrl-C while it stopped
        print(f"asymbot design: interrupted; resume with: {_resume_command(args)}", file=sys.stderr)
        return 130


def _claim(args: argparse.Namespace) -> None:
    """--out without a run's outputs, unless --resume (they are its own) or --force (removed);
    a run directory there is the sweep's to check."""
    from ..design import RunDirError
    from ..design.store import RunDir

    if args.force:
        RunDir.remove(args.out, OUTPUTS)
    elif not args.resume and RunDir.read_manifest(args.out) is None:
        found = [name for name in OUTPUTS if os.path.exists(os.path.join(args.out, name))]
        if found:
            raise RunDirError(f"{args.out} holds the outputs of a run ({found[0]})",
                              "continue it with {resume}, or overwrite it with {force}")


def _resume_command(args: argparse.Namespace) -> str:
    """The command line of this run, as given, with --resume (and without --force)."""
    words = ["asymbot", "design"]
    for action in args.parser._actions:
        value = getattr(args, action.dest, None)
        if not action.option_strings or action.dest in ("help", "resume", "force") or value in (None, action.default):
            continue
        words += [action.option_strings[-1]] + ([] if action.nargs == 0 else [str(value)])
    return shlex.join([*words, "--resume"])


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


def _example(args: argparse.Namespace, client: Any, options: dict[str, Any], pareto: tuple[str, str]) -> int:
    from ..design.example import worked_example

    summary = worked_example(args.out, seed=1 if args.seed is None else args.seed, client=client,
                             table=args.format, pareto=pareto, **options)
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    print(f"task: {summary['task']}")
    counts = summary["designs"].items()
    print("designs: " + ", ".join(f"{k} {v} ({summary['feasible'][k]} feasible)" for k, v in counts))
    for key, what in (("resumed", "designs read back from the run directories"),
                      ("retried_chunks", "chunks evaluated again after their worker process died")):
        if any(summary[key].values()):
            print(f"{what}: " + ", ".join(f"{k} {v}" for k, v in summary[key].items()))
    print("best design [m]: " + ", ".join(f"{k} = {v:.4f}" for k, v in summary["best"].items()))
    print(f"{'metric':>16} {'Table 1':>10} {'best':>10} {'saving':>8}")
    ref, best = summary["metrics"]["table1"], summary["metrics"]["best"]
    for k in ref:
        saving = f"{100 * summary['saving'][k]:.1f}%" if k in summary["saving"] else ""
        print(f"{k:>16} {ref[k]:>10.4g} {best[k]:>10.4g} {saving:>8}")
    print(f"figures and best.toml in {args.out}")
    return 0
