"""Trajectories: the paper's joint-space sinusoids and task-space point-to-point moves.

Joint space
    :func:`paper_trajectory` samples eq. 16–18 (simulation 1: k = (2, 5, 5) rad/s over 5 s;
    simulation 2: k = (10, 25, 35) rad/s over 1 s), reusing :mod:`asymbot.paper`.

Task space
    :func:`quintic` and :func:`cycloidal` are rest-to-rest profiles s(τ), s'(τ), s''(τ) on
    τ ∈ [0, 1] (s(0) = 0, s(1) = 1, s' = s'' = 0 at both ends). A :class:`Segment` moves the
    end effector on a straight line between two points with one of them; :func:`chain` samples a
    sequence of segments at a fixed ``dt``; :func:`point_to_point` is one segment and
    :func:`pick_and_place` the usual lift / traverse / lower cycle with optional dwells.

Joint space from task space
    :func:`to_joint_space` converts (x, ẋ, ẍ) to (q, q̇, q̈) with the core's inverse kinematics,
    ``Mechanism.joint_rates`` and ``Mechanism.joint_accelerations`` (eq. 2 and its time
    derivative), not by finite differences:

    * q = IK(x);  q̇ = Jq⁻¹ Jx ẋ (Jq is diagonal: q̇1 = ẋ1, q̇2 = u·ẋ / J_q22, q̇3 = w·ẋ / J_q33,
      with u = E − C and w = F − D the last two rows of Jx);
    * differentiating |E − C|² = a2² twice gives u·(ẍ − C̈) = −|ẋ − Ċ|² with
      Ċ = C' q̇2, C̈ = C' q̈2 + C'' q̇2², C' = ∂C/∂q2 = (0, a1 sin q2, a1 cos q2),
      C'' = (0, a1 cos q2, −a1 sin q2), and u·C' = J_q22, hence

          q̈2 = (u·ẍ + |ẋ − Ċ|² − (u·C'') q̇2²) / J_q22,

      and likewise for the DF limb with D' = (0, −a1 sin q3, a1 cos q3),
      D'' = (0, −a1 cos q3, −a1 sin q3): q̈3 = (w·ẍ + |ẋ − Ḋ|² − (w·D'') q̇3²) / J_q33;
      q̈1 = ẍ1.

    Along the way every sample is checked (:func:`check_margins`): a point the working mode
    cannot reach raises :class:`~asymbot.errors.WorkspaceError`; one too near a singularity
    (|det Jx|/a2², |J_q22|/(a1 a2), |J_q33|/(a1 a2) or the parallelogram's sin θ_H, the
    core's margins, below :class:`Tolerances`) raises :class:`~asymbot.errors.SingularityError`. The messages
    give the sample, its time and the offending quantity, and the exception's ``index`` is the
    sample.

Your own samples
    :func:`from_samples` takes sampled joint positions q or end-effector positions x (and any
    of their derivatives), computes the missing derivatives with :func:`derivatives` (local
    polynomials of degree 6, stated accuracy there) and returns the checked
    :class:`JointTrajectory`; ``asymbot torques --trajectory F.csv`` and
    ``asymbot control --trajectory F.csv`` read them from a CSV file (:mod:`asymbot.trajectory_csv`).

Units: SI (m, rad, s); x3 points down, so *lifting* decreases x3.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..robot.errors import AsymbotError, SingularityError, WorkspaceError
from ..robot.limits import Tolerances, first_below
from . import paper

__all__ = [
    "PROFILES",
    "JointTrajectory",
    "Segment",
    "TaskTrajectory",
    "Tolerances",
    "chain",
    "check_margins",
    "cycloidal",
    "derivatives",
    "from_samples",
    "joint_point_to_point",
    "margins",
    "paper_trajectory",
    "pick_and_place",
    "off_grid",
    "point_to_point",
    "quintic",
    "resample",
    "time_samples",
    "to_joint_space",
]

Profile = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


# --------------------------------------------------------------------------------------------
# motion profiles


def quintic(tau) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quintic rest-to-rest profile: s = 10τ³ − 15τ⁴ + 6τ⁵ and its first two derivatives in τ.

    τ is clipped to [0, 1] (s = 0 before, 1 after, derivatives 0 outside).
    """
    tau = np.asarray(tau, dtype=float)
    inside = (tau > 0.0) & (tau < 1.0)
    t = np.clip(tau, 0.0, 1.0)
    s = t**3 * (10.0 + t * (-15.0 + 6.0 * t))
    ds = np.where(inside, 30.0 * t**2 * (1.0 - t) ** 2, 0.0)
    dds = np.where(inside, 60.0 * t * (1.0 - t) * (1.0 - 2.0 * t), 0.0)
    return s, ds, dds


def cycloidal(tau) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cycloidal rest-to-rest profile: s = τ − sin(2πτ)/(2π), s' = 1 − cos 2πτ, s'' = 2π sin 2πτ.

    τ is clipped to [0, 1] (s = 0 before, 1 after, derivatives 0 outside).
    """
    tau = np.asarray(tau, dtype=float)
    inside = (tau > 0.0) & (tau < 1.0)
    t = np.clip(tau, 0.0, 1.0)
    w = 2.0 * math.pi
    s = t - np.sin(w * t) / w
    ds = np.where(inside, 1.0 - np.cos(w * t), 0.0)
    dds = np.where(inside, w * np.sin(w * t), 0.0)
    return s, ds, dds


#: Profiles by name.
PROFILES: Mapping[str, Profile] = {"quintic": quintic, "cycloidal": cycloidal}


def _profile(profile: str | Profile) -> Profile:
    if callable(profile):
        return profile
    try:
        return PROFILES[profile]
    except KeyError:
        raise ValueError(f"unknown profile {profile!r} (expected one of {', '.join(PROFILES)})") from None


# --------------------------------------------------------------------------------------------
# trajectory records


def _frozen(*arrays: np.ndarray) -> None:
    for a in arrays:
        if a is not None:
            a.setflags(write=False)


@dataclass(frozen=True, eq=False)
class TaskTrajectory:
    """End-effector motion sampled at times ``t`` (N,): x (m), ẋ (m/s), ẍ (m/s²), each (N, 3).

    ``segments`` holds, when the trajectory was built by :func:`chain`, the labels and
    [start, end) times of its segments.
    """

    t: np.ndarray
    x: np.ndarray
    xd: np.ndarray
    xdd: np.ndarray
    segments: tuple[tuple[str, float, float], ...] = ()

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])


@dataclass(frozen=True, eq=False)
class JointTrajectory:
    """Actuator motion sampled at times ``t`` (N,): q, q̇, q̈ (N, 3; m and rad, m/s and rad/s,
    m/s² and rad/s²); ``x`` (N, 3, m) is the end effector when known."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    x: np.ndarray | None = None
    name: str = ""

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])


# --------------------------------------------------------------------------------------------
# the paper's sinusoids


def paper_trajectory(n: int, dt: float = 1e-3) -> JointTrajectory:
    """The paper's simulation ``n`` (1 or 2), eq. 16–18, sampled every ``dt`` s (ends included).

    Uses :func:`asymbot.paper.spec`, :func:`asymbot.paper.time_grid` and
    :func:`asymbot.paper.joint_trajectory` (analytic derivatives).
    """
    spec = paper.spec(n)
    t = paper.time_grid(spec.duration, dt)
    q, qd, qdd = paper.joint_trajectory(t, spec.k)
    _frozen(t, q, qd, qdd)
    return JointTrajectory(t, q, qd, qdd, name=f"simulation {spec.number}")


def joint_point_to_point(
    start: Sequence[float], end: Sequence[float], duration: float, dt: float = 1e-3, profile: str | Profile = "quintic"
) -> JointTrajectory:
    """A rest-to-rest move of the actuated joints from ``start`` to ``end`` (m, rad, rad) in
    ``duration`` s along ``profile``: q = start + s(t/T) (end − start), sampled every ``dt``
    s from t = 0."""
    a, b = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    if a.shape != (3,) or b.shape != (3,) or not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise ValueError(f"start and end must be 3 finite joint coordinates, got {start!r}, {end!r}")
    t = time_samples(duration, dt)
    s, ds, dds = _profile(profile)(t / duration)
    d = b - a
    q = a + np.multiply.outer(s, d)
    qd, qdd = np.multiply.outer(ds / duration, d), np.multiply.outer(dds / duration**2, d)
    _frozen(t, q, qd, qdd)
    return JointTrajectory(t, q, qd, qdd, name="joint-space move")


# --------------------------------------------------------------------------------------------
# task-space moves


@dataclass(frozen=True)
class Segment:
    """A straight-line move of the end effector from ``start`` to ``end`` (m) in ``duration``
    (s) with a rest-to-rest ``profile`` ("quintic", "cycloidal" or a callable τ -> (s, s', s''));
    ``start == end`` is a dwell."""

    start: tuple[float, float, float]
    end: tuple[float, float, float]
    duration: float
    profile: str | Profile = "quintic"
    label: str = ""

    def __post_init__(self) -> None:
        for name in ("start", "end"):
            v = np.asarray(getattr(self, name), dtype=float)
            if v.shape != (3,) or not np.all(np.isfinite(v)):
                raise ValueError(f"segment {name} must be 3 finite coordinates, got {getattr(self, name)!r}")
            object.__setattr__(self, name, tuple(float(c) for c in v))
        if not (math.isfinite(self.duration) and self.duration > 0.0):
            raise ValueError(f"segment duration must be finite and > 0, got {self.duration}")
        _profile(self.profile)

    @classmethod
    def dwell(cls, point: Sequence[float], duration: float, label: str = "dwell") -> Segment:
        """Stay at ``point`` for ``duration`` s."""
        return cls(tuple(point), tuple(point), duration, "quintic", label)  # type: ignore[arg-type]

    def evaluate(self, t_local) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """x, ẋ, ẍ at local times ``t_local`` (s since the segment's start), each (N, 3)."""
        t_local = np.asarray(t_local, dtype=float)
        T = self.duration
        s, ds, dds = _profile(self.profile)(t_local / T)
        a = np.asarray(self.start)
        d = np.asarray(self.end) - a
        return a + np.multiply.outer(s, d), np.multiply.outer(ds / T, d), np.multiply.outer(dds / (T * T), d)


def time_samples(duration: float, dt: float) -> np.ndarray:
    """0, dt, 2 dt, … up to ``duration`` (included when ``dt`` divides it, to 1e-9 relative)."""
    if not (math.isfinite(dt) and dt > 0.0):
        raise ValueError(f"time step must be finite and > 0, got {dt}")
    if not (math.isfinite(duration) and duration > 0.0):
        raise ValueError(f"duration must be finite and > 0, got {duration}")
    n = int(math.floor(duration / dt + 1e-9))
    return np.arange(n + 1) * dt


def chain(segments: Sequence[Segment], dt: float = 1e-3, *, atol: float = 1e-12) -> TaskTrajectory:
    """Sample the segments one after the other every ``dt`` s, from t = 0.

    Each segment must start where the previous one ends (to ``atol`` m). A sample on a junction
    belongs to the later segment (where both give the same x and zero ẋ, ẍ).
    """
    segs = list(segments)
    if not segs:
        raise ValueError("chain needs at least one segment")
    for i in range(1, len(segs)):
        gap = np.max(np.abs(np.subtract(segs[i].start, segs[i - 1].end)))
        if gap > atol:
            raise ValueError(
                f"segment {i} ({segs[i].label or 'unnamed'}) starts {gap:.3g} m away from where "
                f"segment {i - 1} ({segs[i - 1].label or 'unnamed'}) ends"
            )
    starts = np.concatenate([[0.0], np.cumsum([s.duration for s in segs])])
    t = time_samples(float(starts[-1]), dt)
    which = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(segs) - 1)
    x = np.empty((t.size, 3))
    xd = np.empty((t.size, 3))
    xdd = np.empty((t.size, 3))
    for i, seg in enumerate(segs):
        sel = which == i
        if np.any(sel):
            x[sel], xd[sel], xdd[sel] = seg.evaluate(t[sel] - starts[i])
    _frozen(t, x, xd, xdd)
    labels = tuple((s.label or f"segment {i}", float(starts[i]), float(starts[i + 1])) for i, s in enumerate(segs))
    return TaskTrajectory(t, x, xd, xdd, labels)


def point_to_point(
    start: Sequence[float], end: Sequence[float], duration: float, dt: float = 1e-3, profile: str | Profile = "quintic"
) -> TaskTrajectory:
    """A straight rest-to-rest move from ``start`` to ``end`` (m) in ``duration`` s."""
    return chain([Segment(tuple(start), tuple(end), duration, profile, "move")], dt)  # type: ignore[arg-type]


#: Default pick and place points (m): either side of the home pose x = (0, 0, 0.3195), in the
#: plane of the platform's lowest working height used here.
DEFAULT_PICK = (-0.05, -0.08, 0.36)
DEFAULT_PLACE = (0.05, 0.08, 0.36)


def pick_and_place(
    pick: Sequence[float] = DEFAULT_PICK,
    place: Sequence[float] = DEFAULT_PLACE,
    *,
    lift: float = 0.05,
    lift_time: float = 0.15,
    traverse_time: float = 0.3,
    dwell: float = 0.0,
    return_trip: bool = True,
    profile: str | Profile = "quintic",
    dt: float = 1e-3,
) -> TaskTrajectory:
    """A pick-and-place cycle: [dwell at pick], lift by ``lift`` m (x3 decreases: up), traverse
    to above ``place``, lower, [dwell]; with ``return_trip`` the same back to ``pick`` (so that
    the cycle can be repeated). Every move is rest-to-rest with ``profile``; dwells of ``dwell``
    s (0: none). Sampled every ``dt`` s from t = 0."""
    a = np.asarray(pick, dtype=float)
    b = np.asarray(place, dtype=float)
    up = np.array([0.0, 0.0, -float(lift)])
    if not (math.isfinite(lift) and lift >= 0.0):
        raise ValueError(f"lift must be finite and >= 0, got {lift}")

    def leg(p0: np.ndarray, p1: np.ndarray, name: str) -> list[Segment]:
        out = []
        if dwell > 0.0:
            out.append(Segment.dwell(tuple(p0), dwell, f"dwell at {name}"))
        if lift > 0.0:
            out.append(Segment(tuple(p0), tuple(p0 + up), lift_time, profile, f"lift from {name}"))
        out.append(Segment(tuple(p0 + up), tuple(p1 + up), traverse_time, profile, "traverse"))
        if lift > 0.0:
            out.append(Segment(tuple(p1 + up), tuple(p1), lift_time, profile, "lower"))
        return out

    segs = leg(a, b, "pick")
    if return_trip:
        segs += leg(b, a, "place")
    elif dwell > 0.0:
        segs.append(Segment.dwell(tuple(b), dwell, "dwell at place"))
    return chain(segs, dt)


# --------------------------------------------------------------------------------------------
# margins to the workspace boundary and the singularities


#: The measures of :func:`margins`, in the order of the core's margins.
MEASURES = ("|det Jx|/a2^2", "|J_q22|/(a1 a2)", "|J_q33|/(a1 a2)", "sin theta_H")


def margins(mech, q, x=None) -> dict[str, np.ndarray]:
    """The normalized singularity measures of :class:`Tolerances` at q (N, 3), each (N,),
    from the core (``mech.margins``): at the working-mode x of q, or at the assembly (q, x)
    when ``x`` is given."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    m = np.asarray(mech.margins(q) if x is None else mech.margins(q, np.atleast_2d(np.asarray(x, dtype=float))))
    return {name: np.abs(m[:, k]) for k, name in enumerate(MEASURES)}


def _where(t: np.ndarray | None, i: int) -> str:
    return f"sample {i}" + ("" if t is None else f" (t = {float(t[i]):.6g} s)")


def _raise(exc: type[AsymbotError], msg: str, i: int) -> None:
    err = exc(msg)
    err.index = i
    raise err


def check_margins(mech, q, x=None, t=None, tol: Tolerances | None = None) -> dict[str, np.ndarray]:
    """Raise :class:`SingularityError` (or :class:`WorkspaceError` for the parallelogram out of
    reach) at the first sample whose measures fall below ``tol``; return the measures."""
    tol = Tolerances() if tol is None else tol
    m = margins(mech, q, x)
    first = first_below(np.column_stack(list(m.values())), tol)
    bad = np.flatnonzero(first >= 0)
    if bad.size:
        i = int(bad[0])
        k, limit = MEASURES[first[i]], tol.limits()[first[i]]
        value = m[k][i]
        qi = np.atleast_2d(q)[i]
        if k == "sin theta_H" and value <= 0.0:
            _raise(WorkspaceError, f"{_where(t, i)}: q = {qi.tolist()}: the central (PPaP) limb cannot "
                   f"reach x2: |x2| >= a5 = {mech.params.a5} m", i)
        _raise(SingularityError, f"{_where(t, i)}: q = {qi.tolist()} is too near a singularity: "
               f"{k} = {value:.4g} < {limit:.4g}", i)
    return m


_SAMPLE_PREFIX = re.compile(r"^sample \d+:\s*")


def timed(call: Callable[[], np.ndarray], t: np.ndarray | None) -> np.ndarray:
    """``call()``, a batched call of the core, with the time of the failing sample added to
    its error ("sample i (t = … s): x = (…): why")."""
    try:
        return np.asarray(call())
    except AsymbotError as exc:
        i = getattr(exc, "index", None)
        i = 0 if i is None else int(i)
        _raise(type(exc), f"{_where(t, i)}: {_SAMPLE_PREFIX.sub('', str(exc))}", i)
        raise  # unreachable


def to_joint_space(traj: TaskTrajectory, mech=None, tol: Tolerances | None = None) -> JointTrajectory:
    """(q, q̇, q̈) of the end-effector motion ``traj`` by inverse kinematics and eq. 2 (see the
    module docstring for the formulas); ``mech`` an :class:`asymbot.Mechanism` (Table 1 if
    ``None``). Raises WorkspaceError / SingularityError naming the first bad sample and its time.
    """
    if mech is None:
        from ..robot.mechanism import Mechanism

        mech = Mechanism()
    t = np.asarray(traj.t, dtype=float)
    x = np.atleast_2d(np.asarray(traj.x, dtype=float))
    xd = np.atleast_2d(np.asarray(traj.xd, dtype=float))
    xdd = np.atleast_2d(np.asarray(traj.xdd, dtype=float))
    q = timed(lambda: mech.inverse_kinematics(x), t)
    check_margins(mech, q, x, t, tol)
    qd = np.asarray(mech.joint_rates(q, xd))  # Jq⁻¹ Jx ẋ
    qdd = np.asarray(mech.joint_accelerations(q, qd, xdd))
    _frozen(q, qd, qdd)
    return JointTrajectory(t, q, qd, qdd, x=np.asarray(traj.x), name="task-space trajectory")


# --------------------------------------------------------------------------------------------
# your own samples

#: Samples in each local polynomial of :func:`derivatives`.
STENCIL = 7


def _fornberg(offsets: np.ndarray, order: int) -> np.ndarray:
    """Weights (S, N, order + 1) of the derivatives 0..order at 0 of the polynomial through
    the S nodes ``offsets`` (N, S) of each of N points (Fornberg, Math. Comp. 51, 1988,
    vectorized over the points)."""
    n, size = offsets.shape
    c = np.zeros((size, n, order + 1))
    c[0, :, 0] = 1.0
    c1 = np.ones(n)
    c4 = offsets[:, 0]
    for i in range(1, size):
        c2 = np.ones(n)
        c5, c4 = c4, offsets[:, i]
        for j in range(i):
            c3 = offsets[:, i] - offsets[:, j]
            c2 = c2 * c3
            if j == i - 1:
                for k in range(min(i, order), 0, -1):
                    c[i, :, k] = c1 * (k * c[i - 1, :, k - 1] - c5 * c[i - 1, :, k]) / c2
                c[i, :, 0] = -c1 * c5 * c[i - 1, :, 0] / c2
            for k in range(min(i, order), 0, -1):
                c[j, :, k] = (c4 * c[j, :, k] - k * c[j, :, k - 1]) / c3
            c[j, :, 0] = c4 * c[j, :, 0] / c3
        c1 = c2
    return c


def _check_times(t) -> np.ndarray:
    t = np.array(t, dtype=float)  # a copy: the result is frozen
    if t.ndim != 1:
        raise ValueError(f"t must have shape (N,), got {t.shape}")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise ValueError(f"sample {bad[0]}: t = {t[bad[0]]} is not finite")
    back = np.flatnonzero(np.diff(t) <= 0.0)
    if back.size:
        i = int(back[0]) + 1
        raise ValueError(f"sample {i}: t = {t[i]:.9g} s does not increase (sample {i - 1}: t = {t[i - 1]:.9g} s)")
    return t


def derivatives(t, y) -> tuple[np.ndarray, np.ndarray]:
    """First and second time derivatives of the samples ``y`` (N, k) at the strictly
    increasing times ``t`` (N,), any spacing.

    Each derivative is that of the polynomial of degree 6 through the 7 nearest samples
    (centred, and one-sided within 3 samples of either end; all N samples when N < 7, at
    least 3), by Fornberg's weights. The truncation error is O(h⁶) in ẏ and O(h⁵) in ÿ
    (O(h⁶) at the centred points of a uniform grid). Measured on the paper's simulation 2
    (eq. 16–18, k up to 35 rad/s) sampled at 1 kHz: 2.6e-10 in q̇ and 3.7e-8 in q̈ relative
    to their peaks, the largest at the one-sided ends, 1.1e-11 in q̈ elsewhere (a not-a-knot
    cubic spline: 3.5e-4 in q̈); at 250 Hz 1.1e-6 and 3.7e-5. Nothing is smoothed: rounding
    δ in y costs about 12 δ / h² in ÿ, so measured data needs filtering first.
    """
    t = _check_times(t)
    y = np.asarray(y, dtype=float)
    if y.shape[:1] != t.shape:
        raise ValueError(f"t has {t.size} samples, y {y.shape[0] if y.ndim else 'none'}")
    n = t.size
    if n < 3:
        raise ValueError(f"derivatives need at least 3 samples, got {n}")
    size = min(STENCIL, n)
    start = np.clip(np.arange(n) - size // 2, 0, n - size)
    idx = start[:, None] + np.arange(size)
    w = _fornberg(t[idx] - t[:, None], 2)
    near = y[idx]  # (N, S, ...)
    return np.einsum("sn,ns...->n...", w[:, :, 1], near), np.einsum("sn,ns...->n...", w[:, :, 2], near)


def _samples(name: str, a, n: int) -> np.ndarray:
    v = np.array(a, dtype=float)  # a copy: the result is frozen
    if v.shape != (n, 3):
        raise ValueError(f"{name} must have shape ({n}, 3) for {n} times, got {v.shape}")
    bad = np.argwhere(~np.isfinite(v))
    if bad.size:
        i, k = (int(c) for c in bad[0])
        raise ValueError(f"sample {i}: {name}{k + 1} = {v[i, k]} is not finite")
    return v


def from_samples(t, q=None, x=None, qd=None, qdd=None, mech=None, *, xd=None, xdd=None,
                 tol: Tolerances | None = None, name: str = "samples") -> JointTrajectory:
    """Your own trajectory, sampled at the strictly increasing times ``t`` (N,): joint
    positions ``q`` (N, 3) or end-effector positions ``x`` (N, 3, task space), and any of
    their derivatives (``qd``, ``qdd`` with q; ``xd``, ``xdd`` with x). The missing
    derivatives come from :func:`derivatives` (of the highest-order one given). Task space is
    converted by :func:`to_joint_space` (inverse kinematics in the working mode, the
    Jacobians, and the margins check of ``tol``); joint space is checked by the forward
    kinematics, whose x the result carries. ``mech`` is an :class:`asymbot.Mechanism`
    (Table 1 if ``None``).

    Errors name the sample, its time and the quantity: ``ValueError`` for a time that does
    not increase or a non-finite value, ``WorkspaceError`` / ``SingularityError`` (with
    ``index``) for a sample outside the workspace or too near a singularity.
    """
    if (q is None) == (x is None):
        raise ValueError("give the joint positions q or the end-effector positions x, not both")
    if mech is None:
        from ..robot.mechanism import Mechanism

        mech = Mechanism()
    t = _check_times(t)
    n = t.size
    kind = "q" if x is None else "x"
    given = {"q": (q, qd, qdd), "x": (x, xd, xdd)}[kind]
    other = {"q": ("xd", xd, "xdd", xdd), "x": ("qd", qd, "qdd", qdd)}[kind]
    for label, v in zip(other[::2], other[1::2]):
        if v is not None:
            raise ValueError(f"{label} goes with {'x' if label.startswith('x') else 'q'}, but {kind} was given")
    pos, vel, acc = (None if v is None else _samples(f"{kind}{'d' * k}", v, n) for k, v in enumerate(given))
    assert pos is not None
    if vel is None or acc is None:
        d1, d2 = derivatives(t, pos) if vel is None else (vel, derivatives(t, vel)[0])
        vel = d1 if vel is None else vel
        acc = d2 if acc is None else acc
    _frozen(t, pos, vel, acc)
    if kind == "x":
        joint = to_joint_space(TaskTrajectory(t, pos, vel, acc), mech, tol)
        return JointTrajectory(t, joint.q, joint.qd, joint.qdd, x=joint.x, name=name)
    xs = timed(lambda: mech.forward_kinematics(pos), t)
    _frozen(xs)
    return JointTrajectory(t, pos, vel, acc, x=xs, name=name)


# --------------------------------------------------------------------------------------------
# uniform time grids

#: How far apart the steps of a uniform time grid may be, relative to the largest |t| (or 1 s).
UNIFORM_TOL = 1e-9


def off_grid(t) -> int | None:
    """The first sample of the increasing times ``t`` (N,) that is off the uniform grid of
    their first step (to :data:`UNIFORM_TOL`), or ``None`` when the grid is uniform."""
    t = np.asarray(t, dtype=float)
    steps = np.diff(t)
    if steps.size == 0:
        return None
    off = np.flatnonzero(np.abs(steps - steps[0]) > UNIFORM_TOL * max(1.0, float(np.max(np.abs(t)))))
    return int(off[0]) + 1 if off.size else None


def resample(traj: JointTrajectory, t) -> JointTrajectory:
    """``traj`` at the times ``t`` (within its span) by the quintic Hermite interpolant of
    q, q̇, q̈ over each of its intervals: it passes through every sample with the sample's q̇
    and q̈, so it is twice continuously differentiable, and reproduces a polynomial motion of
    degree 5 exactly. The result has no x (its end effector)."""
    t = _check_times(t)
    src = np.asarray(traj.t, dtype=float)
    if t.size == 0 or t[0] < src[0] or t[-1] > src[-1]:
        raise ValueError(f"resample within [{src[0]:.9g}, {src[-1]:.9g}] s, the trajectory's span")
    i = np.clip(np.searchsorted(src, t, side="right") - 1, 0, src.size - 2)
    h = (src[i + 1] - src[i])[:, None]
    s = (t - src[i])[:, None] / h
    q, qd, qdd = (np.asarray(a, dtype=float) for a in (traj.q, traj.qd, traj.qdd))
    c0, c1, c2 = q[i], h * qd[i], 0.5 * h * h * qdd[i]
    p = q[i + 1] - (c0 + c1 + c2)  # what the cubic to quintic terms must add at s = 1
    v = h * qd[i + 1] - (c1 + 2.0 * c2)
    a = h * h * qdd[i + 1] - 2.0 * c2
    c3, c4, c5 = 10.0 * p - 4.0 * v + 0.5 * a, -15.0 * p + 7.0 * v - a, 6.0 * p - 3.0 * v + 0.5 * a
    pos = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
    vel = (c1 + s * (2.0 * c2 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)))) / h
    acc = (2.0 * c2 + s * (6.0 * c3 + s * (12.0 * c4 + s * 20.0 * c5))) / (h * h)
    _frozen(t, pos, vel, acc)
    return JointTrajectory(t, pos, vel, acc, name=traj.name)
