"""Python-side benchmarks: per-sample cost of the compiled core (inverse dynamics and its
derivatives), the numpy reference and Pinocchio (RNEA and its derivatives on the cut tree), as a
table of medians and ratios measured in one run; then the model predictive controller (docs/mpc.md):
``Mpc.step`` at horizon 20 on the closed loop of ``asymbot mpc``, ``Mpc.solve`` against the horizon,
and scipy's SLSQP on the same problem fed with ``Mpc.cost`` and ``Mpc.gradient``.

    python benches/bench_python.py [--quick] [--mpc]   (--mpc: the controller's tables only)

Figures are medians over repeats (the machine is shared: quote ratios, not absolutes).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import time
import timeit

import numpy as np

import asymbot
import asymbot_rs
from asymbot import reference


def sim2(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """n samples of the paper's simulation 2 (eq. 16-18, k = 10, 25, 35) over 1 s."""
    return sim2_at(np.linspace(0.0, 1.0, n))


def sim2_at(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Simulation 2 at the times t (s): q, qd, qdd of shape (len(t), 3)."""
    return asymbot.paper.joint_trajectory(t, asymbot.paper.spec(2).k)


def median_time(fn, number: int, repeat: int) -> float:
    """Median seconds per call of fn over `repeat` runs of `number` calls."""
    return float(np.median(timeit.repeat(fn, number=number, repeat=repeat)) / number)


def interleaved_ratio(a, b, rounds: int) -> float:
    """Median over `rounds` of a() / b(), the two timed one after the other in each round: a
    ratio that a shared machine's drifting load moves far less than one of two medians taken
    minutes apart."""
    return float(np.median([a() / b() for _ in range(rounds)]))


def machine() -> str:
    model = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as fh:
            model = next(line.split(":", 1)[1].strip() for line in fh if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return f"{model}, {os.cpu_count()} logical cores, {platform.system()}, Python {platform.python_version()}"


def child_batched(n: int, model: str, repeat: int, reuse: bool) -> float:
    """Per-sample seconds of one batched call, in this process (run under RAYON_NUM_THREADS),
    into a new output array each call or, with `reuse`, into one array given as out=."""
    m = asymbot.Mechanism()
    q, qd, qdd = sim2(n)
    out = np.empty((n, 3)) if reuse else None
    return median_time(lambda: m.inverse_dynamics(q, qd, qdd, model=model, out=out), 1, repeat) / n


def child_memory(n: int) -> dict:
    """Peak resident memory of one batched call on n samples, against its inputs and output."""
    import resource

    m = asymbot.Mechanism()
    # fill the inputs in chunks so that no temporary raises the peak above the inputs
    q, qd, qdd = (np.empty((n, 3)) for _ in range(3))
    chunk = 100_000
    for start in range(0, n, chunk):
        part = sim2_at(np.arange(start, min(start + chunk, n)) / (n - 1))
        for dst, src in zip((q, qd, qdd), part):
            dst[start:start + chunk] = src
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    tau = m.inverse_dynamics(q, qd, qdd)
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    return {"n": n, "inputs_bytes": 3 * q.nbytes, "output_bytes": tau.nbytes,
            "peak_before_call": before, "peak_after_call": after, "growth": after - before}


def identification(rep: int) -> list[tuple[str, float]]:
    """Seconds of: the excitation for Table 1 (one run), fitting 1e5 logged samples (10 s of
    the excitation, repeated, with noise on tau and q quantised; q̇ and q̈ derived), and the
    batched regressor per sample at N = 1e5 (distributed)."""
    from asymbot import identify

    t0 = time.perf_counter()
    ex = identify.excitation()
    t_excite = time.perf_counter() - t0
    m = asymbot.Mechanism()
    tau = m.inverse_dynamics(ex.q, ex.qd, ex.qdd, model="distributed")
    n = 100_000
    rows = np.resize(np.arange(len(ex.t) - 1), n)
    step = np.array([1e-6, 2 * np.pi / 2**17, 2 * np.pi / 2**17])
    q = np.round(ex.q[rows] / step) * step
    noisy = tau[rows] + 0.01 * np.sqrt(np.mean(tau**2, axis=0)) * np.random.default_rng(0).normal(size=(n, 3))
    t = np.arange(n) * 1e-3
    t_fit = median_time(lambda: identify.fit(t, q, noisy), 1, rep)
    qs, qds, qdds = sim2(n)
    t_y = median_time(lambda: m.regressor(qs, qds, qdds, model="distributed"), 1, rep) / n
    return [("excitation for Table 1, one run (s)", t_excite), ("fit of 1e5 logged samples (s)", t_fit),
            ("batched regressor, distributed, N = 1e5 (per sample)", t_y)]


def mpc_tables(rep: int) -> None:
    """Print the controller's tables: the step times of the closed loop (0.1 kg unknown, 1 kHz,
    horizon 20, every step of the cycle), and per horizon the median time of a cold ``solve`` to
    tol = 1e-10 and of SLSQP (ftol 1e-12, the bounds as box constraints, from the same cold start)
    from states 1 mm and 5 mrad off the plan at four samples, with J reached relative to the MPC's."""
    from asymbot import mpc, plan
    from asymbot.paths import adept_cycle

    steps = np.concatenate([mpc.closed_loop(omegas=(60.0,)).mpc.step_us for _ in range(rep)])
    print("| Mpc.step from Python, horizon 20, closed loop of asymbot mpc | p50 | p99 | max |")
    print("|---|---|---|---|")
    print(f"| {steps.size} steps | {np.percentile(steps, 50):.1f} us | {np.percentile(steps, 99):.1f} us "
          f"| {steps.max():.1f} us |")
    try:
        from scipy.optimize import minimize
    except ImportError:  # the optimize extra
        minimize = None
    m = asymbot.Mechanism()
    tau_max = np.array([60.0, 15.0, 15.0])
    p = plan.time_optimal(m, adept_cycle(mech=m), 0.9 * tau_max)
    ref = p.states(np.arange(int(p.duration / 1e-3) + 102) * 1e-3)
    print()
    print("| horizon | Mpc.solve (median) | iterations | SLSQP (median) | SLSQP iterations | SLSQP J / Mpc J - 1 |")
    print("|---|---|---|---|---|---|")
    for h in (10, 20, 50, 100):
        c = asymbot_rs.Mpc(m, horizon=h, tau_max=tau_max)
        rows = []
        for k in (50, 150, 250, 350):
            args = (ref.q[k] + [1e-3, 5e-3, -5e-3], ref.qd[k], ref.q[k:k + h + 1], ref.qd[k:k + h + 1],
                    ref.tau[k:k + h])
            sol = c.solve(*args)
            t_solve = median_time(lambda: c.solve(*args), 1, rep)
            if minimize is None:
                rows.append((t_solve, sol.iterations, float("nan"), float("nan"), float("nan")))
                continue
            q, qd, rq, rqd, rt = args
            start = np.clip(rt, -tau_max, tau_max).ravel()

            def cost(u: np.ndarray) -> float:
                try:
                    return c.cost(q, qd, u.reshape(-1, 3), rq, rqd, rt)
                except asymbot.AsymbotError:  # a trial whose states leave the workspace: rejected
                    return math.inf

            def slsqp():
                return minimize(cost, start, jac=lambda u: c.gradient(q, qd, u.reshape(-1, 3), rq, rqd, rt).ravel(),
                                method="SLSQP", bounds=list(zip(-np.tile(tau_max, h), np.tile(tau_max, h))),
                                options={"ftol": 1e-12, "maxiter": 500})

            r = slsqp()
            t_slsqp = median_time(slsqp, 1, max(1, rep // 3))
            rows.append((t_solve, sol.iterations, t_slsqp, r.nit, r.fun / sol.cost - 1.0))
        a = np.array(rows)
        print(f"| {h} | {np.median(a[:, 0]) * 1e6:,.0f} us | {np.median(a[:, 1]):.0f} | "
              f"{np.median(a[:, 2]) * 1e3:,.1f} ms | {np.median(a[:, 3]):.0f} | {np.median(a[:, 4]):.1e} |")


def in_child(args: list[str], threads: int | None = None) -> str:
    env = dict(os.environ)
    if threads is not None:
        env["RAYON_NUM_THREADS"] = str(threads)
    out = subprocess.run([sys.executable, __file__, *args], env=env, check=True, capture_output=True, text=True)
    return out.stdout.strip()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats, no N = 1e7 memory run")
    ap.add_argument("--mpc", action="store_true", help="the model predictive controller's tables only")
    ap.add_argument("--child", nargs="+", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        kind, *rest = args.child
        if kind == "batched":
            print(child_batched(int(rest[0]), rest[1], int(rest[2]), rest[3] == "out"))
        else:
            print(json.dumps(child_memory(int(rest[0]))))
        return

    rep = 3 if args.quick else 7
    if args.mpc:
        print(f"machine: {machine()}; asymbot_rs {asymbot_rs.__version__}")
        mpc_tables(rep)
        return
    m = asymbot.Mechanism()
    p = m.params
    rows: list[tuple[str, float]] = []

    a, b = np.random.rand(3), np.random.rand(3)
    t_add = median_time(lambda: np.add(a, b), 20000, rep)
    q1, qd1, qdd1 = (np.ascontiguousarray(v[1234]) for v in sim2(5000))
    t_scalar = median_time(lambda: m.inverse_dynamics(q1, qd1, qdd1), 20000, rep)
    t_scalar_d = median_time(lambda: m.inverse_dynamics(q1, qd1, qdd1, model="distributed"), 20000, rep)
    l1, ld1, ldd1 = q1.tolist(), qd1.tolist(), qdd1.tolist()
    t_scalar_list = median_time(lambda: m.inverse_dynamics(l1, ld1, ldd1), 20000, rep)
    list_ratio = interleaved_ratio(lambda: median_time(lambda: m.inverse_dynamics(l1, ld1, ldd1), 5000, 1),
                                   lambda: median_time(lambda: m.inverse_dynamics(q1, qd1, qdd1), 5000, 1), 5 * rep)
    rows += [("numpy.add of two 3-vectors", t_add),
             ("scalar inverse_dynamics, lumped", t_scalar),
             ("scalar inverse_dynamics, lumped, from Python lists", t_scalar_list),
             ("scalar inverse_dynamics, distributed", t_scalar_d)]

    t_scalar_dd = median_time(lambda: m.inverse_dynamics_derivatives(q1, qd1, qdd1), 20000, rep)
    rows.append(("scalar inverse_dynamics_derivatives, lumped", t_scalar_dd))

    batched = {}
    for n in (1000, 100_000, 1_000_000):
        q, qd, qdd = sim2(n)
        for model in ("lumped", "distributed"):
            # at N = 1e3 one call is tens of microseconds: time many, so that a median means something
            t = median_time(lambda: m.inverse_dynamics(q, qd, qdd, model=model), max(1, 200_000 // n), rep) / n
            batched[(n, model)] = t
            rows.append((f"batched inverse_dynamics, {model}, N = {n:.0e}", t))
            if n == 100_000:
                continue
            # all the derivatives (τ's and, with q̈ read as torques, q̈'s), in the same run
            for name in ("inverse_dynamics_derivatives", "forward_dynamics_derivatives"):
                fn = getattr(m, name)
                t = median_time(lambda: fn(q, qd, qdd, model=model), 1, rep) / n
                batched[(n, model, name)] = t
                rows.append((f"batched {name}, {model}, N = {n:.0e}", t))

    q, qd, qdd = sim2(100_000)
    t_ref = median_time(lambda: reference.inverse_dynamics(p, q, qd, qdd), 1, rep) / 100_000
    t_ref_d = median_time(lambda: reference.inverse_dynamics(p, q, qd, qdd, model="distributed"), 1, rep) / 100_000
    rows += [("numpy reference, lumped, N = 1e5", t_ref), ("numpy reference, distributed, N = 1e5", t_ref_d)]

    t_rnea = t_rnea_dd = None
    try:
        from asymbot import validate

        pm = validate.pinocchio_mechanism(p)
        tq, tv, ta, _ = pm.solve_state(q[500], qd[500], qdd[500])
        model, data = pm.models["lumped"], pm.datas["lumped"]
        t_rnea = median_time(lambda: pm.pin.rnea(model, data, tq, tv, ta), 5000, rep)
        t_rnea_dd = median_time(lambda: pm.pin.computeRNEADerivatives(model, data, tq, tv, ta), 5000, rep)
        rows.append(("Pinocchio RNEA on the open tree (one call)", t_rnea))
        rows.append((f"Pinocchio computeRNEADerivatives on the open tree (one call, nv = {model.nv})", t_rnea_dd))
    except ImportError:
        pass
    try:
        import mujoco

        from asymbot import export

        mj = mujoco.MjModel.from_xml_string(export.mjcf(p))
        md = mujoco.MjData(mj)
        mujoco.mj_resetDataKeyframe(mj, md, mj.key("home").id)
        rows.append(("MuJoCo mj_step of the exported MJCF (RK4, closed loops)",
                     median_time(lambda: mujoco.mj_step(mj, md), 2000, rep)))
    except ImportError:
        pass

    x_exp = np.random.default_rng(0).uniform(-1.0, 1.0, 100_000)
    t_exp = median_time(lambda: np.exp(x_exp), 20, rep) / x_exp.size
    rows.append(("numpy.exp of float64, N = 1e5 (per element)", t_exp))
    q, qd, qdd = sim2(1000)
    tau, y_exp = np.empty((1000, 3)), np.empty_like(x_exp)
    # each call into new arrays, then both into arrays given as out=
    exp_ratio = {
        out: interleaved_ratio(
            lambda: min(timeit.repeat(lambda: m.inverse_dynamics(q, qd, qdd, out=tau if out else None),
                                      number=200, repeat=1)) / 200 / 1000,
            lambda: min(timeit.repeat(lambda: np.exp(x_exp, out=y_exp if out else None),
                                      number=20, repeat=1)) / 20 / x_exp.size,
            5 * rep,
        )
        for out in (False, True)
    }

    def child(threads: int, out: bool) -> float:
        return float(in_child(["--child", "batched", "1000000", "lumped", str(rep), "out" if out else "new"],
                              threads=threads))

    # the two processes alternating: the median of each, and of each pair's ratio; into a
    # new output array each call (which the operating system zero-fills page by page) and into out=
    speed_up = {}
    for out in (False, True):
        pairs = np.array([(child(1, out), child(os.cpu_count() or 1, out)) for _ in range(rep)])
        one, two = np.median(pairs, axis=0)
        speed_up[out] = (one / two, float(np.median(pairs[:, 0] / pairs[:, 1])))
        into = "out=" if out else "new output"
        rows += [(f"batched lumped N = 1e6, {into}, 1 thread", one),
                 (f"batched lumped N = 1e6, {into}, {os.cpu_count()} threads", two)]

    try:
        ident = identification(rep)
    except ImportError:  # scipy: the identify extra
        ident = []

    print(f"machine: {machine()}; asymbot_rs {asymbot_rs.__version__}, SIMD level {asymbot_rs.simd_level()}")
    print()
    print("| call | per sample |")
    print("|---|---|")
    for name, t in rows:
        print(f"| {name} | {t * 1e9:,.1f} ns |")
    for name, t in ident:
        shown = f"{t:.3f} s" if name.endswith("(s)") else f"{t * 1e9:,.1f} ns"
        print(f"| {name.replace(' (s)', '')} | {shown} |")
    print()
    lumped_1e6 = batched[(1_000_000, "lumped")]
    print("| ratio | value |")
    print("|---|---|")
    print(f"| scalar call / numpy.add | {t_scalar / t_add:.2f} |")
    print(f"| scalar call from lists / from float64 arrays (at most 1.5) | {t_scalar_list / t_scalar:.2f} "
          f"(alternating, median of {5 * rep} rounds: {list_ratio:.2f}) |")
    print(f"| batched lumped N = 1e3 (SIMD level {asymbot_rs.simd_level()}) / numpy.exp per element | "
          f"{batched[(1000, 'lumped')] / t_exp:.1f} (alternating, median of {5 * rep} rounds: new outputs "
          f"{exp_ratio[False]:.1f}, both into out= {exp_ratio[True]:.1f}) |")
    print(f"| distributed / lumped, batched N = 1e6 | {batched[(1_000_000, 'distributed')] / lumped_1e6:.2f} |")
    print(f"| numpy reference / batched core (lumped, N = 1e5 vs 1e6) | {t_ref / lumped_1e6:.1f} |")
    if t_rnea is not None:
        print(f"| one Pinocchio RNEA call / batched core sample (N = 1e6) | {t_rnea / lumped_1e6:.0f} |")
    for model in ("lumped", "distributed"):
        for n in (1000, 1_000_000):
            for name in ("inverse_dynamics_derivatives", "forward_dynamics_derivatives"):
                print(f"| batched {name} / batched inverse_dynamics, {model}, N = {n:.0e} | "
                      f"{batched[(n, model, name)] / batched[(n, model)]:.2f} |")
    if t_rnea_dd is not None:
        dd_1e6 = batched[(1_000_000, "lumped", "inverse_dynamics_derivatives")]
        print(f"| one Pinocchio computeRNEADerivatives call / one RNEA call | {t_rnea_dd / t_rnea:.1f} |")
        print(f"| one Pinocchio computeRNEADerivatives call / batched derivatives sample (lumped, N = 1e6) | "
              f"{t_rnea_dd / dd_1e6:.0f} |")
        print(f"| one Pinocchio computeRNEADerivatives call / scalar inverse_dynamics_derivatives call | "
              f"{t_rnea_dd / t_scalar_dd:.1f} |")
    for out, into in ((False, "a new output each call"), (True, "into out=")):
        print(f"| parallel speed-up at N = 1e6 (1 thread / all), {into} | {speed_up[out][0]:.2f} "
              f"(median of the {rep} pairs' ratios: {speed_up[out][1]:.2f}) |")
    if ident:
        print(f"| batched regressor / batched inverse dynamics, distributed, N = 1e5 | "
              f"{ident[2][1] / batched[(100_000, 'distributed')]:.2f} |")
    if not args.quick:
        mem = json.loads(in_child(["--child", "memory", "10000000"]))
        print(f"| N = 1e7: peak RSS growth during the call / output size | {mem['growth'] / mem['output_bytes']:.2f} "
              f"({mem['growth'] / 2**20:.0f} MiB for a {mem['output_bytes'] / 2**20:.0f} MiB output; inputs "
              f"{mem['inputs_bytes'] / 2**20:.0f} MiB) |")
    print()
    mpc_tables(rep)


if __name__ == "__main__":
    main()
