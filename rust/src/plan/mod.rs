//! Time-optimal motion along a task-space path under the actuators' limits (TOPP): the path
//! x(s), x′(s), x″(s) given on a grid of s, the fastest ṡ(s) that keeps every actuator
//! effort (and, optionally, every joint rate and acceleration) within its limit, with the
//! path at rest at both ends of each of its pieces.
//!
//! At each grid point the closed-form inverse kinematics gives q, the Jacobians q′ and q″
//! (exact: [`Mechanism::joint_rates`] and [`Mechanism::joint_accelerations`] at ṡ = 1,
//! s̈ = 0), and three inverse-dynamics evaluations the coefficients of
//! τ = a s̈ + b ṡ² + c + fv∘q′ ṡ + τ_c. TOPP-RA (Pham & Pham 2018) then computes the
//! controllable sets backwards and the profile forwards on x = ṡ², u = s̈ (module `topp`);
//! every one-step problem is solved in closed form. Friction:
//!
//! - Coulomb (τ_c): exact for the sign law (fc∘sign(q′), since ṡ > 0 along the path), except
//!   next to a grid interval in which some q′_j changes sign, where both signs are allowed
//!   for (conservative); bounded by 0 and fc∘sign(q′) for the smooth law (conservative).
//! - Viscous (fv∘q′ ṡ = fv∘q′ √x, not linear in x): conservative. Where it opposes the
//!   actuator it is bounded by √x ≤ (x + ν²)/(2ν), exact at x = ν², and where it helps it is
//!   left out; ν is the previous pass's ṡ, and the passes repeat until the time settles.
//!
//! The planner allocates its per-grid-point vectors once and reuses them from one path to the
//! next: [`durations`] plans many translated copies of one path (a map of the cycle time over
//! the workspace, a design study) with one planner per thread.

// every check is written so that NaN fails it: !(v > 0.0), not v <= 0.0
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod path;
mod topp;

use nalgebra::Vector3;

use crate::batch::OnError;
use crate::dynamics::{self, Model, PathTerms};
use crate::error::{finite, BatchError, Error, ErrorCode, GridPoint, Input, Place, Singularity};
use crate::kinematics::{self, Assembly, Configuration};
use crate::mechanism::{JointAccelerations, JointRates, Kernel, Mechanism};
use crate::Limb;
use topp::{u_max, Half, Interval};

/// The actuators' limits: |τ_i| ≤ tau_max\[i\] (N, N·m, N·m), |q̇_i| ≤ qd_max\[i\] (m/s,
/// rad/s, rad/s) and |q̈_i| ≤ qdd_max\[i\] (m/s², rad/s², rad/s²), each +∞ for none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    tau_max: [f64; 3],
    qd_max: [f64; 3],
    qdd_max: [f64; 3],
}

const TAU_NAMES: [&str; 3] = ["tau_max[0]", "tau_max[1]", "tau_max[2]"];
const QD_NAMES: [&str; 3] = ["qd_max[0]", "qd_max[1]", "qd_max[2]"];
const QDD_NAMES: [&str; 3] = ["qdd_max[0]", "qdd_max[1]", "qdd_max[2]"];

impl Limits {
    /// Effort, rate and acceleration limits, each > 0 (+∞ for none); some effort or
    /// acceleration limit must be finite, since without one nothing bounds s̈ and the motion
    /// would take no time.
    pub fn new(tau_max: [f64; 3], qd_max: [f64; 3], qdd_max: [f64; 3]) -> Result<Self, Error> {
        for (names, v) in [(TAU_NAMES, tau_max), (QD_NAMES, qd_max), (QDD_NAMES, qdd_max)] {
            if let Some((name, value)) = names.into_iter().zip(v).find(|(_, value)| !(*value > 0.0)) {
                return Err(Error::InvalidParameter { name, value, requirement: "> 0 (inf for none)" });
            }
        }
        if !tau_max.iter().chain(&qdd_max).any(|v| v.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "tau_max",
                value: f64::INFINITY,
                requirement: "finite for some actuator (or some qdd_max finite): with no limit on the accelerations the motion takes no time",
            });
        }
        Ok(Limits { tau_max, qd_max, qdd_max })
    }

    /// Effort limits only.
    pub fn efforts(tau_max: [f64; 3]) -> Result<Self, Error> {
        Self::new(tau_max, [f64::INFINITY; 3], [f64::INFINITY; 3])
    }

    /// |τ| limits.
    pub fn tau_max(&self) -> [f64; 3] {
        self.tau_max
    }

    /// |q̇| limits (+∞: none).
    pub fn qd_max(&self) -> [f64; 3] {
        self.qd_max
    }

    /// |q̈| limits (+∞: none).
    pub fn qdd_max(&self) -> [f64; 3] {
        self.qdd_max
    }
}

/// The smallest singularity margins ([`Mechanism::margins`]) a path may come to: det Jx/a2²,
/// |J_q22|/(a1 a2) and |J_q33|/(a1 a2), and sin θ_H of the parallelogram. The defaults are
/// those of `asymbot.trajectories.Tolerances`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarginLimits {
    /// det Jx/a2² (working mode: > 0)
    pub det_jx: f64,
    /// |J_q22|/(a1 a2) and |J_q33|/(a1 a2)
    pub jq: f64,
    /// sin θ_H
    pub parallelogram: f64,
}

impl Default for MarginLimits {
    fn default() -> Self {
        MarginLimits { det_jx: 0.05, jq: 0.05, parallelogram: 0.3 }
    }
}

impl MarginLimits {
    /// Margin limits, each finite and ≥ 0.
    pub fn new(det_jx: f64, jq: f64, parallelogram: f64) -> Result<Self, Error> {
        for (name, value) in [("det_jx", det_jx), ("jq", jq), ("parallelogram", parallelogram)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::InvalidParameter { name, value, requirement: "finite and >= 0" });
            }
        }
        Ok(MarginLimits { det_jx, jq, parallelogram })
    }

    /// These limits, each raised to at least `tol` (the mechanism's singularity threshold).
    fn at_least(&self, tol: f64) -> Self {
        MarginLimits { det_jx: self.det_jx.max(tol), jq: self.jq.max(tol), parallelogram: self.parallelogram.max(tol) }
    }

    /// `Err(Singular)` naming the first margin of `m` (in the order of
    /// [`Mechanism::margins`]) below its limit.
    fn check(&self, m: &[f64; 4]) -> Result<(), Error> {
        let measures = [
            (Singularity::DetJx, m[0], self.det_jx),
            (Singularity::Arm(Limb::Left), m[1].abs(), self.jq),
            (Singularity::Arm(Limb::Right), m[2].abs(), self.jq),
            (Singularity::Parallelogram, m[3], self.parallelogram),
        ];
        match measures.into_iter().find(|(_, v, tol)| !(v >= tol)) {
            Some((kind, value, tol)) => Err(Error::Singular { kind, value, tol }),
            None => Ok(()),
        }
    }
}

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

    fn row(a: &[f64], i: usize) -> Vector3<f64> {
        Vector3::new(a[3 * i], a[3 * i + 1], a[3 * i + 2])
    }

    /// Checks the grid: pieces of ≥ 2 points adding up to N, s finite and increasing within
    /// each piece.
    ///
    /// # Panics
    /// If x, x′, x″ do not hold 3N values (a caller bug).
    fn check(&self) -> Result<(), Error> {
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

/// What the planner knows of one grid point.
#[derive(Clone, Copy, Debug)]
struct Point {
    qp: Vector3<f64>,
    qpp: Vector3<f64>,
    terms: PathTerms<f64>,
}

/// Half-planes per grid point: two per effort limit, two per finite acceleration limit.
const MAX_ROWS: usize = 12;

/// Which constraint is closest to its limit on an interval ([`Profile::active`]): 0–2 the
/// effort of actuator 1–3, 3–5 its rate, 6–8 its acceleration; [`NONE`] at the last point of
/// a piece.
pub const NONE: u8 = u8::MAX;

/// Friction passes at most (only with viscous friction; one pass otherwise).
const MAX_PASSES: usize = 8;

/// The passes stop when the time changes by less than this, relatively.
const PASS_TOL: f64 = 1e-9;

/// Time-optimal path parameterisation for one mechanism, mass model and set of limits; its
/// vectors are reused from one path to the next.
#[derive(Clone, Debug)]
pub struct Planner {
    mech: Mechanism,
    model: Model,
    limits: Limits,
    margins: MarginLimits,
    /// the acceleration limits in force
    accel: [bool; 3],
    /// 1/tau_max, 1/qd_max, 1/qdd_max
    inverse: [[f64; 3]; 3],
    points: Vec<Point>,
    /// rows() half-planes per point
    halves: Vec<Half>,
    /// rate limit on x at each point
    cap: Vec<f64>,
    /// the viscous bound's tangent points ν
    nu: Vec<f64>,
    /// tops of the controllable sets
    k_hi: Vec<f64>,
    /// x = ṡ²
    x: Vec<f64>,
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
    /// smallest singularity margins the path may come to.
    pub fn new(mech: Mechanism, model: Model, limits: Limits, margins: MarginLimits) -> Self {
        Planner {
            mech,
            model,
            limits,
            margins,
            accel: limits.qdd_max.map(f64::is_finite),
            inverse: [limits.tau_max, limits.qd_max, limits.qdd_max].map(|l| l.map(|v| 1.0 / v)),
            points: Vec::new(),
            halves: Vec::new(),
            cap: Vec::new(),
            nu: Vec::new(),
            k_hi: Vec::new(),
            x: Vec::new(),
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

    fn rows_per_point(&self) -> usize {
        6 + 2 * self.accel.iter().filter(|a| **a).count()
    }

    /// The fastest motion along `path`: returns the total time (s); [`Planner::profile`]
    /// gives the rest. An error at a grid point names it ([`Error::grid_point`]).
    pub fn plan(&mut self, path: &TaskPath<'_>) -> Result<f64, Error> {
        self.plan_translated(path, &Vector3::zeros())
    }

    /// [`Planner::plan`] of `path` translated by `offset` (m), as [`durations`] plans each of
    /// its copies: the grid points' x are x + offset.
    pub fn plan_translated(&mut self, path: &TaskPath<'_>, offset: &Vector3<f64>) -> Result<f64, Error> {
        let duration = self.plan_time(path, offset)?;
        self.details(path);
        Ok(duration)
    }

    /// [`Planner::plan_translated`] without the maximum-velocity curve and the active
    /// constraints (the profile's `sd_max`, `active` and `usage` are left stale), for the
    /// batch.
    fn plan_time(&mut self, path: &TaskPath<'_>, offset: &Vector3<f64>) -> Result<f64, Error> {
        path.check()?;
        finite("offset", offset)?;
        let n = path.len();
        let m = self.rows_per_point();
        self.points.clear();
        for i in 0..n {
            let x = TaskPath::row(path.x, i) + offset;
            let at = GridPoint { index: i, s: path.s[i], x: x.into() };
            let pt = self
                .point(&x, &TaskPath::row(path.xp, i), &TaskPath::row(path.xpp, i))
                .map_err(|e| e.at(Place { point: Some(at), ..Place::default() }))?;
            self.hold_still(&pt).map_err(|(joint, effort, limit)| Error::CannotHold { at, joint, effort, limit })?;
            self.points.push(pt);
        }
        self.widen_coulomb(path.pieces);
        let viscous = self.points.iter().any(|p| p.terms.viscous != Vector3::zeros());
        for v in [&mut self.k_hi, &mut self.x, &mut self.u, &mut self.t, &mut self.cap, &mut self.usage] {
            v.clear();
            v.resize(n, 0.0);
        }
        self.nu.clear();
        self.nu.resize(n, 1.0);
        self.halves.clear();
        self.halves.resize(n * m, Half::default());
        for i in 0..n {
            let given = path.sd_cap.get(i).map_or(f64::INFINITY, |v| v * v);
            self.cap[i] = self.rate_cap(&self.points[i]).min(given);
        }
        let mut duration = f64::INFINITY;
        self.passes = 0;
        while self.passes < MAX_PASSES {
            for i in 0..n {
                let rows = self.rows(&self.points[i], self.nu[i]);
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
            let floor = 1e-3 * self.x.iter().fold(0.0f64, |a, &x| a.max(x)).sqrt();
            for (nu, &x) in self.nu.iter_mut().zip(&self.x) {
                *nu = x.sqrt().max(floor).max(f64::MIN_POSITIVE);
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

    /// q, q′, q″ and the coefficients of τ at x, refusing an x outside the workspace or
    /// beyond the margin limits.
    fn point(&self, x: &Vector3<f64>, xp: &Vector3<f64>, xpp: &Vector3<f64>) -> Result<Point, Error> {
        let (p, k, tol) = (self.mech.params(), self.mech.coefficients(), self.mech.singular_tol());
        finite("x", x)?;
        finite("xp", xp)?;
        finite("xpp", xpp)?;
        // the angles of x, assembled at x itself: one forward kinematics fewer than
        // Mechanism::inverse_kinematics followed by a configuration at q
        let q = kinematics::inverse_kinematics(p, x, Assembly::Any)?;
        let c = Configuration::assemble(p, &q, x);
        if !(c.det_jx > 0.0) {
            let distance = (kinematics::forward_kinematics(p, &q)? - x).norm();
            return Err(Error::OtherAssemblyMode { distance });
        }
        kinematics::check_configuration(p, tol, x[1], c.det_jx, c.s)?;
        self.margins.at_least(tol).check(&c.margins(p))?;
        let qp = Vector3::from(JointRates.eval(k, &c, &[q, *xp]));
        let qpp = Vector3::from(JointAccelerations.eval(k, &c, &[q, qp, *xpp]));
        let terms = dynamics::path_terms(k, self.model, &c, &qp, &qpp);
        let t = &terms;
        let all = [qp, qpp, t.a, t.b, t.c, t.viscous, t.coulomb[0], t.coulomb[1]];
        if !all.iter().all(|v| v.iter().all(|e| e.is_finite())) {
            return Err(Error::NonFiniteResult { quantity: "the path's joint rates or effort coefficients" });
        }
        Ok(Point { qp, qpp, terms })
    }

    /// `Err((joint, effort, limit))` if an effort limit cannot hold the robot at rest at `pt`
    /// against gravity and the Coulomb friction of a motion along the path.
    fn hold_still(&self, pt: &Point) -> Result<(), (usize, f64, f64)> {
        let t = &pt.terms;
        for j in 0..3 {
            let (lo, hi) = (t.c[j] + t.coulomb[0][j], t.c[j] + t.coulomb[1][j]);
            let effort = if hi.abs() >= lo.abs() { hi } else { lo };
            if !(effort.abs() < self.limits.tau_max[j]) {
                return Err((j, effort.abs(), self.limits.tau_max[j]));
            }
        }
        Ok(())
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

    /// The rate limits as a bound on x: |q′_j| √x ≤ qd_max_j (and x ≤ ṡ_cap², see
    /// [`TaskPath::sd_cap`]).
    fn rate_cap(&self, pt: &Point) -> f64 {
        (0..3).fold(f64::INFINITY, |cap, j| {
            let v = self.limits.qd_max[j] / pt.qp[j].abs();
            cap.min(v * v)
        })
    }

    /// The half-planes of grid point `pt`, with the viscous term bounded at tangent point ν:
    /// τ = a u + b x + c + d √x + τ_c with d = fv∘q′ and τ_c ∈ [lo, hi] must stay within
    /// ±tau_max; since √x ≤ w = (x + ν²)/(2ν), d √x ≤ max(d, 0)·w and ≥ min(d, 0)·w.
    fn rows(&self, pt: &Point, nu: f64) -> [Half; MAX_ROWS] {
        let t = &pt.terms;
        let mut out = [Half::default(); MAX_ROWS];
        for j in 0..3 {
            let tau = self.limits.tau_max[j];
            let (dp, dm) = (t.viscous[j].max(0.0), t.viscous[j].min(0.0));
            out[2 * j] = Half {
                alpha: t.a[j],
                beta: t.b[j] + dp / (2.0 * nu),
                gamma: tau - t.c[j] - t.coulomb[1][j] - 0.5 * dp * nu,
            };
            out[2 * j + 1] = Half {
                alpha: -t.a[j],
                beta: -(t.b[j] + dm / (2.0 * nu)),
                gamma: tau + t.c[j] + t.coulomb[0][j] + 0.5 * dm * nu,
            };
        }
        let mut r = 6;
        for j in (0..3).filter(|&j| self.accel[j]) {
            let qdd = self.limits.qdd_max[j];
            out[r] = Half { alpha: pt.qp[j], beta: pt.qpp[j], gamma: qdd };
            out[r + 1] = Half { alpha: -pt.qp[j], beta: -pt.qpp[j], gamma: qdd };
            r += 2;
        }
        out
    }

    /// The half-planes of the interval from point i to i + 1 (both points' constraints, and
    /// x_{i+1} ≥ 0), into `buf`; returns how many.
    fn interval_rows(&self, i: usize, two_delta: f64, buf: &mut [Half; 2 * MAX_ROWS + 1]) -> usize {
        let m = self.rows_per_point();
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
        self.x[start] = 0.0;
        self.t[start] = if start == 0 { 0.0 } else { self.t[start - 1] };
        for i in start..end - 1 {
            let two_delta = 2.0 * (path.s[i + 1] - path.s[i]);
            let len = self.interval_rows(i, two_delta, &mut buf);
            let x = self.x[i];
            let u = u_max(&buf[..len], x).min((self.k_hi[i + 1] - x) / two_delta);
            let next = (x + two_delta * u).clamp(0.0, self.k_hi[i + 1]);
            let speed = x.sqrt() + next.sqrt();
            if !(speed > 0.0) {
                return Err(cannot_move(i));
            }
            // s̈ constant over the interval: Δt = Δs / (mean of ṡ at its ends)
            self.t[i + 1] = self.t[i] + two_delta / speed;
            self.u[i] = (next - x) / two_delta;
            self.x[i + 1] = next;
        }
        self.u[end - 1] = 0.0;
        Ok(self.t[end - 1] - self.t[start])
    }

    /// ṡ, the maximum-velocity curve and the active constraints of the last plan.
    fn details(&mut self, path: &TaskPath<'_>) {
        let (n, m) = (path.len(), self.rows_per_point());
        self.sd.clear();
        self.sd.extend(self.x.iter().map(|x| x.sqrt()));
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
                let (a, ua) = self.usage(&self.points[i], self.x[i], u);
                let (b, ub) = self.usage(&self.points[i + 1], self.x[i + 1], u);
                (self.active[i], self.usage[i]) = if ua >= ub { (a, ua) } else { (b, ub) };
            }
            self.usage[start + len - 1] = 0.0;
            start += len;
        }
    }

    /// The constraint closest to its limit at `pt` for (x, u), and its use (value / limit).
    fn usage(&self, pt: &Point, x: f64, u: f64) -> (u8, f64) {
        let (t, sd) = (&pt.terms, x.sqrt());
        let mut best = (NONE, f64::NEG_INFINITY);
        let mut consider = |code: usize, v: f64| {
            if v > best.1 {
                best = (code as u8, v);
            }
        };
        for j in 0..3 {
            let tau = t.a[j] * u + t.b[j] * x + t.c[j] + t.viscous[j] * sd;
            let effort = (tau + t.coulomb[1][j]).max(-(tau + t.coulomb[0][j]));
            let [tau, qd, qdd] = &self.inverse;
            consider(j, effort * tau[j]);
            consider(3 + j, pt.qp[j].abs() * sd * qd[j]);
            consider(6 + j, (pt.qp[j] * u + pt.qpp[j] * x).abs() * qdd[j]);
        }
        best
    }
}

/// The time of the fastest motion along each translated copy of `path`: `offsets` holds K
/// translations (3K values, m), `times` receives K durations (s). With the `parallel`
/// feature the paths are spread over all cores, one planner (a clone of `planner`, whose
/// vectors it reuses) per thread. A path that cannot be planned stops the batch
/// ([`OnError::Raise`]: the [`BatchError`] names the path and its offset) or gets NaN and
/// the code of its error ([`OnError::Mask`]).
///
/// # Panics
/// If `times` (or the codes) do not hold K values, or the path's slices disagree.
pub fn durations(
    planner: &Planner,
    path: &TaskPath<'_>,
    offsets: &[f64],
    times: &mut [f64],
    on_error: OnError<'_>,
) -> Result<usize, BatchError> {
    let k = offsets.len() / 3;
    assert!(offsets.len() == 3 * k && times.len() == k, "3K offsets and K times");
    let mut codes = match on_error {
        OnError::Raise => None,
        OnError::Mask(c) => {
            assert_eq!(c.len(), k, "one error code per path");
            Some(c)
        }
    };
    let run = |start: usize, times: &mut [f64], mut codes: Option<&mut [u8]>| -> Result<usize, BatchError> {
        let mut p = planner.clone();
        let mut failed = 0;
        for (r, time) in times.iter_mut().enumerate() {
            let offset = TaskPath::row(offsets, start + r);
            let (value, code) = match p.plan_time(path, &offset) {
                Ok(t) => (t, ErrorCode::Ok),
                Err(error) => match codes {
                    None => {
                        let input = Some(Input::new("offset", &offset));
                        return Err(BatchError { index: start + r, input, error });
                    }
                    Some(_) => (f64::NAN, error.code()),
                },
            };
            *time = value;
            if let Some(c) = codes.as_deref_mut() {
                c[r] = code as u8;
                failed += usize::from(code != ErrorCode::Ok);
            }
        }
        Ok(failed)
    };
    #[cfg(feature = "parallel")]
    if k > 1 && rayon::current_num_threads() > 1 {
        use rayon::prelude::*;
        let chunk = k.div_ceil(4 * rayon::current_num_threads()).max(1);
        let code_chunks: Vec<Option<&mut [u8]>> = match codes.as_deref_mut() {
            Some(c) => c.chunks_mut(chunk).map(Some).collect(),
            None => (0..k.div_ceil(chunk)).map(|_| None).collect(),
        };
        return times
            .par_chunks_mut(chunk)
            .zip(code_chunks)
            .enumerate()
            .map(|(c, (t, codes))| run(c * chunk, t, codes))
            .reduce(
                || Ok(0),
                |a, b| match (a, b) {
                    (Err(x), Err(y)) => Err(if x.index <= y.index { x } else { y }),
                    (Err(x), _) | (_, Err(x)) => Err(x),
                    (Ok(x), Ok(y)) => Ok(x + y),
                },
            );
    }
    run(0, times, codes)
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
        for v in [&mut p.k_hi, &mut p.x, &mut p.u, &mut p.t] {
            v.resize(n, 0.0);
        }
        p.cap = vec![cap; n];
        p.halves = (0..n).flat_map(|i| [rows(i); 3].into_iter().flatten()).collect();
        let time = p.piece(&path, &Vector3::zeros(), 0, n).unwrap();
        (time, p.x.clone())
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

    #[test]
    fn limits_are_checked() {
        assert!(matches!(Limits::efforts([1.0, 0.0, 1.0]), Err(Error::InvalidParameter { name: "tau_max[1]", .. })));
        // inf: no limit for that actuator, but some effort or acceleration limit must be finite
        assert_eq!(Limits::efforts([1.0, f64::INFINITY, 1.0]).unwrap().tau_max()[1], f64::INFINITY);
        assert!(matches!(Limits::efforts([f64::INFINITY; 3]), Err(Error::InvalidParameter { name: "tau_max", .. })));
        assert!(Limits::new([f64::INFINITY; 3], [1.0; 3], [f64::INFINITY; 3]).is_err());
        assert!(Limits::new([f64::INFINITY; 3], [f64::INFINITY; 3], [f64::INFINITY, 1.0, f64::INFINITY]).is_ok());
        assert!(Limits::new([1.0; 3], [f64::INFINITY; 3], [1.0, -1.0, 1.0]).is_err());
        assert!(Limits::new([1.0; 3], [f64::NAN; 3], [1.0; 3]).is_err());
        assert!(MarginLimits::new(0.1, -0.1, 0.3).is_err());
        assert_eq!(Limits::efforts([2.0; 3]).unwrap().tau_max(), [2.0; 3]);
    }
}
