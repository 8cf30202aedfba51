"""Throughput of asymbot.design on the default task (a 10³-point workspace grid and one Adept
cycle of 1001 samples, no cycle-time planning): time per design, the share spent in the Rust
core, and designs per minute on local threads, local processes and a Dask LocalCluster of 1 and
2 worker processes; what writing each chunk to a run directory costs, and what resuming a run
stopped halfway saves.

    python benches/bench_design.py [--n 20000] [--quick] [--json] [--only runs]

One run per configuration (each evaluates n Latin-hypercube designs); the machine is shared,
so state its load with the figures (the script prints the load average before and after).
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import resource
import shutil
import statistics
import tempfile
import time

from asymbot import design


def rust_share(task: design.Task, n: int) -> dict[str, float]:
    """Evaluate n designs in this thread under cProfile; the time inside the compiled core's
    methods (asymbot_rs.Mechanism.*) against the whole evaluation."""
    values = design.sample(task, "lhs", n, seed=1)
    design.evaluate_many(values[:64], task)  # warm up
    prof = cProfile.Profile()
    t0 = time.perf_counter()
    prof.enable()
    for s in range(0, n, 64):
        design.evaluate_many(values[s:s + 64], task)
    prof.disable()
    total = time.perf_counter() - t0
    stats = pstats.Stats(prof).stats  # type: ignore[attr-defined]
    core = sum(st[2] for (_, _, name), st in stats.items() if "asymbot_rs.Mechanism" in name)
    by_call: dict[str, float] = {}
    for (_, _, name), st in stats.items():
        if "asymbot_rs.Mechanism" in name:
            key = name.split("'")[1]
            by_call[key] = by_call.get(key, 0.0) + st[2] / n * 1e6
    return {"us_per_design_profiled": total / n * 1e6, "rust_us_per_design": core / n * 1e6,
            "rust_share": core / total, "per_call_us": by_call}  # type: ignore[dict-item]


def cpu_seconds() -> float:
    """CPU time of this process and its finished children (a local process pool, once shut down)."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def throughput(task: design.Task, n: int, **run: object) -> dict[str, float]:
    """Wall time of one run of n designs, and (locally) the CPU time it took: on a shared machine
    the CPU time per design is the steadier figure, 2 cores / CPU time the capacity of two idle
    cores."""
    c0, t0 = cpu_seconds(), time.perf_counter()
    res = design.run(task, "lhs", n, seed=0, progress=False, **run)  # type: ignore[arg-type]
    dt, cpu = time.perf_counter() - t0, cpu_seconds() - c0
    assert len(res.table) == n
    out = {"seconds": dt, "us_per_design": dt / n * 1e6, "designs_per_minute": 60.0 * n / dt}
    if run.get("local") != "processes" and "client" not in run:  # pool processes are not our children
        out["cpu_us_per_design"] = cpu / n * 1e6
    return out


def dask_throughput(task: design.Task, n: int, workers: int) -> dict[str, float]:
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            design.run(task, "lhs", 256, seed=1, client=client, progress=False)  # warm the workers up
            return throughput(task, n, client=client)


def write_overhead(task: design.Task, n: int, pairs: int = 5) -> dict[str, float]:
    """CPU time of a sweep in this thread (``workers=1``: the evaluations and the writes in one
    process) with and without a run directory, in alternating pairs (the median of the pairs'
    ratios: the machine's load drifts); and the CPU time of the writes alone."""
    from asymbot.design import store

    written = 0.0
    real = store.RunDir.write

    def timed(self, *args):  # the writes' own CPU time
        nonlocal written
        c0 = time.process_time()
        real(self, *args)
        written += time.process_time() - c0

    store.RunDir.write = timed  # type: ignore[method-assign]
    ratios, plain, direct, writes = [], [], [], []
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for i in range(pairs):
                c0 = time.process_time()
                design.run(task, "lhs", n, seed=i, workers=1, progress=False)
                a = time.process_time() - c0
                written = 0.0
                c0 = time.process_time()
                design.run(task, "lhs", n, seed=i, workers=1, progress=False, out=os.path.join(tmp, str(i)))
                b = time.process_time() - c0
                ratios.append(b / a - 1.0)
                plain.append(a)
                direct.append(b)
                writes.append(written / a)
    finally:
        store.RunDir.write = real  # type: ignore[method-assign]
    return {"overhead": statistics.median(ratios), "overhead_min": min(ratios), "overhead_max": max(ratios),
            "writes_share": statistics.median(writes), "cpu_us_per_design": statistics.median(plain) / n * 1e6,
            "cpu_us_per_design_written": statistics.median(direct) / n * 1e6}


def resume_saving(task: design.Task, n: int) -> dict[str, float]:
    """On 2 local processes: a whole run into a run directory; the same run resumed with every
    chunk there (reading them back is all it does); and resumed with the second half of the
    chunks removed (a run stopped halfway)."""
    tmp = tempfile.mkdtemp()
    try:
        out = os.path.join(tmp, "run")
        kw: dict = dict(workers=2, local="processes", progress=False, out=out)
        t0 = time.perf_counter()
        design.run(task, "lhs", n, seed=0, **kw)
        whole = time.perf_counter() - t0
        t0 = time.perf_counter()
        design.run(task, "lhs", n, seed=0, resume=True, **kw)
        read = time.perf_counter() - t0
        chunks = sorted(os.listdir(os.path.join(out, "chunks")))
        for name in chunks[len(chunks) // 2:]:
            os.remove(os.path.join(out, "chunks", name))
        t0 = time.perf_counter()
        res = design.run(task, "lhs", n, seed=0, resume=True, **kw)
        half = time.perf_counter() - t0
    finally:
        shutil.rmtree(tmp)
    return {"whole_s": whole, "read_back_s": read, "resumed": res.resumed, "resume_half_s": half,
            "saved_s": whole - half, "saved_share": 1.0 - half / whole}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=20000, help="designs per configuration (default 20000)")
    ap.add_argument("--quick", action="store_true", help="2000 designs per configuration")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--only", choices=("throughput", "runs"), help="only the throughputs, or only the run directory's "
                    "overhead and the resume")
    args = ap.parse_args()
    n = 2000 if args.quick else args.n
    task = design.Task.default(cycle_time=False)
    out: dict[str, object] = {"n": n, "grid_points": len(task.grid[0]), "motion_samples": len(task.samples[0]),
                              "load_before": os.getloadavg()}
    if args.only != "runs":
        out["profile"] = rust_share(task, min(n, 4000))
        out["inline (1 thread)"] = throughput(task, n, workers=1)
        out["threads x2"] = throughput(task, n, workers=2, local="threads")
        out["processes x2"] = throughput(task, n, workers=2, local="processes")
        out["dask 1 worker"] = dask_throughput(task, n, 1)
        out["dask 2 workers"] = dask_throughput(task, n, 2)
    if args.only != "throughput":
        out["write_overhead"] = write_overhead(task, min(n, 4000))
        out["resume"] = resume_saving(task, n)
    out["load_after"] = os.getloadavg()
    if args.json:
        print(json.dumps(out, indent=2))
        return
    print(f"default task: {out['grid_points']} grid points, {out['motion_samples']} motion samples, n = {n}")
    print(f"load average before {out['load_before']}, after {out['load_after']}")
    prof = out.get("profile")
    if isinstance(prof, dict):
        print(f"one thread, profiled: {prof['us_per_design_profiled']:.0f} us/design, of which Rust "
              f"{prof['rust_us_per_design']:.0f} us ({100 * prof['rust_share']:.0f} %)")
        print("  " + ", ".join(f"{k} {v:.0f} us" for k, v in prof["per_call_us"].items()))
        print(f"{'configuration':<20} {'wall us/design':>15} {'designs/min':>12} {'CPU us/design':>14}")
        for k, v in out.items():
            if isinstance(v, dict) and "designs_per_minute" in v:
                cpu = f"{v['cpu_us_per_design']:.0f}" if "cpu_us_per_design" in v else "-"
                print(f"{k:<20} {v['us_per_design']:>15.0f} {v['designs_per_minute']:>12.0f} {cpu:>14}")
    w, r = out.get("write_overhead"), out.get("resume")
    if isinstance(w, dict) and isinstance(r, dict):
        print(f"writing each chunk to a run directory (one thread, CPU time, median of 5 pairs): "
              f"{100 * w['overhead']:+.1f} % ({100 * w['overhead_min']:+.1f} to {100 * w['overhead_max']:+.1f} %); "
              f"the writes themselves {100 * w['writes_share']:.1f} %")
        print(f"2 processes, {n} designs: whole run {r['whole_s']:.1f} s; resumed with all done (read back) "
              f"{r['read_back_s']:.1f} s; resumed halfway ({r['resumed']} done) {r['resume_half_s']:.1f} s, "
              f"{r['saved_s']:.1f} s ({100 * r['saved_share']:.0f} %) less than starting again")


if __name__ == "__main__":
    main()
