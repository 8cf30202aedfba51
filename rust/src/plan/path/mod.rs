//! Geometric task-space paths x(s), x′(s) = dx/ds, x″(s) on a path parameter s (m), their
//! check against a mechanism ([`Path::check`]) and their grid for the [`Planner`](super::Planner) (docs/planning.md, "Paths"; the same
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
//! let mech = Mechanism::new(Params::paper());
//! cycle.check(&mech, &MarginLimits::default(), asymbot::plan::path::CHECK_SPACING)?;
//! // checked: the planner needs to check its grid points in the working mode only
//! let limits = Limits::efforts([60.0, 15.0, 15.0])?;
//! let mut planner = Planner::new(mech, Model::Distributed, limits, MarginLimits::new(0.0, 0.0, 0.0)?);
//! let time = planner.plan(&grid.task_path())?;
//! assert!((time - 0.4231).abs() < 1e-4); // README.md
//! # Ok::<(), asymbot::Error>(())
//! ```

mod blend;
pub(crate) mod check;
mod grid;
mod numeric;
mod stroke;

use nalgebra::Vector3;

use crate::error::Error;
use numeric::pairwise_sum;

pub use check::CHECK_SPACING;
pub use grid::{Grid, TaskPath};
use stroke::check_points;
pub use stroke::{Piece, Stroke};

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

/// Strokes one after the other, each from rest to rest: s runs over [0, length], stroke k
/// over [starts\[k\], starts\[k\] + its length].
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    strokes: Vec<Stroke>,
    starts: Vec<f64>,
    length: f64,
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
/// ends at `at`. Not checked against a mechanism: [`Path::check`] does.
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
