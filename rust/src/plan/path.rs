//! Geometric task-space paths x(s), x′(s) = dx/ds, x″(s) on a path parameter s (m), and
//! their grid for the [`Planner`](super::Planner) (docs/planning.md, "Paths"; the same
//! builders as Python's `asymbot.paths`, which give the same grid).
//!
//! A [`Path`] is a sequence of [`Stroke`]s, each run from rest to rest (a pick-and-place
//! cycle stops where it picks and where it places: the path reverses there). A stroke goes
//! through its waypoints on straight segments joined by corner blends ([`Piece`]):
//!
//! - a straight segment is parameterised by its arc length (|x′| = 1, x″ = 0);
//! - a corner is replaced by a symmetric quintic Bézier curve B0…B5 tangent to both segments,
//!   with zero curvature at both ends (B0, B1, B2 on the incoming segment, B3, B4, B5 on the
//!   outgoing one), so that x, x′ and x″ are continuous along the stroke. Its one free shape
//!   parameter λ, the length of x′ at its ends in units of the setback e (the distance from
//!   the corner to where the blend starts), minimises the blend's peak curvature
//!   (golden-section search); the setback is then scaled so that the peak curvature is
//!   1/`radius`: `radius` is the smallest radius of curvature on the stroke. On a blend s
//!   runs over [0, λe], close to its arc length;
//! - a radius of 0 ([`polyline`]) leaves the corners sharp: the path stops at each (one
//!   stroke per segment).
//!
//! Every sum is written out in a fixed order (and the grid's sums in numpy's pairwise
//! order), with no fused multiply-add, so that the numbers are those of `asymbot.paths` on
//! every CPU: the shape search takes the same steps, the grid gets the same points.
//!
//! ```
//! use asymbot::plan::path::{adept_cycle, Axis};
//! use asymbot::plan::{Limits, MarginLimits, Planner};
//! use asymbot::{Mechanism, Model, Params};
//! use nalgebra::Vector3;
//!
//! let cycle = adept_cycle(Vector3::new(-0.1525, 0.0, 0.32), Axis::X1, 0.025, 0.305, 0.01)?;
//! let grid = cycle.grid(1000, asymbot::plan::path::BLEND_SHARE)?;
//! cycle.check_grid(&grid)?;
//! let limits = Limits::efforts([60.0, 15.0, 15.0])?;
//! let mut planner = Planner::new(Mechanism::new(Params::paper()), Model::Distributed, limits, MarginLimits::default());
//! let time = planner.plan(&grid.task_path())?;
//! assert!((time - 0.4231).abs() < 1e-4); // README.md
//! # Ok::<(), asymbot::Error>(())
//! ```

use nalgebra::Vector3;

use super::TaskPath;
use crate::error::Error;

/// Largest turn between two segments that a blend takes (rad), 150°: a sharper turn, or a
/// reversal, must stop (split the path into strokes there).
pub const MAX_TURN: f64 = 150f64.to_radians();

/// Fewest grid intervals a planner's grid may put on one blend ([`Path::check_grid`]): with
/// fewer, the efforts between grid points stray from the limits by more than about 1e-3
/// (docs/planning.md, "Discretisation").
pub const MIN_BLEND_INTERVALS: usize = 48;

/// Share of a path's grid intervals that go to its corner blends ([`Path::grid`]).
pub const BLEND_SHARE: f64 = 0.5;

/// Waypoints closer than this (m) coincide; straight parts shorter than this are left out.
const TINY: f64 = 1e-12;

/// Turns below this (rad) need no blend.
const STRAIGHT: f64 = 1e-9;

/// The quintic Bernstein basis in power form: B(σ) = Σ_k C_k σ^k with C_k = Σ_i POWER\[k\]\[i\] B_i.
const POWER: [[f64; 6]; 6] = [
    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [-5.0, 5.0, 0.0, 0.0, 0.0, 0.0],
    [10.0, -20.0, 10.0, 0.0, 0.0, 0.0],
    [-10.0, 30.0, -30.0, 10.0, 0.0, 0.0],
    [5.0, -20.0, 30.0, -20.0, 5.0, 0.0],
    [-1.0, 5.0, -10.0, 10.0, -5.0, 1.0],
];

/// x, x′ = dx/ds and x″ at one s of a path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathPoint {
    /// x(s) (m)
    pub x: Vector3<f64>,
    /// x′(s)
    pub xp: Vector3<f64>,
    /// x″(s) (1/m)
    pub xpp: Vector3<f64>,
}

/// |v| with the squares added in a fixed order.
fn norm(v: &Vector3<f64>) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// numpy's sum of `v` (its pairwise summation: blocks of 8 partial sums), so that the grid's
/// shares round as in `asymbot.paths`.
fn pairwise_sum(v: &[f64]) -> f64 {
    let n = v.len();
    if n < 8 {
        v.iter().fold(0.0, |a, b| a + b)
    } else if n <= 128 {
        let mut r: [f64; 8] = core::array::from_fn(|j| v[j]);
        let whole = n - n % 8;
        for block in v[8..whole].chunks_exact(8) {
            for (r, b) in r.iter_mut().zip(block) {
                *r += b;
            }
        }
        let res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        v[whole..].iter().fold(res, |a, b| a + b)
    } else {
        let half = n / 2 - (n / 2) % 8;
        pairwise_sum(&v[..half]) + pairwise_sum(&v[half..])
    }
}

/// The power-form coefficients C_k of the blend with control points `b`.
fn power_form(b: &[Vector3<f64>; 6]) -> [Vector3<f64>; 6] {
    POWER.map(|p| (1..6).fold(b[0] * p[0], |c, i| c + b[i] * p[i]))
}

/// x′ and x″ (and x, with `position`) of the blend of power coefficients `c` at σ, where s
/// runs over [0, `length`]: Horner's scheme on B(σ), B′(σ)/ℓ, B″(σ)/ℓ².
fn bezier(c: &[Vector3<f64>; 6], sigma: f64, length: f64, position: bool) -> PathPoint {
    let (mut x, mut dx, mut ddx) = (c[5], c[5] * 5.0, c[5] * 20.0);
    for k in (0..5).rev() {
        if position {
            x = x * sigma + c[k];
        }
        if k >= 1 {
            dx = dx * sigma + c[k] * k as f64;
        }
        if k >= 2 {
            ddx = ddx * sigma + c[k] * (k * (k - 1)) as f64;
        }
    }
    PathPoint { x, xp: dx / length, xpp: ddx / (length * length) }
}

/// B0…B5 of the blend at `corner` between the unit directions `d_in` and `d_out`: B0, B5 at
/// the setback e, x′ = d_in, d_out and x″ = 0 at the ends, s over [0, λe].
fn controls(corner: Vector3<f64>, d_in: Vector3<f64>, d_out: Vector3<f64>, e: f64, lambda: f64) -> [Vector3<f64>; 6] {
    let ell = lambda * e;
    let (b0, b5) = (corner - d_in * e, corner + d_out * e);
    [b0, b0 + d_in * (0.2 * ell), b0 + d_in * (0.4 * ell), b5 - d_out * (0.4 * ell), b5 - d_out * (0.2 * ell), b5]
}

/// The values numpy's `linspace(a, b, n)` gives: a + i·((b − a)/(n − 1)), the last one b.
fn linspace(a: f64, b: f64, n: usize) -> impl Iterator<Item = f64> {
    let step = (b - a) / (n - 1) as f64;
    (0..n).map(move |i| if i + 1 == n { b } else { i as f64 * step + a })
}

/// Peak curvature |x′ × x″|/|x′|³ of the blend of a turn by `turn` rad with setback 1 and
/// shape λ, over `n` points evenly spaced in σ.
fn peak_curvature(turn: f64, lambda: f64, n: usize) -> f64 {
    let b = controls(Vector3::zeros(), Vector3::x(), Vector3::new(turn.cos(), turn.sin(), 0.0), 1.0, lambda);
    let c = power_form(&b);
    linspace(0.0, 1.0, n).fold(f64::NEG_INFINITY, |peak, sigma| {
        let PathPoint { xp: d, xpp: dd, .. } = bezier(&c, sigma, lambda, false);
        // the cross product's components as numpy's cross computes them
        let cross = Vector3::new(d[1] * dd[2] - d[2] * dd[1], d[2] * dd[0] - d[0] * dd[2], d[0] * dd[1] - d[1] * dd[0]);
        let speed = norm(&d);
        peak.max(norm(&cross) / (speed * speed * speed))
    })
}

/// (λ, κ̂): the shape of least peak curvature for a turn by `turn` rad (golden-section search
/// on λ in [0.3, 3], 40 steps, the curvature on 401 points) and that peak curvature at
/// setback 1 (on 20001 points): a blend of radius r has the setback κ̂ r.
fn shape(turn: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (0.3, 3.0);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut fa, mut fb) = (peak_curvature(turn, a, 401), peak_curvature(turn, b, 401));
    for _ in 0..40 {
        if fa < fb {
            (hi, b, fb) = (b, a, fa);
            a = hi - g * (hi - lo);
            fa = peak_curvature(turn, a, 401);
        } else {
            (lo, a, fa) = (a, b, fb);
            b = lo + g * (hi - lo);
            fb = peak_curvature(turn, b, 401);
        }
    }
    let lambda = 0.5 * (lo + hi);
    (lambda, peak_curvature(turn, lambda, 20001))
}

/// One piece of a stroke over [s0, s1] of its s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Piece {
    /// A straight segment: x = start + (s − s0)·dir, |dir| = 1.
    Segment {
        /// where it starts on the stroke's s (m)
        s0: f64,
        /// where it ends (m)
        s1: f64,
        /// x at s0 (m)
        start: Vector3<f64>,
        /// its unit direction
        dir: Vector3<f64>,
    },
    /// A corner blend: the quintic Bézier curve of `control` at σ = (s − s0)/(s1 − s0).
    Blend {
        /// where it starts on the stroke's s (m)
        s0: f64,
        /// where it ends (m)
        s1: f64,
        /// B0…B5 (m)
        control: [Vector3<f64>; 6],
    },
}

impl Piece {
    /// [s0, s1].
    pub fn span(&self) -> (f64, f64) {
        match *self {
            Piece::Segment { s0, s1, .. } | Piece::Blend { s0, s1, .. } => (s0, s1),
        }
    }

    /// Whether it is a corner blend.
    pub fn is_blend(&self) -> bool {
        matches!(self, Piece::Blend { .. })
    }

    /// x, x′, x″ at `s` of the stroke (not clipped to the piece).
    pub fn evaluate(&self, s: f64) -> PathPoint {
        match self {
            Piece::Segment { s0, start, dir, .. } => {
                PathPoint { x: start + dir * (s - s0), xp: *dir, xpp: Vector3::zeros() }
            }
            Piece::Blend { s0, s1, control } => {
                let length = s1 - s0;
                bezier(&power_form(control), (s - s0) / length, length, true)
            }
        }
    }

    /// The same piece moved by `offset` (m).
    fn translated(&self, offset: &Vector3<f64>) -> Piece {
        match *self {
            Piece::Segment { s0, s1, start, dir } => Piece::Segment { s0, s1, start: start + offset, dir },
            Piece::Blend { s0, s1, control } => Piece::Blend { s0, s1, control: control.map(|b| b + offset) },
        }
    }
}

/// One rest-to-rest move through its waypoints on straight segments joined by quintic corner
/// blends whose smallest radius of curvature is `radius` (0 for a single straight segment);
/// s runs over [0, length].
#[derive(Clone, Debug, PartialEq)]
pub struct Stroke {
    points: Vec<Vector3<f64>>,
    radius: f64,
    pieces: Vec<Piece>,
    length: f64,
}

/// `Err` unless there are two waypoints or more, all finite.
fn check_points(points: &[Vector3<f64>]) -> Result<(), Error> {
    if points.len() < 2 {
        return Err(Error::TooFewWaypoints { count: points.len() });
    }
    match points.iter().flat_map(|p| p.iter()).find(|v| !v.is_finite()) {
        Some(&value) => Err(Error::InvalidParameter { name: "waypoints", value, requirement: "finite" }),
        None => Ok(()),
    }
}

/// The direction and length of the segment from waypoint `index` to the next; `Err` where
/// they coincide.
fn segment(points: &[Vector3<f64>], index: usize) -> Result<(Vector3<f64>, f64), Error> {
    let d = points[index + 1] - points[index];
    let length = norm(&d);
    if length <= TINY {
        return Err(Error::CoincidentWaypoints { index, point: points[index].into() });
    }
    Ok((d / length, length))
}

impl Stroke {
    /// The stroke through `points` (two or more, finite) with corner blends of `radius` (m,
    /// finite and > 0). Collinear waypoints need no blend; a turn sharper than [`MAX_TURN`]
    /// ([`Error::SharpTurn`]) and blends that do not fit their segment
    /// ([`Error::BlendTooLong`]) are refused.
    pub fn new(points: &[Vector3<f64>], radius: f64) -> Result<Stroke, Error> {
        check_points(points)?;
        if !(radius.is_finite() && radius > 0.0) {
            return Err(Error::InvalidParameter { name: "radius", value: radius, requirement: "finite and > 0" });
        }
        let segments = (0..points.len() - 1).map(|k| segment(points, k)).collect::<Result<Vec<_>, _>>()?;
        // setback and shape λ at each waypoint (none at the ends and where the stroke is straight)
        let mut corners: Vec<Option<(f64, f64)>> = vec![None; points.len()];
        let mut shapes: Vec<(u64, (f64, f64))> = Vec::new();
        for k in 1..points.len() - 1 {
            let (a, b) = (segments[k - 1].0, segments[k].0);
            let turn = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]).clamp(-1.0, 1.0).acos();
            if turn <= STRAIGHT {
                continue;
            }
            if turn > MAX_TURN {
                return Err(Error::SharpTurn { index: k, point: points[k].into(), turn, max: MAX_TURN });
            }
            // the Adept cycle's corners all turn by 90°: one search for all
            let (lambda, peak) = match shapes.iter().find(|(bits, _)| *bits == turn.to_bits()) {
                Some((_, found)) => *found,
                None => {
                    let found = shape(turn);
                    shapes.push((turn.to_bits(), found));
                    found
                }
            };
            corners[k] = Some((peak * radius, lambda));
        }
        let setback = |k: usize| corners[k].map_or(0.0, |c| c.0);
        for (k, &(_, length)) in segments.iter().enumerate() {
            let need = setback(k) + setback(k + 1);
            if need > length * (1.0 + 1e-12) {
                return Err(Error::BlendTooLong { segment: k, radius, need, length });
            }
        }
        let mut pieces = Vec::with_capacity(2 * segments.len());
        let mut s = 0.0;
        for (k, &(dir, length)) in segments.iter().enumerate() {
            let straight = length - setback(k) - setback(k + 1);
            if straight > TINY {
                let start = points[k] + dir * setback(k);
                pieces.push(Piece::Segment { s0: s, s1: s + straight, start, dir });
                s += straight;
            }
            if let Some((e, lambda)) = corners[k + 1] {
                let control = controls(points[k + 1], dir, segments[k + 1].0, e, lambda);
                pieces.push(Piece::Blend { s0: s, s1: s + lambda * e, control });
                s += lambda * e;
            }
        }
        Ok(Stroke { points: points.to_vec(), radius, pieces, length: s })
    }

    /// The straight stroke from waypoint `index` of `points` to the next (radius 0).
    fn straight(points: &[Vector3<f64>], index: usize) -> Result<Stroke, Error> {
        let (dir, length) = segment(points, index)?;
        let start = points[index];
        let piece = Piece::Segment { s0: 0.0, s1: length, start, dir };
        Ok(Stroke { points: vec![start, points[index + 1]], radius: 0.0, pieces: vec![piece], length })
    }

    /// The waypoints (m).
    pub fn points(&self) -> &[Vector3<f64>] {
        &self.points
    }

    /// The corner radius (m; 0 for a straight stroke).
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The range of s, [0, length] (m).
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The segments and blends in order.
    pub fn pieces(&self) -> &[Piece] {
        &self.pieces
    }

    /// The [s0, s1] of each corner blend.
    pub fn blends(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.pieces.iter().filter(|p| p.is_blend()).map(Piece::span)
    }

    /// x, x′, x″ at `s`, clipped to [0, length]; at a joint, the later piece's.
    pub fn evaluate(&self, s: f64) -> PathPoint {
        let s = s.clamp(0.0, self.length);
        let which = self.pieces.partition_point(|p| p.span().0 <= s).saturating_sub(1);
        self.pieces[which].evaluate(s)
    }

    /// The stroke's geometric length ∫|x′| ds (m; Gauss–Legendre, 12 points a piece).
    pub fn arc_length(&self) -> f64 {
        self.pieces
            .iter()
            .map(|p| {
                let (s0, s1) = p.span();
                let h = 0.5 * (s1 - s0);
                GAUSS_12.iter().map(|&(node, weight)| weight * norm(&p.evaluate(s0 + h * (node + 1.0)).xp)).sum::<f64>()
                    * h
            })
            .sum()
    }

    /// The same stroke moved by `offset` (m).
    fn translated(&self, offset: &Vector3<f64>) -> Stroke {
        Stroke {
            points: self.points.iter().map(|p| p + offset).collect(),
            radius: self.radius,
            pieces: self.pieces.iter().map(|p| p.translated(offset)).collect(),
            length: self.length,
        }
    }
}

/// The 12-point Gauss–Legendre rule on [−1, 1]: (node, weight).
const GAUSS_12: [(f64, f64); 12] = {
    const HALF: [(f64, f64); 6] = [
        (0.125_233_408_511_468_9, 0.249_147_045_813_402_77),
        (0.367_831_498_998_180_2, 0.233_492_536_538_354_8),
        (0.587_317_954_286_617_5, 0.203_167_426_723_065_92),
        (0.769_902_674_194_304_7, 0.160_078_328_543_346_22),
        (0.904_117_256_370_474_9, 0.106_939_325_995_318_43),
        (0.981_560_634_246_719_2, 0.047_175_336_386_511_83),
    ];
    let mut rule = [(0.0, 0.0); 12];
    let mut i = 0;
    while i < 6 {
        rule[i] = (-HALF[5 - i].0, HALF[5 - i].1);
        rule[6 + i] = HALF[i];
        i += 1;
    }
    rule
};

/// Strokes one after the other, each from rest to rest: s runs over [0, length], stroke k
/// over [starts\[k\], starts\[k\] + its length].
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    strokes: Vec<Stroke>,
    starts: Vec<f64>,
    length: f64,
}

/// A path sampled for the [`Planner`](super::Planner) ([`Path::grid`]): s, the stroke of each
/// point, x, x′, x″ (3 values a point) and the points of each stroke (a stroke's last point
/// and the next one's first are two points with the same x). [`Grid::task_path`] is the
/// planner's view of it.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    s: Vec<f64>,
    stroke: Vec<usize>,
    x: Vec<f64>,
    xp: Vec<f64>,
    xpp: Vec<f64>,
    pieces: Vec<usize>,
    blend_share: f64,
}

impl Grid {
    /// The planner's view: s, x, x′, x″ and the points per stroke, with no speed cap.
    pub fn task_path(&self) -> TaskPath<'_> {
        TaskPath { s: &self.s, x: &self.x, xp: &self.xp, xpp: &self.xpp, pieces: &self.pieces, sd_cap: &[] }
    }

    /// The path parameter at each grid point (m).
    pub fn s(&self) -> &[f64] {
        &self.s
    }

    /// The stroke of each grid point.
    pub fn stroke(&self) -> &[usize] {
        &self.stroke
    }

    /// x at each grid point (m; 3 values a point).
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// x′ at each grid point (3 values a point).
    pub fn xp(&self) -> &[f64] {
        &self.xp
    }

    /// x″ at each grid point (1/m; 3 values a point).
    pub fn xpp(&self) -> &[f64] {
        &self.xpp
    }

    /// The grid points of each stroke.
    pub fn pieces(&self) -> &[usize] {
        &self.pieces
    }

    /// The share of the intervals on the blends that it was made with.
    pub fn blend_share(&self) -> f64 {
        self.blend_share
    }

    /// Number of grid points.
    pub fn len(&self) -> usize {
        self.s.len()
    }

    /// Whether it has no point (never, for a grid of a path).
    pub fn is_empty(&self) -> bool {
        self.s.is_empty()
    }
}

impl Path {
    /// The path of `strokes` (one or more), each starting where the one before ends (within
    /// 1e-12 m in every coordinate, [`Error::StrokeGap`]).
    pub fn new(strokes: Vec<Stroke>) -> Result<Path, Error> {
        if strokes.is_empty() {
            return Err(Error::InvalidParameter { name: "strokes", value: 0.0, requirement: "at least one" });
        }
        for k in 1..strokes.len() {
            let (end, start) = (strokes[k - 1].points.last().expect("two waypoints or more"), strokes[k].points[0]);
            let distance = (start - end).abs().max();
            if distance > TINY {
                return Err(Error::StrokeGap { stroke: k, distance });
            }
        }
        let lengths: Vec<f64> = strokes.iter().map(|s| s.length).collect();
        let mut starts = Vec::with_capacity(strokes.len());
        lengths.iter().fold(0.0, |start, l| {
            starts.push(start);
            start + l
        });
        Ok(Path { strokes, starts, length: pairwise_sum(&lengths) })
    }

    /// The strokes.
    pub fn strokes(&self) -> &[Stroke] {
        &self.strokes
    }

    /// Where each stroke starts on s (m).
    pub fn starts(&self) -> &[f64] {
        &self.starts
    }

    /// The range of s, [0, length] (m).
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The first waypoint (m).
    pub fn start(&self) -> Vector3<f64> {
        self.strokes[0].points[0]
    }

    /// The geometric length of the whole path (m).
    pub fn arc_length(&self) -> f64 {
        self.strokes.iter().map(Stroke::arc_length).sum()
    }

    /// The stroke that `s` belongs to: a point where two strokes meet belongs to the later one.
    pub fn stroke_at(&self, s: f64) -> usize {
        self.starts.partition_point(|start| *start <= s).clamp(1, self.strokes.len()) - 1
    }

    /// x, x′, x″ at the path parameter `s` (finite; clipped to the range of stroke `stroke`).
    pub fn evaluate(&self, s: f64, stroke: usize) -> Result<PathPoint, Error> {
        if !s.is_finite() {
            return Err(Error::InvalidParameter { name: "s", value: s, requirement: "finite" });
        }
        match self.strokes.get(stroke) {
            Some(st) => Ok(st.evaluate(s - self.starts[stroke])),
            None => Err(Error::InvalidParameter {
                name: "stroke",
                value: stroke as f64,
                requirement: "below the number of strokes",
            }),
        }
    }

    /// The same path moved by `offset` (m).
    pub fn translated(&self, offset: &Vector3<f64>) -> Path {
        Path {
            strokes: self.strokes.iter().map(|s| s.translated(offset)).collect(),
            starts: self.starts.clone(),
            length: self.length,
        }
    }

    /// `n` grid points, evenly spaced within each straight segment and within each blend; the
    /// blends get `blend_share` (in [0, 1)) of the intervals, in proportion to their lengths,
    /// the segments the rest, since the efforts vary over a blend's few millimetres as they
    /// do over a segment's decimetres. At least an interval per segment and blend
    /// ([`Error::GridTooSmall`]). The intervals that rounding leaves go to the pieces with the
    /// largest shortfall (ties to the earlier piece).
    pub fn grid(&self, n: usize, blend_share: f64) -> Result<Grid, Error> {
        let k = self.strokes.len();
        let pieces: Vec<(usize, &Piece)> =
            self.strokes.iter().enumerate().flat_map(|(j, st)| st.pieces.iter().map(move |p| (j, p))).collect();
        let least = pieces.len() + k;
        if n < least {
            return Err(Error::GridTooSmall { points: n, least });
        }
        if !(0.0..1.0).contains(&blend_share) {
            return Err(Error::InvalidParameter { name: "blend_share", value: blend_share, requirement: "in [0, 1)" });
        }
        let lengths: Vec<f64> = pieces.iter().map(|(_, p)| p.span().1 - p.span().0).collect();
        let total_of = |blend: bool| {
            let of: Vec<f64> =
                pieces.iter().zip(&lengths).filter(|((_, p), _)| p.is_blend() == blend).map(|(_, l)| *l).collect();
            pairwise_sum(&of)
        };
        let share = if pieces.iter().any(|(_, p)| p.is_blend()) { blend_share } else { 0.0 };
        let (on_blends, on_segments) = (share / total_of(true).max(1e-300), (1.0 - share) / total_of(false));
        let weights: Vec<f64> =
            pieces.iter().map(|(_, p)| if p.is_blend() { on_blends } else { on_segments }).collect();
        let weighted: Vec<f64> = lengths.iter().zip(&weights).map(|(l, w)| l * w).collect();
        let total = pairwise_sum(&weighted);
        let intervals = (n - k) as f64;
        let ideal: Vec<f64> = lengths.iter().zip(&weights).map(|(l, w)| intervals * l * w / total).collect();
        let mut count: Vec<usize> = ideal.iter().map(|v| (v.floor() as usize).max(1)).collect();
        let mut order: Vec<usize> = (0..count.len()).collect();
        let shortfall = |i: usize| count[i] as f64 - ideal[i];
        order.sort_by(|&a, &b| shortfall(a).total_cmp(&shortfall(b)));
        let extra = (n - k).saturating_sub(count.iter().sum());
        for &i in &order[..extra] {
            count[i] += 1;
        }
        // (only where short pieces were raised to one interval)
        while count.iter().sum::<usize>() > n - k {
            let most = count.iter().enumerate().rev().max_by_key(|(_, c)| **c).map(|(i, _)| i).expect("pieces");
            count[most] -= 1;
        }
        let mut grid = Grid {
            s: Vec::with_capacity(n),
            stroke: Vec::with_capacity(n),
            x: Vec::with_capacity(3 * n),
            xp: Vec::with_capacity(3 * n),
            xpp: Vec::with_capacity(3 * n),
            pieces: vec![0; k],
            blend_share,
        };
        for (i, ((j, piece), &c)) in pieces.iter().zip(&count).enumerate() {
            // each piece on its own points; its last one is the next one's first, but for
            // the last piece of a stroke
            let last_of_stroke = pieces.get(i + 1).is_none_or(|(next, _)| next != j);
            let (s0, s1) = piece.span();
            for (m, local) in linspace(s0, s1, c + 1).enumerate() {
                if m == c && !last_of_stroke {
                    break;
                }
                let p = piece.evaluate(local);
                grid.s.push(self.starts[*j] + local);
                grid.stroke.push(*j);
                grid.x.extend(p.x.iter());
                grid.xp.extend(p.xp.iter());
                grid.xpp.extend(p.xpp.iter());
                grid.pieces[*j] += 1;
            }
        }
        Ok(grid)
    }

    /// `Err(GridTooCoarse)` if a corner blend gets fewer than [`MIN_BLEND_INTERVALS`]
    /// intervals of `grid` (one of this path's grids), naming the coarsest blend and the
    /// smallest grid of the same blend share that would do: the efforts between grid points,
    /// which the planner does not see, would stray from the limits by more than about 1e-3
    /// (docs/planning.md).
    pub fn check_grid(&self, grid: &Grid) -> Result<(), Error> {
        let Some((k, s0, s1, intervals)) = self.coarsest_blend(grid) else { return Ok(()) };
        let fine = |n: usize| self.grid(n, grid.blend_share).map(|g| self.coarsest_blend(&g).is_none());
        let (mut lo, mut hi) = (grid.len(), grid.len());
        while !fine(hi)? {
            (lo, hi) = (hi, 2 * hi);
        }
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            (lo, hi) = if fine(mid)? { (lo, mid) } else { (mid, hi) };
        }
        let start = self.starts[k];
        Err(Error::GridTooCoarse {
            radius: self.strokes[k].radius,
            s0: start + s0,
            s1: start + s1,
            intervals,
            min: MIN_BLEND_INTERVALS,
            need: hi,
        })
    }

    /// (stroke, s0, s1, intervals) of the blend with the fewest grid intervals (its length
    /// over the longest interval that overlaps it), if below [`MIN_BLEND_INTERVALS`].
    fn coarsest_blend(&self, grid: &Grid) -> Option<(usize, f64, f64, f64)> {
        let mut worst: Option<(usize, f64, f64, f64)> = None;
        for (k, st) in self.strokes.iter().enumerate() {
            let local: Vec<f64> =
                grid.s.iter().zip(&grid.stroke).filter(|(_, j)| **j == k).map(|(s, _)| s - self.starts[k]).collect();
            for (s0, s1) in st.blends() {
                let eps = 1e-9 * (s1 - s0);
                let longest = local
                    .windows(2)
                    .filter(|w| w[1] > s0 + eps && w[0] < s1 - eps)
                    .map(|w| w[1] - w[0])
                    .fold(f64::NEG_INFINITY, f64::max);
                let intervals = (s1 - s0) / longest;
                if intervals < MIN_BLEND_INTERVALS as f64 * (1.0 - 1e-9) && worst.is_none_or(|w| intervals < w.3) {
                    worst = Some((k, s0, s1, intervals));
                }
            }
        }
        worst
    }
}

/// A path through `points` (two or more): one stroke with corner blends of `radius` (m,
/// finite), or, with `radius` 0, one stroke per segment (a stop at each corner).
pub fn polyline(points: &[Vector3<f64>], radius: f64) -> Result<Path, Error> {
    check_points(points)?;
    if !(radius.is_finite() && radius >= 0.0) {
        return Err(Error::InvalidParameter { name: "radius", value: radius, requirement: "finite and >= 0" });
    }
    if radius == 0.0 {
        return Path::new((0..points.len() - 1).map(|k| Stroke::straight(points, k)).collect::<Result<_, _>>()?);
    }
    Path::new(vec![Stroke::new(points, radius)?])
}

/// The axis along which an [`adept_cycle`] runs across.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// along x1 (the central slider)
    X1,
    /// along x2
    X2,
}

/// The Adept cycle from `at` (m): `height` up (towards the base, −x3), `length` along
/// +`axis`, `height` down, and back the same way: two strokes (there and back), each from
/// rest to rest, with corner blends of `radius` (m; 0 stops at the corners too). Starts and
/// ends at `at`. The planner checks that its grid points lie in the working mode with the
/// margins it is given (Python's `adept_cycle` also checks the path on a finer sampling).
pub fn adept_cycle(at: Vector3<f64>, axis: Axis, height: f64, length: f64, radius: f64) -> Result<Path, Error> {
    crate::error::finite("at", &at)?;
    for (name, value) in [("height", height), ("length", length)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(Error::InvalidParameter { name, value, requirement: "finite and > 0" });
        }
    }
    let up = Vector3::new(0.0, 0.0, -height);
    let mut across = Vector3::zeros();
    across[axis as usize] = length;
    let there = [at, at + up, at + up + across, at + across];
    let back = [there[3], there[2], there[1], there[0]];
    let mut strokes = polyline(&there, radius)?.strokes;
    strokes.extend(polyline(&back, radius)?.strokes);
    Path::new(strokes)
}
