"""Geometric task-space paths: x(s), x′(s) = dx/ds and x″(s) on a path parameter s (m).

A :class:`Path` is a sequence of *strokes*, each run from rest to rest (a pick-and-place cycle
stops where it picks and where it places: the path reverses there). A stroke goes through its
waypoints on straight segments joined by *corner blends*:

* a straight segment is parameterised by its arc length (|x′| = 1, x″ = 0);
* a corner is replaced by a symmetric quintic Bézier curve B0…B5 tangent to both segments,
  with zero curvature at both ends (B0, B1, B2 on the incoming segment, B3, B4, B5 on the
  outgoing one), so that x, x′ **and** x″ are continuous along the stroke: the curvature is
  continuous (a circular arc would only be tangent-continuous, with a jump of curvature,
  hence of the actuator efforts at speed, where it meets the segments). Its one free shape
  parameter, the length ℓ of x′ at its ends in units of the setback e (the distance from the
  corner to where the blend starts), minimises the blend's peak curvature; the setback is
  then scaled so that the peak curvature is 1/``radius``. So ``radius`` is the smallest
  radius of curvature on the stroke; a 90° corner gets a setback of 1.17 ``radius`` (a
  circular fillet of the same radius: 1.0). On a blend s runs over [0, ℓ] and |x′| stays
  within a few per cent to 13 % (90°) of 1, so s is close to the arc length there too.
* ``radius=0`` leaves the corners sharp: the path then stops at each of them (one stroke per
  segment).

:func:`adept_cycle` builds the standard pick-and-place benchmark (25 mm up, 305 mm across,
25 mm down, and back) and checks that it lies in the working mode with a singularity margin
(:func:`check_path`). Everything is vectorised numpy.

Units: m; x3 points down, so *up* (towards the base) decreases x3.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from asymbot_rs import Path as _CorePath

from ..motion.trajectories import Tolerances
from ..robot.errors import ParameterError, WorkspaceError

__all__ = [
    "BLEND_SHARE",
    "MAX_TURN",
    "MIN_BLEND_INTERVALS",
    "Grid",
    "Path",
    "Stroke",
    "adept_cycle",
    "check_path",
    "polyline",
]

#: Largest turn between two segments that a blend takes (rad): a sharper turn, or a reversal,
#: must stop (split the path into strokes there).
MAX_TURN = math.radians(150.0)

#: Fewest grid intervals a planner's grid may put on one blend (see :meth:`Path.check_grid`).
MIN_BLEND_INTERVALS = 48

#: Share of a path's grid intervals that go to its corner blends (:meth:`Path.grid`).
BLEND_SHARE = 0.5

# the quintic Bézier blend in power form: p(σ) = Σ_k C[k] σ^k with C = _POWER @ B
_BINOMIAL = np.array([math.comb(5, i) for i in range(6)], dtype=float)
_POWER = np.array(
    [[_BINOMIAL[i] * math.comb(5 - i, k - i) * (-1.0) ** (k - i) if k >= i else 0.0 for i in range(6)]
     for k in range(6)]
)


def _norms(v: np.ndarray) -> np.ndarray:
    """|v| of each row of ``v`` (N, 3), summed in a fixed order (see :func:`_bezier`)."""
    return np.sqrt(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1] + v[:, 2] * v[:, 2])


def _bezier(control: np.ndarray, sigma: np.ndarray, length: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """x(s), x′(s), x″(s) of the blend with control points ``control`` (6, 3) at σ = s/ℓ.

    Every sum here and in the blend's shape is written out in a fixed order, with no BLAS
    product (whose order and use of FMA differ between CPUs): the shape search then takes the
    same steps on every CPU, and the Rust builder (``asymbot::plan::path``) gives the same
    numbers."""
    c = _POWER[:, 0, None] * control[0]  # (6, 3) power coefficients C = _POWER @ B
    for i in range(1, 6):
        c = c + _POWER[:, i, None] * control[i]
    sig = sigma[:, None]
    x = c[5]
    dx = 5.0 * c[5]
    ddx = 20.0 * c[5]
    for k in range(4, -1, -1):
        x = x * sig + c[k]
        if k >= 1:
            dx = dx * sig + k * c[k]
        if k >= 2:
            ddx = ddx * sig + k * (k - 1) * c[k]
    return x, dx / length, ddx / (length * length)


def _controls(corner: np.ndarray, d_in: np.ndarray, d_out: np.ndarray, setback: float, lam: float) -> np.ndarray:
    """B0…B5 of the blend at ``corner`` between unit directions d_in and d_out: B0, B5 at the
    setback, x′ = d_in, d_out and x″ = 0 at the ends with s over [0, lam·setback]."""
    e, ell = setback, lam * setback
    b0, b5 = corner - e * d_in, corner + e * d_out
    return np.array([b0, b0 + 0.2 * ell * d_in, b0 + 0.4 * ell * d_in,
                     b5 - 0.4 * ell * d_out, b5 - 0.2 * ell * d_out, b5])


def _peak_curvature(turn: float, lam: float, n: int = 2001) -> float:
    """Peak curvature of the blend of a turn by ``turn`` rad with setback 1 and shape ``lam``."""
    ctrl = _controls(np.zeros(3), np.array([1.0, 0.0, 0.0]), np.array([math.cos(turn), math.sin(turn), 0.0]), 1.0, lam)
    _, d, dd = _bezier(ctrl, np.linspace(0.0, 1.0, n), lam)
    cross = _norms(np.cross(d, dd))
    speed = _norms(d)
    return float(np.max(cross / (speed * speed * speed)))


@lru_cache(maxsize=256)
def _shape(turn: float) -> tuple[float, float]:
    """(λ, κ̂): the shape of least peak curvature for a turn by ``turn`` rad (golden-section
    search on λ in [0.3, 3]) and that peak curvature at setback 1 (the setback of a blend of
    radius r is κ̂ r)."""
    lo, hi = 0.3, 3.0
    g = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = hi - g * (hi - lo), lo + g * (hi - lo)
    fa, fb = _peak_curvature(turn, a, 401), _peak_curvature(turn, b, 401)
    for _ in range(40):
        if fa < fb:
            hi, b, fb = b, a, fa
            a = hi - g * (hi - lo)
            fa = _peak_curvature(turn, a, 401)
        else:
            lo, a, fa = a, b, fb
            b = lo + g * (hi - lo)
            fb = _peak_curvature(turn, b, 401)
    lam = 0.5 * (lo + hi)
    return lam, _peak_curvature(turn, lam, 20001)


@dataclass(frozen=True, eq=False)
class _Piece:
    """A straight segment (``control`` = (start, unit direction)) or a blend (``control`` =
    B0…B5) over [s0, s1] of its stroke's s."""

    s0: float
    s1: float
    control: np.ndarray
    blend: bool

    def evaluate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self.blend:
            return _bezier(self.control, (s - self.s0) / (self.s1 - self.s0), self.s1 - self.s0)
        start, d = self.control
        x = start + np.multiply.outer(s - self.s0, d)
        return x, np.broadcast_to(d, x.shape).copy(), np.zeros_like(x)

    def shifted(self, offset: np.ndarray) -> _Piece:
        c = self.control.copy()
        if self.blend:
            c += offset
        else:
            c[0] += offset
        return _Piece(self.s0, self.s1, c, self.blend)


def _points(points: Sequence[Sequence[float]] | np.ndarray) -> np.ndarray:
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or p.shape[0] < 2:
        raise ParameterError(f"waypoints must have shape (K, 3) with K >= 2, got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ParameterError("waypoints must be finite")
    return p


class Stroke:
    """One rest-to-rest move through ``points`` (K, 3) on straight segments joined by
    quintic corner blends whose smallest radius of curvature is ``radius`` (m, > 0); s runs
    over [0, :attr:`length`]. Collinear waypoints need no blend; a turn sharper than
    :data:`MAX_TURN` and a blend that does not fit its segments raise ``ParameterError``."""

    def __init__(self, points: Sequence[Sequence[float]] | np.ndarray, radius: float) -> None:
        p = _points(points)
        if not (math.isfinite(radius) and radius > 0.0):
            raise ParameterError(f"radius must be finite and > 0 within a stroke, got {radius}")
        seg = np.diff(p, axis=0)
        lengths = _norms(seg)
        if np.any(lengths <= 1e-12):
            i = int(np.argmax(lengths <= 1e-12))
            raise ParameterError(f"waypoints {i} and {i + 1} coincide")
        dirs = seg / lengths[:, None]
        setbacks = np.zeros(len(p))  # at each waypoint
        shapes: dict[int, float] = {}
        for k in range(1, len(p) - 1):
            a, b = dirs[k - 1], dirs[k]
            turn = math.acos(min(max(float(a[0] * b[0] + a[1] * b[1] + a[2] * b[2]), -1.0), 1.0))
            if turn <= 1e-9:
                continue
            if turn > MAX_TURN:
                raise ParameterError(
                    f"the path turns by {math.degrees(turn):.1f} degrees at waypoint {k} {p[k].tolist()}: more than "
                    f"{math.degrees(MAX_TURN):.0f} degrees needs a stop there (split it into strokes)"
                )
            lam, peak = _shape(turn)
            setbacks[k], shapes[k] = peak * radius, lam
        for k in range(len(lengths)):
            need = setbacks[k] + setbacks[k + 1]
            if need > lengths[k] * (1.0 + 1e-12):
                raise ParameterError(
                    f"corner blends of radius {radius:g} m need {need:.6g} m of segment {k} "
                    f"(waypoints {k} to {k + 1}), which is {lengths[k]:.6g} m long: use a smaller radius"
                )
        pieces: list[_Piece] = []
        s = 0.0
        for k in range(len(lengths)):
            a = p[k] + setbacks[k] * dirs[k]
            straight = lengths[k] - setbacks[k] - setbacks[k + 1]
            if straight > 1e-12:
                pieces.append(_Piece(s, s + straight, np.array([a, dirs[k]]), False))
                s += straight
            if k + 1 in shapes:
                lam = shapes[k + 1]
                ctrl = _controls(p[k + 1], dirs[k], dirs[k + 1], setbacks[k + 1], lam)
                pieces.append(_Piece(s, s + lam * setbacks[k + 1], ctrl, True))
                s += lam * setbacks[k + 1]
        self.points = p
        self.radius = float(radius)
        self._pieces = tuple(pieces)
        self._starts = np.array([q.s0 for q in pieces])
        self.length = s

    @classmethod
    def _from(cls, points: np.ndarray, radius: float, pieces: tuple[_Piece, ...], length: float) -> Stroke:
        self = cls.__new__(cls)
        self.points, self.radius, self._pieces, self.length = points, radius, pieces, length
        self._starts = np.array([q.s0 for q in pieces])
        return self

    @property
    def blends(self) -> tuple[tuple[float, float], ...]:
        """The [s0, s1] of each corner blend."""
        return tuple((q.s0, q.s1) for q in self._pieces if q.blend)

    def evaluate(self, s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """x(s), x′(s), x″(s) at ``s`` (N,) in [0, length] (clipped), each (N, 3)."""
        s = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, self.length)
        which = np.clip(np.searchsorted(self._starts, s, side="right") - 1, 0, len(self._pieces) - 1)
        x, xp, xpp = (np.empty((s.size, 3)) for _ in range(3))
        for i, piece in enumerate(self._pieces):
            sel = which == i
            if np.any(sel):
                x[sel], xp[sel], xpp[sel] = piece.evaluate(s[sel])
        return x, xp, xpp

    def arc_length(self) -> float:
        """The stroke's geometric length (m): ∫|x′| ds (Gauss–Legendre, 12 points a piece)."""
        nodes, weights = np.polynomial.legendre.leggauss(12)
        total = 0.0
        for q in self._pieces:
            h = 0.5 * (q.s1 - q.s0)
            _, d, _ = q.evaluate(q.s0 + h * (nodes + 1.0))
            total += h * float(weights @ np.linalg.norm(d, axis=1))
        return total

    def translated(self, offset: np.ndarray) -> Stroke:
        return Stroke._from(self.points + offset, self.radius, tuple(q.shifted(offset) for q in self._pieces),
                            self.length)


@dataclass(frozen=True, eq=False)
class Grid:
    """A path sampled for a planner: ``s`` (N,) with ``x``, ``xp``, ``xpp`` (N, 3) and the
    stroke of each point; ``pieces`` holds the number of points of each stroke (a stroke's
    last point and the next one's first are two points with the same x)."""

    s: np.ndarray
    stroke: np.ndarray
    x: np.ndarray
    xp: np.ndarray
    xpp: np.ndarray
    pieces: tuple[int, ...]


class Path:
    """Strokes one after the other, each from rest to rest: s runs over [0, :attr:`length`],
    stroke k over [starts[k], starts[k] + strokes[k].length]."""

    def __init__(self, strokes: Sequence[Stroke]) -> None:
        if not strokes:
            raise ParameterError("a path needs at least one stroke")
        for k in range(1, len(strokes)):
            gap = float(np.max(np.abs(strokes[k].points[0] - strokes[k - 1].points[-1])))
            if gap > 1e-12:
                raise ParameterError(f"stroke {k} starts {gap:.3g} m away from where stroke {k - 1} ends")
        self.strokes = tuple(strokes)
        lengths = np.array([s.length for s in self.strokes])
        self.starts = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
        self.length = float(lengths.sum())
        self._grids: dict[tuple[int, float], Grid] = {}  # grid() is asked for the same grid again and again
        self._core: _CorePath | None = None
        self._checked: list[tuple[object, Tolerances]] = []  # (mech, tolerances) that check_path accepted

    def arc_length(self) -> float:
        """The geometric length of the whole path (m)."""
        return float(sum(s.arc_length() for s in self.strokes))

    @property
    def start(self) -> np.ndarray:
        return self.strokes[0].points[0]

    def evaluate(self, s, stroke=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """x(s), x′(s), x″(s) (N, 3 each) at the path parameter ``s`` (N,); ``stroke`` (N,)
        says which stroke each s belongs to (default: a point where two strokes meet belongs
        to the later one)."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        if stroke is None:
            stroke = np.clip(np.searchsorted(self.starts, s, side="right") - 1, 0, len(self.strokes) - 1)
        stroke = np.broadcast_to(np.asarray(stroke), s.shape)
        x, xp, xpp = (np.empty((s.size, 3)) for _ in range(3))
        for k, st in enumerate(self.strokes):
            sel = stroke == k
            if np.any(sel):
                x[sel], xp[sel], xpp[sel] = st.evaluate(s[sel] - self.starts[k])
        return x, xp, xpp

    def grid(self, n: int, blend_share: float = BLEND_SHARE) -> Grid:
        """``n`` grid points, evenly spaced within each straight segment and within each
        blend; the blends get ``blend_share`` of the intervals (in proportion to their
        lengths; the segments the rest), since the efforts vary over a blend's few millimetres
        as they do over a segment's decimetres. Remembered: the same grid is returned again
        (its arrays are read-only)."""
        key = (n, blend_share)
        if key in self._grids:
            return self._grids[key]
        k = len(self.strokes)
        pieces = [(j, q) for j, st in enumerate(self.strokes) for q in st._pieces]
        least = len(pieces) + k  # an interval per segment and blend
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < least:
            raise ParameterError(f"grid must be an integer >= {least} (an interval per segment and blend), got {n!r}")
        if not (0.0 <= blend_share < 1.0):
            raise ParameterError(f"blend_share must be in [0, 1), got {blend_share}")
        lengths = np.array([q.s1 - q.s0 for _, q in pieces])
        blend = np.array([q.blend for _, q in pieces])
        share = blend_share if blend.any() else 0.0
        weight = np.where(blend, share / max(lengths[blend].sum(), 1e-300), (1.0 - share) / lengths[~blend].sum())
        ideal = (n - k) * lengths * weight / (lengths * weight).sum()
        count = np.maximum(1, np.floor(ideal).astype(int))
        order = np.argsort(count - ideal, kind="stable")  # the largest shortfalls first (ties: the earlier piece)
        count[order[: max(0, n - k - int(count.sum()))]] += 1
        while count.sum() > n - k:  # (only when short pieces were raised to 1)
            count[np.argmax(count)] -= 1
        # each segment and blend evaluated on its own points (its last one is the next one's first)
        rows: list[tuple[np.ndarray, ...]] = []
        counts = []
        for j in range(k):
            mine = [(q, c) for (jj, q), c in zip(pieces, count) if jj == j]
            for i, (q, c) in enumerate(mine):
                local = np.linspace(q.s0, q.s1, c + 1)[: None if i == len(mine) - 1 else -1]
                rows.append((self.starts[j] + local, np.full(local.size, j), *q.evaluate(local)))
            counts.append(int(sum(c for _, c in mine)) + 1)
        s, stroke, x, xp, xpp = (np.concatenate(parts) for parts in zip(*rows))
        for a in (s, stroke, x, xp, xpp):
            a.setflags(write=False)
        grid = Grid(s, stroke, x, xp, xpp, tuple(counts))
        self._grids[key] = grid
        return grid

    def check_grid(self, grid: Grid) -> None:
        """Raise ``ParameterError`` if a corner blend gets fewer than
        :data:`MIN_BLEND_INTERVALS` grid intervals: the efforts between grid points, which
        the planner does not see, would stray from the limits by more than about 1e-3
        (docs/planning.md). The message gives the smallest grid of :meth:`grid` that would do."""
        worst = self._coarsest_blend(grid)
        if worst is not None:
            k, s0, s1, intervals = worst
            lo, hi = grid.s.size, grid.s.size
            while self._coarsest_blend(self.grid(hi)) is not None:
                lo, hi = hi, 2 * hi
            while hi - lo > 1:
                mid = (lo + hi) // 2
                lo, hi = (lo, mid) if self._coarsest_blend(self.grid(mid)) is None else (mid, hi)
            raise ParameterError(
                f"the grid is too coarse for the corner radius {self.strokes[k].radius:g} m: the blend at "
                f"s = {self.starts[k] + s0:.6g}..{self.starts[k] + s1:.6g} m gets {intervals:.1f} grid "
                f"intervals, fewer than {MIN_BLEND_INTERVALS}: use a grid of {hi} points or more, or a larger "
                f"radius"
            )

    def _coarsest_blend(self, grid: Grid) -> tuple[int, float, float, float] | None:
        """(stroke, s0, s1, intervals) of the blend with the fewest grid intervals, if below
        :data:`MIN_BLEND_INTERVALS`."""
        worst = None
        for k, st in enumerate(self.strokes):
            local = grid.s[grid.stroke == k] - self.starts[k]
            h = np.diff(local)
            for s0, s1 in st.blends:
                eps = 1e-9 * (s1 - s0)
                over = (local[1:] > s0 + eps) & (local[:-1] < s1 - eps)  # the intervals that overlap the blend
                intervals = (s1 - s0) / h[over].max()
                if intervals < MIN_BLEND_INTERVALS * (1.0 - 1e-9) and (worst is None or intervals < worst[3]):
                    worst = (k, s0, s1, float(intervals))
        return worst

    def core(self) -> _CorePath:
        """The same path as an ``asymbot_rs.Path`` (the core's, which the smooth planner and
        the sampling of a plan evaluate), its values this path's to the last bit; made once."""
        if self._core is None:
            self._core = _CorePath._from_pieces(
                [(st.points, st.radius, [(q.s0, q.s1, q.control) for q in st._pieces]) for st in self.strokes])
        return self._core

    def checked_for(self, mech, tolerances: Tolerances | None = None) -> bool:
        """Whether :func:`check_path` accepted this path for this very ``mech`` and
        ``tolerances`` (the defaults if ``None``)."""
        tol = Tolerances() if tolerances is None else tolerances
        return any(m is mech and t == tol for m, t in self._checked)

    def __getstate__(self) -> dict:
        # the core's twin does not pickle (core() makes it again), and a copy is checked anew
        return {**self.__dict__, "_core": None, "_checked": []}

    def translated(self, offset: Sequence[float]) -> Path:
        """The same path moved by ``offset`` (m)."""
        o = np.asarray(offset, dtype=float).reshape(3)
        return Path([s.translated(o) for s in self.strokes])


def polyline(points: Sequence[Sequence[float]] | np.ndarray, radius: float = 0.0) -> Path:
    """A path through ``points`` (K, 3): one stroke with corner blends of ``radius`` (m), or,
    with ``radius=0``, one stroke per segment (a stop at each corner)."""
    p = _points(points)
    if not (math.isfinite(radius) and radius >= 0.0):
        raise ParameterError(f"radius must be finite and >= 0, got {radius}")
    if radius == 0.0:
        return Path([_segment(p[k], p[k + 1]) for k in range(len(p) - 1)])
    return Path([Stroke(p, radius)])


def _segment(a: np.ndarray, b: np.ndarray) -> Stroke:
    """A straight stroke from a to b."""
    d = b - a
    length = float(_norms(d[None])[0])
    if length <= 1e-12:
        raise ParameterError(f"waypoints {a.tolist()} and {b.tolist()} coincide")
    piece = _Piece(0.0, length, np.array([a, d / length]), False)
    return Stroke._from(np.array([a, b]), 0.0, (piece,), length)


#: The axes a cycle may run along.
AXES = {"x1": 0, "x2": 1}


def adept_cycle(
    at: Sequence[float] = (-0.1525, 0.0, 0.32),
    axis: str = "x1",
    height: float = 0.025,
    length: float = 0.305,
    radius: float = 0.01,
    *,
    mech=None,
    tolerances: Tolerances | None = None,
    check: bool = True,
) -> Path:
    """The Adept cycle from ``at`` (m): ``height`` up (towards the base, −x3), ``length``
    along +``axis`` ("x1" or "x2"), ``height`` down, and back the same way; two strokes (there
    and back), each from rest to rest, with corner blends of ``radius`` (m; 0 stops at the
    corners too). Starts and ends at ``at``.

    With ``check`` (the default) the path is sampled every 0.25 mm and refused
    (:func:`check_path`) where it leaves the working mode of ``mech`` (Table 1 if ``None``) or
    comes closer to a singularity than ``tolerances``.
    """
    a = np.asarray(at, dtype=float).reshape(-1)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ParameterError(f"at must be 3 finite coordinates, got {at!r}")
    if axis not in AXES:
        raise ParameterError(f"axis must be 'x1' or 'x2', got {axis!r}")
    for name, v in (("height", height), ("length", length)):
        if not (math.isfinite(v) and v > 0.0):
            raise ParameterError(f"{name} must be finite and > 0, got {v}")
    up = np.array([0.0, 0.0, -height])
    across = np.zeros(3)
    across[AXES[axis]] = length
    there = np.array([a, a + up, a + up + across, a + across])
    path = Path([*polyline(there, radius).strokes, *polyline(there[::-1], radius).strokes])
    if check:
        check_path(path, mech, tolerances)
    return path


def check_path(path: Path, mech=None, tolerances: Tolerances | None = None, spacing: float = 2.5e-4) -> None:
    """Sample ``path`` every ``spacing`` m of s and raise, naming s and x of the first bad
    point, ``WorkspaceError`` where the working mode of ``mech`` (Table 1 if ``None``) cannot
    reach it, else ``SingularityError`` where a singularity margin (the core's margins) is
    below ``tolerances`` (:class:`asymbot.trajectories.Tolerances`). Checked by the core
    (``asymbot_rs.Path.check``); the path remembers it (:meth:`Path.checked_for`), so that
    the planner does not check the margins again."""
    if mech is None:
        from ..robot.mechanism import Mechanism

        mech = Mechanism()
    tol = Tolerances() if tolerances is None else tolerances
    try:
        path.core().check(mech, tol.core_margins(), spacing)
    except WorkspaceError as exc:
        reach = max(float(np.max(np.abs(st.points[:, 0]))) for st in path.strokes)
        a2 = mech.params.a2
        if reach >= a2:
            exc.args = (f"{exc}; the path's waypoints reach |x1| = {reach:.6g} m >= a2 = {a2:g} m, where the distal "
                        f"bars cannot reach",)
        raise
    path._checked.append((mech, tol))
