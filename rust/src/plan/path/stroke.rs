//! One stroke of a path: straight segments joined by corner blends, run from rest to rest.

use nalgebra::Vector3;

use super::blend::{bezier, controls, power_form, shape};
use super::numeric::norm;
use super::{PathPoint, MAX_TURN, STRAIGHT, TINY};
use crate::error::Error;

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
    pub(super) points: Vec<Vector3<f64>>,
    pub(super) radius: f64,
    pub(super) pieces: Vec<Piece>,
    pub(super) length: f64,
}

/// `Err` unless there are two waypoints or more, all finite.
pub(super) fn check_points(points: &[Vector3<f64>]) -> Result<(), Error> {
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

    /// The stroke of `pieces` made elsewhere (Python's `asymbot.paths`, whose pieces these
    /// are), through `points` (two or more, finite) with corner radius `radius` (m, ≥ 0):
    /// the pieces must follow one another from s = 0, each over an increasing span, with
    /// finite values and unit directions on the segments.
    pub fn from_pieces(points: &[Vector3<f64>], radius: f64, pieces: Vec<Piece>) -> Result<Stroke, Error> {
        check_points(points)?;
        if !(radius.is_finite() && radius >= 0.0) {
            return Err(Error::InvalidParameter { name: "radius", value: radius, requirement: "finite and >= 0" });
        }
        let mut s = 0.0;
        for p in &pieces {
            let (s0, s1) = p.span();
            if s0 != s || !(s1 > s0 && s1.is_finite()) {
                return Err(Error::InvalidParameter {
                    name: "pieces",
                    value: s0,
                    requirement: "one after the other from s = 0, each over an increasing span",
                });
            }
            let (finite, unit) = match p {
                Piece::Segment { start, dir, .. } => {
                    (start.iter().chain(dir.iter()).all(|v| v.is_finite()), (norm(dir) - 1.0).abs() <= 1e-12)
                }
                Piece::Blend { control, .. } => (control.iter().flat_map(|b| b.iter()).all(|v| v.is_finite()), true),
            };
            if !(finite && unit) {
                return Err(Error::InvalidParameter {
                    name: "pieces",
                    value: s0,
                    requirement: "finite, with a unit direction on each segment",
                });
            }
            s = s1;
        }
        if pieces.is_empty() {
            return Err(Error::InvalidParameter { name: "pieces", value: 0.0, requirement: "at least one" });
        }
        Ok(Stroke { points: points.to_vec(), radius, pieces, length: s })
    }

    /// The straight stroke from waypoint `index` of `points` to the next (radius 0).
    pub(super) fn straight(points: &[Vector3<f64>], index: usize) -> Result<Stroke, Error> {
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
    pub(super) fn translated(&self, offset: &Vector3<f64>) -> Stroke {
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
