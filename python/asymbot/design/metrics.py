"""The evaluation of designs: every metric in the batched core, a few calls per design.

A *metric function* takes the mechanisms of a chunk of designs and the task and returns
columns (one value per design). :func:`metric_functions` lists those a task runs:

* :func:`workspace_metrics`: inverse kinematics over the workspace grid (masked), the core's
  margins there and the task Jacobian J = Jx⁻¹Jq: whether the required workspace lies inside
  the working mode with the margin, and the global conditioning index, the mean of 1/κ(J)
  (volume-weighted over the grid);
* :func:`motion_metrics`: every motion converted to joint space per design (inverse
  kinematics, ``joint_rates``, ``joint_accelerations``, all masked) and the distributed model's
  inverse dynamics along it: the margins along the motion, the peak and RMS (time-weighted)
  actuator efforts, the peak speeds and the peak mechanical power |τ_i q̇_i|;
* :func:`cycle_time_metrics`: the Adept cycles planned time-optimally under the motor limits
  (``asymbot.plan.time_optimal`` on ``asymbot.paths.adept_cycle``), unless the task turns it
  off.

:func:`derive` then adds the constraints (feasible, what fails, a violation measure for the
optimizer). Each design's values are computed from its own samples only, so they do not
depend on which designs share its chunk.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from ..robot.errors import ParameterError
from ..robot.limits import ACTUATORS, first_below
from ..robot.mechanism import Mechanism
from ..robot.params import FIELD_DOCS, Params
from .task import VARIABLES, Task

__all__ = [
    "COLUMNS",
    "CONSTRAINTS",
    "Metric",
    "assemble",
    "cycle_time_metrics",
    "derive",
    "evaluate",
    "evaluate_many",
    "evaluate_params",
    "inside_margins",
    "inverse_condition",
    "label",
    "metric_functions",
    "motion_metrics",
    "workspace_metrics",
]

#: A metric function: the chunk's mechanisms and the task -> columns of one value per design.
Metric = Callable[[Sequence[Mechanism], Task], dict[str, np.ndarray]]

#: The constraints, in the order they are reported in the ``fails`` column (a require bound on a
#: metric appears as ``require:<metric>``).
CONSTRAINTS = (
    "assembles",  # Params accepts the lengths (|L - l| - a1 < a2)
    "workspace_reach",  # every grid point reachable in the working mode
    "workspace_margin",  # ... with every margin at least the task's
    "motion_reach",  # every motion sample reachable and convertible to joint space
    "motion_margin",  # ... with every margin at least the task's
    "tau_max",  # peak |tau_i| <= tau_max_i
    "qd_max",  # peak |qd_i| <= qd_max_i
    "cycle_time",  # the planner found a plan (when it runs)
)

def _per_actuator() -> dict[str, tuple[str, str, str]]:
    out: dict[str, tuple[str, str, str]] = {}
    for i, (name, effort, speed) in enumerate(ACTUATORS, start=1):
        out |= {
            f"peak_tau{i}": (f"peak |τ{i}|", effort, f"largest magnitude of τ{i} along the motions, actuator {name}"),
            f"rms_tau{i}": (f"RMS τ{i}", effort, f"root mean square of τ{i} over the motions (time-weighted)"),
            f"peak_qd{i}": (f"peak |q̇{i}|", speed, f"largest magnitude of q̇{i} along the motions"),
            f"peak_power{i}": (f"peak |τ{i} q̇{i}|", "W", f"largest magnitude of the mechanical power τ{i} q̇{i}"),
        }
    return out


#: Every column of a sweep's table but the design variables (whose units are ``Params``'):
#: (label, unit, meaning), the unit "" where a value has none. The figures' axes use it
#: (:func:`label`); docs/design.md lists it (a test keeps the two the same).
COLUMNS: dict[str, tuple[str, str, str]] = {
    "assembles": ("assembles", "", "the RSS limbs close: Params accepts the lengths"),
    "workspace_reachable": ("workspace reachable", "", "every grid point reachable in the working mode"),
    "workspace_fraction": ("workspace fraction", "", "share of the grid points inside with every margin"),
    "contains_workspace": ("contains the workspace", "", "every grid point inside with every margin"),
    "gci": ("GCI", "", "global conditioning index: volume-weighted mean of 1/κ(J) over the reached grid points"),
    "min_det_jx": ("smallest det Jx/a2²", "", "smallest parallel-singularity margin over the reached grid points"),
    "min_jq": ("smallest J_q/(a1 a2)", "", "smallest serial-singularity margin (an arm stretched or folded)"),
    "min_sin_theta_h": ("smallest sin θ_H", "", "smallest parallelogram margin (flat at 0)"),
    "motions_reachable": ("motions reachable", "", "every motion sample reachable and convertible to joint space"),
    "motion_fraction": ("motion fraction", "", "share of the motion samples inside with every margin"),
    "motions_ok": ("motions inside", "", "every motion sample inside with every margin"),
    **_per_actuator(),
    "cycle_time": ("cycle time", "s", "the Adept cycles planned time-optimally under the motor limits, summed"),
    "max_tau_ratio": ("max_i peak |τi|/τ_max,i", "", "the motors' largest share in use"),
    "within_limits": ("within the limits", "", "every peak within tau_max and qd_max"),
    "feasible": ("feasible", "", "every constraint holds"),
    "fails": ("fails", "", "the failed constraints, joined by ';'"),
    "violation": ("violation", "", "≥ 0, 0 exactly for a feasible design: what CMA-ES ranks infeasible designs by"),
}


def label(column: str) -> str:
    """An axis label for a column of the table: its label and unit, e.g. ``peak |τ2| [N·m]``
    (a design variable: ``a1 [m]``; a column not in :data:`COLUMNS`: its name)."""
    if column in FIELD_DOCS:
        return f"{column} [{FIELD_DOCS[column][0]}]"
    text, unit, _ = COLUMNS.get(column, (column, "", ""))
    return f"{text} [{unit}]" if unit else text


#: Violation given to a design that does not assemble, plus (|L − l| − a1 − a2)/a2.
UNASSEMBLED_VIOLATION = 1e6


#: Matrices per block of :func:`inverse_condition` (its temporaries stay in cache: a block of
#: 4096 costs about a third per matrix of one of 64 000).
BLOCK = 4096


def inverse_condition(J: np.ndarray) -> np.ndarray:
    """1/κ(J) = σ_min/σ_max of 3 × 3 matrices J (..., 3, 3), in closed form: the eigenvalues of
    JᵀJ by the trigonometric method, the smallest as det(J)²/(λ_max λ_mid) for accuracy when
    it is small. NaN where J is not finite; 0 for a singular J."""
    flat = np.asarray(J, dtype=float).reshape(-1, 9)
    out = np.empty(flat.shape[0])
    for s in range(0, flat.shape[0], BLOCK):
        out[s:s + BLOCK] = _inverse_condition(flat[s:s + BLOCK])
    return out.reshape(J.shape[:-2])


def _inverse_condition(flat: np.ndarray) -> np.ndarray:
    j = np.ascontiguousarray(flat.T)  # the nine entries, each contiguous
    j00, j01, j02, j10, j11, j12, j20, j21, j22 = j
    # A = JᵀJ (symmetric)
    a00 = j00 * j00 + j10 * j10 + j20 * j20
    a11 = j01 * j01 + j11 * j11 + j21 * j21
    a22 = j02 * j02 + j12 * j12 + j22 * j22
    a01 = j00 * j01 + j10 * j11 + j20 * j21
    a02 = j00 * j02 + j10 * j12 + j20 * j22
    a12 = j01 * j02 + j11 * j12 + j21 * j22
    det_j = j00 * (j11 * j22 - j12 * j21) - j01 * (j10 * j22 - j12 * j20) + j02 * (j10 * j21 - j11 * j20)
    with np.errstate(invalid="ignore", divide="ignore"):
        q = (a00 + a11 + a22) / 3.0
        d00, d11, d22 = a00 - q, a11 - q, a22 - q
        p2 = d00 * d00 + d11 * d11 + d22 * d22 + 2.0 * (a01 * a01 + a02 * a02 + a12 * a12)
        p = np.sqrt(p2 / 6.0)
        # det(A − qI) / (2 p³), the cosine of 3φ
        r = (d00 * (d11 * d22 - a12 * a12) - a01 * (a01 * d22 - a12 * a02) + a02 * (a01 * a12 - d11 * a02)) / (
            2.0 * p * p * p
        )
        phi = np.arccos(np.clip(r, -1.0, 1.0)) / 3.0
        lmax = q + 2.0 * p * np.cos(phi)
        lmid = 3.0 * q - lmax - (q + 2.0 * p * np.cos(phi + 2.0 * math.pi / 3.0))
        lmin = np.clip(det_j * det_j / (lmax * lmid), 0.0, None)
        out = np.sqrt(np.where(lmid > 0.0, lmin, 0.0) / lmax)
    out = np.where(p2 <= 1e-30 * q * q, 1.0, out)  # JᵀJ a multiple of the identity: isotropic
    return np.where(np.isfinite(a00 + a11 + a22 + a01 + a02 + a12), np.minimum(out, 1.0), np.nan)


def _working(m: np.ndarray, ok: Any) -> np.ndarray:
    """Samples computed and in the working mode (det Jx > 0 at the assembly (q, x): m the core's
    margins (..., 4) there)."""
    with np.errstate(invalid="ignore"):
        return ok & (m[..., 0] > 0.0)


def inside_margins(m: np.ndarray, ok: Any, task: Task) -> np.ndarray:
    """Samples computed, in the working mode and with every margin at least the task's (the
    core's check, :func:`asymbot.limits.first_below`)."""
    return _working(m, ok) & (first_below(m, task.tolerances) < 0)


def _masked_min(v: np.ndarray, ok: np.ndarray) -> np.ndarray:
    out = np.where(ok, v, np.inf).min(axis=1, initial=np.inf)
    return np.where(np.isfinite(out), out, np.nan)


def _masked_max(v: np.ndarray, ok: np.ndarray) -> np.ndarray:
    out = np.where(ok, v, -np.inf).max(axis=1, initial=-np.inf)
    return np.where(np.isfinite(out), out, np.nan)


def workspace_metrics(mechs: Sequence[Mechanism], task: Task) -> dict[str, np.ndarray]:
    """``workspace_reachable``, ``workspace_fraction`` (share of the grid points inside with the
    margin), ``contains_workspace``, ``gci`` (volume-weighted mean of 1/κ(J) over the grid points
    the design reaches), ``min_det_jx``, ``min_jq``, ``min_sin_theta_h`` (smallest margins over the
    reachable grid points)."""
    X, w = task.grid
    n, N = len(mechs), X.shape[0]
    ok = np.empty((n, N), dtype=bool)
    m = np.empty((n, N, 4))
    J = np.empty((n, N, 3, 3))
    for i, mech in enumerate(mechs):  # three core calls per design
        # either assembly mode: the sign of det Jx in the margins at (q, x) tells the working
        # mode (the same test as assembly="working", which costs a forward kinematics more)
        q, ok[i], _ = mech.inverse_kinematics(X, assembly="any", errors="mask")
        m[i], _, _ = mech.margins(q, X, errors="mask")
        J[i], _, _ = mech.task_jacobian(q, errors="mask")
    ok = _working(m, ok)
    within = inside_margins(m, ok, task)
    J[..., 1:] /= task.gci_length  # the revolute columns, m/rad -> 1/rad
    ic = inverse_condition(J)
    good = ok & np.isfinite(ic)  # the Jacobian is that of the working-mode x of q: only valid there
    with np.errstate(invalid="ignore", divide="ignore"):
        # row by row (not a matrix product, whose blocking depends on the number of rows): a
        # design's value does not depend on its chunk
        gci = (np.where(good, ic, 0.0) * w).sum(axis=1) / (good * w).sum(axis=1)
    out: dict[str, Any] = {
        "workspace_reachable": ok.all(axis=1),
        "workspace_fraction": within.mean(axis=1),
        "contains_workspace": within.all(axis=1),
        "gci": gci,
        "min_det_jx": _masked_min(m[..., 0], ok),
        "min_jq": _masked_min(np.minimum(m[..., 1], m[..., 2]), ok),
        "min_sin_theta_h": _masked_min(m[..., 3], ok),
    }
    return out


def motion_metrics(mechs: Sequence[Mechanism], task: Task) -> dict[str, np.ndarray]:
    """``motions_reachable``, ``motion_fraction`` (share of the samples inside with the margin),
    ``motions_ok``, and per actuator i = 1, 2, 3: ``peak_tau{i}``, ``rms_tau{i}`` (N or N·m),
    ``peak_qd{i}`` (m/s or rad/s), ``peak_power{i}`` (W), over the samples computed."""
    X, Xd, Xdd, w = task.samples
    n, N = len(mechs), X.shape[0]
    ok = np.empty((n, N), dtype=bool)
    m = np.empty((n, N, 4))
    qd = np.empty((n, N, 3))
    tau = np.empty((n, N, 3))
    for i, mech in enumerate(mechs):  # five core calls per design
        q, _, _ = mech.inverse_kinematics(X, assembly="any", errors="mask")  # as in workspace_metrics
        m[i], _, _ = mech.margins(q, X, errors="mask")
        qd[i], _, _ = mech.joint_rates(q, Xd, errors="mask")
        qdd, _, _ = mech.joint_accelerations(q, qd[i], Xdd, errors="mask")
        tau[i], ok[i], _ = mech.inverse_dynamics(q, qd[i], qdd, "distributed", errors="mask")
    ok = _working(m, ok)  # the rates are those of the working-mode x of q: only valid there
    within = inside_margins(m, ok, task)
    out: dict[str, Any] = {
        "motions_reachable": ok.all(axis=1),
        "motion_fraction": within.mean(axis=1) if N else np.ones(n),  # no motion: nothing fails
        "motions_ok": within.all(axis=1),
    }
    with np.errstate(invalid="ignore", divide="ignore"):
        wok = np.where(ok, w, 0.0)
        for k in range(3):
            t, v = np.abs(tau[..., k]), np.abs(qd[..., k])
            out[f"peak_tau{k + 1}"] = _masked_max(t, ok)
            out[f"rms_tau{k + 1}"] = np.sqrt((wok * np.where(ok, t * t, 0.0)).sum(axis=1) / wok.sum(axis=1))
            out[f"peak_qd{k + 1}"] = _masked_max(v, ok)
            out[f"peak_power{k + 1}"] = _masked_max(t * v, ok)
    return out


def cycle_time_metrics(mechs: Sequence[Mechanism], task: Task) -> dict[str, np.ndarray]:
    """``cycle_time`` (s): the time-optimal time of the task's Adept cycles (their sum, each
    planned on its own) under ``tau_max`` (and ``qd_max`` where finite), distributed model,
    the task's margins; NaN where the planner refuses the design (a path outside the workspace
    or the margin, limits that cannot hold the robot)."""
    from ..planning import paths, plan

    qd_max = task.qd_max if all(math.isfinite(v) for v in task.qd_max) else None
    cycles = [  # the geometric paths, shared by the designs; each plan checks them against its design
        paths.adept_cycle(at=c.at, axis=c.axis, height=c.height, length=c.length, radius=c.radius, check=False)
        for c in task.adept_cycles
    ]
    out = np.zeros(len(mechs))
    for i, mech in enumerate(mechs):
        for path in cycles:
            try:
                out[i] += plan.time_optimal(mech, path, task.tau_max, qd_max=qd_max, model="distributed",
                                            tolerances=task.tolerances).duration
            except ValueError:  # every asymbot error
                out[i] = math.nan
                break
    return {"cycle_time": out}


def metric_functions(task: Task) -> tuple[Metric, ...]:
    """The metric functions ``task`` runs, in order."""
    fns: list[Metric] = [workspace_metrics, motion_metrics]
    if task.plans_cycle_time:
        fns.append(cycle_time_metrics)
    return tuple(fns)


def derive(cols: dict[str, np.ndarray], task: Task) -> dict[str, np.ndarray]:
    """Add ``max_tau_ratio`` (max_i peak_tau_i / tau_max_i), ``within_limits``, ``feasible``,
    ``fails`` (the failed constraints of :data:`CONSTRAINTS` and ``require:<metric>``, joined by
    ';'; '' if none) and ``violation`` (≥ 0, 0 exactly for a feasible design: the shares of grid
    points and motion samples outside the margin plus the relative excess over each limit and
    require bound) to the metric columns ``cols`` of assembled designs."""
    n = len(cols["workspace_fraction"])
    peak = np.column_stack([cols[f"peak_tau{k}"] for k in (1, 2, 3)])
    speed = np.column_stack([cols[f"peak_qd{k}"] for k in (1, 2, 3)])
    tau_r = peak / np.asarray(task.tau_max)
    qd_r = speed / np.asarray(task.qd_max)
    with np.errstate(invalid="ignore"):
        cols["max_tau_ratio"] = tau_r.max(axis=1)
        # a peak that could not be computed (no sample of the motion reachable) is motion_reach's
        # failure, not the limit's
        tau_ok = ~(tau_r > 1.0).any(axis=1)
        qd_ok = ~(qd_r > 1.0).any(axis=1)
    cols["within_limits"] = tau_ok & qd_ok
    checks: list[tuple[str, np.ndarray]] = [
        ("workspace_reach", cols["workspace_reachable"]),
        ("workspace_margin", ~cols["workspace_reachable"] | cols["contains_workspace"]),
        ("motion_reach", cols["motions_reachable"]),
        ("motion_margin", ~cols["motions_reachable"] | cols["motions_ok"]),
        ("tau_max", tau_ok),
        ("qd_max", qd_ok),
    ]
    over = lambda r: np.nansum(np.clip(r - 1.0, 0.0, None), axis=1)  # noqa: E731
    violation = (1.0 - cols["workspace_fraction"]) + (1.0 - cols["motion_fraction"]) + over(tau_r) + over(qd_r)
    if "cycle_time" in cols:
        planned = np.isfinite(cols["cycle_time"])
        checks.append(("cycle_time", planned))
        violation = violation + ~planned
    for name, (lo, hi) in task.require.items():
        if name not in cols:
            raise ValueError(f"require: {name!r} is not a metric (metrics: {', '.join(sorted(cols))})")
        v = cols[name].astype(float)
        with np.errstate(invalid="ignore"):
            inside = (v >= lo) & (v <= hi)
        checks.append((f"require:{name}", inside))
        scale = max(abs(lo) if math.isfinite(lo) else 0.0, abs(hi) if math.isfinite(hi) else 0.0, 1e-12)
        short = np.where(np.isnan(v), 1.0, (np.clip(lo - v, 0.0, None) + np.clip(v - hi, 0.0, None)) / scale)
        violation = violation + np.where(inside, 0.0, np.maximum(short, 1e-12))
    fails = np.full(n, "", dtype=object)
    feasible = np.ones(n, dtype=bool)
    for name, good in checks:
        bad = ~good.astype(bool)
        feasible &= ~bad
        fails[bad] = [f"{f};{name}" if f else name for f in fails[bad]]
    cols["feasible"] = feasible
    cols["fails"] = fails
    # a design with every share at 1 and every limit met has violation 0 exactly
    cols["violation"] = np.where(feasible, 0.0, np.maximum(violation, 1e-12))
    return cols


def evaluate_params(params: Sequence[Params], task: Task) -> dict[str, np.ndarray]:
    """Every metric of :func:`metric_functions` and :func:`derive` for designs that assemble
    (a chunk, as a Dask worker or a local thread receives it)."""
    mechs = [Mechanism(p) for p in params]
    cols: dict[str, np.ndarray] = {}
    for fn in metric_functions(task):
        cols.update(fn(mechs, task))
    return derive(cols, task)


def assemble(task: Task, values: np.ndarray) -> tuple[list[Params | None], np.ndarray]:
    """The ``Params`` of each row of ``values`` (n, len(task.names)), ``None`` where it cannot
    assemble, and (|L − l| − a1 − a2)/a2 of each row (how far from assembling; < 0 for those that
    do)."""
    out: list[Params | None] = []
    gap = np.empty(len(values))
    for i, row in enumerate(values):
        lengths = {k: getattr(task.base, k) for k in VARIABLES} | dict(zip(task.names, row.tolist()))
        gap[i] = (abs(lengths["L"] - lengths["l"]) - lengths["a1"] - lengths["a2"]) / lengths["a2"]
        try:
            out.append(task.design(row))
        except ParameterError:
            out.append(None)
    return out, gap


def merge(values: np.ndarray, names: Sequence[str], assembled: Sequence[bool] | np.ndarray, gap: np.ndarray,
          parts: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Full columns for all designs: the variables ``values``, ``assembles``, and the columns
    ``parts`` of the assembled ones (in order), with NaN / False and the violation of a design
    that does not assemble for the others."""
    n = len(values)
    ok = np.asarray(assembled, dtype=bool)
    cols: dict[str, np.ndarray] = {k: values[:, j].astype(float) for j, k in enumerate(names)}
    cols["assembles"] = ok
    for k, v in parts.items():
        v = np.asarray(v)
        if v.dtype == bool:
            full = np.zeros(n, dtype=bool)
        elif v.dtype == object:
            full = np.full(n, "assembles", dtype=object)
        else:
            full = np.full(n, np.nan)
        full[ok] = v
        cols[k] = full
    if "violation" in cols:
        cols["violation"][~ok] = UNASSEMBLED_VIOLATION + np.clip(np.nan_to_num(gap[~ok]), 0.0, None)
    return cols


def _designs(designs: Any, task: Task) -> tuple[np.ndarray, list[Params | None], np.ndarray]:
    """(values, Params or None, assembly gap) of an (n, k) design array or a sequence of designs."""
    if isinstance(designs, np.ndarray) and designs.dtype != object:
        values = np.asarray(designs, dtype=float)
        if values.ndim != 2 or values.shape[1] != len(task.names):
            raise ValueError(f"a design array must be (n, {len(task.names)}) ({', '.join(task.names)}), "
                             f"got {values.shape}")
        params, gap = assemble(task, values)
        return values, params, gap
    rows, params = [], []
    for d in designs:
        fields = d.as_dict() if isinstance(d, Params) else dict(Params.paper().as_dict() | dict(d))
        rows.append([float(fields[k]) for k in task.names])
        try:
            params.append(Params.coerce(d).replace(M=task.payload))
        except ParameterError:
            params.append(None)
    values = np.array(rows, dtype=float).reshape(len(rows), len(task.names))
    return values, params, np.full(len(rows), np.nan)


def evaluate_many(designs: Any, task: Task) -> dict[str, np.ndarray]:
    """Evaluate many designs in one call: ``designs`` is an (n, k) array of the task's variables
    (columns in the order of ``task.names``; rows that cannot assemble get ``assembles`` False)
    or a sequence of ``Params`` (or mappings of their fields), evaluated as given with the task's
    payload. Returns the columns (each (n,)): the variables, ``assembles``, the metrics and the
    constraints of :func:`derive`. One thread; ``run`` spreads chunks over cores or a cluster."""
    values, params, gap = _designs(designs, task)
    ok = [p is not None for p in params]
    parts = evaluate_params([p for p in params if p is not None], task)
    return merge(values, task.names, ok, gap, parts)


def evaluate(params: Params | Mapping[str, Any], task: Task) -> dict[str, Any]:
    """Evaluate one design (a ``Params`` or a mapping of its fields, evaluated as given with the
    task's payload): a dict of plain values with at least ``assembles``, ``contains_workspace``,
    ``gci``, ``peak_tau1..3``, ``rms_tau1..3`` and, when the planner runs, ``cycle_time`` (see
    :func:`workspace_metrics`, :func:`motion_metrics`, :func:`derive`)."""
    cols = evaluate_many([params], task)
    return {k: (v[0].item() if isinstance(v[0], np.generic) else v[0]) for k, v in cols.items()}
