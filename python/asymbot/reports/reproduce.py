"""Reproduce the paper's results: figures, ``report.md`` and ``summary.json``.

Computing and writing are separate, so that a design sweep can call the computing part alone:

* :func:`summarize` runs the two simulations (eq. 16–18) and, each switchable, cross-checks the
  torques against the Pinocchio multibody model (the paper used ADAMS), maps the workspace,
  studies where det Jx = 0 and times both torque models; it returns a :class:`Summary` and
  writes nothing;
* :func:`write` draws the figures of a :class:`Summary` (and an animation of simulation 2,
  :mod:`asymbot.animation`) and writes ``report.md`` and ``summary.json`` into a directory;
* :func:`reproduce` is the two in a row, the front end of ``asymbot reproduce``.
"""

from __future__ import annotations

import json
import math
import os
import platform
import statistics
import sys
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..analysis import validate
from ..analysis.validate import PinocchioTorques
from ..analysis.workspace import Workspace, det_jx_zero_in_working_mode, tangent_singularity_x1, trajectory_margins
from ..analysis.workspace import workspace as sample_workspace  # summarize's flag ``workspace`` takes the name
from ..motion import paper
from ..robot.mechanism import Mechanism
from ..robot.params import Params
from ..robot.types import MODELS, Model

#: Window of the relative errors, as in the paper: [0.1 s, end].
T_FROM = 0.1
#: Pinocchio is evaluated every this many seconds (markers in Fig. 6–11).
PINOCCHIO_EVERY = 0.01
#: Workspace grid (cells per axis) and q-integral resolution.
WORKSPACE_N = 96
WORKSPACE_NQ = 160
#: Slices of the singularity maps and workspace figure (x1 in m).
X1_SLICES = (0.0, 0.1, 0.2)
#: Figure formats :func:`write` knows.
FORMATS = ("png", "svg", "pdf")

#: Figures and the simulation they need (None: always, 0: any), in report order:
#: (file stem, simulation, caption).
FIGURES: tuple[tuple[str, int | None, str], ...] = (
    ("fig03_singularity_maps", None, "Singularity maps: det Jx and det Jq on slices x1 = const"),
    ("fig04_workspace", None, "Workspace (working mode, platform below the base)"),
    ("fig05_end_effector_position", 1, "End-effector position, speed and acceleration, simulation 1"),
    ("fig06_lumped_tau1", 1, "Lumped masses: force τ1, with Pinocchio"),
    ("fig07_lumped_tau2", 1, "Lumped masses: torque τ2, with Pinocchio"),
    ("fig08_lumped_tau3", 1, "Lumped masses: torque τ3, with Pinocchio"),
    ("fig09_distributed_tau1", 1, "Distributed masses: force τ1, with Pinocchio"),
    ("fig10_distributed_tau2", 1, "Distributed masses: torque τ2, with Pinocchio"),
    ("fig11_distributed_tau3", 1, "Distributed masses: torque τ3, with Pinocchio"),
    ("fig12_lumped_vs_distributed_tau2", 1, "Lumped vs distributed masses: τ2, simulation 1"),
    ("fig13_lumped_vs_distributed_tau3", 1, "Lumped vs distributed masses: τ3, simulation 1"),
    ("fig14_sim2_lumped_vs_distributed_tau2", 2, "Simulation 2: lumped vs distributed τ2"),
    ("fig15_sim2_lumped_vs_distributed_tau3", 2, "Simulation 2: lumped vs distributed τ3"),
    ("fig16_relative_difference", 0, "Lumped vs distributed: relative difference against time"),
)
#: The figure that needs the workspace grid (:func:`summarize` with ``workspace=True``).
WORKSPACE_FIGURE = "fig04_workspace"
#: The animation :func:`write` adds with the figures: (simulation, file name, caption).
ANIMATION = (2, "anim_sim2.gif", "Simulation 2 in motion (distributed masses): bars, joints, platform, "
             "end-effector trace and the actuator efforts")


def figure_names(sims: Iterable[int] = (1, 2), fmt: str = "png", workspace: bool = True) -> list[str]:
    """File names :func:`write` draws for ``sims`` (fig16 needs any simulation, fig04 the
    workspace)."""
    sims = set(sims)
    return [
        f"{stem}.{fmt}" for stem, need, _ in FIGURES
        if (need is None or need in sims or (need == 0 and sims)) and (workspace or stem != WORKSPACE_FIGURE)
    ]


def animation_names(sims: Iterable[int] = (1, 2)) -> list[str]:
    """The animation :func:`write` draws with the figures for ``sims`` (simulation 2's)."""
    return [ANIMATION[1]] if ANIMATION[0] in set(sims) else []


# --------------------------------------------------------------------------------------------
# small helpers


class Progress:
    """A one-line progress bar on stderr, shown only when enabled."""

    def __init__(self, total: int, enabled: bool, width: int = 24) -> None:
        self.total, self.enabled, self.width, self.done = max(total, 1), enabled, width, 0
        self._last = 0

    def step(self, label: str) -> None:
        if not self.enabled:
            return
        self.done = min(self.done + 1, self.total)
        fill = int(self.width * self.done / self.total)
        line = f"\r[{'#' * fill}{'.' * (self.width - fill)}] {self.done}/{self.total} {label}"
        sys.stderr.write(line.ljust(self._last))
        self._last = len(line)
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _progress(progress: bool | Progress | None, total: int) -> Progress:
    """``progress`` itself if it is a bar, else a new bar of ``total`` steps, shown if
    ``progress`` is true or, for ``None``, if stderr is a terminal."""
    if isinstance(progress, Progress):
        return progress
    return Progress(total, sys.stderr.isatty() if progress is None else bool(progress))


def machine_description() -> dict[str, Any]:
    """CPU model, logical core count, OS and Python of this machine."""
    cpu = ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as fh:
            for line in fh:
                if line.lower().startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {
        "cpu": cpu or platform.processor() or platform.machine() or "unknown",
        "cores": os.cpu_count(),
        "os": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
    }


def _finite(v: Any) -> Any:
    """JSON-safe: NaN/inf -> None, numpy scalars -> Python numbers, recursively."""
    if isinstance(v, dict):
        return {str(k): _finite(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_finite(x) for x in v]
    if isinstance(v, np.ndarray):
        return _finite(v.tolist())
    if isinstance(v, (np.floating, float)):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, np.integer):
        return int(v)
    return v


def pinocchio_agreement(
    sim: paper.Simulation, pin: PinocchioTorques, t_from: float = T_FROM
) -> dict[Model, list[float]]:
    """Per model and actuator: max |τ_ours − τ_pin| / max |τ_pin| over the Pinocchio samples
    with t ≥ t_from."""
    idx = np.searchsorted(sim.t, pin.t - 1e-12)
    out: dict[Model, list[float]] = {}
    for model, tau_pin in pin.tau.items():
        ours = sim.tau(model)[idx]
        out[model] = [float(v) for v in paper.relative_difference(ours, tau_pin, pin.t, t_from)]
    return out


def time_engine(engine: Any, sim: paper.Simulation, repeats: int = 7) -> dict[str, float]:
    """Median wall time per sample (s) of the batched ``inverse_dynamics`` of each model on
    ``sim``'s samples (after one warm-up call)."""
    out: dict[str, float] = {}
    for model in MODELS:
        engine.inverse_dynamics(sim.q, sim.qd, sim.qdd, model=model)
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            engine.inverse_dynamics(sim.q, sim.qd, sim.qdd, model=model)
            times.append(time.perf_counter() - t0)
        out[model] = statistics.median(times) / len(sim.t)
    return out


def det_jx_findings(p: Params) -> dict[str, Any]:
    """The paper's claim "det Jx = 0 only if a1 > a2", checked numerically (see
    :mod:`asymbot.workspace`): where det Jx = 0 lies in the working mode for ``p``, and the
    smallest a1 (others kept) for which the tangent singularity reaches the plane x1 = 0."""
    here = det_jx_zero_in_working_mode(p, (0.0, 0.05, 0.1, 0.2))
    x1_min = tangent_singularity_x1(p)

    def tangent_at_0(a1: float) -> bool:
        try:
            pa = p.replace(a1=a1)
        except ValueError:
            return False
        return bool(det_jx_zero_in_working_mode(pa, (0.0,), n=2000)["tangent"][0]["found"])

    lo, hi = 1e-3, 2.0 * (p.a2 + abs(p.L - p.l))
    threshold = math.nan
    if tangent_at_0(hi) and not tangent_at_0(lo):
        for _ in range(30):
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if tangent_at_0(mid) else (mid, hi)
        threshold = hi
    return {
        "paper_claim": "det Jx = 0 occurs only if a1 > a2",
        "tangent_threshold_a1_at_x1_0": threshold,
        "predicted_threshold_a1": p.a2 - abs(p.L - p.l),
        "paper_threshold_a1": p.a2,
        "tangent_in_workspace": {f"x1={e['x1']:g}": e["found_below_base"] for e in here["tangent"]},
        "coincident_in_working_mode": {f"x1={e['x1']:g}": e["found"] for e in here["coincident"]},
        "coincident_in_workspace": {f"x1={e['x1']:g}": e["found_below_base"] for e in here["coincident"]},
        "examples": {k: [e for e in here[k] if e["found"]][:2] for k in ("tangent", "coincident")},
        "tangent_min_abs_x1": x1_min,
    }


def _check_format(fmt: str) -> None:
    if fmt not in FORMATS:
        raise ValueError(f"unknown figure format {fmt!r} (expected png, svg or pdf)")


def _check_sims(sims: Iterable[int]) -> tuple[int, ...]:
    """The simulation numbers, sorted and without repeats; ``ValueError`` for an unknown one."""
    return tuple(paper.spec(s).number for s in sorted({int(s) for s in sims}))


# --------------------------------------------------------------------------------------------
# computing


@dataclass(frozen=True, eq=False)
class SimulationSummary:
    """One of the paper's simulations: the record, its numbers (``summary.json``'s
    ``"sim<n>"``) and Pinocchio's torques along it (``None`` if not computed)."""

    simulation: paper.Simulation
    numbers: Mapping[str, Any]
    pinocchio: PinocchioTorques | None = None


@dataclass(frozen=True, eq=False)
class Summary:
    """Everything :func:`write` writes, computed by :func:`summarize`.

    ``simulations`` by number; ``workspace`` the sampled workspace (``None`` if not computed);
    ``det_jx`` the study of where det Jx = 0 (:func:`det_jx_findings`), ``timing`` the cost per
    sample of both torque models on this machine, each ``None`` if not computed; ``pinocchio``
    the Pinocchio version used, ``"skipped"``, why it is unavailable, or ``None`` when no
    simulation ran; ``runtime_s`` the seconds :func:`summarize` took.
    """

    params: Params
    dt: float
    simulations: Mapping[int, SimulationSummary]
    workspace: Workspace | None
    det_jx: Mapping[str, Any] | None
    timing: Mapping[str, Any] | None
    pinocchio: str | None
    runtime_s: float

    @property
    def sims(self) -> tuple[int, ...]:
        """The simulations, in order."""
        return tuple(self.simulations)

    def as_dict(self) -> dict[str, Any]:
        """The content of ``summary.json``: JSON-safe (NaN and inf become ``None``)."""
        out: dict[str, Any] = {f"sim{n}": dict(s.numbers) for n, s in self.simulations.items()}
        ws = self.workspace
        if ws is not None:
            out["workspace"] = {
                "volume_m3": ws.volume,
                "volume_q_integral_m3": ws.volume_q,
                "volume_both_sides_of_base_m3": ws.volume_any_side,
                "volume_q_integral_both_sides_m3": ws.volume_q_any_side,
                "grid": list(ws.inside.shape),
                "extent_m": ws.extent(),
                "method": ws.method,
                "definition": "working mode of the home pose (Jq22 > 0, Jq33 > 0, det Jx > 0), |x2| < a5, "
                "x3 > 0 (platform below the base); no joint limits or collisions",
            }
        if self.det_jx is not None:
            out["det_jx"] = dict(self.det_jx)
        if self.timing is not None:
            out["timing"] = dict(self.timing)
        out["pinocchio"] = self.pinocchio
        out["params"] = self.params.as_dict()
        out["paper"] = dict(paper.PAPER_REPORTS)
        out["runtime_s"] = self.runtime_s
        return _finite(out)


def _simulation_numbers(sim: paper.Simulation, dt: float) -> dict[str, Any]:
    """``summary.json``'s entry of one simulation, without the Pinocchio comparison."""
    entry = paper.reported(sim)
    entry.update(
        samples=len(sim.t),
        dt=dt,
        duration=float(sim.t[-1]),
        peak_speed_time=float(sim.t[int(np.argmax(sim.speed))]),
        peak_accel_time=float(sim.t[int(np.argmax(sim.accel))]),
        max_abs_tau={m: [float(v) for v in np.max(np.abs(sim.tau(m)), axis=0)] for m in MODELS},
        singularity_margins=trajectory_margins(sim.params, sim.q, sim.x),
    )
    return entry


def _summarize_steps(n_sims: int, pinocchio: bool, workspace: bool, det_jx: bool, timing: bool) -> int:
    return n_sims * (1 + pinocchio) + workspace + det_jx + timing


def summarize(
    params: Params | None = None,
    sims: Sequence[int] = (1, 2),
    dt: float = 1e-3,
    pinocchio: bool = True,
    workspace: bool = True,
    det_jx: bool = True,
    timing: bool = True,
    progress: bool | Progress | None = None,
) -> Summary:
    """Compute everything the reproduction reports, writing nothing.

    ``params``: Table 1 if ``None``; ``sims``: which of the paper's simulations (1, 2);
    ``dt``: time step (s). The optional pieces, each on by default: ``pinocchio`` the
    cross-check with :mod:`asymbot.validate` (skipped with a note if Pinocchio is not
    installed), ``workspace`` the workspace grid and volumes, ``det_jx`` the study of where
    det Jx = 0, ``timing`` the cost per sample of both torque models (wall time, so it differs
    from run to run). ``progress``: a progress bar on stderr (a :class:`Progress` to continue,
    or true/false; default: when stderr is a terminal).
    """
    start = time.perf_counter()
    sims = _check_sims(sims)
    p = Params.paper() if params is None else params
    bar = _progress(progress, _summarize_steps(len(sims), pinocchio, workspace, det_jx, timing))
    records: dict[int, SimulationSummary] = {}
    pin_note = None if pinocchio else "skipped"
    pin_cost = None
    for n in sims:
        sim = paper.simulation(n, p, dt)
        bar.step(f"simulation {n}")
        entry = _simulation_numbers(sim, dt)
        pin = None
        if pinocchio:
            try:
                t0 = time.perf_counter()
                pin = validate.simulation_torques(sim, PINOCCHIO_EVERY)
                cost = (time.perf_counter() - t0) / len(pin.t)
            except ImportError as exc:
                pin_note = f"Pinocchio unavailable ({exc})"
            else:
                entry["pinocchio_max_rel"] = pinocchio_agreement(sim, pin)
                entry["pinocchio_samples"] = len(pin.t)
                pin_cost = cost if pin_cost is None else min(pin_cost, cost)
            bar.step(f"Pinocchio, simulation {n}")
        records[n] = SimulationSummary(sim, entry, pin)

    ws = None
    if workspace:
        ws = sample_workspace(p, WORKSPACE_N, WORKSPACE_NQ)
        bar.step("workspace")
    findings = None
    if det_jx:
        findings = det_jx_findings(p)
        bar.step("det Jx study")
    cost_per_sample = None
    if timing:
        first = records.get(1) or next(iter(records.values()), None)
        if first is not None:
            timing_sim = first.simulation
            cost_s = time_engine(Mechanism(p), timing_sim)
            cost_per_sample = {
                "engine": "rust",
                "samples_per_call": len(timing_sim.t),
                "lumped_s_per_sample": cost_s["lumped"],
                "distributed_s_per_sample": cost_s["distributed"],
                "pinocchio_s_per_sample": pin_cost,
                "machine": machine_description(),
                "method": "median of 7 batched inverse_dynamics calls over one simulation, per sample",
            }
        bar.step("timing")
    pins = [r.pinocchio for r in records.values() if r.pinocchio is not None]
    note = pin_note or (pins[0].version if pins else None)
    return Summary(p, dt, records, ws, findings, cost_per_sample, note, time.perf_counter() - start)


# --------------------------------------------------------------------------------------------
# writing


def write(
    summary: Summary,
    out_dir: str,
    plots: bool = True,
    fmt: str = "png",
    progress: bool | Progress | None = None,
) -> dict[str, Any]:
    """Write the figures of ``summary`` (unless ``plots`` is false; fig04 only if it has the
    workspace; with simulation 2, its animation :data:`ANIMATION`), ``report.md`` and
    ``summary.json`` into ``out_dir`` (created if needed) and
    return the content of ``summary.json``.

    ``fmt``: png, svg or pdf; ``progress`` as for :func:`summarize`. The ``runtime_s`` written
    is the time :func:`summarize` took plus the time spent drawing the figures.
    """
    start = time.perf_counter()
    _check_format(fmt)
    os.makedirs(out_dir, exist_ok=True)
    names = []
    if plots:
        names = figure_names(summary.sims, fmt, summary.workspace is not None) + animation_names(summary.sims)
    bar = _progress(progress, len(names))
    if plots:
        _write_figures(out_dir, fmt, summary, bar)
    bar.close()
    numbers = summary.as_dict()
    numbers["runtime_s"] = summary.runtime_s + (time.perf_counter() - start)
    with open(os.path.join(out_dir, "summary.json"), "w", encoding="utf-8") as fh:
        json.dump(numbers, fh, indent=2, ensure_ascii=False)
        fh.write("\n")
    with open(os.path.join(out_dir, "report.md"), "w", encoding="utf-8") as fh:
        fh.write(render_report(numbers, summary.sims, names, fmt))
    return numbers


def reproduce(
    out_dir: str,
    params: Params | None = None,
    sims: Sequence[int] = (1, 2),
    plots: bool = True,
    fmt: str = "png",
    dt: float = 1e-3,
    pinocchio: bool = True,
    progress: bool | None = None,
) -> dict[str, Any]:
    """:func:`summarize` then :func:`write`: the figures (unless ``plots`` is false),
    ``report.md`` and ``summary.json`` in ``out_dir``; returns the content of ``summary.json``.

    ``sims``: which of the paper's simulations (1, 2); ``fmt``: png, svg or pdf; ``dt``: time
    step (s); ``pinocchio``: cross-check with :mod:`asymbot.validate` when Pinocchio is
    installed; ``progress``: show a progress bar on stderr (default: when stderr is a terminal).
    """
    _check_format(fmt)  # before the computation, as are the simulation numbers and the directory
    sims = _check_sims(sims)
    os.makedirs(out_dir, exist_ok=True)
    n_figures = len(figure_names(sims, fmt)) + len(animation_names(sims)) if plots else 0
    bar = _progress(progress, _summarize_steps(len(sims), pinocchio, True, True, True) + n_figures)
    summary = summarize(params, sims, dt, pinocchio, progress=bar)
    return write(summary, out_dir, plots, fmt, progress=bar)


def _write_figures(out_dir: str, fmt: str, summary: Summary, bar: Progress) -> None:
    from . import plots

    def save(stem: str, fig: Any) -> None:
        plots.save(fig, os.path.join(out_dir, f"{stem}.{fmt}"))
        bar.step(stem)

    p, records = summary.params, summary.simulations
    sims = [records[n].simulation for n in sorted(records)]
    save("fig03_singularity_maps", plots.singularity_maps(p, X1_SLICES, sims=sims))
    if summary.workspace is not None:
        save(WORKSPACE_FIGURE, plots.workspace(summary.workspace, sims, X1_SLICES))
    if 1 in records:
        s1, pin = records[1].simulation, records[1].pinocchio
        save("fig05_end_effector_position", plots.end_effector_position(s1))
        for model, first in zip(MODELS, (6, 9)):
            for k in range(3):
                save(f"fig{first + k:02d}_{model}_tau{k + 1}", plots.torque(s1, k + 1, model, pin, first + k))
        save("fig12_lumped_vs_distributed_tau2", plots.lumped_vs_distributed(s1, 2, 12, T_FROM))
        save("fig13_lumped_vs_distributed_tau3", plots.lumped_vs_distributed(s1, 3, 13, T_FROM))
    if 2 in records:
        s2 = records[2].simulation
        save("fig14_sim2_lumped_vs_distributed_tau2", plots.lumped_vs_distributed(s2, 2, 14, T_FROM))
        save("fig15_sim2_lumped_vs_distributed_tau3", plots.lumped_vs_distributed(s2, 3, 15, T_FROM))
    if sims:
        save("fig16_relative_difference", plots.relative_differences(sims, T_FROM))
    if ANIMATION[0] in records:
        from . import animation

        sim = records[ANIMATION[0]].simulation
        title = f"simulation {sim.number} of the paper, distributed masses"
        sc = animation.scene(p, sim.t, sim.q, sim.tau("distributed"), title=title)
        animation.write(sc, os.path.join(out_dir, ANIMATION[1]))
        bar.step(ANIMATION[1])


# --------------------------------------------------------------------------------------------
# report.md


def _num(v: Any, fmt: str = ".3g") -> str:
    return "n/a" if v is None else format(v, fmt)


def _pct(v: Any) -> str:
    return "n/a" if v is None else f"{100 * v:.2f} %"


def _us(v: Any) -> str:
    if v is None:
        return "n/a"
    return f"{v * 1e6:.3g} µs" if v >= 1e-7 else f"{v * 1e9:.3g} ns"


def render_report(summary: dict[str, Any], sims: Sequence[int], figures: Sequence[str], fmt: str) -> str:
    """``report.md`` from the content of ``summary.json`` (:meth:`Summary.as_dict`)."""
    P = paper.PAPER_REPORTS
    L: list[str] = []
    w = L.append
    w("# Reproduction: Dynamic Model of a 3-dof Asymmetric Parallel Mechanism\n")
    params = summary.get("params", {})
    table1 = Params.paper().as_dict()
    changed = {k: v for k, v in params.items() if not math.isclose(v, table1[k], rel_tol=1e-12, abs_tol=0.0)}
    w("Parameters: " + ("Table 1 of the paper (SI units, slender-rod inertias)." if not changed else
                        "Table 1 except " + ", ".join(f"{k} = {v:g}" for k, v in changed.items()) +
                        " — the paper's numbers below are for Table 1."))
    timing = summary.get("timing")
    if timing:
        w(f"Closed form evaluated by the {timing['engine']} engine. Multibody cross-check: "
          f"{summary.get('pinocchio') or 'not run'} (the paper used ADAMS).")
    w("")

    w("## End-effector peaks (max over the whole interval of the Euclidean norms)\n")
    w("| simulation | quantity | ours | ours, rounded as the paper | paper |")
    w("| --- | --- | --- | --- | --- |")
    for n in sims:
        s = summary[f"sim{n}"]
        ref = P[f"sim{n}"]
        w(f"| {n} | peak speed \\|ẋ\\| [m/s] | {s['peak_speed']:.4f} (t = {s['peak_speed_time']:.3f} s) | "
          f"{round(s['peak_speed'], 1):.1f} | {ref['peak_speed']:.1f} |")
        w(f"| {n} | peak acceleration \\|ẍ\\| [m/s²] | {s['peak_accel']:.3f} (t = {s['peak_accel_time']:.3f} s) | "
          f"{round(s['peak_accel'], 1):.1f} | {ref['peak_accel']:.1f} |")
    w("")

    w(f"## Lumped vs distributed masses, largest relative difference on [{T_FROM:g} s, end]\n")
    w("r_i = max |τ_i,lumped − τ_i,distributed| / max |τ_i,distributed| over the window.\n")
    w("| simulation | τ1 | τ2 | τ3 | paper |")
    w("| --- | --- | --- | --- | --- |")
    for n in sims:
        r = summary[f"sim{n}"]["lumped_vs_distributed_max_rel"]
        w(f"| {n} | {_pct(r[0])} | {_pct(r[1])} | {_pct(r[2])} | < 5 %"
          + (" (τ2, τ3 shown)" if n == 1 else " (\"same magnitude\", τ2, τ3 shown)") + " |")
    bound = P["lumped_vs_distributed_max_rel"]
    over = [(n, k + 1, v) for n in sims for k, v in enumerate(summary[f"sim{n}"]["lumped_vs_distributed_max_rel"])
            if v >= bound]
    if over:
        w("\nAbove the paper's 5 %: " + ", ".join(f"simulation {n} τ{k} ({_pct(v)})" for n, k, v in over)
          + ". The distributed model uses slender-rod inertias (I = m a²/12) unless the parameters"
          " give others; the paper does not state its inertias.")
    w("")

    w(f"## Closed form against the multibody model, largest relative error on [{T_FROM:g} s, end]\n")
    w("max |τ_i,ours − τ_i,multibody| / max |τ_i,multibody| on samples every "
      f"{PINOCCHIO_EVERY * 1e3:g} ms. Ours: Pinocchio; the paper's: ADAMS.\n")
    w("| simulation | model | τ1 | τ2 | τ3 | paper (ADAMS, simulation 1) |")
    w("| --- | --- | --- | --- | --- | --- |")
    bounds = P["adams_max_rel_err"]
    for n in sims:
        agr = summary[f"sim{n}"].get("pinocchio_max_rel")
        for model in MODELS:
            vals = agr[model] if agr else [None] * 3
            w(f"| {n} | {model} | {_num(vals[0], '.1e')} | {_num(vals[1], '.1e')} | {_num(vals[2], '.1e')} | "
              f"< {100 * bounds[model]:g} % |")
    if not any(summary[f"sim{n}"].get("pinocchio_max_rel") for n in sims):
        w(f"\nPinocchio comparison not available: {summary.get('pinocchio')}.")
    w("")

    if timing:
        m = timing["machine"]
        w("## Cost per sample\n")
        w(f"{timing['method']} ({timing['samples_per_call']} samples). This machine: {m['cpu']}, "
          f"{m['cores']} logical cores, {m['os']}, Python {m['python']}, numpy {m['numpy']}. "
          f"Paper: {P['machine']}.\n")
        w(f"| model | ours ({timing['engine']}) | paper (Scilab) | ratio paper / ours |")
        w("| --- | --- | --- | --- |")
        for model in MODELS:
            ours = timing[f"{model}_s_per_sample"]
            ref = P["cost_per_sample"][model]
            w(f"| {model} | {_us(ours)} | {_us(ref)} | {ref / ours:.3g} |")
        if timing.get("pinocchio_s_per_sample"):
            w(f"| both, Pinocchio (Python loop, loop closure solved per sample) | "
              f"{_us(timing['pinocchio_s_per_sample'])} | — | — |")
        w("")

    ws = summary.get("workspace")
    if ws:
        w("## Workspace\n")
        w(f"Volume ≈ **{ws['volume_m3']:.4f} m³** ({ws['volume_m3'] * 1e3:.1f} L) by {ws['method']}; the "
          f"q-integral gives {ws['volume_q_integral_m3']:.4f} m³. Definition: {ws['definition']}. "
          f"Without the x3 > 0 condition (arms folded up, platform above the base too): "
          f"{ws['volume_both_sides_of_base_m3']:.4f} m³.\n")
        ext = ws["extent_m"]
        w("Extent: " + ", ".join(f"{k} ∈ [{v[0]:.3f}, {v[1]:.3f}] m" for k, v in ext.items()) + ".\n")

    d = summary.get("det_jx")
    if d or sims:
        w("## Where det Jx = 0 (the paper: \"only if a1 > a2\")\n")
        w("det Jx = (x' − c2) × (x' − c3) in the x2–x3 plane: it vanishes when the two distal bars are "
          "parallel in projection — tangent elbow circles (bars collinear, the paper's Fig. 3b) or "
          "coincident ones (q2 = q3 = ±arccos(−(L − l)/a1)).\n")
    if d:
        w("| check | result |")
        w("| --- | --- |")
        w(f"| smallest a1 (others as given) for which the tangent singularity reaches the plane x1 = 0 in "
          f"the working mode | {_num(d['tangent_threshold_a1_at_x1_0'], '.4f')} m |")
        w(f"| the paper's threshold a2 | {d['paper_threshold_a1']:.4f} m |")
        w(f"| geometric threshold a2 − \\|L − l\\| | {d['predicted_threshold_a1']:.4f} m |")
        for k, v in d["tangent_in_workspace"].items():
            w(f"| tangent singularity inside the workspace at {k} m | {'yes' if v else 'no'} |")
        w(f"| smallest \\|x1\\| with the tangent singularity in the working mode | "
          f"{_num(d['tangent_min_abs_x1']['x1_found'], '.4f')} m (predicted "
          f"√(a2² − (a1 + \\|L − l\\|)²) = {d['tangent_min_abs_x1']['x1_predicted']:.4f} m) |")
        for k, v in d["coincident_in_working_mode"].items():
            w(f"| coincident-circle singularity in the working mode at {k} m | {'yes' if v else 'no'}"
              f" (inside the workspace, below the base: {'yes' if d['coincident_in_workspace'][k] else 'no'}) |")
        w("")
    if sims:
        for n in sims:
            mg = summary[f"sim{n}"]["singularity_margins"]
            w(f"Simulation {n} keeps min det Jx = {mg['min_det_jx_rel']:.3f} and min det Jq = "
              f"{mg['min_det_jq_rel']:.3f} of their home-pose values.")
        w("")

    if figures:
        w("## Figures\n")
        captions = {stem: cap for stem, _, cap in FIGURES}
        captions[ANIMATION[1].rsplit(".", 1)[0]] = ANIMATION[2]
        for name in figures:
            stem = name.rsplit(".", 1)[0]
            cap = captions.get(stem, stem)
            w(f"![{cap}]({name})\n" if fmt in ("png", "svg") or name.endswith(".gif") else f"- [{cap}]({name})")
        w("")
    w(f"Generated by `asymbot reproduce` in {summary.get('runtime_s', float('nan')):.1f} s.")
    return "\n".join(L) + "\n"
