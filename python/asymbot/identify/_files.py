"""Files of identification: the measured log (CSV in; the excitation trajectory goes out by
:func:`asymbot.trajectory_csv.write`), the report (markdown and figures) and the identified
parameters (TOML)."""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np

from ..motion import trajectory_csv
from ..robot.errors import AsymbotError
from ..robot.params import Params
from ._estimate import Identification

__all__ = ["read_log", "write_params", "write_report"]


def read_log(path: str) -> trajectory_csv.Samples:
    """Read a measured log: the columns t, q1..q3, tau1..tau3 and optionally qd1..qd3 and
    qdd1..qdd3 (both or neither), in any order, SI units (a unit in brackets allowed and
    checked: ``tau2 [N m]``), by :func:`asymbot.trajectory_csv.parse`, whose errors name the
    file, the line and the column (a missing or unknown column, a cell that is not a number,
    the rows that are not finite, a time that does not increase)."""
    try:
        log = trajectory_csv.parse(path)
    except OSError as exc:
        raise AsymbotError(f"cannot read {path}: {exc.strerror or exc}") from exc
    missing = [f"{k}1..{k}3" for k in ("q", "tau") if k not in log.arrays]
    if missing:
        raise AsymbotError(f"{path}: missing column(s) {', '.join(missing)}: a log has t, q1..q3 (the encoders), "
                           "tau1..tau3 and optionally qd1..qd3 and qdd1..qdd3")
    if ("qd" in log.arrays) != ("qdd" in log.arrays):
        raise AsymbotError(f"{path}: give both qd1..qd3 and qdd1..qdd3, or neither (then they are derived from q)")
    return log


def write_params(path: str, params: Params, comments: Sequence[str] = ()) -> None:
    """``params`` as the commented TOML file of :meth:`Params.to_toml` (``--params`` reads it
    back), after ``comments`` (one line each)."""
    with open(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write("".join(f"# {c}\n" for c in comments) + params.to_toml())


def plot_fit(ident: Identification, torque_path: str, residual_path: str) -> None:
    """Two figures: the measured (filtered) torques with the identified model's, and the
    residuals with ±σ of each joint."""
    import matplotlib.pyplot as plt

    units = ("N", "N·m", "N·m")
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True, layout="constrained")
    for j, ax in enumerate(axes):
        ax.plot(ident.t, ident.tau[:, j], lw=1.6, label="measured (filtered)")
        ax.plot(ident.t, ident.tau_fit[:, j], "--", lw=1.0, label="identified model")
        ax.set_ylabel(f"τ{j + 1} [{units[j]}]")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title(f"{ident.model} model, {len(ident.beta)} base parameters")
    axes[-1].set_xlabel("t [s]")
    fig.savefig(torque_path, dpi=120)
    plt.close(fig)
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True, layout="constrained")
    res = ident.tau - ident.tau_fit
    for j, ax in enumerate(axes):
        ax.plot(ident.t, res[:, j], lw=0.8)
        for s in (-ident.sigma[j], ident.sigma[j]):
            ax.axhline(s, color="k", lw=0.6, ls=":")
        ax.set_ylabel(f"τ{j + 1} residual [{units[j]}]")
    rms = ", ".join(f"{r:.3g}" for r in ident.rms)
    axes[0].set_title(f"residuals (dotted: ±σ of each joint), RMS {rms}")
    axes[-1].set_xlabel("t [s]")
    fig.savefig(residual_path, dpi=120)
    plt.close(fig)


def write_report(out: str, ident: Identification, log: str, prior: str, params_written: bool) -> str:
    """report.md, torque.png and residuals.png in ``out``; returns the report's path."""
    os.makedirs(out, exist_ok=True)
    plot_fit(ident, os.path.join(out, "torque.png"), os.path.join(out, "residuals.png"))
    tau_rms = np.sqrt(np.mean(ident.tau**2, axis=0))
    derivatives = (f"derived from q (zero-phase Butterworth at {ident.cutoff:.3g} Hz, then local polynomials of "
                   "degree 6)" if ident.derived else "given in the log")
    lines = [
        f"# Identification from {log}",
        "",
        f"- model: {ident.model}, {len(ident.beta)} base parameters, {ident.method.upper()}"
        + (" with physical bounds" if ident.bounds else ""),
        f"- samples: {ident.samples}; equations after the parallel filter and decimation by {ident.decimate}: "
        f"{ident.equations}",
        f"- joint rates and accelerations: {derivatives}",
        f"- condition number of the weighted base regressor: {ident.condition_number:.4g} (SI units), "
        f"{ident.scaled_condition_number:.4g} (unit-norm columns)",
        "- residual RMS: " + ", ".join(f"τ{j + 1} {r:.4g} ({100 * r / max(t, 1e-300):.3g} % of its RMS)"
                                       for j, (r, t) in enumerate(zip(ident.rms, tau_rms))),
        "",
        ident.table(),
        "",
        *(f"- note: {n}" for n in ident.notes()),
        *([""] if ident.active else []),
        "Standard deviations from the weighted residuals, σ = √diag(σ̂²(W_FᵀW_F)⁻¹) over the parameters F "
        "not held at a bound; a relative σ above 10 % means the log does not excite that combination well. "
        "The figures show every filtered, decimated sample, those near a joint's standstill (left out of the "
        "fit) included.",
        "",
    ]
    needed = ident.needs_prior()
    if params_written:
        lines.append(f"`identified.toml`: the geometry, g and v_eps of the parameter file, the standard parameters "
                     f"the base parameters give, and {', '.join(needed)} from the prior ({prior}).")
    lines += ["", "![torques](torque.png)", "", "![residuals](residuals.png)", ""]
    path = os.path.join(out, "report.md")
    with open(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write("\n".join(lines))
    return path
