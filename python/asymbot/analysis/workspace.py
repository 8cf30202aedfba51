"""Workspace and singularities of the 2RSS+PPaP mechanism, by discretization (the paper's
section 2 and its ref. [8]).

Every kinematic quantity comes from the compiled core in batch (``asymbot.Mechanism`` with
``errors="mask"``: the samples the core refuses are masked, not raised); this module only
samples grids and counts. The singularity measures are the core's margins
(``Mechanism.margins``), the one definition used everywhere.

Definitions (lengths in m):

* Projected onto the x2–x3 plane, the distal-bar constraints of eq. 1 are circles of radius
  ρ = √(a2² − x1²) about c2 = (l − L − a1 cos q2, a1 sin q2) and c3 = (L − l + a1 cos q3,
  a1 sin q3); the platform point x' = (x2, x3) is on both. In this notation
  det Jx = (x' − c2) × (x' − c3) (2-D cross product),
  Jq22 = a1 (x' − c2)·(sin q2, cos q2) and Jq33 = a1 (x' − c3)·(−sin q3, cos q3).
* The *working mode* is the one of the home pose q = (0, π/4, π/4): both elbows in the inverse
  kinematic branch with Jq22 > 0 and Jq33 > 0, and the platform on the forward-kinematic root
  with det Jx > 0 (docs/conventions.md).
* The *workspace* is the set of x reachable in the working mode with the parallelogram
  assembled (|x2| < a5) and the platform below the base plane (x3 > 0; without this the arms
  could fold up and carry the platform through the base to an almost mirror-image region above
  it, which ``below_base=False`` includes). Its boundary is made of det Jq = 0 (an arm fully
  stretched or folded, the paper's Fig. 3a), det Jx = 0 (the two distal bars parallel in
  projection, Fig. 3b), |x2| = a5 and x3 = 0. No joint limits, actuator strokes or collisions
  between bodies are modelled.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..robot.mechanism import Mechanism
from ..robot.params import Params

#: How the volume is estimated (for reports).
VOLUME_METHOD = (
    "cell count on a regular x-grid (cell centres, closed-form inverse kinematics, working-mode "
    "and |x2| < a5 tests), cross-checked by the change of variables V = ∫ |det Jq / det Jx| dq "
    "over a q-grid (midpoint rule, closed-form forward kinematics)"
)


def _p(p: Params | None) -> Params:
    return Params.paper() if p is None else p


def _rows(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(a, dtype=float).reshape(-1, 3))


def determinants(p: Params, margins: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """det Jx (m²), Jq22 and Jq33 (m²) and det Jq = Jq22·Jq33 (m⁴) from the core's margins
    (..., 4) (``Mechanism.margins``): the margins scaled back to their units."""
    a1a2, a22 = p.a1 * p.a2, p.a2 * p.a2
    det_jx, jq22, jq33 = margins[..., 0] * a22, margins[..., 1] * a1a2, margins[..., 2] * a1a2
    return det_jx, jq22, jq33, jq22 * jq33


@dataclass(frozen=True, eq=False)
class Classification:
    """Per-point tests of :func:`classify` (all arrays of the points' shape)."""

    q: np.ndarray  # (..., 3) inverse kinematics on the home elbow branch, either mode (NaN where unreachable)
    reachable: np.ndarray  # both arms reach: inside det Jq = 0
    assembled_mode: np.ndarray  # det Jx > 0: x is the working-mode root of its q
    parallelogram: np.ndarray  # |x2| < a5 (where reachable)
    below_base: np.ndarray  # x3 > 0
    det_jx: np.ndarray
    det_jq: np.ndarray

    @property
    def inside(self) -> np.ndarray:
        """In the workspace (platform below the base)."""
        return self.inside_any_side & self.below_base

    @property
    def inside_any_side(self) -> np.ndarray:
        """In the working mode with the parallelogram assembled, above or below the base."""
        return self.reachable & self.assembled_mode & self.parallelogram


def classify(p: Params, x: np.ndarray) -> Classification:
    """Which of the points x (..., 3) are in the workspace, and why not (all by the core:
    inverse kinematics in either assembly mode, then the margins at (q, x))."""
    x = np.asarray(x, dtype=float)
    shape = x.shape[:-1]
    mech = Mechanism(p)
    X = _rows(x)
    q, ok, _ = mech.inverse_kinematics(X, assembly="any", errors="mask")
    reach = np.asarray(ok)
    m, _, _ = mech.margins(q, X, errors="mask")
    det_jx, _, _, det_jq = determinants(p, m)
    with np.errstate(invalid="ignore"):
        mode = reach & (det_jx > 0.0)
        par = reach & (m[:, 3] > 0.0)  # sin θ_H > 0: |x2| < a5
    return Classification(
        q.reshape(shape + (3,)), reach.reshape(shape), mode.reshape(shape), par.reshape(shape),
        x[..., 2] > 0.0, det_jx.reshape(shape), det_jq.reshape(shape),
    )


# --------------------------------------------------------------------------------------------
# workspace and volume


def _bounds(p: Params) -> tuple[tuple[float, float], ...]:
    reach = p.a1 + p.a2
    return ((-p.a2, p.a2), (-p.a5, p.a5), (-reach, reach))


def _centres(lo: float, hi: float, n: int) -> np.ndarray:
    h = (hi - lo) / n
    return lo + h * (np.arange(n) + 0.5)


@dataclass(frozen=True, eq=False)
class Workspace:
    """The workspace sampled on a regular x-grid of cell centres ``x1``, ``x2``, ``x3`` (m):
    ``inside`` (n1, n2, n3) below the base, ``inside_any_side`` also above it; volumes in m³ by
    cell count (``volume``, ``volume_any_side``) and by the q-grid integral (``volume_q``,
    ``volume_q_any_side``); ``bounds`` of the box searched (m)."""

    x1: np.ndarray
    x2: np.ndarray
    x3: np.ndarray
    inside: np.ndarray
    inside_any_side: np.ndarray
    volume: float
    volume_any_side: float
    volume_q: float
    volume_q_any_side: float
    bounds: tuple[tuple[float, float], ...]
    method: str = VOLUME_METHOD

    def extent(self, any_side: bool = False) -> dict[str, tuple[float, float]]:
        """Smallest and largest coordinate of the inside cells, per axis (m)."""
        mask = self.inside_any_side if any_side else self.inside
        out = {}
        for i, (name, ax) in enumerate((("x1", self.x1), ("x2", self.x2), ("x3", self.x3))):
            other = tuple(j for j in range(3) if j != i)
            hit = mask.any(axis=other)
            out[name] = (float(ax[hit].min()), float(ax[hit].max())) if hit.any() else (math.nan, math.nan)
        return out


def volume_q_integral(p: Params | None = None, n: int = 160) -> tuple[float, float]:
    """Workspace volume (m³; below the base, and on either side) as ∫ |det(∂x/∂q)| dq =
    ∫ |det Jq / det Jx| dq over the working-mode q set (q1 ∈ (−a2, a2), q2, q3 over a full
    turn), midpoint rule with n² · n/2 cells.

    The working-mode map q -> x is one-to-one, so this is an estimate independent of the x-grid.
    The integrand has an integrable singularity at det Jx = 0, so it converges slowly (~1 %).
    """
    p = _p(p)
    n1 = max(n // 2, 4)
    q1 = _centres(-p.a2, p.a2, n1)
    ang = _centres(-math.pi, math.pi, n)
    cell = (2 * p.a2 / n1) * (2 * math.pi / n) ** 2
    below = either = 0.0
    Q2, Q3 = np.meshgrid(ang, ang, indexing="ij")
    mech = Mechanism(p)
    for a in q1:  # one q1 layer at a time keeps memory small
        q = _rows(np.stack([np.full_like(Q2, a), Q2, Q3], axis=-1))
        x, ok, _ = mech.forward_kinematics(q, errors="mask")
        m, _, _ = mech.margins(q, errors="mask")
        det_jx, jq22, jq33, det_jq = determinants(p, m)
        with np.errstate(invalid="ignore", divide="ignore"):
            keep = ok & (jq22 > 0) & (jq33 > 0) & (m[:, 3] > 0) & (det_jx > 0)
            dv = np.abs(det_jq / det_jx)
            either += float(np.sum(dv[keep]))
            below += float(np.sum(dv[keep & (x[:, 2] > 0)]))
    return below * cell, either * cell


def workspace(p: Params | None = None, n: int = 96, n_q: int = 160) -> Workspace:
    """Sample the workspace on an n × n × n grid over x1 ∈ [−a2, a2], x2 ∈ [−a5, a5],
    x3 ∈ [−(a1 + a2), a1 + a2] and estimate its volume two ways (see ``VOLUME_METHOD``;
    ``n_q = 0`` skips the q-grid integral)."""
    p = _p(p)
    b = _bounds(p)
    axes = [_centres(lo, hi, n) for lo, hi in b]
    X = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    c = classify(p, X)
    cell = math.prod((hi - lo) / n for lo, hi in b)
    inside, any_side = c.inside, c.inside_any_side
    vq = volume_q_integral(p, n_q) if n_q else (math.nan, math.nan)
    return Workspace(
        axes[0], axes[1], axes[2], inside, any_side,
        float(inside.sum()) * cell, float(any_side.sum()) * cell, vq[0], vq[1], b,
    )


# --------------------------------------------------------------------------------------------
# singularity maps


@dataclass(frozen=True, eq=False)
class SliceMap:
    """det Jx (m²) and det Jq (m⁴) over the plane x1 = ``x1`` (m) on the grid ``x2`` × ``x3``
    (2-D arrays, m), with the working-mode inverse kinematics; NaN where an arm cannot reach."""

    x1: float
    x2: np.ndarray
    x3: np.ndarray
    det_jx: np.ndarray
    det_jq: np.ndarray
    reachable: np.ndarray
    inside: np.ndarray


def singularity_slice(p: Params | None, x1: float, n: int = 241) -> SliceMap:
    """det Jx and det Jq over the slice x1 = const of the search box (see :func:`workspace`)."""
    p = _p(p)
    (_, _), (y0, y1), (z0, z1) = _bounds(p)
    pad = 0.02
    x2 = np.linspace(y0 - pad, y1 + pad, n)
    x3 = np.linspace(z0, z1, int(n * (z1 - z0) / (y1 - y0 + 2 * pad)) | 1)
    X2, X3 = np.meshgrid(x2, x3, indexing="xy")
    X = np.stack([np.full_like(X2, x1), X2, X3], axis=-1)
    c = classify(p, X)
    det_jx = np.where(c.reachable, c.det_jx, np.nan)
    det_jq = np.where(c.reachable, c.det_jq, np.nan)
    return SliceMap(float(x1), X2, X3, det_jx, det_jq, c.reachable, c.inside)


def trajectory_margins(p: Params, q: np.ndarray, x: np.ndarray | None = None) -> dict[str, float]:
    """Smallest det Jx and det Jq along a motion q (N, 3), each relative to its value at the
    home pose (``x``, the end effector at q, is not needed: the core's margins are at the
    working-mode x of q)."""
    mech = Mechanism(p)
    home = determinants(p, mech.margins([0.0, math.pi / 4, math.pi / 4]))
    det_jx, _, _, det_jq = determinants(p, mech.margins(_rows(q)))
    return {"min_det_jx_rel": float(np.min(det_jx) / home[0]), "min_det_jq_rel": float(np.min(det_jq) / home[3])}


# --------------------------------------------------------------------------------------------
# the paper's claim: det Jx = 0 "will occur only if a1 > a2"


def _arm_margin(p: Params, q: np.ndarray, x: np.ndarray) -> np.ndarray:
    """min(Jq22, Jq33)/a2² at the assemblies (q, x) (> 0: both arms in the working branch),
    from the core's margins; NaN where the core refuses (q, x)."""
    if len(q) == 0:
        return np.zeros(0)
    m, _, _ = Mechanism(p).margins(_rows(q), _rows(x), errors="mask")
    return np.minimum(m[:, 1], m[:, 2]) * (p.a1 / p.a2)


def _tangent_configurations(p: Params, x1: float, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Elbow angles (q2, q3) and platform point where the two distal-bar circles are tangent
    (|c3 − c2| = 2ρ, the distal bars collinear in projection: det Jx = 0), for q2 on an n-grid.
    Returns q (M, 3), x (M, 3) and min(Jq22, Jq33)/a2² there (> 0: inside the working mode)."""
    rho = math.sqrt(p.a2 * p.a2 - x1 * x1)
    q2 = np.linspace(-math.pi, math.pi, n, endpoint=False)
    c2 = np.stack([p.l - p.L - p.a1 * np.cos(q2), p.a1 * np.sin(q2)], axis=-1)
    o3 = np.array([p.L - p.l, 0.0])  # c3 runs on the circle |c3 − o3| = a1
    # intersect the circle about c2 with radius 2ρ and the circle about o3 with radius a1
    v = o3 - c2
    dist = np.linalg.norm(v, axis=1)
    R, r = 2.0 * rho, p.a1
    with np.errstate(invalid="ignore", divide="ignore"):
        a = (dist**2 + R * R - r * r) / (2 * dist)
        hh = np.sqrt(R * R - a * a)
        base = c2 + (a / dist)[:, None] * v
        perp = np.stack([-v[:, 1], v[:, 0]], axis=-1) / dist[:, None]
    qs, xs, margins = [], [], []
    for sign in (1.0, -1.0):
        c3 = base + sign * hh[:, None] * perp
        good = np.isfinite(c3).all(axis=1)
        q3 = np.arctan2(c3[:, 1], (c3[:, 0] - o3[0]))  # c3 − o3 = a1 (cos q3, sin q3)
        mid = 0.5 * (c2 + c3)
        q = np.stack([np.full_like(q2, x1), q2, q3], axis=-1)[good]
        x = np.stack([np.full_like(q2, x1), mid[:, 0], mid[:, 1]], axis=-1)[good]
        qs.append(q)
        xs.append(x)
        margins.append(_arm_margin(p, q, x))
    return np.concatenate(qs), np.concatenate(xs), np.concatenate(margins)


def _coincident_configurations(p: Params, x1: float, n: int = 721):
    """Both elbow circles coincide (c2 = c3: q2 = q3 = arccos(−(L − l)/a1), needs a1 ≥ |L − l|):
    det Jx = 0 wherever the platform is on the circle. Returns (q, x, margin) as above."""
    cq = -(p.L - p.l) / p.a1
    if abs(cq) > 1.0:
        empty = np.zeros((0, 3))
        return empty, empty, np.zeros(0)
    rho = math.sqrt(p.a2 * p.a2 - x1 * x1)
    qs, xs, ms = [], [], []
    for qe in (math.acos(cq), -math.acos(cq)):
        c = np.array([p.l - p.L - p.a1 * math.cos(qe), p.a1 * math.sin(qe)])
        alpha = np.linspace(-math.pi, math.pi, n, endpoint=False)
        x = np.stack([np.full_like(alpha, x1), c[0] + rho * np.cos(alpha), c[1] + rho * np.sin(alpha)], axis=-1)
        q = np.tile([x1, qe, qe], (n, 1))
        qs.append(q)
        xs.append(x)
        ms.append(_arm_margin(p, q, x))
    return np.concatenate(qs), np.concatenate(xs), np.concatenate(ms)


def det_jx_zero_in_working_mode(
    p: Params, x1_values: Sequence[float] = (0.0,), n: int = 4000, tol: float = 1e-6
) -> dict[str, Any]:
    """Whether det Jx = 0 occurs inside the working mode (Jq22, Jq33 > tol·a2², parallelogram
    assembled) on the planes x1 ∈ ``x1_values``, found by enumerating the configurations where
    det Jx = 0 (tangent and coincident distal-bar circles) rather than by sampling a grid.

    For each kind and plane: ``found`` (anywhere), ``found_below_base`` (with x3 > 0, i.e. in
    the workspace as defined here) and an example configuration.
    """
    out: dict[str, Any] = {"tangent": [], "coincident": []}
    for x1 in x1_values:
        for kind, (q, x, m) in (
            ("tangent", _tangent_configurations(p, float(x1), n)),
            ("coincident", _coincident_configurations(p, float(x1))),
        ):
            ok = (m > tol) & (np.abs(x[:, 1]) < p.a5)
            below = ok & (x[:, 2] > 0.0)
            entry: dict[str, Any] = {"x1": float(x1), "found": bool(ok.any()), "found_below_base": bool(below.any())}
            pick = below if below.any() else ok
            if pick.any():
                i = int(np.argmax(np.where(pick, m, -np.inf)))
                entry["example_q"] = [float(v) for v in q[i]]
                entry["example_x"] = [float(v) for v in x[i]]
                entry["margin"] = float(m[i])
            out[kind].append(entry)
    out["any"] = any(e["found"] for k in ("tangent", "coincident") for e in out[k])
    out["any_below_base"] = any(e["found_below_base"] for k in ("tangent", "coincident") for e in out[k])
    return out


def tangent_singularity_x1(p: Params, n_x1: int = 301, n: int = 2000) -> dict[str, float]:
    """Smallest |x1| at which the tangent singularity (distal bars collinear in projection,
    det Jx = 0) lies in the working mode, by scanning x1 ∈ [0, a2); beside the prediction of the
    geometry: the circles can be tangent with both arms in the working mode iff
    √(a2² − x1²) < a1 + |L − l|, i.e. |x1| > √(a2² − (a1 + |L − l|)²) (0 if a1 + |L − l| > a2)."""
    found = math.nan
    for x1 in np.linspace(0.0, p.a2, n_x1, endpoint=False):
        _, x, m = _tangent_configurations(p, float(x1), n)
        if np.any((m > 1e-6) & (np.abs(x[:, 1]) < p.a5)):
            found = float(x1)
            break
    s = p.a1 + abs(p.L - p.l)
    predicted = 0.0 if s > p.a2 * (1 + 1e-12) else math.sqrt(max(p.a2 * p.a2 - s * s, 0.0))
    return {"x1_found": found, "x1_predicted": predicted, "x1_step": p.a2 / n_x1}


def det_jx_study(p: Params | None = None, a1_values: Sequence[float] | None = None,
                 x1_values: Sequence[float] = (0.0,)) -> list[dict[str, Any]]:
    """Sweep a1 (other parameters of ``p`` kept) and report, per a1, whether det Jx = 0 occurs in
    the working mode (tangent or coincident circles; anywhere and below the base) on the planes
    ``x1_values``, beside the paper's condition a1 > a2 and the conditions the geometry gives at
    x1 = 0: tangent bars need a1 + |L − l| > a2, coincident elbows a1 ≥ |L − l| (and L ≠ l)."""
    p = _p(p)
    values = np.round(np.linspace(0.05, 0.5, 19), 4) if a1_values is None else a1_values
    rows = []
    for a1 in values:
        try:
            pa = p.replace(a1=float(a1))
        except ValueError:
            continue
        r = det_jx_zero_in_working_mode(pa, x1_values)
        rows.append(
            {
                "a1": float(a1),
                "paper_condition_a1_gt_a2": bool(pa.a1 > pa.a2),
                "tangent_condition": bool(pa.a1 + abs(pa.L - pa.l) > pa.a2 * (1 + 1e-12)),
                "coincident_condition": bool(pa.a1 >= abs(pa.L - pa.l) and pa.L != pa.l),
                "tangent_found": any(e["found"] for e in r["tangent"]),
                "tangent_found_below_base": any(e["found_below_base"] for e in r["tangent"]),
                "coincident_found": any(e["found"] for e in r["coincident"]),
                "coincident_found_below_base": any(e["found_below_base"] for e in r["coincident"]),
            }
        )
    return rows
