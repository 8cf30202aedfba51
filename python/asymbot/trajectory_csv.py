"""Trajectories as CSV files: your own samples in, the actuator efforts out.

Input (:func:`read`, ``asymbot torques --trajectory F.csv``, ``asymbot control --trajectory
F.csv``): a header row, then one sample a row. The columns are ``t`` and either ``q1, q2,
q3`` (joint space; optionally ``qd1..qd3`` and ``qdd1..qdd3``) or ``x1, x2, x3`` (task space;
optionally ``xd1..xd3`` and ``xdd1..xdd3``), in any order. A name may carry its unit in
brackets, as the output's do (``t [s]``, ``q2 [rad]``, ``qdd1 [m/s^2]``); a unit given must
be the SI one. Blank lines and lines starting with ``#`` are skipped. The missing derivatives
come from :func:`asymbot.trajectories.derivatives`; task space is converted by inverse
kinematics and the Jacobians (:func:`asymbot.trajectories.from_samples`).

Every error names the file, its line and the column: a missing or unknown column, a cell
that is not a finite number, a time that does not increase, a row outside the workspace or
too near a singularity.

Output (:data:`HEADER`, :func:`write`): t, q1..q3, x1..x3, tau1..tau3, qd1..qd3,
qdd1..qdd3, units in the header, 15 significant digits.
"""

from __future__ import annotations

import csv
import re
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TypeVar

import numpy as np

from .errors import AsymbotError
from .trajectories import JointTrajectory, Tolerances, _timed, from_samples

__all__ = ["HEADER", "Samples", "parse", "read", "write"]

#: The output's columns, units in brackets (τ1 is the force of the prismatic actuator).
HEADER = (
    "t [s]",
    "q1 [m]",
    "q2 [rad]",
    "q3 [rad]",
    "x1 [m]",
    "x2 [m]",
    "x3 [m]",
    "tau1 [N]",
    "tau2 [N m]",
    "tau3 [N m]",
    "qd1 [m/s]",
    "qd2 [rad/s]",
    "qd3 [rad/s]",
    "qdd1 [m/s^2]",
    "qdd2 [rad/s^2]",
    "qdd3 [rad/s^2]",
)

#: The input's quantities: name -> the SI unit of each component.
QUANTITIES: dict[str, tuple[str, str, str]] = {
    "q": ("m", "rad", "rad"),
    "qd": ("m/s", "rad/s", "rad/s"),
    "qdd": ("m/s^2", "rad/s^2", "rad/s^2"),
    "x": ("m", "m", "m"),
    "xd": ("m/s", "m/s", "m/s"),
    "xdd": ("m/s^2", "m/s^2", "m/s^2"),
}
_UNITS = {"t": "s"} | {f"{k}{i + 1}": u[i] for k, u in QUANTITIES.items() for i in range(3)}
_COLUMN = re.compile(r"\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[([^\]]*)\])?\s*")
_EXPECTED = "t and q1..q3 (joint space, optionally qd1..qd3, qdd1..qdd3) or x1..x3 (task space, optionally xd, xdd)"

T = TypeVar("T")


def _unit(u: str) -> str:
    """A unit in one spelling: no spaces, ² and ** as ^."""
    return re.sub(r"\s+", "", u).replace("²", "^2").replace("**", "^").replace("·", "")


@dataclass(frozen=True, eq=False)
class Samples:
    """The columns of a trajectory file: times ``t`` (N,), the given quantities by name (q,
    qd, qdd or x, xd, xdd, and those of ``parse``'s ``extra``; (N, 3) each), and the file line
    of each sample (N,)."""

    path: str
    t: np.ndarray
    arrays: dict[str, np.ndarray]
    lines: np.ndarray

    def locate(self, call: Callable[[], T]) -> T:
        """``call()``, with an error about sample i (``index``) prefixed by its file and line."""
        try:
            return call()
        except AsymbotError as exc:
            i = getattr(exc, "index", None)
            if i is None:
                raise
            err = type(exc)(f"{self.path} line {int(self.lines[i])}: {exc}")
            err.index = i
            raise err from None

    def trajectory(self, mech=None, tol: Tolerances | None = None) -> JointTrajectory:
        """The checked joint-space trajectory (:func:`asymbot.trajectories.from_samples`)."""
        given = {k: v for k, v in self.arrays.items() if k in QUANTITIES}
        return self.locate(lambda: from_samples(self.t, mech=mech, tol=tol, name=self.path, **given))

    def inverse_dynamics(self, mech, traj: JointTrajectory, model: str) -> np.ndarray:
        """τ (N, 3) of ``traj`` (this file's trajectory), errors located in the file."""
        return self.locate(lambda: _timed(lambda: mech.inverse_dynamics(traj.q, traj.qd, traj.qdd, model), traj.t))


def parse(path: str, extra: Mapping[str, tuple[str, str, str]] | None = None) -> Samples:
    """Read and check the columns of the trajectory file ``path`` (see the module docstring).
    ``extra``: further quantities the file may hold, each as three columns with the SI unit
    of each (the efforts of a measured log: ``{"tau": ("N", "N m", "N m")}``). Raises
    ``ValueError`` naming the line and the column, ``OSError`` if it cannot be read."""
    extra = dict(extra or {})
    units = _UNITS | {f"{k}{i + 1}": _unit(u[i]) for k, u in extra.items() for i in range(3)}
    expected = _EXPECTED + "".join(f", {k}1..{k}3" for k in extra)
    with open(path, encoding="utf-8", newline="") as fh:
        reader = csv.reader(fh)
        header: list[str] | None = None
        rows: list[list[str]] = []
        lines: list[int] = []
        for row in reader:
            if not any(c.strip() for c in row) or row[0].lstrip().startswith("#"):
                continue
            if header is None:
                header = row
                header_line = reader.line_num
                continue
            rows.append(row)
            lines.append(reader.line_num)
    if header is None:
        raise ValueError(f"{path}: no header row (expected {expected})")
    names = []
    for c, cell in enumerate(header):
        m = _COLUMN.fullmatch(cell)
        name = m.group(1).lower() if m else cell
        where = f"{path} line {header_line}, column {c + 1} {cell.strip()!r}"
        if m is None or name not in units:
            raise ValueError(f"{where}: unknown column (expected {expected})")
        if name in names:
            raise ValueError(f"{where}: {name} appears twice")
        unit = m.group(2)
        if unit is not None and unit.strip() and _unit(unit) != units[name]:
            raise ValueError(f"{where}: the unit of {name} must be {units[name]} (SI units throughout)")
        names.append(name)
    have = set(names)
    kinds = [k for k in ("q", "x") if any(f"{k}{i}" in have for i in (1, 2, 3))]
    if "t" not in have or len(kinds) != 1:
        why = "both joint (q) and task-space (x) columns" if len(kinds) > 1 else "missing columns"
        raise ValueError(f"{path}: {why}: the columns are {', '.join(names)}; expected {expected}")
    for k in (*QUANTITIES, *extra):
        present = [f"{k}{i}" for i in (1, 2, 3) if f"{k}{i}" in have]
        if present and k in QUANTITIES and k[0] != kinds[0]:
            raise ValueError(f"{path}: column {present[0]} goes with {k[0]}1..{k[0]}3, but the file gives "
                             f"{kinds[0]}1..{kinds[0]}3")
        if 0 < len(present) < 3:
            missing = [f"{k}{i}" for i in (1, 2, 3) if f"{k}{i}" not in have]
            raise ValueError(f"{path}: missing column(s) {', '.join(missing)} (have {', '.join(names)})")
    data = np.empty((len(rows), len(names)))
    for r, (row, line) in enumerate(zip(rows, lines)):
        if len(row) != len(names):
            raise ValueError(f"{path} line {line}: {len(row)} values for the {len(names)} columns of the header")
        for c, cell in enumerate(row):
            try:
                data[r, c] = float(cell)
            except ValueError:
                raise ValueError(f"{path} line {line}, column {c + 1} {names[c]!r}: {cell.strip()!r} is not a "
                                 "number") from None
    bad = np.flatnonzero(~np.all(np.isfinite(data), axis=1))
    if bad.size:
        r = int(bad[0])
        c = int(np.flatnonzero(~np.isfinite(data[r]))[0])
        more = ""
        if bad.size > 1:
            shown = ", ".join(str(lines[i]) for i in bad[:10]) + (f" and {bad.size - 10} more" if bad.size > 10 else "")
            more = f" ({bad.size} rows are not finite: lines {shown})"
        raise ValueError(f"{path} line {lines[r]}, column {c + 1} {names[c]!r}: {rows[r][c].strip()} is not finite"
                         + more)
    col = {n: data[:, i] for i, n in enumerate(names)}
    t = col["t"]
    back = np.flatnonzero(np.diff(t) <= 0.0)
    if back.size:
        i = int(back[0]) + 1
        raise ValueError(f"{path} line {lines[i]}, column {names.index('t') + 1} 't': t = {t[i]:.9g} s does not "
                         f"increase (line {lines[i - 1]}: t = {t[i - 1]:.9g} s)")
    k = kinds[0]
    if t.size == 0 or (t.size < 3 and not {f"{k}d1", f"{k}dd1"} <= have):
        raise ValueError(f"{path}: {t.size} sample(s); the derivatives need at least 3" if t.size else
                         f"{path}: no samples after the header")
    arrays = {k: np.column_stack([col[f"{k}{i}"] for i in (1, 2, 3)]) for k in (*QUANTITIES, *extra) if f"{k}1" in have}
    return Samples(path, t, arrays, np.asarray(lines))


def read(path: str, mech=None, tol: Tolerances | None = None) -> JointTrajectory:
    """The checked joint-space trajectory of the file ``path``: :func:`parse`, then
    :func:`asymbot.trajectories.from_samples` (``mech``: an :class:`asymbot.Mechanism`, Table 1
    if ``None``; ``tol``: the margins a task-space file must keep)."""
    return parse(path).trajectory(mech, tol)


def write(path: str, t, q, x, tau, qd, qdd) -> int:
    """Write the columns of :data:`HEADER` (each (N, 3) but ``t``) to ``path`` ('-' for
    stdout) with 15 significant digits; return the number of rows."""
    data = np.column_stack([t, q, x, tau, qd, qdd])
    header = ",".join(HEADER)
    if path == "-":
        np.savetxt(sys.stdout, data, delimiter=",", header=header, comments="", fmt="%.15g")
    else:
        with open(path, "w", encoding="utf-8", newline="\n") as fh:
            np.savetxt(fh, data, delimiter=",", header=header, comments="", fmt="%.15g")
    return data.shape[0]
