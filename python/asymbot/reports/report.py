"""``report.md`` of a reproduction (:func:`render_report`, from the content of ``summary.json``)
and the figures it lists (:data:`FIGURES`, :data:`ANIMATION`)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

from ..motion import paper
from ..robot.params import Params
from ..robot.types import MODELS
from .summary import PINOCCHIO_EVERY, T_FROM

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
#: The figure that needs the workspace grid (:func:`asymbot.reports.summary.summarize` with ``workspace=True``).
WORKSPACE_FIGURE = "fig04_workspace"
#: The animation :func:`asymbot.reports.reproduce.write` adds with the figures: (simulation, file name, caption).
ANIMATION = (2, "anim_sim2.gif", "Simulation 2 in motion (distributed masses): bars, joints, platform, "
             "end-effector trace and the actuator efforts")


def figure_names(sims: Iterable[int] = (1, 2), fmt: str = "png", workspace: bool = True) -> list[str]:
    """File names :func:`asymbot.reports.reproduce.write` draws for ``sims`` (fig16 needs any simulation, fig04 the
    workspace)."""
    sims = set(sims)
    return [
        f"{stem}.{fmt}" for stem, need, _ in FIGURES
        if (need is None or need in sims or (need == 0 and sims)) and (workspace or stem != WORKSPACE_FIGURE)
    ]


def animation_names(sims: Iterable[int] = (1, 2)) -> list[str]:
    """The animation :func:`asymbot.reports.reproduce.write` draws with the figures for ``sims`` (simulation 2's)."""
    return [ANIMATION[1]] if ANIMATION[0] in set(sims) else []


def _num(v: Any, fmt: str = ".3g") -> str:
    return "n/a" if v is None else format(v, fmt)


def _pct(v: Any) -> str:
    return "n/a" if v is None else f"{100 * v:.2f} %"


def _us(v: Any) -> str:
    if v is None:
        return "n/a"
    return f"{v * 1e6:.3g} µs" if v >= 1e-7 else f"{v * 1e9:.3g} ns"


def render_report(summary: dict[str, Any], sims: Sequence[int], figures: Sequence[str], fmt: str) -> str:
    """``report.md`` from the content of ``summary.json`` (:meth:`asymbot.reports.summary.Summary.as_dict`)."""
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
