"""Trajectory files: the one CSV format that every command of asymbot writes and reads
(``docs/file-formats.md`` describes it column by column).

Input (:func:`parse`, :func:`read`; ``asymbot torques|control|animate --trajectory F.csv``,
``asymbot identify --data LOG.csv``): a header row, then one sample a row. The columns are
``t`` and ``q1, q2, q3`` (joint space; optionally ``qd1..qd3`` and ``qdd1..qdd3``) or ``x1, x2,
x3`` (task space; optionally ``xd1..xd3`` and ``xdd1..xdd3``), and optionally ``tau1..tau3``, in
any order. When both q and x are given, q is used and x (with its derivatives) is ignored;
the efforts are read (``Samples.arrays["tau"]``) but only a log's reader uses them. A name may
carry its unit in brackets, as the output's do (``t [s]``, ``q2 [rad]``, ``qdd1 [m/s^2]``); a unit
given must be the SI one. Blank lines and lines starting with ``#`` are skipped. The missing
derivatives come from :func:`asymbot.trajectories.derivatives`; task space is converted by
inverse kinematics and the Jacobians (:func:`asymbot.trajectories.from_samples`).

Every error names the file, its line and the column: a missing or unknown column, a cell
that is not a finite number, a time that does not increase, a row outside the workspace or
too near a singularity.

Output (:data:`HEADER`, :func:`write`): t, q1..q3, qd1..qd3, qdd1..qdd3, x1..x3, tau1..tau3
(those known), units in the header, 15 significant digits.
"""

from __future__ import annotations

import csv
import re
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TypeVar

import numpy as np

from ..robot.errors import AsymbotError
from .trajectories import JointTrajectory, Tolerances, from_samples, timed

__all__ = ["EFFORTS", "HEADER", "QUANTITIES", "Samples", "parse", "read", "write"]

#: The motion's quantities: name -> the SI unit of each component.
QUANTITIES: dict[str, tuple[str, str, str]] = {
    "q": ("m", "rad", "rad"),
    "qd": ("m/s", "rad/s", "rad/s"),
    "qdd": ("m/s^2", "rad/s^2", "rad/s^2"),
    "x": ("m", "m", "m"),
    "xd": ("m/s", "m/s", "m/s"),
    "xdd": ("m/s^2", "m/s^2", "m/s^2"),
}
#: The actuator efforts (τ1 is the force of the prismatic actuator), with their SI units.
EFFORTS: dict[str, tuple[str, str, str]] = {"tau": ("N", "N m", "N m")}
#: The columns written (:func:`write`), in this order, units in brackets; a file holds those
#: of them that are known (an excitation has no efforts).
HEADER = (
    "t [s]",
    "q1 [m]", "q2 [rad]", "q3 [rad]",
    "qd1 [m/s]", "qd2 [rad/s]", "qd3 [rad/s]",
    "qdd1 [m/s^2]", "qdd2 [rad/s^2]", "qdd3 [rad/s^2]",
    "x1 [m]", "x2 [m]", "x3 [m]",
    "tau1 [N]", "tau2 [N m]", "tau3 [N m]",
)  # fmt: skip
_COLUMN = re.compile(r"\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[([^\]]*)\])?\s*")
_EXPECTED = ("t and q1..q3 (joint space, optionally qd1..qd3, qdd1..qdd3) or x1..x3 (task space, optionally "
             "xd, xdd), optionally tau1..tau3")

T = TypeVar("T")


def _unit(u: str) -> str:
    """A unit in one spelling: no spaces, ² and ** as ^."""
    return re.sub(r"\s+", "", u).replace("²", "^2").replace("**", "^").replace("·", "")


@dataclass(frozen=True, eq=False)
class Samples:
    """The columns of a trajectory file: times ``t`` (N,), the given quantities by name (q,
    qd, qdd, x, xd, xdd, tau and those of ``parse``'s ``extra``; (N, 3) each), and the file
    line of each sample (N,)."""

    path: str
    t: np.ndarray
    arrays: dict[str, np.ndarray]
    lines: np.ndarray

    @property
    def kind(self) -> str:
        """"q" (the motion is the joint positions, x ignored if given) or "x" (task space)."""
        return "q" if "q" in self.arrays else "x"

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
        """The checked joint-space trajectory (:func:`asymbot.trajectories.from_samples`) of
        q and its derivatives, or of x and its derivatives when the file has no q."""
        k = self.kind
        given = {n: self.arrays[n] for n in (k, f"{k}d", f"{k}dd") if n in self.arrays}
        return self.locate(lambda: from_samples(self.t, mech=mech, tol=tol, name=self.path, **given))

    def inverse_dynamics(self, mech, traj: JointTrajectory, model: str) -> np.ndarray:
        """τ (N, 3) of ``traj`` (this file's trajectory), errors located in the file."""
        return self.locate(lambda: timed(lambda: mech.inverse_dynamics(traj.q, traj.qd, traj.qdd, model), traj.t))


def _rows(path: str) -> tuple[list[str], int, list[list[str]], list[int]]:
    """The header, its line, the rows and their lines of the CSV file ``path``."""
    header: list[str] | None = None
    header_line = 0
    rows: list[list[str]] = []
    lines: list[int] = []
    try:
        with open(path, encoding="utf-8", newline="") as fh:
            reader = csv.reader(fh)
            for row in reader:
                if not any(c.strip() for c in row) or row[0].lstrip().startswith("#"):
                    continue
                if header is None:
                    header, header_line = row, reader.line_num
                else:
                    rows.append(row)
                    lines.append(reader.line_num)
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path} is not a text (UTF-8) CSV file: {exc.reason} at byte {exc.start}") from None
    if header is None:
        raise ValueError(f"{path}: no header row (expected {_EXPECTED})")
    return header, header_line, rows, lines


def parse(path: str, extra: Mapping[str, tuple[str, str, str]] | None = None) -> Samples:
    """Read and check the columns of the trajectory file ``path`` (see the module docstring).
    ``extra``: further quantities the file may hold, each as three columns with the SI unit
    of each. Raises ``ValueError`` naming the line and the column, ``OSError`` if it cannot be
    read."""
    extra = dict(extra or {})
    quantities = QUANTITIES | EFFORTS | extra
    units = {"t": "s"} | {f"{k}{i + 1}": _unit(u[i]) for k, u in quantities.items() for i in range(3)}
    expected = _EXPECTED + "".join(f", {k}1..{k}3" for k in extra if k not in EFFORTS)
    header, header_line, rows, lines = _rows(path)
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
    if "t" not in have or not kinds:
        raise ValueError(f"{path}: missing columns: the columns are {', '.join(names)}; expected {expected}")
    k = kinds[0]  # q when given, else x
    for name in quantities:
        present = [f"{name}{i}" for i in (1, 2, 3) if f"{name}{i}" in have]
        if present and name in ("qd", "qdd") and k == "x":
            raise ValueError(f"{path}: column {present[0]} goes with q1..q3, but the file gives x1..x3 only")
        if 0 < len(present) < 3:
            missing = [f"{name}{i}" for i in (1, 2, 3) if f"{name}{i}" not in have]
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
    if t.size == 0 or (t.size < 3 and not {f"{k}d1", f"{k}dd1"} <= have):
        raise ValueError(f"{path}: {t.size} sample(s); the derivatives need at least 3" if t.size else
                         f"{path}: no samples after the header")
    arrays = {n: np.column_stack([col[f"{n}{i}"] for i in (1, 2, 3)]) for n in quantities if f"{n}1" in have}
    return Samples(path, t, arrays, np.asarray(lines))


def read(path: str, mech=None, tol: Tolerances | None = None) -> JointTrajectory:
    """The checked joint-space trajectory of the file ``path``: :func:`parse`, then
    :func:`asymbot.trajectories.from_samples` (``mech``: an :class:`asymbot.Mechanism`, Table 1
    if ``None``; ``tol``: the margins a task-space file must keep)."""
    return parse(path).trajectory(mech, tol)


def write(path: str, t, q, x=None, tau=None, qd=None, qdd=None) -> int:
    """Write the columns of :data:`HEADER` that are given (each (N, 3) but ``t``; ``None``:
    left out) to ``path`` ('-' for stdout) with 15 significant digits, -0 as 0; return the
    number of rows."""
    given = {"t": t, "q": q, "qd": qd, "qdd": qdd, "x": x, "tau": tau}
    columns = [name for name in HEADER if given[name.split()[0].rstrip("123")] is not None]
    data = np.column_stack([np.asarray(v, dtype=float) for v in given.values() if v is not None]) + 0.0
    header = ",".join(columns)
    if path == "-":
        np.savetxt(sys.stdout, data, delimiter=",", header=header, comments="", fmt="%.15g")
    else:
        with open(path, "w", encoding="utf-8", newline="\n") as fh:
            np.savetxt(fh, data, delimiter=",", header=header, comments="", fmt="%.15g")
    return data.shape[0]
