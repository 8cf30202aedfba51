"""Figures of a design exploration: the workspaces of designs against a task
(:func:`design_workspaces`) and a sweep's table in the plane of two metrics
(:func:`design_pareto`). Each returns a :class:`matplotlib.figure.Figure` built without
``pyplot`` (save it with :func:`asymbot.plots.save`)."""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ..reports.plots import new_figure
from ..robot.params import Params
from . import metrics


def design_workspaces(task, designs: dict[str, Params], n: int = 181) -> Figure:
    """The workspaces of ``designs`` (label -> Params) against a design task
    (:class:`asymbot.design.Task`), in the planes x1 = const (x2–x3) and x2 = const (x1–x3)
    through the centre of the required workspace: solid, the workspace (working mode, platform
    below the base); dashed, where every singularity margin is at least the task's; grey, the
    required workspace's section; black, the task's motions projected."""
    from ..robot.mechanism import Mechanism

    X, _ = task.grid
    c = 0.5 * (X.min(axis=0) + X.max(axis=0))
    reach = max(p.a1 + p.a2 for p in designs.values())
    a2 = max(p.a2 for p in designs.values())
    a5 = max(p.a5 for p in designs.values())
    planes = (("x2", "x1", 1, 0, np.linspace(-a5, a5, n)), ("x1", "x2", 0, 1, np.linspace(-a2, a2, n)))
    z = np.linspace(0.0, reach, n)
    fig, ax = new_figure(1, 2, (12.0, 5.2))
    xs = task.samples[0]
    for a, (hname, fixed_name, h, fixed, hv) in zip(ax[0], planes):
        H, Z = np.meshgrid(hv, z, indexing="xy")
        P = np.zeros(H.shape + (3,))
        P[..., h], P[..., 2], P[..., fixed] = H, Z, c[fixed]
        flat = P.reshape(-1, 3)
        for k, (label, p) in enumerate(designs.items()):
            mech = Mechanism(p)
            q, ok, _ = mech.inverse_kinematics(flat, errors="mask")
            m, _, _ = mech.margins(q, flat, errors="mask")
            color = f"C{k}"
            with np.errstate(invalid="ignore"):
                inside = ok & (m[:, 3] > 0.0)  # the RSS limbs reach in the working mode, |x2| < a5
            a.contour(H, Z, inside.reshape(H.shape).astype(float), [0.5], colors=color, linewidths=1.6)
            a.contour(H, Z, metrics.inside_margins(m, ok, task).reshape(H.shape).astype(float), [0.5], colors=color,
                      linewidths=1.0, linestyles="--")
            a.plot([], [], color=color, label=label)
        sel = np.abs(X[:, fixed] - c[fixed]) <= 0.5 * (X[:, fixed].max() - X[:, fixed].min()) + 1e-12
        a.fill_between([X[sel, h].min(), X[sel, h].max()], X[sel, 2].min(), X[sel, 2].max(), color="0.6",
                       alpha=0.45, label="required workspace", lw=0)
        if len(xs):
            a.plot(xs[:, h], xs[:, 2], color="k", lw=1.0, label="motions (projected)")
        a.set_aspect("equal")
        a.invert_yaxis()
        a.set_xlabel(f"{hname} [m]")
        a.set_ylabel("x3 [m] (down)")
        a.set_title(f"{fixed_name} = {c[fixed]:.4g} m", fontsize=10)
    ax[0, 0].legend(fontsize=8, loc="lower left")
    fig.suptitle("Workspaces (solid) and where every singularity margin holds (dashed)", fontsize=10)
    return fig


def design_pareto(table, front, x: str, y: str, reference: dict[str, Any] | None = None) -> Figure:
    """A design sweep's table in the plane of the metrics ``x`` and ``y``: infeasible designs
    grey, feasible blue, the Pareto front ``front`` (rows of the table) red; ``reference`` (a dict
    of the same metrics, e.g. Table 1's) a black star. The axes are labelled with the columns'
    labels and units (:data:`asymbot.design.metrics.COLUMNS`)."""
    fig, ax = new_figure(1, 1, (6.5, 4.8))
    a = ax[0, 0]
    feas = table["feasible"].to_numpy(dtype=bool)
    if feas.any():  # frame the feasible designs (the infeasible ones reach far: near a singularity)
        for col, setlim in ((x, a.set_xlim), (y, a.set_ylim)):
            v = table[col][feas].to_numpy(dtype=float)
            lo, hi = float(np.nanmin(v)), float(np.nanmax(v))
            pad = 0.08 * (hi - lo) or 0.05 * abs(hi) or 1.0
            setlim(lo - pad, hi + pad)
    a.scatter(table[x][~feas], table[y][~feas], s=4, color="0.75", label=f"infeasible ({int((~feas).sum())})",
              rasterized=True)
    a.scatter(table[x][feas], table[y][feas], s=6, color="C0", label=f"feasible ({int(feas.sum())})", rasterized=True)
    a.plot(front[x], front[y], "o-", color="C3", ms=4, lw=1.2, label=f"Pareto front ({len(front)})")
    if reference is not None:
        a.plot([reference[x]], [reference[y]], "k*", ms=12, label="reference (Table 1)")
    a.set_xlabel(metrics.label(x))
    a.set_ylabel(metrics.label(y))
    a.legend(fontsize=8)
    a.grid(alpha=0.3)
    return fig
