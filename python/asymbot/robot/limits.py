"""Actuator limits, the singularity margins, and a check of a motion's demands against them.

:class:`Tolerances` holds the smallest singularity margins a motion may come to (the core's
defaults, ``asymbot_rs.DEFAULT_MARGINS``). :func:`limit_triple` is the one check of a
per-actuator limit (a number for all three or three, each > 0, ``inf`` for none), the core's
(``asymbot_rs.check_limit``), that the planner, the design tasks, the effort-optimal moves
and :class:`ActuatorLimits` share, with the names ``tau_max`` (|τ|), ``qd_max`` (|q̇|),
``qdd_max`` (|q̈|), ``tau_rate_max`` (|τ̇|) and ``jerk_max`` (|q⃛|).

>>> lim = ActuatorLimits(effort=(80.0, 20.0, 20.0), speed=(1.5, 10.0, 10.0))
>>> report = check(lim, qd, tau, t=t)       # qd, tau: (N, 3)
>>> report.ok, print(report)

Units (SI): actuator 1 is the prismatic joint (force in N, speed in m/s), actuators 2 and 3 the
revolute joints (torque in N·m, speed in rad/s). A limit of ``math.inf`` means "not limited".
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from asymbot_rs import DEFAULT_MARGINS, check_limit, margins_below

from .errors import ParameterError

__all__ = [
    "ActuatorLimits",
    "ExcitationLimits",
    "LimitCheck",
    "LimitsReport",
    "Tolerances",
    "check",
    "first_below",
    "limit_triple",
]

#: Actuator names and units: (name, effort unit, speed unit).
ACTUATORS = (("q1 (prismatic)", "N", "m/s"), ("q2 (revolute)", "N·m", "rad/s"), ("q3 (revolute)", "N·m", "rad/s"))


def limit_triple(name: str, v: Sequence[float] | float | None, *, required: bool = True,
                 finite: bool = False) -> tuple[float, float, float]:
    """The limit ``name`` (``tau_max``, ``qd_max``, ``qdd_max``, ``tau_rate_max`` or
    ``jerk_max``) per actuator: one number for all three or three, each > 0 (``inf``: no
    limit for that actuator, unless ``finite``), checked by the core
    (``asymbot_rs.check_limit``); ``None`` is no limit at all unless ``required``. Raises
    :class:`ParameterError` (a ``ValueError``) naming the component at fault."""
    if v is None:
        if required:
            raise ParameterError(f"{name} is required")
        return (math.inf, math.inf, math.inf)
    return check_limit(name, v, finite=finite)


@dataclass(frozen=True)
class Tolerances:
    """Smallest accepted values of the normalized singularity measures (all dimensionless),
    the core's margins (``Mechanism.margins``).

    ``det_jx``: |det Jx| / a2² (parallel, "type 2" singularity; ≈ 0.96 at home);
    ``jq``: |J_q22| / (a1 a2) and |J_q33| / (a1 a2) (serial, an arm stretched or folded; ≈ 0.99
    at home); ``parallelogram``: sin θ_H = √(a5² − x2²) / a5 (the central limb's bars flat;
    1 at x2 = 0, 0.3 at |x2| ≈ 0.954 a5). The defaults are the core's
    (``asymbot_rs.DEFAULT_MARGINS``, Rust ``asymbot::plan::DEFAULT_MARGINS``).
    """

    det_jx: float = DEFAULT_MARGINS[0]
    jq: float = DEFAULT_MARGINS[1]
    parallelogram: float = DEFAULT_MARGINS[2]

    def core_margins(self) -> tuple[float, float, float]:
        """The three limits in the form the core's calls take as ``margins`` (that of
        ``asymbot_rs.DEFAULT_MARGINS``)."""
        return (self.det_jx, self.jq, self.parallelogram)

    def limits(self) -> tuple[float, float, float, float]:
        """The limit of each of the core's four margins (``Mechanism.margins``' order)."""
        return (self.det_jx, self.jq, self.jq, self.parallelogram)


def first_below(m: np.ndarray, tol: Tolerances | None = None) -> np.ndarray:
    """The first margin of each sample of ``m`` (..., 4), the core's margins
    (``Mechanism.margins``), below ``tol`` (the defaults if ``None``): its place 0–3, or −1
    where every margin holds (NaN is below every limit); checked by the core in one call
    (``asymbot_rs.margins_below``)."""
    t = Tolerances() if tol is None else tol
    return np.asarray(margins_below(np.asarray(m, dtype=float), t.core_margins()))


@dataclass(frozen=True)
class ActuatorLimits:
    """Per-actuator magnitude limits: ``effort`` |τ_i| (N, N·m, N·m), the planner's
    ``tau_max``, and ``speed`` |q̇_i| (m/s, rad/s, rad/s), its ``qd_max``; errors name them
    so. A scalar applies to all three; ``inf`` disables a limit."""

    effort: tuple[float, float, float] = (math.inf, math.inf, math.inf)
    speed: tuple[float, float, float] = (math.inf, math.inf, math.inf)

    def __post_init__(self) -> None:
        object.__setattr__(self, "effort", limit_triple("tau_max", self.effort))
        object.__setattr__(self, "speed", limit_triple("qd_max", self.speed))

    @property
    def tau_max(self) -> tuple[float, float, float]:
        """``effort``, by the planner's name."""
        return self.effort

    @property
    def qd_max(self) -> tuple[float, float, float]:
        """``speed``, by the planner's name."""
        return self.speed


@dataclass(frozen=True)
class ExcitationLimits(ActuatorLimits):
    """The :class:`~asymbot.limits.ActuatorLimits` of an excitation, per joint: ``effort``
    |τ| of the nominal robot (N, N·m, N·m) and ``speed`` |q̇| (m/s, rad/s, rad/s), plus
    ``acceleration`` |q̈| (m/s², rad/s², rad/s², the planner's ``qdd_max``). A scalar applies to all three; ``inf`` for
    none. The defaults are about what the paper's simulation 2 demands of Table 1
    (``asymbot.identify.excitation``)."""

    effort: tuple[float, float, float] = (60.0, 12.0, 12.0)
    speed: tuple[float, float, float] = (1.0, 8.0, 8.0)
    acceleration: tuple[float, float, float] = (20.0, 250.0, 250.0)

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "acceleration", limit_triple("qdd_max", self.acceleration))

    @property
    def qdd_max(self) -> tuple[float, float, float]:
        """``acceleration``, by the planner's name."""
        return self.acceleration


@dataclass(frozen=True)
class LimitCheck:
    """One actuator and one quantity ("effort" or "speed"): the peak |demand|, its limit, the
    sample index (and time, when known) of the peak, and whether peak <= limit."""

    actuator: int  # 0, 1, 2
    quantity: str
    peak: float
    limit: float
    index: int
    time: float | None
    unit: str

    @property
    def ok(self) -> bool:
        return bool(self.peak <= self.limit)

    @property
    def ratio(self) -> float:
        """peak / limit (0 for an unlimited actuator)."""
        return self.peak / self.limit if math.isfinite(self.limit) else 0.0

    def as_dict(self) -> dict:
        return {
            "actuator": self.actuator + 1,
            "quantity": self.quantity,
            "peak": self.peak,
            "limit": self.limit,
            "ratio": self.ratio,
            "index": self.index,
            "time": self.time,
            "unit": self.unit,
            "ok": self.ok,
        }


@dataclass(frozen=True)
class LimitsReport:
    """The :class:`LimitCheck` of every actuator and quantity; ``ok`` if all pass."""

    checks: tuple[LimitCheck, ...]

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.checks)

    @property
    def failures(self) -> tuple[LimitCheck, ...]:
        return tuple(c for c in self.checks if not c.ok)

    def get(self, actuator: int, quantity: str) -> LimitCheck:
        """The check of ``actuator`` (1, 2 or 3) and ``quantity`` ("effort" or "speed")."""
        for c in self.checks:
            if c.actuator == actuator - 1 and c.quantity == quantity:
                return c
        raise KeyError((actuator, quantity))

    def as_dicts(self) -> list[dict]:
        return [c.as_dict() for c in self.checks]

    def __str__(self) -> str:
        head = f"{'actuator':<15} {'quantity':<8} {'peak':>15} {'limit':>15} {'use':>7}  {'peak at':<24} result"
        lines = [head, "-" * len(head)]
        for c in self.checks:
            name = ACTUATORS[c.actuator][0]
            at = f"sample {c.index}" + ("" if c.time is None else f", t = {c.time:.4g} s")
            peak = f"{c.peak:.4g} {c.unit}"
            limit = "none" if not math.isfinite(c.limit) else f"{c.limit:.4g} {c.unit}"
            use = "-" if not math.isfinite(c.limit) else f"{100.0 * c.ratio:.1f}%"
            lines.append(
                f"{name:<15} {c.quantity:<8} {peak:>15} {limit:>15} {use:>7}  {at:<24} "
                f"{'ok' if c.ok else 'EXCEEDED'}"
            )
        n = len(self.failures)
        lines.append("all limits respected" if n == 0 else f"{n} limit(s) exceeded")
        return "\n".join(lines)


def check(limits: ActuatorLimits, qd, tau, t=None) -> LimitsReport:
    """Peak |q̇_i| and |τ_i| over the samples of ``qd`` and ``tau`` ((N, 3) or (3,)) against
    ``limits``; ``t`` (N,) adds the time of each peak to the report."""
    qd = np.atleast_2d(np.asarray(qd, dtype=float))
    tau = np.atleast_2d(np.asarray(tau, dtype=float))
    if qd.ndim != 2 or qd.shape[1] != 3 or tau.shape != qd.shape:
        raise ValueError(f"qd and tau must both be (N, 3), got {qd.shape} and {tau.shape}")
    if qd.shape[0] == 0:
        raise ValueError("no samples to check")
    if not (np.all(np.isfinite(qd)) and np.all(np.isfinite(tau))):
        raise ValueError("qd and tau must be finite")
    times = None if t is None else np.asarray(t, dtype=float).reshape(-1)
    if times is not None and times.shape[0] != qd.shape[0]:
        raise ValueError(f"t has {times.shape[0]} samples, qd and tau {qd.shape[0]}")
    out = []
    for quantity, data, lim, unit_col in (("effort", tau, limits.effort, 1), ("speed", qd, limits.speed, 2)):
        mag = np.abs(data)
        idx = np.argmax(mag, axis=0)
        for i in range(3):
            k = int(idx[i])
            out.append(
                LimitCheck(i, quantity, float(mag[k, i]), lim[i], k, None if times is None else float(times[k]),
                           ACTUATORS[i][unit_col])
            )
    out.sort(key=lambda c: (c.actuator, c.quantity))
    return LimitsReport(tuple(out))
