"""What a design must do: the required workspace, the motions, the payload, the motor limits,
the singularity margin, and the design variables with their bounds (:class:`Task`).

Units are SI (m, kg, s, N, N·m); x3 points down, so *up* decreases x3.

Mass model (:class:`LinearDensity`): the bars' masses follow their lengths,
m1 = ρ1·a1 (each proximal bar), m2 = ρ2·a2 (each distal bar), m5 = ρ5·a5 (the parallelogram's
bars together), with the densities of the base design unless given (Table 1: ρ1 = ρ2 = 1 kg/m,
ρ5 = 2 kg/m). The bars' rotational inertias are then uniform slender rods, I = m·a²/12 (the
``Params`` default), unless the base design sets them explicitly, in which case they stay
fixed. The platform m3, the sliders m4 and m6 and the friction are the base design's and do not
scale; the load M is the task's ``payload``. Another model is any picklable callable taking
the lengths (a dict with L, l, a1, a2, a5) and returning ``Params`` fields.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..motion.trajectories import JointTrajectory, Segment, TaskTrajectory, Tolerances, chain, pick_and_place
from ..robot.errors import ParameterError
from ..robot.limits import limit_triple
from ..robot.params import Params

__all__ = [
    "VARIABLES",
    "AdeptCycle",
    "Box",
    "Cylinder",
    "LinearDensity",
    "Task",
]

#: The lengths a design may vary (``Params`` fields, m).
VARIABLES = ("L", "l", "a1", "a2", "a5")


def _point(name: str, v: Any) -> tuple[float, float, float]:
    a = np.asarray(v, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be 3 finite coordinates (m), got {v!r}")
    return (float(a[0]), float(a[1]), float(a[2]))


def _positive(name: str, v: Any) -> float:
    x = float(v)
    if not (math.isfinite(x) and x > 0.0):
        raise ValueError(f"{name} must be finite and > 0, got {v!r}")
    return x


def _trapezoid(n: int) -> np.ndarray:
    """Weights of the trapezoid rule on n equally spaced points of [0, 1] (one point: 1)."""
    if n == 1:
        return np.ones(1)
    w = np.full(n, 1.0 / (n - 1))
    w[[0, -1]] *= 0.5
    return w


def _counts(name: str, n: Any, k: int) -> tuple[int, ...]:
    a = np.broadcast_to(np.asarray(n), (k,))
    if not all(float(v).is_integer() and v >= 1 for v in a):
        raise ValueError(f"{name} must be {k} positive integers (or one), got {n!r}")
    return tuple(int(v) for v in a)


@dataclass(frozen=True)
class Box:
    """The axis-aligned box ``lo`` ≤ x ≤ ``hi`` (m), sampled on a regular grid of ``n`` points per
    axis (one number or three; the faces and corners included)."""

    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    n: tuple[int, int, int] | int = 10

    def __post_init__(self) -> None:
        lo, hi = _point("Box lo", self.lo), _point("Box hi", self.hi)
        if any(a > b for a, b in zip(lo, hi)):
            raise ValueError(f"Box needs lo <= hi on every axis, got lo = {lo}, hi = {hi}")
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)
        object.__setattr__(self, "n", _counts("Box n", self.n, 3))

    def grid(self) -> tuple[np.ndarray, np.ndarray]:
        """The grid points (N, 3) and their quadrature weights (N,), summing to 1 (trapezoid rule:
        a weighted mean over the points is the mean over the box's volume)."""
        n = self.n
        assert isinstance(n, tuple)
        axes = [np.linspace(a, b, k) for a, b, k in zip(self.lo, self.hi, n)]
        x = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
        w = np.einsum("i,j,k->ijk", *(_trapezoid(k) for k in n)).reshape(-1)
        return x, w / w.sum()


@dataclass(frozen=True)
class Cylinder:
    """The upright cylinder (axis ∥ x3) of ``radius`` and ``height`` (m) centred at ``centre``
    (its middle), sampled on ``n = (rings, angles, levels)``: the axis and ``rings`` circles up to
    the radius, ``angles`` points on each, ``levels`` heights (the end faces included)."""

    centre: tuple[float, float, float]
    radius: float
    height: float
    n: tuple[int, int, int] = (4, 16, 10)

    def __post_init__(self) -> None:
        object.__setattr__(self, "centre", _point("Cylinder centre", self.centre))
        object.__setattr__(self, "radius", _positive("Cylinder radius", self.radius))
        object.__setattr__(self, "height", _positive("Cylinder height", self.height))
        object.__setattr__(self, "n", _counts("Cylinder n", self.n, 3))

    def grid(self) -> tuple[np.ndarray, np.ndarray]:
        """The grid points (N, 3) and their volume weights (N,), summing to 1 (trapezoid rule in
        r·dr and x3, equal weights around each circle)."""
        rings, angles, levels = self.n
        r = self.radius * np.arange(rings + 1) / rings
        wr = _trapezoid(rings + 1) * r  # ∫ f r dr; the axis point gets weight 0 but is checked
        phi = 2.0 * math.pi * np.arange(angles) / angles
        z = self.centre[2] + self.height * (np.linspace(0.0, 1.0, levels) - 0.5)
        wz = _trapezoid(levels)
        pts = [np.array([[0.0, 0.0]])] + [ri * np.column_stack([np.cos(phi), np.sin(phi)]) for ri in r[1:]]
        wts = [np.array([wr[0]])] + [np.full(angles, wi / angles) for wi in wr[1:]]
        disc, wd = np.concatenate(pts), np.concatenate(wts)
        x = np.column_stack([
            np.tile(disc[:, 0] + self.centre[0], levels), np.tile(disc[:, 1] + self.centre[1], levels),
            np.repeat(z, len(disc)),
        ])
        w = np.outer(wz, wd).reshape(-1)
        return x, w / w.sum()


@dataclass(frozen=True)
class AdeptCycle:
    """The Adept cycle at ``at`` (m): ``height`` up (towards the base, x3 decreasing), ``length``
    along +``axis`` ("x1" or "x2"), ``height`` down, and the same back to ``at``. As a motion it
    is six straight rest-to-rest quintic segments (up and down in ``lift_time``, across in
    ``traverse_time``, s) sampled every ``dt`` s; the cycle-time metric plans the same cycle
    time-optimally (``asymbot.paths.adept_cycle`` with corner blends of ``radius``, m)."""

    at: tuple[float, float, float]
    axis: str = "x1"
    height: float = 0.025
    length: float = 0.305
    lift_time: float = 0.1
    traverse_time: float = 0.3
    dt: float = 1e-3
    radius: float = 0.01

    def __post_init__(self) -> None:
        object.__setattr__(self, "at", _point("AdeptCycle at", self.at))
        if self.axis not in ("x1", "x2"):
            raise ValueError(f"AdeptCycle axis must be 'x1' or 'x2', got {self.axis!r}")
        for name in ("height", "length", "lift_time", "traverse_time", "dt", "radius"):
            object.__setattr__(self, name, _positive(f"AdeptCycle {name}", getattr(self, name)))

    @property
    def corners(self) -> tuple[tuple[float, float, float], ...]:
        """at, above at, above the far end, the far end (m)."""
        a = np.asarray(self.at)
        up = np.array([0.0, 0.0, -self.height])
        across = np.zeros(3)
        across[0 if self.axis == "x1" else 1] = self.length
        return tuple(tuple(float(c) for c in v) for v in (a, a + up, a + up + across, a + across))  # type: ignore[misc]

    def trajectory(self) -> TaskTrajectory:
        """The cycle as quintic segments, there and back, sampled every ``dt`` s."""
        c = self.corners
        times = (self.lift_time, self.traverse_time, self.lift_time)
        names = ("up", "across", "down")
        there = [Segment(c[i], c[i + 1], times[i], "quintic", f"{names[i]} (there)") for i in range(3)]
        back = [Segment(c[3 - i], c[2 - i], times[i], "quintic", f"{names[i]} (back)") for i in range(3)]
        return chain(there + back, self.dt)


TaskMotion = AdeptCycle | TaskTrajectory


@dataclass(frozen=True)
class LinearDensity:
    """m1 = ρ1·a1, m2 = ρ2·a2, m5 = ρ5·a5 (kg/m; ``None``: the base design's m/length). The
    inertias follow as slender rods unless the base sets them (see the module docstring)."""

    rho1: float | None = None
    rho2: float | None = None
    rho5: float | None = None

    def resolve(self, base: Params) -> LinearDensity:
        """The same model with every ``None`` density taken from ``base``."""
        out = {}
        for name, mass, length in (("rho1", base.m1, base.a1), ("rho2", base.m2, base.a2), ("rho5", base.m5, base.a5)):
            v = getattr(self, name)
            v = mass / length if v is None else float(v)
            if not (math.isfinite(v) and v >= 0.0):
                raise ParameterError(f"density {name} must be finite and >= 0 (kg/m), got {v}")
            out[name] = v
        return LinearDensity(**out)

    def __call__(self, lengths: Mapping[str, float]) -> dict[str, float]:
        assert self.rho1 is not None and self.rho2 is not None and self.rho5 is not None, "call resolve() first"
        return {"m1": self.rho1 * lengths["a1"], "m2": self.rho2 * lengths["a2"], "m5": self.rho5 * lengths["a5"]}


MassModel = Callable[[Mapping[str, float]], Mapping[str, float]]


def _tolerances(margin: Tolerances | float | Mapping[str, float]) -> Tolerances:
    if isinstance(margin, Tolerances):
        tol = margin
    elif isinstance(margin, Mapping):
        unknown = set(margin) - {"det_jx", "jq", "parallelogram"}
        if unknown:
            raise ValueError(f"unknown margin(s) {sorted(unknown)}: expected det_jx, jq, parallelogram")
        tol = Tolerances(**{k: float(v) for k, v in margin.items()})
    else:
        m = float(margin)
        tol = Tolerances(m, m, m)
    for k in ("det_jx", "jq", "parallelogram"):
        v = getattr(tol, k)
        if not (math.isfinite(v) and 0.0 <= v < 1.0):
            raise ValueError(f"margin {k} must be in [0, 1), got {v}")
    return tol


@dataclass(frozen=True, eq=False, kw_only=True)
class Task:
    """A design task. ``workspace`` (:class:`Box` or :class:`Cylinder`) must lie inside the
    working mode with ``margin`` at every grid point; every motion (an :class:`AdeptCycle` or an
    ``asymbot.trajectories.TaskTrajectory``, e.g. ``pick_and_place(...)``) must stay inside with
    the margin and within the motor limits ``tau_max`` (N, N·m, N·m) and ``qd_max`` (m/s, rad/s,
    rad/s; inf: none) carrying ``payload`` (kg).

    ``margin``: the smallest accepted normalized singularity margins (the core's,
    ``Mechanism.margins``): a :class:`~asymbot.trajectories.Tolerances`, one number for all
    three, or a mapping with det_jx, jq, parallelogram.

    ``variables``: the lengths that vary (a subset of :data:`VARIABLES`) with their (lo, hi)
    bounds in m. The other fields come from ``base`` (Table 1 by default), the masses from
    ``masses`` (:class:`LinearDensity` of the base by default).

    ``objective``: the metric that ``run`` minimises (or maximises with ``maximize=True``) over
    the feasible designs; ``require``: further bounds (lo, hi) on any metric, e.g.
    ``{"gci": (0.2, inf)}``. ``gci_length`` (m) divides the revolute columns of J before its
    condition number is taken (1 m: J in SI units). ``cycle_time``: plan the Adept cycles
    time-optimally (``asymbot.plan``, about 5 ms a design; ``False`` skips it).
    """

    workspace: Box | Cylinder
    tau_max: tuple[float, float, float]
    motions: Sequence[TaskMotion] = ()
    payload: float = 0.0
    qd_max: tuple[float, float, float] = (math.inf, math.inf, math.inf)
    margin: Tolerances | float | Mapping[str, float] = field(default_factory=Tolerances)
    variables: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    base: Params = field(default_factory=Params.paper)
    masses: MassModel = field(default_factory=LinearDensity)
    objective: str = "max_tau_ratio"
    maximize: bool = False
    require: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    gci_length: float = 1.0
    cycle_time: bool = True
    name: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.workspace, Box | Cylinder):
            raise TypeError(f"workspace must be a Box or a Cylinder, got {type(self.workspace).__name__}")
        motions = tuple(self.motions)
        for i, m in enumerate(motions):
            if isinstance(m, JointTrajectory):
                raise TypeError(
                    f"motion {i} is a JointTrajectory: a joint-space motion does not say where the end "
                    "effector goes once the lengths change; give it in task space (a TaskTrajectory, "
                    "e.g. x = Mechanism(p).forward_kinematics(q) of the design it was made for)"
                )
            if not isinstance(m, AdeptCycle | TaskTrajectory):
                raise TypeError(f"motion {i} must be an AdeptCycle or a TaskTrajectory, got {type(m).__name__}")
        object.__setattr__(self, "motions", motions)
        if not isinstance(self.base, Params):
            raise TypeError(f"base must be an asymbot.Params, got {type(self.base).__name__}")
        payload = float(self.payload)
        if not (math.isfinite(payload) and payload >= 0.0):
            raise ParameterError(f"payload must be finite and >= 0 (kg), got {self.payload!r}")
        object.__setattr__(self, "payload", payload)
        object.__setattr__(self, "tau_max", limit_triple("tau_max", self.tau_max, finite=True))
        object.__setattr__(self, "qd_max", limit_triple("qd_max", self.qd_max))
        object.__setattr__(self, "margin", _tolerances(self.margin))
        object.__setattr__(self, "gci_length", _positive("gci_length", self.gci_length))
        if isinstance(self.masses, LinearDensity):
            object.__setattr__(self, "masses", self.masses.resolve(self.base))
        elif not callable(self.masses):
            raise TypeError("masses must be a LinearDensity or a callable lengths -> Params fields")
        object.__setattr__(self, "variables", self._checked_variables())
        # the base's fields with the payload (None for the inertias that follow their bars)
        object.__setattr__(self, "_fields", self.base.to_dict() | {"M": payload})
        require = {}
        for k, v in dict(self.require).items():
            lo, hi = (float(b) for b in v)
            if math.isnan(lo) or math.isnan(hi) or lo > hi:
                raise ValueError(f"require {k}: bounds must be (lo, hi) with lo <= hi, got {v!r}")
            require[str(k)] = (lo, hi)
        object.__setattr__(self, "require", require)

    def _checked_variables(self) -> dict[str, tuple[float, float]]:
        out: dict[str, tuple[float, float]] = {}
        for name, b in dict(self.variables).items():
            if name not in VARIABLES:
                raise ParameterError(f"unknown design variable {name!r} (expected some of {', '.join(VARIABLES)})")
            lo, hi = (float(v) for v in b)
            if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < lo < hi):
                raise ParameterError(f"bounds of {name} must be finite with 0 < lo < hi (m), got {tuple(b)!r}")
            out[name] = (lo, hi)
        # Params refuses |L − l| − a1 ≥ a2 (the RSS limbs cannot close): if every design in the
        # bounds does, no sample can assemble. The smallest |L − l| − a1 − a2 over the box:
        box = {k: out.get(k, (getattr(self.base, k),) * 2) for k in VARIABLES}
        (L0, L1), (l0, l1) = box["L"], box["l"]
        gap = max(0.0, L0 - l1, l0 - L1) - box["a1"][1] - box["a2"][1]
        if gap >= 0.0:
            raise ParameterError(
                f"the bounds cannot assemble: every design in them has |L - l| - a1 >= a2 (the RSS limbs cannot "
                f"close; at best |L - l| - a1 - a2 = {gap:.4g} m): widen a1 or a2 upwards, or bring L and l closer"
            )
        return out

    # ----------------------------------------------------------------------------------------
    # designs

    @property
    def names(self) -> tuple[str, ...]:
        """The design variables, in the column order of a design array."""
        return tuple(self.variables)

    def design(self, values: Mapping[str, float] | Sequence[float] | np.ndarray) -> Params:
        """The ``Params`` of one design: ``values`` of the variables (a mapping, or a sequence in
        the order of :attr:`names`), the masses of the mass model, the task's payload, the rest
        from ``base``. Raises ``ParameterError`` if it cannot assemble."""
        if not isinstance(values, Mapping):
            a = np.asarray(values, dtype=float).reshape(-1)
            if a.shape != (len(self.names),):
                raise ValueError(f"a design needs {len(self.names)} values ({', '.join(self.names)}), got {a.size}")
            values = dict(zip(self.names, a.tolist()))
        unknown = set(values) - set(VARIABLES)
        if unknown:
            raise ParameterError(f"unknown design variable(s) {sorted(unknown)}")
        lengths = {k: float(values.get(k, getattr(self.base, k))) for k in VARIABLES}
        return Params(**(self._fields | lengths | dict(self.masses(lengths))))  # type: ignore[attr-defined]

    def reference(self) -> Params:
        """The base design with the task's masses and payload (Table 1 by default): what a best
        design is compared against."""
        return self.design({})

    # ----------------------------------------------------------------------------------------
    # samples the metrics use (computed once per task, also on a Dask worker)

    @functools.cached_property
    def grid(self) -> tuple[np.ndarray, np.ndarray]:
        """The workspace grid (N, 3) and its weights (N,)."""
        x, w = self.workspace.grid()
        x.setflags(write=False)
        w.setflags(write=False)
        return x, w

    @functools.cached_property
    def samples(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """All motions' samples one after the other: x, ẋ, ẍ (M, 3) and time weights (M,)
        summing to 1 (each sample stands for duration/samples of its motion)."""
        trajs = [m.trajectory() if isinstance(m, AdeptCycle) else m for m in self.motions]
        if not trajs:
            z = np.zeros((0, 3))
            return z, z, z, np.zeros(0)
        x, xd, xdd = (np.ascontiguousarray(np.concatenate([getattr(t, a) for t in trajs])) for a in ("x", "xd", "xdd"))
        w = np.concatenate([np.full(len(t), max(t.duration, 1e-300) / len(t)) for t in trajs])
        w /= w.sum()
        for a in (x, xd, xdd, w):
            a.setflags(write=False)
        return x, xd, xdd, w

    @property
    def tolerances(self) -> Tolerances:
        """``margin``, as the :class:`~asymbot.trajectories.Tolerances` it is after construction."""
        assert isinstance(self.margin, Tolerances)
        return self.margin

    @property
    def adept_cycles(self) -> tuple[AdeptCycle, ...]:
        return tuple(m for m in self.motions if isinstance(m, AdeptCycle))

    @property
    def plans_cycle_time(self) -> bool:
        """Whether the cycle-time metric runs (Adept cycles given and ``cycle_time`` on)."""
        return bool(self.adept_cycles) and bool(self.cycle_time)

    # ----------------------------------------------------------------------------------------
    # the default task and TOML

    @classmethod
    def default(cls, **changes: Any) -> Task:
        """The benchmark task: a 10 × 10 × 10 grid over the box x1 ∈ [−0.15, 0.15],
        x2 ∈ [−0.1, 0.1], x3 ∈ [0.29, 0.35] m; one Adept cycle at (−0.1525, 0, 0.32) along x1
        (up and down in 0.1 s, across in 0.3 s: 1001 samples over 1 s); payload 0.1 kg;
        τ_max = (60 N, 15 N·m, 15 N·m); the default margins; all five lengths free within
        ±40 % of Table 1."""
        p = Params.paper()
        kw: dict[str, Any] = dict(
            workspace=Box((-0.15, -0.1, 0.29), (0.15, 0.1, 0.35), 10),
            motions=(AdeptCycle((-0.1525, 0.0, 0.32), "x1"),),
            payload=0.1,
            tau_max=(60.0, 15.0, 15.0),
            variables={k: (0.6 * getattr(p, k), 1.4 * getattr(p, k)) for k in VARIABLES},
            name="default",
        )
        kw.update(changes)
        return cls(**kw)

    @classmethod
    def from_toml(cls, path: str) -> Task:
        """Read a task file (the format is in docs/design.md)."""
        import tomllib

        try:
            with open(path, "rb") as fh:
                data = tomllib.load(fh)
        except OSError as exc:
            raise ValueError(f"cannot read task file {path}: {exc.strerror or exc}") from exc
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise ValueError(f"task file {path} is not valid TOML: {exc}") from exc
        try:
            return cls.from_mapping(data)
        except (ValueError, TypeError, KeyError) as exc:
            raise type(exc)(f"task file {path}: {exc}") from exc

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> Task:
        """A task from the mapping a task file holds (see :meth:`from_toml`)."""
        data = dict(data)
        known = {"name", "workspace", "motions", "payload", "tau_max", "qd_max", "margin", "variables", "params",
                 "scaling", "objective", "maximize", "require", "gci_length", "cycle_time"}
        unknown = set(data) - known
        if unknown:
            raise ValueError(f"unknown key(s) {sorted(unknown)} (expected some of {', '.join(sorted(known))})")
        if "workspace" not in data or "tau_max" not in data:
            raise ValueError("a task needs [workspace] and tau_max")
        kw: dict[str, Any] = {k: data[k] for k in ("name", "payload", "tau_max", "qd_max", "margin", "objective",
                                                   "maximize", "require", "gci_length", "cycle_time") if k in data}
        kw["workspace"] = _workspace_from(data["workspace"])
        kw["motions"] = tuple(_motion_from(i, m) for i, m in enumerate(data.get("motions", [])))
        kw["variables"] = {k: tuple(v) for k, v in data.get("variables", {}).items()}
        if "params" in data:
            kw["base"] = Params.from_mapping(data["params"])
        if "scaling" in data:
            kw["masses"] = LinearDensity(**_only(data["scaling"], ("rho1", "rho2", "rho5"), "[scaling]"))
        return cls(**kw)


def _only(d: Mapping[str, Any], keys: Sequence[str], where: str) -> dict[str, Any]:
    unknown = set(d) - set(keys)
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {sorted(unknown)} (expected some of {', '.join(keys)})")
    return dict(d)


def _workspace_from(d: Mapping[str, Any]) -> Box | Cylinder:
    d = dict(d)
    shape = d.pop("shape", "box")
    if shape == "box":
        return Box(**_only(d, ("lo", "hi", "n"), "[workspace] (box)"))
    if shape == "cylinder":
        kw = _only(d, ("centre", "radius", "height", "n"), "[workspace] (cylinder)")
        return Cylinder(**kw)
    raise ValueError(f"[workspace] shape must be 'box' or 'cylinder', got {shape!r}")


def _motion_from(i: int, d: Mapping[str, Any]) -> TaskMotion:
    d = dict(d)
    kind = d.pop("kind", None)
    where = f"[[motions]] {i} ({kind})"
    if kind == "adept":
        return AdeptCycle(**_only(d, ("at", "axis", "height", "length", "lift_time", "traverse_time", "dt", "radius"),
                                  where))
    if kind == "pick_and_place":
        kw = _only(d, ("pick", "place", "lift", "lift_time", "traverse_time", "dwell", "return_trip", "profile", "dt"),
                   where)
        return pick_and_place(**kw)
    if kind == "segments":
        kw = _only(d, ("segments", "dt"), where)
        segs = [Segment(**_only(s, ("start", "end", "duration", "profile", "label"), f"{where} segment {j}"))
                for j, s in enumerate(kw.get("segments", []))]
        return chain(segs, kw.get("dt", 1e-3))
    raise ValueError(f"[[motions]] {i}: kind must be 'adept', 'pick_and_place' or 'segments', got {kind!r}")

