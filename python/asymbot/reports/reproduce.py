"""Reproduce the paper's results: figures, ``report.md`` and ``summary.json``.

Computing and writing are separate, so that a design sweep can call the computing part alone
(:mod:`asymbot.reports.summary`; ``report.md`` is rendered by :mod:`asymbot.reports.report`):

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
import os
import time
from collections.abc import Sequence
from typing import Any

from ..robot.params import Params
from ..robot.types import MODELS
from .report import ANIMATION, WORKSPACE_FIGURE, animation_names, figure_names, render_report
from .summary import T_FROM, Progress, Summary, check_sims, progress_bar, summarize, summarize_steps

#: Slices of the singularity maps and workspace figure (x1 in m).
X1_SLICES = (0.0, 0.1, 0.2)
#: Figure formats :func:`write` knows.
FORMATS = ("png", "svg", "pdf")



def _check_format(fmt: str) -> None:
    if fmt not in FORMATS:
        raise ValueError(f"unknown figure format {fmt!r} (expected png, svg or pdf)")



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
    bar = progress_bar(progress, len(names))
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
    sims = check_sims(sims)
    os.makedirs(out_dir, exist_ok=True)
    n_figures = len(figure_names(sims, fmt)) + len(animation_names(sims)) if plots else 0
    bar = progress_bar(progress, summarize_steps(len(sims), pinocchio, True, True, True) + n_figures)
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
