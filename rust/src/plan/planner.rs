//! The planner: the grid points' joint-space terms, TOPP-RA's two passes on each piece of the
//! path, the friction passes, and the profile.

// every check is written so that NaN fails it: !(v > 0.0), not v <= 0.0
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use nalgebra::Vector3;

use super::constraints::{Constraints, Point, MAX_ROWS, NONE};
use super::path::check::{within_margins, working_point};
use super::path::TaskPath;
use super::terms::path_terms;
use super::topp::{u_max, Half, Interval};
use super::{Limits, MarginLimits};
use crate::dynamics::Model;
use crate::error::{finite, Error, GridPoint, Place};
use crate::mechanism::{JointAccelerations, JointRates, Kernel, Mechanism};

/// Friction passes at most (only with viscous friction; one pass otherwise).
const MAX_PASSES: usize = 8;

/// The passes stop when the time changes by less than this, relatively.
const PASS_TOL: f64 = 1e-9;

/// Time-optimal path parameterisation for one mechanism, mass model and set of limits; its
/// vectors are reused from one path to the next.
#[derive(Clone, Debug)]
pub struct Planner {
    pub(super) mech: Mechanism,
    pub(super) model: Model,
    pub(super) limits: Limits,
    constraints: Constraints,
    margins: MarginLimits,
    points: Vec<Point>,
    /// constraints.rows() half-planes per point
    halves: Vec<Half>,
    /// the cap on ṡ² at each point (rate limits and the path's sd_cap)
    cap: Vec<f64>,
    /// the viscous bound's tangent points ν
    nu: Vec<f64>,
    /// tops of the controllable sets
    k_hi: Vec<f64>,
    /// ṡ² (TOPP-RA's state x)
    sd_sq: Vec<f64>,
    /// u = s̈ on the interval that starts at each point
    u: Vec<f64>,
    t: Vec<f64>,
    sd: Vec<f64>,
    sd_max: Vec<f64>,
    active: Vec<u8>,
    usage: Vec<f64>,
    duration: f64,
    passes: usize,
}

/// The result of [`Planner::plan`], per grid point.
#[derive(Clone, Copy, Debug)]
pub struct Profile<'a> {
    /// time at each grid point (s), from 0 at the path's start
    pub t: &'a [f64],
    /// ṡ (m/s)
    pub sd: &'a [f64],
    /// s̈ on the interval from this point to the next (m/s²; 0 at a piece's last point)
    pub sdd: &'a [f64],
    /// the maximum-velocity curve: the largest ṡ the limits allow at the point (+∞ if
    /// none binds)
    pub sd_max: &'a [f64],
    /// the constraint closest to its limit on the interval from this point ([`NONE`] code
    /// list)
    pub active: &'a [u8],
    /// how close it is: effort, rate or acceleration over its limit (≈ 1)
    pub usage: &'a [f64],
    /// total time (s)
    pub duration: f64,
    /// friction passes made (1 without viscous friction)
    pub passes: usize,
}

impl Planner {
    /// A planner for `mech` with mass model `model`, the actuators' `limits` and the
    /// smallest singularity margins the path may come to at the grid points (for a path
    /// checked by [`Path::check`](super::path::Path::check), `MarginLimits::new(0.0, 0.0,
    /// 0.0)`: the grid points in the working mode only, above the mechanism's threshold).
    pub fn new(mech: Mechanism, model: Model, limits: Limits, margins: MarginLimits) -> Self {
        Planner {
            mech,
            model,
            limits,
            constraints: Constraints::new(&limits),
            margins,
            points: Vec::new(),
            halves: Vec::new(),
            cap: Vec::new(),
            nu: Vec::new(),
            k_hi: Vec::new(),
            sd_sq: Vec::new(),
            u: Vec::new(),
            t: Vec::new(),
            sd: Vec::new(),
            sd_max: Vec::new(),
            active: Vec::new(),
            usage: Vec::new(),
            duration: f64::NAN,
            passes: 0,
        }
    }

    /// The fastest motion along `path`: returns the total time (s); [`Planner::profile`]
    /// gives the rest. An error at a grid point names it ([`Error::grid_point`]).
    pub fn plan(&mut self, path: &TaskPath<'_>) -> Result<f64, Error> {
        self.plan_translated(path, &Vector3::zeros())
    }

    /// [`Planner::plan`] of `path` translated by `offset` (m), as [`durations`](super::durations) plans each of
    /// its copies: the grid points' x are x + offset.
    pub fn plan_translated(&mut self, path: &TaskPath<'_>, offset: &Vector3<f64>) -> Result<f64, Error> {
        let duration = self.plan_time(path, offset)?;
        self.details(path);
        Ok(duration)
    }

    /// [`Planner::plan_translated`] without the maximum-velocity curve and the active
    /// constraints (the profile's `sd_max`, `active` and `usage` are left stale), for the
    /// batch.
    pub(crate) fn plan_time(&mut self, path: &TaskPath<'_>, offset: &Vector3<f64>) -> Result<f64, Error> {
        path.check()?;
        finite("offset", offset)?;
        let n = path.len();
        let m = self.constraints.rows();
        self.points.clear();
        for i in 0..n {
            let x = TaskPath::row(path.x, i) + offset;
            let at = GridPoint { index: i, s: path.s[i], x: x.into() };
            let pt = self
                .point(&x, &TaskPath::row(path.xp, i), &TaskPath::row(path.xpp, i))
                .map_err(|e| e.at(Place { point: Some(at), ..Place::default() }))?;
            self.constraints.effort.hold_still(&pt).map_err(|(joint, effort, limit)| Error::CannotHold {
                at,
                joint,
                effort,
                limit,
            })?;
            self.points.push(pt);
        }
        self.widen_coulomb(path.pieces);
        let viscous = self.points.iter().any(|p| p.terms.viscous != Vector3::zeros());
        for v in [&mut self.k_hi, &mut self.sd_sq, &mut self.u, &mut self.t, &mut self.cap, &mut self.usage] {
            v.clear();
            v.resize(n, 0.0);
        }
        self.nu.clear();
        self.nu.resize(n, 1.0);
        self.halves.clear();
        self.halves.resize(n * m, Half::default());
        for i in 0..n {
            let given = path.sd_cap.get(i).map_or(f64::INFINITY, |v| v * v);
            self.cap[i] = self.constraints.cap(&self.points[i]).min(given);
        }
        let mut duration = f64::INFINITY;
        self.passes = 0;
        while self.passes < MAX_PASSES {
            for i in 0..n {
                let rows = self.constraints.halves(&self.points[i], self.nu[i]);
                self.halves[i * m..(i + 1) * m].copy_from_slice(&rows[..m]);
            }
            let mut start = 0;
            let mut total = 0.0;
            for &len in path.pieces {
                total += self.piece(path, offset, start, start + len)?;
                start += len;
            }
            self.passes += 1;
            let settled = (total - duration).abs() <= PASS_TOL * total;
            duration = total;
            if !viscous || settled {
                break;
            }
            // the next pass bounds the viscous term by its tangent at this pass's speed
            let floor = 1e-3 * self.sd_sq.iter().fold(0.0f64, |a, &v| a.max(v)).sqrt();
            for (nu, &sd_sq) in self.nu.iter_mut().zip(&self.sd_sq) {
                *nu = sd_sq.sqrt().max(floor).max(f64::MIN_POSITIVE);
            }
        }
        self.duration = duration;
        Ok(duration)
    }

    /// The last plan's profile.
    pub fn profile(&self) -> Profile<'_> {
        Profile {
            t: &self.t,
            sd: &self.sd,
            sdd: &self.u,
            sd_max: &self.sd_max,
            active: &self.active,
            usage: &self.usage,
            duration: self.duration,
            passes: self.passes,
        }
    }

    /// q, q′, q″ and the coefficients of τ at x, refusing an x out of the working mode or
    /// beyond the margin limits (the per-point check of [`Path::check`](super::path::Path::check)).
    fn point(&self, x: &Vector3<f64>, xp: &Vector3<f64>, xpp: &Vector3<f64>) -> Result<Point, Error> {
        finite("x", x)?;
        finite("xp", xp)?;
        finite("xpp", xpp)?;
        let (q, c) = working_point(&self.mech, x)?;
        within_margins(&self.mech, &self.margins, &c)?;
        let k = self.mech.coefficients();
        let qp = Vector3::from(JointRates.eval(k, &c, &[q, *xp]));
        let qpp = Vector3::from(JointAccelerations.eval(k, &c, &[q, qp, *xpp]));
        let terms = path_terms(k, self.model, &c, &qp, &qpp);
        let t = &terms;
        let all = [qp, qpp, t.a, t.b, t.c, t.viscous, t.coulomb[0], t.coulomb[1]];
        if !all.iter().all(|v| v.iter().all(|e| e.is_finite())) {
            return Err(Error::NonFiniteResult { quantity: "the path's joint rates or effort coefficients" });
        }
        Ok(Point { qp, qpp, terms })
    }

    /// Where q′_j changes sign between two grid points, the Coulomb friction jumps by
    /// 2 fc_j inside the interval, which neither end sees: each point's Coulomb bounds become
    /// the hull of its own and its neighbours' (within its piece), so that both intervals
    /// around it are covered. Exact where the sign does not change.
    fn widen_coulomb(&mut self, pieces: &[usize]) {
        let mut start = 0;
        for &len in pieces {
            let mut before = self.points[start].terms.coulomb;
            for i in start..start + len {
                let own = self.points[i].terms.coulomb;
                let after = self.points.get(i + 1).filter(|_| i + 1 < start + len).map_or(own, |p| p.terms.coulomb);
                let c = &mut self.points[i].terms.coulomb;
                c[0] = own[0].inf(&before[0]).inf(&after[0]);
                c[1] = own[1].sup(&before[1]).sup(&after[1]);
                before = own;
            }
            start += len;
        }
    }

    /// The half-planes of the interval from point i to i + 1 (both points' constraints, and
    /// x_{i+1} ≥ 0), into `buf`; returns how many.
    fn interval_rows(&self, i: usize, two_delta: f64, buf: &mut [Half; 2 * MAX_ROWS + 1]) -> usize {
        let m = self.constraints.rows();
        buf[..m].copy_from_slice(&self.halves[i * m..(i + 1) * m]);
        for (b, h) in buf[m..2 * m].iter_mut().zip(&self.halves[(i + 1) * m..(i + 2) * m]) {
            *b = h.ahead(two_delta);
        }
        buf[2 * m] = Half::reach_nonnegative(two_delta);
        2 * m + 1
    }

    /// Plans the piece of grid points start..end, rest to rest, from time t[start]; returns
    /// its duration.
    fn piece(&mut self, path: &TaskPath<'_>, offset: &Vector3<f64>, start: usize, end: usize) -> Result<f64, Error> {
        let cannot_move = |i: usize| Error::CannotMove {
            at: GridPoint { index: i, s: path.s[i], x: (TaskPath::row(path.x, i) + offset).into() },
        };
        let mut buf = [Half::default(); 2 * MAX_ROWS + 1];
        // backward: the controllable sets K_i = [0, k_hi[i]], K_end = {0}
        self.k_hi[end - 1] = 0.0;
        for i in (start..end - 1).rev() {
            let two_delta = 2.0 * (path.s[i + 1] - path.s[i]);
            let len = self.interval_rows(i, two_delta, &mut buf);
            let mut k = Interval::up_to(self.cap[i]);
            k.eliminate(&buf[..len]);
            k.eliminate_with(&buf[..len], Half::reach_at_most(two_delta, self.k_hi[i + 1]));
            if k.is_empty() || k.lo() > 0.0 {
                return Err(cannot_move(i));
            }
            self.k_hi[i] = k.hi();
        }
        // forward: the largest s̈ that stays controllable
        self.sd_sq[start] = 0.0;
        self.t[start] = if start == 0 { 0.0 } else { self.t[start - 1] };
        for i in start..end - 1 {
            let two_delta = 2.0 * (path.s[i + 1] - path.s[i]);
            let len = self.interval_rows(i, two_delta, &mut buf);
            let sd_sq = self.sd_sq[i];
            let u = u_max(&buf[..len], sd_sq).min((self.k_hi[i + 1] - sd_sq) / two_delta);
            let next = (sd_sq + two_delta * u).clamp(0.0, self.k_hi[i + 1]);
            let speed = sd_sq.sqrt() + next.sqrt();
            if !(speed > 0.0) {
                return Err(cannot_move(i));
            }
            // s̈ constant over the interval: Δt = Δs / (mean of ṡ at its ends)
            self.t[i + 1] = self.t[i] + two_delta / speed;
            self.u[i] = (next - sd_sq) / two_delta;
            self.sd_sq[i + 1] = next;
        }
        self.u[end - 1] = 0.0;
        Ok(self.t[end - 1] - self.t[start])
    }

    /// ṡ, the maximum-velocity curve and the active constraints of the last plan.
    fn details(&mut self, path: &TaskPath<'_>) {
        let (n, m) = (path.len(), self.constraints.rows());
        self.sd.clear();
        self.sd.extend(self.sd_sq.iter().map(|v| v.sqrt()));
        self.sd_max.clear();
        self.active.clear();
        self.active.resize(n, NONE);
        for i in 0..n {
            let mut k = Interval::up_to(self.cap[i]);
            k.eliminate(&self.halves[i * m..(i + 1) * m]);
            self.sd_max.push(k.hi().max(0.0).sqrt());
        }
        let mut start = 0;
        for &len in path.pieces {
            for i in start..start + len - 1 {
                let u = self.u[i];
                let (a, ua) = self.constraints.usage(&self.points[i], self.sd_sq[i], u);
                let (b, ub) = self.constraints.usage(&self.points[i + 1], self.sd_sq[i + 1], u);
                (self.active[i], self.usage[i]) = if ua >= ub { (a, ua) } else { (b, ub) };
            }
            self.usage[start + len - 1] = 0.0;
            start += len;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Params;

    /// Plans one piece on the grid `s` whose every point has the half-planes `rows` (the same
    /// two repeated to fill six) and rate cap `cap`, bypassing the mechanism.
    fn synthetic(s: &[f64], rows: impl Fn(usize) -> [Half; 2], cap: f64) -> (f64, Vec<f64>) {
        let n = s.len();
        let mut p = Planner::new(
            Mechanism::new(Params::paper()),
            Model::Lumped,
            Limits::efforts([1.0; 3]).unwrap(),
            MarginLimits::default(),
        );
        let zeros = vec![0.0; 3 * n];
        let pieces = [n];
        let path = TaskPath { s, x: &zeros, xp: &zeros, xpp: &zeros, pieces: &pieces, sd_cap: &[] };
        for v in [&mut p.k_hi, &mut p.sd_sq, &mut p.u, &mut p.t] {
            v.resize(n, 0.0);
        }
        p.cap = vec![cap; n];
        p.halves = (0..n).flat_map(|i| [rows(i); 3].into_iter().flatten()).collect();
        let time = p.piece(&path, &Vector3::zeros(), 0, n).unwrap();
        (time, p.sd_sq.clone())
    }

    fn grid(n: usize, length: f64) -> Vec<f64> {
        (0..n).map(|i| length * i as f64 / (n - 1) as f64).collect()
    }

    /// |s̈| ≤ 1 over s ∈ [0, 1], rest to rest: full acceleration to s = 1/2 and full braking,
    /// T = 2 exactly when s = 1/2 is a grid point (x is linear in s on each half).
    #[test]
    fn a_double_integrator_is_bang_bang() {
        let unit = |_| [Half { alpha: 1.0, beta: 0.0, gamma: 1.0 }, Half { alpha: -1.0, beta: 0.0, gamma: 1.0 }];
        let (t, x) = synthetic(&grid(101, 1.0), unit, f64::INFINITY);
        assert!((t - 2.0).abs() < 1e-12, "{t}");
        assert!((x[50] - 1.0).abs() < 1e-12 && x[0] == 0.0 && x[100] == 0.0);
        // an even grid misses the switching point by half an interval: O(Δ) slower
        let (t, _) = synthetic(&grid(100, 1.0), unit, f64::INFINITY);
        assert!(t > 2.0 && t < 2.0 + 0.02, "{t}");
    }

    /// With ṡ ≤ v as well: a trapezoid, T = L/v + v/a.
    #[test]
    fn a_rate_cap_gives_a_trapezoid() {
        let unit = |_| [Half { alpha: 1.0, beta: 0.0, gamma: 1.0 }, Half { alpha: -1.0, beta: 0.0, gamma: 1.0 }];
        let (t, x) = synthetic(&grid(401, 2.0), unit, 0.25);
        assert!((t - (2.0 / 0.5 + 0.5)).abs() < 1e-12, "{t}");
        assert!(x.iter().all(|&x| x <= 0.25 + 1e-15));
    }

    /// |s̈ + ṡ²| ≤ 1 (drag on the path): ṡ² = 1 − e^(−2s) accelerating, e^(2(1−s)) − 1
    /// braking, T = arccosh(e^s*) + arctan(√(e^(2(1−s*)) − 1)) with the switch s* where they
    /// meet; the planner converges to it at first order in the grid spacing.
    #[test]
    fn a_velocity_term_is_followed() {
        let drag = |_| [Half { alpha: 1.0, beta: 1.0, gamma: 1.0 }, Half { alpha: -1.0, beta: -1.0, gamma: 1.0 }];
        let e2 = 1f64.exp().powi(2);
        let switch = 0.5 * ((1.0 + e2) / 2.0).ln();
        let exact = switch.exp().acosh() + ((2.0 * (1.0 - switch)).exp() - 1.0).sqrt().atan();
        let (t1, _) = synthetic(&grid(1001, 1.0), drag, f64::INFINITY);
        let (t2, _) = synthetic(&grid(4001, 1.0), drag, f64::INFINITY);
        let (e1, e2) = ((t1 - exact).abs(), (t2 - exact).abs());
        assert!(e1 < 1e-3 * exact && e2 < 0.5 * e1, "{t1} {t2} {exact}");
    }
}
