"""The computing half of the reproduction of the paper's results (:func:`summarize`): the two
simulations (eq. 16–18) and, each switchable, the cross-check of the torques against the
Pinocchio multibody model (the paper used ADAMS), the workspace, where det Jx = 0, and the
timings of both torque models, as a :class:`Summary` that writes nothing (a design sweep can
call it alone). :mod:`asymbot.reports.reproduce` draws and writes it."""

from __future__ import annotations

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


def progress_bar(progress: bool | Progress | None, total: int) -> Progress:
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


def check_sims(sims: Iterable[int]) -> tuple[int, ...]:
    """The simulation numbers, sorted and without repeats; ``ValueError`` for an unknown one."""
    return tuple(paper.spec(s).number for s in sorted({int(s) for s in sims}))


@dataclass(frozen=True, eq=False)
class SimulationSummary:
    """One of the paper's simulations: the record, its numbers (``summary.json``'s
    ``"sim<n>"``) and Pinocchio's torques along it (``None`` if not computed)."""

    simulation: paper.Simulation
    numbers: Mapping[str, Any]
    pinocchio: PinocchioTorques | None = None


@dataclass(frozen=True, eq=False)
class Summary:
    """Everything :func:`asymbot.reports.reproduce.write` writes, computed by :func:`summarize`.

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


def summarize_steps(n_sims: int, pinocchio: bool, workspace: bool, det_jx: bool, timing: bool) -> int:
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
    sims = check_sims(sims)
    p = Params.paper() if params is None else params
    bar = progress_bar(progress, summarize_steps(len(sims), pinocchio, workspace, det_jx, timing))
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
