"""asymbot.paths: straight segments and quintic corner blends, continuous to the second
derivative; the Adept cycle and its checks; the planner's grid; the Rust builders
(asymbot_rs.Path) give the same paths and grids."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import asymbot_rs
from asymbot import paths
from asymbot.errors import ParameterError, SingularityError, WorkspaceError
from asymbot.trajectories import Tolerances

CORNERS = np.array([[0.0, 0.0, 0.3], [0.0, 0.0, 0.27], [0.2, 0.0, 0.27], [0.25, 0.08, 0.3], [0.1, 0.1, 0.33]])


def curvature(xp: np.ndarray, xpp: np.ndarray) -> np.ndarray:
    return np.linalg.norm(np.cross(xp, xpp), axis=1) / np.linalg.norm(xp, axis=1) ** 3


@pytest.mark.parametrize("radius", [0.004, 0.01])
def test_a_stroke_is_continuous_to_the_curvature(radius: float) -> None:
    st = paths.Stroke(CORNERS, radius)
    # every joint between a segment and a blend: x, x' and x'' agree from both sides
    joints = sorted({b for blend in st.blends for b in blend})
    assert len(joints) == 2 * 3
    eps = 1e-12
    for s in joints:
        left, right = st.evaluate([s - eps]), st.evaluate([s + eps])
        for a, b, scale in zip(left, right, (1e-11, 1e-9, 1e-6 / radius)):
            assert np.max(np.abs(a - b)) < scale, (s, a, b)
    # the ends and the waypoints
    x, xp, xpp = st.evaluate([0.0, st.length])
    np.testing.assert_allclose(x, CORNERS[[0, -1]], atol=1e-15)
    # straight parts: unit speed, no curvature; blends: curvature 0 at their ends
    s = np.linspace(0.0, st.length, 20001)
    x, xp, xpp = st.evaluate(s)
    on_blend = np.zeros(s.size, bool)
    for b0, b1 in st.blends:
        on_blend |= (s > b0) & (s < b1)
    np.testing.assert_allclose(np.linalg.norm(xp[~on_blend], axis=1), 1.0, atol=1e-14)
    assert np.max(np.abs(xpp[~on_blend])) == 0.0
    # x' and x'' are the derivatives of x (central differences on the fine grid)
    h = s[1] - s[0]
    np.testing.assert_allclose(np.gradient(x, h, axis=0)[1:-1], xp[1:-1], atol=4.0 * (h / radius) ** 2)
    np.testing.assert_allclose(np.gradient(xp, h, axis=0)[2:-2], xpp[2:-2], atol=0.05 / radius)


@pytest.mark.parametrize("turn", [30.0, 90.0, 135.0])
def test_the_radius_is_the_smallest_radius_of_curvature(turn: float) -> None:
    a = math.radians(turn)
    points = [[0.0, 0.0, 0.3], [0.1, 0.0, 0.3], [0.1 + 0.1 * math.cos(a), 0.1 * math.sin(a), 0.3]]
    st = paths.Stroke(points, 0.01)
    (b0, b1), = st.blends
    _, xp, xpp = st.evaluate(np.linspace(b0, b1, 20001))
    assert np.max(curvature(xp, xpp)) == pytest.approx(100.0, rel=1e-6)
    # |x'| stays near 1 on the blend: s is close to the arc length there too
    speed = np.linalg.norm(xp, axis=1)
    assert 0.85 < speed.min() and speed.max() < 1.25


def test_lengths_and_translation() -> None:
    line = paths.polyline([[0.0, 0.0, 0.3], [0.1, 0.05, 0.3]])
    assert line.arc_length() == pytest.approx(math.hypot(0.1, 0.05), rel=1e-14)
    p = paths.adept_cycle(radius=0.01)
    assert len(p.strokes) == 2 and p.starts[1] == p.strokes[0].length
    # shorter than the polyline (0.71 m) by what the four corners cut
    assert 0.68 < p.arc_length() < 0.71
    moved = p.translated((0.01, -0.02, 0.0))
    s = np.linspace(0.0, p.length, 77)
    np.testing.assert_allclose(moved.evaluate(s)[0], p.evaluate(s)[0] + [0.01, -0.02, 0.0], atol=1e-15)
    np.testing.assert_allclose(moved.evaluate(s)[2], p.evaluate(s)[2], atol=1e-9)
    # sharp corners: a stop at each, one stroke per segment
    assert len(paths.polyline(CORNERS, 0.0).strokes) == 4


def test_the_adept_cycle_goes_up_across_down_and_back() -> None:
    at = np.array([-0.1525, 0.0, 0.32])
    p = paths.adept_cycle(at, "x1", radius=0.01)
    there, back = p.strokes
    np.testing.assert_allclose(there.points, [at, at + [0, 0, -0.025], at + [0.305, 0, -0.025], at + [0.305, 0, 0]])
    np.testing.assert_allclose(back.points, there.points[::-1])
    x, _, _ = p.evaluate([0.0, p.length])
    np.testing.assert_allclose(x, [at, at], atol=1e-15)
    # it leaves upwards (x3 decreasing: towards the base) and comes back down
    _, xp, _ = p.evaluate([0.0, p.length])
    np.testing.assert_allclose(xp, [[0, 0, -1], [0, 0, 1]], atol=1e-15)
    q = paths.adept_cycle((0.0, -0.1525, 0.32), "x2", radius=0.01)
    np.testing.assert_allclose(q.strokes[0].points[2], [0.0, 0.1525, 0.295])


def test_the_adept_cycle_is_refused_where_it_does_not_fit() -> None:
    with pytest.raises(WorkspaceError) as info:
        paths.adept_cycle((0.0, 0.0, 0.32), "x1")
    msg = str(info.value)
    # the first point refused is named; the cycle reaches x1 = 0.305 > a2 = 0.3 at its far end
    assert "s = 0.29" in msg and "x = (0.27" in msg and "|x1| = 0.305 m >= a2 = 0.3 m" in msg, msg
    # a demanding margin makes the Table 1 cycle too near a singularity
    with pytest.raises(SingularityError, match="det Jx"):
        paths.adept_cycle((-0.1525, 0.0, 0.32), "x1", tolerances=Tolerances(det_jx=0.7))
    # without the check it is built, for a planner that checks its own grid
    assert paths.adept_cycle((0.0, 0.0, 0.32), check=False).length > 0.0


@pytest.mark.parametrize(
    "kwargs,word",
    [
        (dict(radius=0.03), "smaller radius"),  # the blend needs more than the 25 mm rise
        (dict(radius=-0.01), "radius"),
        (dict(radius=math.nan), "radius"),
        (dict(axis="x3"), "axis"),
        (dict(height=0.0), "height"),
        (dict(length=math.inf), "length"),
        (dict(at=(0.0, 0.0)), "at"),
        (dict(at=(0.0, math.nan, 0.3)), "at"),
    ],
)
def test_bad_cycles_are_refused(kwargs: dict, word: str) -> None:
    with pytest.raises(ParameterError, match=word):
        paths.adept_cycle(**kwargs)


def test_a_reversal_needs_a_stop() -> None:
    with pytest.raises(ParameterError, match="split it into strokes"):
        paths.Stroke([[0, 0, 0.3], [0.1, 0, 0.3], [0.0, 0.001, 0.3]], 0.001)
    with pytest.raises(ParameterError, match="coincide"):
        paths.polyline([[0, 0, 0.3], [0, 0, 0.3]])


def test_the_grid_puts_points_on_the_blends_and_refuses_too_few() -> None:
    p = paths.adept_cycle(radius=0.01)
    g = p.grid(1000)
    assert g.s.size == 1000 and sum(g.pieces) == 1000 and g.pieces == (500, 500)
    # each stroke starts and ends on a grid point, the reversal twice (once a stroke)
    assert g.s[0] == 0.0 and g.s[499] == g.s[500] == p.starts[1] and g.s[-1] == p.length
    blend = np.zeros(g.s.size - 1, bool)
    for k, st in enumerate(p.strokes):
        for b0, b1 in st.blends:
            mid = 0.5 * (g.s[1:] + g.s[:-1]) - p.starts[k]
            blend |= (g.stroke[1:] == k) & (g.stroke[:-1] == k) & (mid > b0) & (mid < b1)
    assert abs(blend.sum() / (g.s.size - 2) - paths.BLEND_SHARE) < 0.01
    p.check_grid(g)
    with pytest.raises(ParameterError, match="too coarse") as info:
        p.check_grid(p.grid(200))
    need = int(str(info.value).split("use a grid of ")[1].split()[0])
    p.check_grid(p.grid(need))
    with pytest.raises(ParameterError, match="too coarse"):
        p.check_grid(p.grid(need - 1))
    for bad in (5, 2.5, True):
        with pytest.raises(ParameterError, match="grid"):
            p.grid(bad)  # type: ignore[arg-type]


# --------------------------------------------------------------------------------------------
# the Rust builders (asymbot_rs.Path, asymbot::plan::path) give the same paths and grids


RUST_CASES = {
    "adept-x1": (lambda: paths.adept_cycle(radius=0.01), lambda: asymbot_rs.Path.adept_cycle()),
    "adept-x2-2mm": (lambda: paths.adept_cycle((0.0, -0.1525, 0.32), "x2", 0.02, 0.25, 0.002, check=False),
                     lambda: asymbot_rs.Path.adept_cycle((0.0, -0.1525, 0.32), "x2", 0.02, 0.25, 0.002)),
    "adept-sharp": (lambda: paths.adept_cycle(radius=0.0), lambda: asymbot_rs.Path.adept_cycle(radius=0.0)),
    "corners-4mm": (lambda: paths.polyline(CORNERS, 0.004), lambda: asymbot_rs.Path(CORNERS, 0.004)),
    "corners-10mm": (lambda: paths.polyline(CORNERS, 0.01), lambda: asymbot_rs.Path(CORNERS, 0.01)),
    "corners-sharp": (lambda: paths.polyline(CORNERS), lambda: asymbot_rs.Path(CORNERS)),
}


def agree(a, b, scale: float) -> None:
    """a and b within 1e-12 of ``scale``, the path's largest value of that quantity."""
    assert np.shape(a) == np.shape(b)
    assert np.max(np.abs(np.asarray(a) - np.asarray(b)), initial=0.0) <= 1e-12 * scale


@pytest.mark.parametrize("case", RUST_CASES)
@pytest.mark.parametrize("n,share", [(1000, paths.BLEND_SHARE), (401, paths.BLEND_SHARE), (1000, 0.2)])
def test_the_rust_grid_is_the_python_grid(case: str, n: int, share: float) -> None:
    py, rs = (make() for make in RUST_CASES[case])
    g = py.grid(n, share)
    s, stroke, x, xp, xpp, pieces = rs.grid(n, share)
    assert pieces == g.pieces and stroke.tolist() == g.stroke.tolist()
    agree(s, g.s, py.length)
    for mine, theirs in ((x, g.x), (xp, g.xp), (xpp, g.xpp)):
        agree(mine, theirs, float(np.max(np.abs(theirs))))


@pytest.mark.parametrize("case", RUST_CASES)
def test_the_rust_path_is_the_python_path(case: str) -> None:
    py, rs = (make() for make in RUST_CASES[case])
    assert len(rs.starts) == len(py.strokes)
    agree(rs.starts, py.starts, py.length)
    agree(rs.length, py.length, py.length)
    agree(rs.stroke_lengths, [st.length for st in py.strokes], py.length)
    assert rs.radii == tuple(st.radius for st in py.strokes)
    for mine, st in zip(rs.points, py.strokes):
        np.testing.assert_array_equal(mine, st.points)
    for mine, st in zip(rs.blends, py.strokes):
        agree(mine, st.blends, py.length)
    assert rs.arc_length() == pytest.approx(py.arc_length(), rel=1e-13)
    # anywhere on the path, with the stroke given or found (a joint belongs to the later one)
    s = np.concatenate([np.linspace(-0.01, py.length + 0.01, 2001), py.starts])
    x, xp, xpp = py.evaluate(s)
    mine = rs.evaluate(s)
    for a, b in zip(mine, (x, xp, xpp)):
        agree(a, b, float(np.max(np.abs(b))))
    stroke = np.zeros(s.size, int)
    for a, b in zip(rs.evaluate(s, stroke), py.evaluate(s, stroke)):
        agree(a, b, float(np.max(np.abs(b))))
    one = rs.evaluate(float(s[7]), 0)
    assert one[0].shape == (3,) and np.allclose(one[0], py.evaluate([s[7]], [0])[0][0], rtol=0.0, atol=1e-15)
    moved = rs.translated((0.01, -0.02, 0.0))
    agree(moved.grid(500)[2], py.translated((0.01, -0.02, 0.0)).grid(500).x, 0.5)


@pytest.mark.parametrize("case", RUST_CASES)
def test_a_python_path_has_its_twin_in_the_core(case: str) -> None:
    """Path.core(), which the core's smooth planner and a plan's sampling evaluate, gives this
    path's values to the last bit, translated paths too."""
    py = RUST_CASES[case][0]()
    for path in (py, py.translated((0.013, -0.021, 0.004))):
        core = path.core()
        assert core is path.core()
        s = np.concatenate([np.linspace(-0.01, path.length + 0.01, 4001), path.starts])
        stroke = np.clip(np.searchsorted(path.starts, s, side="right") - 1, 0, len(path.strokes) - 1)
        for a, b in zip(core.evaluate(s, stroke), path.evaluate(s, stroke)):
            np.testing.assert_array_equal(a, b)
        assert core.length == path.length and core.starts == tuple(path.starts)
    with pytest.raises(asymbot_rs.AsymbotError, match="pieces"):
        asymbot_rs.Path._from_pieces([(np.zeros((2, 3)), 0.0, [(0.0, 0.0, np.zeros((2, 3)))])])


def test_the_rust_builders_refuse_what_python_refuses() -> None:
    p, r = paths.adept_cycle(radius=0.01), asymbot_rs.Path.adept_cycle()
    # the same grid is named as the smallest that would do
    with pytest.raises(ParameterError, match="too coarse") as theirs:
        p.check_grid(p.grid(200))
    with pytest.raises(ParameterError, match="too coarse") as mine:
        r.check_grid(200)
    need = [re.search(r"corner radius 0\.01 m: .* use a grid of (\d+) points", str(e.value)) for e in (mine, theirs)]
    assert need[0] and need[1] and need[0][1] == need[1][1], (mine.value, theirs.value)
    r.check_grid(1000)
    bad = [
        (dict(radius=0.03), "smaller radius"),
        (dict(radius=-0.01), "radius"),
        (dict(axis="x3"), "axis"),
        (dict(height=0.0), "height"),
        (dict(length=math.inf), "length"),
    ]
    for kwargs, word in bad:
        with pytest.raises(ParameterError, match=word):
            asymbot_rs.Path.adept_cycle(**kwargs)  # type: ignore[arg-type]
    with pytest.raises(asymbot_rs.AsymbotError, match=r"at\[1\] = NaN is not finite"):
        asymbot_rs.Path.adept_cycle((0.0, math.nan, 0.3))
    with pytest.raises(ParameterError, match="split it into strokes"):
        asymbot_rs.Path([[0, 0, 0.3], [0.1, 0, 0.3], [0.0, 0.001, 0.3]], 0.001)
    with pytest.raises(ParameterError, match="coincide"):
        asymbot_rs.Path([[0, 0, 0.3], [0, 0, 0.3]])
    with pytest.raises(ParameterError, match="at least 2 waypoints"):
        asymbot_rs.Path([[0, 0, 0.3]])
    with pytest.raises(ParameterError, match=r"grid must be an integer >= 12 .*got 5"):
        r.grid(5)
    with pytest.raises(ParameterError, match="sample 1: parameter s = NaN must be finite"):
        r.evaluate([0.0, math.nan])
    with pytest.raises(ParameterError, match="stroke"):
        r.evaluate(0.0, 2)
