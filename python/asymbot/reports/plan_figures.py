"""Figures of a time-optimal plan (:mod:`asymbot.plan`): ṡ(s) against the maximum-velocity
curve, the efforts against their limits, the path in 3-D, and a map of the cycle time over
the workspace. Each function returns a :class:`matplotlib.figure.Figure` built without
``pyplot`` (save it with :func:`asymbot.plots.save`)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ..planning.plan import ACTIVE, CycleMap, Plan, PlanSamples
from ..robot.types import TAU_LABELS
from .plots import new_figure

#: Colours of the active constraints (effort, rate, acceleration of actuators 1-3).
_ACTIVE_COLOURS = ("C0", "C1", "C2", "C4", "C5", "C6", "C7", "C8", "C9")


def speed(plan: Plan, samples: PlanSamples | None = None) -> Figure:
    """ṡ(s) of the plan with the maximum-velocity curve, coloured by the constraint at its
    limit on each interval; a smooth plan adds its ṡ(s) (from ``samples`` or a 0.1 ms
    sampling)."""
    fig, ax = new_figure(1, 1, (8.0, 4.2))
    a = ax[0, 0]
    finite = np.where(np.isfinite(plan.sd_max), plan.sd_max, np.nan)
    top = np.nanmax(plan.sd) * 3.0
    for k in np.unique(plan.stroke):
        sel = np.flatnonzero(plan.stroke == k)
        a.plot(plan.s[sel], np.minimum(finite[sel], top), color="0.55", lw=1.0,
               label="maximum-velocity curve" if k == 0 else None)
        for i in sel[:-1]:
            c = int(plan.active[i])
            a.plot(plan.s[i:i + 2], plan.sd[i:i + 2], color=_ACTIVE_COLOURS[c], lw=2.0)
    for c in np.unique(plan.active[plan.active < len(ACTIVE)]):
        a.plot([], [], color=_ACTIVE_COLOURS[int(c)], lw=2.0, label=f"ṡ, {ACTIVE[int(c)]} at its limit")
    if plan.window > 0.0:
        t = np.linspace(0.0, plan.duration, 4000) if samples is None else samples.t
        k, s, sd, _ = plan.timing(t)
        a.plot(s, sd, "k--", lw=1.0, label=f"smooth plan (window {1e3 * plan.window:.1f} ms)")
    for s0 in plan.path.starts[1:]:
        a.axvline(s0, color="0.8", lw=0.8)
    a.set_ylim(0.0, top)
    a.set_xlabel("path parameter s [m]")
    a.set_ylabel("ṡ [m/s]")
    a.grid(alpha=0.3)
    a.legend(loc="upper right", fontsize=8)
    a.set_title(f"{plan.duration:.4f} s on {plan.grid} grid points ({plan.model} model)", fontsize=9)
    fig.suptitle("Path speed against the maximum-velocity curve")
    return fig


def torques(plan: Plan, samples: PlanSamples) -> Figure:
    """τ(t) of each actuator against ±tau_max."""
    fig, ax = new_figure(3, 1, (8.0, 6.5), sharex=True)
    for j, (sym, unit) in enumerate(TAU_LABELS):
        a = ax[j, 0]
        a.plot(samples.t, samples.tau[:, j], color=f"C{j}", lw=1.0)
        for sign in (1.0, -1.0):
            a.axhline(sign * plan.tau_max[j], color="k", ls="--", lw=0.8)
        peak = np.max(np.abs(samples.tau[:, j])) / plan.tau_max[j]
        a.set_ylabel(f"{sym} [{unit}]")
        a.set_title(f"peak |{sym}| = {100.0 * peak:.2f} % of {plan.tau_max[j]:g} {unit}", fontsize=9)
        a.grid(alpha=0.3)
    ax[-1, 0].set_xlabel("time t [s]")
    fig.suptitle("Actuator efforts against their limits (recomputed by the model)")
    return fig


def path3d(plan: Plan, samples: PlanSamples) -> Figure:
    """The path in 3-D (x3 down), coloured by speed |ẋ|, with its corner blends and start."""
    fig = Figure(figsize=(7.0, 5.5), layout="constrained")
    # drawn in the order given: mplot3d's depth sort would bury the blends under the points
    a = fig.add_subplot(projection="3d", computed_zorder=False)
    x = samples.x
    v = np.linalg.norm(np.gradient(x, samples.t, axis=0), axis=1)
    points = a.scatter(x[:, 0], x[:, 1], x[:, 2], c=v, s=5, cmap="viridis", depthshade=False, zorder=1)
    label: str | None = "corner blends"
    for st in plan.path.strokes:
        for b0, b1 in st.blends:
            xb, _, _ = st.evaluate(np.linspace(b0, b1, 30))
            a.plot(xb[:, 0], xb[:, 1], xb[:, 2], color="C3", lw=3.0, zorder=2, label=label)
            label = None
    a.scatter(*x[0], color="k", s=40, marker="o", label="start and end", depthshade=False, zorder=3)
    # each axis at least a quarter of the longest span, so that a flat cycle still reads in 3-D
    centre, spans = 0.5 * (x.max(axis=0) + x.min(axis=0)), np.ptp(x, axis=0)
    half = 0.5 * np.maximum(spans, 0.25 * spans.max()) * 1.1
    a.set_xlim(centre[0] - half[0], centre[0] + half[0])
    a.set_ylim(centre[1] - half[1], centre[1] + half[1])
    a.set_zlim(centre[2] + half[2], centre[2] - half[2])  # x3 points down
    a.set_box_aspect(half / half.max())
    a.view_init(elev=25.0, azim=-60.0)
    # few ticks, and the labels clear of them: an axis seen at a slant has little room
    for axis, name, h, pad in zip(("x", "y", "z"), ("x1 [m]", "x2 [m]", "x3 [m] (down)"), half, (18, 18, 12)):
        a.locator_params(axis=axis, nbins=4 if h > 0.5 * half.max() else 2)
        getattr(a, f"set_{axis}label")(name, labelpad=pad)
    fig.colorbar(points, ax=a, shrink=0.6, pad=0.1, label="|ẋ| [m/s]")
    a.legend(loc="upper left", fontsize=8)
    fig.suptitle(f"Path, {plan.duration:.4f} s")
    return fig


def cycle_map(m: CycleMap, marks: dict[str, tuple[float, float]] | None = None) -> Figure:
    """The cycle time over the map's positions (blank where the cycle does not fit), with
    the fastest position and ``marks`` (name -> (u, v)) marked."""
    fig, ax = new_figure(1, 1, (7.0, 5.5))
    a = ax[0, 0]
    du, dv = np.diff(m.u[:2])[0] if m.u.size > 1 else 1.0, np.diff(m.v[:2])[0] if m.v.size > 1 else 1.0
    extent = (m.u[0] - du / 2, m.u[-1] + du / 2, m.v[0] - dv / 2, m.v[-1] + dv / 2)
    image = a.imshow(np.ma.masked_invalid(m.times), origin="lower", extent=extent, aspect="equal", cmap="viridis_r")
    fig.colorbar(image, ax=a, label="cycle time [s]")
    if np.any(np.isfinite(m.times)):
        u, v, t = m.best()
        a.plot(u, v, "r*", ms=12, label=f"fastest: {t:.4f} s at ({u:.3f}, {v:.3f})")
    for name, (u, v) in (marks or {}).items():
        a.plot(u, v, "wo", mec="k", ms=7, label=name)
    a.set_xlabel(f"{m.axes[0]} of the cycle's centre [m]")
    a.set_ylabel(f"{m.axes[1]} of the cycle's centre [m]")
    a.legend(loc="upper right", fontsize=8)
    a.set_title(f"{int(np.isfinite(m.times).sum())} of {m.times.size} positions fit", fontsize=9)
    fig.suptitle("Time-optimal cycle time over the workspace")
    return fig
