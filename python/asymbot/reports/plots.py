"""Figures of the paper (Fig. 3–15) and a few of our own, with matplotlib.

Every function builds and returns a :class:`matplotlib.figure.Figure` without touching
``pyplot``'s global state, so it renders with the Agg backend whatever backend a notebook has
selected (``fig.savefig(path)``; in a notebook the returned figure displays itself).
Simulations are :class:`asymbot.paper.Simulation` records; Pinocchio torques, when given, are
an :class:`asymbot.validate.PinocchioTorques` record.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ..analysis.validate import PinocchioTorques
from ..motion.paper import Simulation, relative_difference
from ..robot.params import Params
from ..robot.types import TAU_LABELS, Model

#: Symbol and unit of each actuator effort.
MODEL_NAMES = {"lumped": "lumped masses", "distributed": "distributed masses"}


def new_figure(nrows: int = 1, ncols: int = 1, size: tuple[float, float] = (7.0, 4.0), **kw):
    fig = Figure(figsize=size, layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False, **kw)
    return fig, axes


def _sim_label(sim: Simulation) -> str:
    return f"simulation {sim.number}"


def end_effector_position(sim: Simulation) -> Figure:
    """Fig. 5: x1, x2, x3 against time, and |ẋ|, |ẍ| with their peaks."""
    fig, ax = new_figure(2, 1, (7.5, 6.0), sharex=True)
    for i, style in enumerate(("-", "--", "-.")):
        ax[0, 0].plot(sim.t, sim.x[:, i], style, label=f"x{i + 1}")
    ax[0, 0].set_ylabel("position [m]")
    ax[0, 0].legend(loc="best", ncols=3)
    ax[0, 0].grid(alpha=0.3)
    a = ax[1, 0]
    a.plot(sim.t, sim.speed, color="C0", label="|ẋ|")
    a.set_ylabel("speed |ẋ| [m/s]", color="C0")
    b = a.twinx()
    b.plot(sim.t, sim.accel, color="C3", lw=0.8, label="|ẍ|")
    b.set_ylabel("acceleration |ẍ| [m/s²]", color="C3")
    i, j = int(np.argmax(sim.speed)), int(np.argmax(sim.accel))
    a.plot(sim.t[i], sim.speed[i], "o", color="C0")
    b.plot(sim.t[j], sim.accel[j], "s", color="C3")
    a.set_title(f"peak |ẋ| = {sim.speed[i]:.3f} m/s, peak |ẍ| = {sim.accel[j]:.2f} m/s²", fontsize=9)
    a.set_xlabel("time t [s]")
    a.grid(alpha=0.3)
    fig.suptitle(f"End-effector position, {_sim_label(sim)} (paper Fig. 5)")
    return fig


def torque(sim: Simulation, actuator: int, model: Model, pinocchio: PinocchioTorques | None = None,
           paper_fig: int | None = None, max_markers: int = 120) -> Figure:
    """τ_actuator (1-based) of ``model`` against time; with Pinocchio's torques (markers, at
    most ``max_markers`` drawn) and, below, the closed form minus Pinocchio at every Pinocchio
    sample, if given."""
    name, unit = TAU_LABELS[actuator - 1]
    k = actuator - 1
    pin = pinocchio if pinocchio is not None and model in pinocchio.tau else None
    if pin is not None:
        fig, ax = new_figure(2, 1, (7.0, 5.0), sharex=True, height_ratios=(2.4, 1.0))
    else:
        fig, ax = new_figure(size=(7.0, 3.8))
    a = ax[0, 0]
    a.plot(sim.t, sim.tau(model)[:, k], label="closed form (this work)")
    if pin is not None:
        step = max(1, len(pin.t) // max_markers)
        a.plot(pin.t[::step], pin.tau[model][::step, k], "o", ms=3.5, mfc="none", color="C1",
               label=f"multibody model ({pin.version})")
        idx = np.searchsorted(sim.t, pin.t - 1e-12)
        b = ax[1, 0]
        b.plot(pin.t, sim.tau(model)[idx, k] - pin.tau[model][:, k], ".", ms=2.0, color="C1")
        b.set_ylabel(f"closed form −\nmultibody [{unit}]")
        b.set_xlabel("time t [s]")
        b.grid(alpha=0.3)
        b.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
    else:
        a.set_xlabel("time t [s]")
    a.set_ylabel(f"{name} [{unit}]")
    a.grid(alpha=0.3)
    a.legend(loc="best", fontsize=8)
    kind = "force" if actuator == 1 else "torque"
    ref = f" (paper Fig. {paper_fig})" if paper_fig else ""
    title = f"{MODEL_NAMES[model].capitalize()}: {kind} {name}, {_sim_label(sim)}{ref}"
    if pin is not None:
        fig.suptitle(title)
    else:
        a.set_title(title)
    return fig


def lumped_vs_distributed(sim: Simulation, actuator: int, paper_fig: int | None = None,
                          t_from: float = 0.1) -> Figure:
    """τ_actuator of both models superposed, and their difference relative to the largest
    distributed |τ| on [t_from, end]."""
    name, unit = TAU_LABELS[actuator - 1]
    k = actuator - 1
    fig, ax = new_figure(2, 1, (7.0, 5.2), sharex=True, height_ratios=(2.2, 1.0))
    a = ax[0, 0]
    a.plot(sim.t, sim.tau_distributed[:, k], label="distributed masses")
    a.plot(sim.t, sim.tau_lumped[:, k], "--", label="lumped masses")
    a.set_ylabel(f"{name} [{unit}]")
    a.grid(alpha=0.3)
    a.legend(loc="best", fontsize=8)
    b = ax[1, 0]
    sel = sim.t >= t_from - 1e-12
    scale = np.max(np.abs(sim.tau_distributed[sel, k]))
    rel = (sim.tau_lumped[:, k] - sim.tau_distributed[:, k]) / scale
    b.plot(sim.t, 100.0 * rel, color="C2")
    r = relative_difference(sim.tau_lumped, sim.tau_distributed, sim.t, t_from)[k]
    b.axhline(0.0, color="0.5", lw=0.6)
    b.set_ylabel("(lumped − distr.)\n/ max|distr.| [%]")
    b.set_xlabel("time t [s]")
    b.grid(alpha=0.3)
    b.set_title(f"largest on [{t_from:g} s, end]: {100 * r:.2f} %", fontsize=9)
    ref = f" (paper Fig. {paper_fig})" if paper_fig else ""
    fig.suptitle(f"Lumped vs distributed masses: {name}, {_sim_label(sim)}{ref}")
    return fig


def relative_differences(sims: Sequence[Simulation], t_from: float = 0.1) -> Figure:
    """|τ_lumped − τ_distributed| / max|τ_distributed| (on [t_from, end]) against time, per
    actuator, for each simulation."""
    fig, ax = new_figure(len(sims), 1, (7.5, 2.8 * len(sims) + 0.6))
    for a, sim in zip(ax[:, 0], sims):
        sel = sim.t >= t_from - 1e-12
        scale = np.max(np.abs(sim.tau_distributed[sel]), axis=0)
        rel = np.abs(sim.tau_lumped - sim.tau_distributed) / scale
        r = relative_difference(sim.tau_lumped, sim.tau_distributed, sim.t, t_from)
        for k, (name, _) in enumerate(TAU_LABELS):
            a.plot(sim.t, 100.0 * rel[:, k], lw=0.9, label=f"{name} (max {100 * r[k]:.2f} %)")
        a.axhline(5.0, color="k", ls=":", lw=0.8, label="paper's bound, 5 %")
        a.axvspan(sim.t[0], t_from, color="0.9")
        a.set_ylabel("relative difference [%]")
        a.set_xlabel("time t [s]")
        a.set_title(_sim_label(sim), fontsize=10)
        a.grid(alpha=0.3)
        a.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    fig.suptitle("Lumped vs distributed masses: |Δτ| / max|τ distributed|")
    return fig


def workspace(ws, sims: Sequence[Simulation] = (), x1_slices: Sequence[float] = (0.0, 0.1, 0.2),
              x3_slice: float = 0.3) -> Figure:
    """Fig. 4: the workspace (an :class:`asymbot.workspace.Workspace`) in slices x1 = const
    (x2–x3 planes), x2 = 0 (x1–x3) and x3 = ``x3_slice`` (x1–x2), and a 3-D view of its boundary
    cells; the simulated end-effector paths are drawn projected onto each plane."""
    fig = Figure(figsize=(13.0, 8.6), layout="constrained")
    ncol = max(3, len(x1_slices))
    gs = fig.add_gridspec(2, ncol)
    kw: dict[str, Any] = dict(cmap="Blues", vmin=0, vmax=1.6, aspect="equal", interpolation="nearest",
                              origin="lower")
    top = ws.x3[ws.inside.any(axis=(0, 1))].max() if ws.inside.any() else ws.x3[-1]
    z0, z1 = -0.03, float(top) + 0.03

    def paths(a, i, j):
        for k, sim in enumerate(sims):
            a.plot(sim.x[:, i], sim.x[:, j], lw=0.8, color=f"C{k + 1}", label=f"{_sim_label(sim)} (projected)")

    for c, x1 in enumerate(x1_slices):
        a = fig.add_subplot(gs[0, c])
        i = int(np.argmin(np.abs(ws.x1 - x1)))
        a.imshow(ws.inside[i].T, extent=(ws.x2[0], ws.x2[-1], ws.x3[0], ws.x3[-1]), **kw)
        a.set_ylim(z1, z0)
        a.set_title(f"slice x1 = {ws.x1[i]:.3f} m", fontsize=10)
        a.set_xlabel("x2 [m]")
        a.set_ylabel("x3 [m] (down)")
        paths(a, 1, 2)
        if sims and c == 0:
            a.legend(fontsize=7, loc="lower left")
    a = fig.add_subplot(gs[1, 0])
    j = int(np.argmin(np.abs(ws.x2)))
    a.imshow(ws.inside[:, j, :].T, extent=(ws.x1[0], ws.x1[-1], ws.x3[0], ws.x3[-1]), **kw)
    a.set_ylim(z1, z0)
    a.set_title(f"slice x2 = {ws.x2[j]:.3f} m", fontsize=10)
    a.set_xlabel("x1 [m]")
    a.set_ylabel("x3 [m] (down)")
    paths(a, 0, 2)
    a = fig.add_subplot(gs[1, 1])
    k3 = int(np.argmin(np.abs(ws.x3 - x3_slice)))
    a.imshow(ws.inside[:, :, k3].T, extent=(ws.x1[0], ws.x1[-1], ws.x2[0], ws.x2[-1]), **kw)
    a.set_title(f"slice x3 = {ws.x3[k3]:.3f} m", fontsize=10)
    a.set_xlabel("x1 [m]")
    a.set_ylabel("x2 [m]")
    paths(a, 0, 1)
    ax3 = fig.add_subplot(gs[1, 2:], projection="3d")
    # boundary cells (inside, with a face neighbour outside), thinned
    m = np.pad(ws.inside, 1)
    interior = m.copy()
    for axis in range(3):
        for shift in (1, -1):
            interior &= np.roll(m, shift, axis=axis)
    edge = np.argwhere((m & ~interior)[1:-1, 1:-1, 1:-1])
    edge = edge[:: max(1, len(edge) // 6000)]
    X1, X2, X3 = ws.x1[edge[:, 0]], ws.x2[edge[:, 1]], ws.x3[edge[:, 2]]
    ax3.scatter(X1, X2, X3, c=X3, s=1.0, cmap="viridis", alpha=0.5, depthshade=False, rasterized=True)
    ax3.set_xlabel("x1 [m]")
    ax3.set_ylabel("x2 [m]")
    ax3.set_zlabel("x3 [m] (down)")
    ax3.invert_zaxis()
    ax3.set_title("boundary cells (3-D)", fontsize=10)
    fig.suptitle(f"Workspace (working mode, platform below the base): volume ≈ {ws.volume:.4f} m³ "
                 f"({'×'.join(map(str, ws.inside.shape))} grid; q-integral {ws.volume_q:.4f} m³)")
    return fig


def singularity_maps(p: Params | None = None, x1_slices: Sequence[float] = (0.0, 0.1, 0.2),
                     n: int = 241, sims: Sequence[Simulation] = ()) -> Figure:
    """Fig. 3: det Jx and det Jq over slices x1 = const, in the working-mode inverse kinematics;
    the workspace boundary det Jq = 0 is the edge of the coloured region (solid black), the set
    det Jx = 0 the dashed red line; the shaded outline is the workspace (below the base)."""
    from ..analysis.workspace import singularity_slice

    p = Params.paper() if p is None else p
    k = len(x1_slices)
    fig, ax = new_figure(2, k, (4.2 * k, 8.6))
    maps = [singularity_slice(p, x1, n) for x1 in x1_slices]
    vjx = max(float(np.nanmax(np.abs(s.det_jx))) for s in maps)
    vjq = max(float(np.nanmax(np.abs(s.det_jq))) for s in maps)
    for j, s in enumerate(maps):
        for row, (field, label, cmap, vmin, vmax) in enumerate(
            (
                (s.det_jx, "det Jx [m²]", "RdBu", -vjx, vjx),
                (s.det_jq, "det Jq [m⁴]", "viridis", 0.0, vjq),
            )
        ):
            a = ax[row, j]
            mesh = a.pcolormesh(s.x2, s.x3, field, cmap=cmap, vmin=vmin, vmax=vmax, shading="auto",
                                 rasterized=True)
            fig.colorbar(mesh, ax=a, label=label, shrink=0.8)
            a.contour(s.x2, s.x3, s.reachable.astype(float), [0.5], colors="k", linewidths=1.2)
            with np.errstate(invalid="ignore"):
                a.contour(s.x2, s.x3, np.where(s.reachable, s.det_jx, np.nan), [0.0], colors="r",
                          linewidths=1.4, linestyles="--")
            a.contour(s.x2, s.x3, s.inside.astype(float), [0.5], colors="w", linewidths=0.8)
            for kk, sim in enumerate(sims):
                sel = np.abs(sim.x[:, 0] - s.x1) < 0.01
                a.plot(sim.x[sel, 1], sim.x[sel, 2], ".", ms=1.0, color=f"C{kk + 1}")
            a.set_aspect("equal")
            a.invert_yaxis()
            a.set_xlabel("x2 [m]")
            a.set_ylabel("x3 [m] (down)")
            a.set_title(f"{label.split(' [')[0]}, x1 = {s.x1:g} m", fontsize=10)
    fig.suptitle("Singularity maps (paper Fig. 3): black = det Jq = 0 (workspace boundary), "
                 "red dashed = det Jx = 0, white = workspace below the base", fontsize=10)
    return fig


def save(fig: Figure, path: str, dpi: int = 110) -> None:
    """Write ``fig`` (format from the file name) and free it."""
    fig.savefig(path, dpi=dpi)
    fig.clear()
