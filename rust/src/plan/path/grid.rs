//! A path's grid for the planner, and the planner's view of a grid ([`TaskPath`]).

// every check is written so that NaN fails it: !(v > 0.0), not v <= 0.0
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use nalgebra::Vector3;

use super::numeric::{linspace, pairwise_sum};
use super::{Path, Piece, MIN_BLEND_INTERVALS};
use crate::error::Error;

/// A task-space path sampled on a grid of s: `s` (N), x, x′ = dx/ds and x″ (3N each,
/// row-major), made of pieces of `pieces[k]` consecutive grid points, each run from rest to
/// rest (where a path reverses, it stops: the point is the last of one piece and, with its
/// own x′, the first of the next).
#[derive(Clone, Copy, Debug)]
pub struct TaskPath<'a> {
    /// path parameter at the grid points (m), increasing within each piece
    pub s: &'a [f64],
    /// x(s) (m)
    pub x: &'a [f64],
    /// x′(s)
    pub xp: &'a [f64],
    /// x″(s) (1/m)
    pub xpp: &'a [f64],
    /// grid points per piece (each ≥ 2, adding up to N)
    pub pieces: &'a [usize],
    /// a cap on ṡ at each grid point (N values, > 0, +∞ for none), or empty for none: e.g. an
    /// end-effector speed limit v (ṡ ≤ v/|x′|)
    pub sd_cap: &'a [f64],
}

impl TaskPath<'_> {
    /// Number of grid points.
    pub fn len(&self) -> usize {
        self.s.len()
    }

    /// Whether the path has no grid point.
    pub fn is_empty(&self) -> bool {
        self.s.is_empty()
    }

    /// Row `i` of the 3-value rows `a`.
    pub(crate) fn row(a: &[f64], i: usize) -> Vector3<f64> {
        Vector3::new(a[3 * i], a[3 * i + 1], a[3 * i + 2])
    }

    /// Checks the grid: pieces of ≥ 2 points adding up to N, s finite and increasing within
    /// each piece.
    ///
    /// # Panics
    /// If x, x′, x″ do not hold 3N values (a caller bug).
    pub(crate) fn check(&self) -> Result<(), Error> {
        let n = self.len();
        assert!(self.x.len() == 3 * n && self.xp.len() == 3 * n && self.xpp.len() == 3 * n, "3N values each");
        if self.pieces.iter().sum::<usize>() != n || self.pieces.is_empty() {
            return Err(Error::InvalidParameter {
                name: "pieces",
                value: self.pieces.iter().sum::<usize>() as f64,
                requirement: "a sum equal to the number of grid points, and at least one piece",
            });
        }
        if !self.sd_cap.is_empty() {
            assert_eq!(self.sd_cap.len(), n, "N speed caps, or none");
            if let Some(i) = self.sd_cap.iter().position(|v| !(*v > 0.0)) {
                return Err(Error::InvalidParameter { name: "sd_cap", value: self.sd_cap[i], requirement: "> 0" });
            }
        }
        let mut start = 0;
        for &len in self.pieces {
            if len < 2 {
                return Err(Error::InvalidParameter { name: "pieces", value: len as f64, requirement: ">= 2 each" });
            }
            for i in start..start + len {
                if !self.s[i].is_finite() {
                    return Err(Error::NonFinite { argument: "s", component: i, value: self.s[i] });
                }
                if i > start && !(self.s[i] > self.s[i - 1]) {
                    return Err(Error::InvalidParameter {
                        name: "s",
                        value: self.s[i],
                        requirement: "increasing within each piece",
                    });
                }
            }
            start += len;
        }
        Ok(())
    }
}

/// A path sampled for the [`Planner`](crate::plan::Planner) ([`Path::grid`]): s, the stroke of each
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
