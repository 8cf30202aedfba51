//! Smooth plans: the time law s(t) of a bang-bang plan averaged over a window w in time (the
//! FIR smoothing of Biagiotti & Melchiorri), which makes s̈ continuous and s⃛ bounded, at the
//! cost of w per stroke. Where the smoothed plan, checked every 10 µs (w/100 if finer),
//! exceeds a limit, the bang-bang plan under it gets a local cap on ṡ and is planned again,
//! until every limit holds ([`Planner::plan_smooth`]). The bang-bang time is a lower bound on
//! any plan under the extra limits, so [`Smooth::optimum`] bounds the smooth plan's distance
//! from the optimum (docs/planning.md, "Smooth plans").
//!
//! The arithmetic is written term by term in a fixed order, with no fused multiply-add: h² as
//! h·h, h³ and the relief factors by `powf` (the C library's `pow`), so that the plans are the
//! same on every CPU.

// every check is written so that NaN fails it: !(v > 0.0), not v <= 0.0
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::path::{Path, TaskPath};
use super::{Planner, Profile};
use crate::batch::OnError;
use crate::dynamics::Model;
use crate::error::Error;
use crate::kinematics::Assembly;
use crate::Mechanism;

/// Time step of the smooth plan's check (s), at most; and at most the window over this.
const CHECK_DT: f64 = 1e-5;
const CHECK_STEPS_PER_WINDOW: f64 = 100.0;

/// Bang-bang plans a smooth plan may take (every 10th also widens the window).
const ATTEMPTS: usize = 60;

/// The time law of one stroke of a bang-bang plan, in local time from 0: s̈ constant on each
/// grid interval. Before 0 and after its duration the stroke is at rest at its ends.
#[derive(Clone, Debug)]
struct Law {
    t: Vec<f64>,
    s: Vec<f64>,
    sd: Vec<f64>,
    sdd: Vec<f64>,
    /// ∫_0^t s dt at the grid times
    area: Vec<f64>,
}

impl Law {
    /// The law of grid points with times `t`, path parameters `s`, ṡ `sd` and s̈ `sdd`.
    fn of(t: &[f64], s: &[f64], sd: &[f64], sdd: &[f64]) -> Law {
        let mut area = Vec::with_capacity(t.len());
        area.push(0.0);
        for i in 0..t.len() - 1 {
            let h = t[i + 1] - t[i];
            let step = s[i] * h + 0.5 * sd[i] * (h * h) + sdd[i] * h.powf(3.0) / 6.0;
            area.push(if i == 0 { step } else { area[i] + step });
        }
        let t0 = t[0];
        Law { t: t.iter().map(|v| v - t0).collect(), s: s.to_vec(), sd: sd.to_vec(), sdd: sdd.to_vec(), area }
    }

    fn duration(&self) -> f64 {
        self.t[self.t.len() - 1]
    }

    /// s, ṡ, s̈ and ∫_0^τ s at local time `tau` (any real).
    fn at(&self, tau: f64) -> [f64; 4] {
        let (n, end) = (self.t.len(), self.duration());
        let c = tau.clamp(0.0, end);
        let i = self.t.partition_point(|v| *v <= c).saturating_sub(1).min(n - 2);
        let h = c - self.t[i];
        let (v, a) = (self.sd[i], self.sdd[i]);
        let s = (self.s[i] + v * h + 0.5 * a * (h * h)).min(self.s[n - 1]);
        let sd = (v + a * h).max(0.0);
        let area = self.area[i] + self.s[i] * h + 0.5 * v * (h * h) + a * h.powf(3.0) / 6.0;
        // at rest at the ends outside [0, duration]
        let before = if tau < 0.0 { self.s[0] * tau } else { 0.0 };
        let after = if tau > end { self.s[n - 1] * (tau - end) } else { 0.0 };
        let inside = tau >= 0.0 && tau <= end;
        [s, if inside { sd } else { 0.0 }, if inside { a } else { 0.0 }, area + before + after]
    }

    /// s, ṡ, s̈ of the moving average of s over [τ − w, τ].
    fn smoothed(&self, tau: f64, w: f64) -> [f64; 3] {
        let [s1, sd1, _, a1] = self.at(tau);
        let [s0, sd0, _, a0] = self.at(tau - w);
        [(a1 - a0) / w, (s1 - s0) / w, (sd1 - sd0) / w]
    }
}

/// The time law s(t) of a plan: per stroke, s̈ constant on each grid interval of its
/// bang-bang plan, averaged over the `window` in time for a smooth plan.
#[derive(Clone, Debug)]
pub struct TimeLaw {
    strokes: Vec<Law>,
    window: f64,
    duration: f64,
    /// where each stroke starts in time, and ends
    starts: Vec<f64>,
    ends: Vec<f64>,
}

/// A plan sampled in time: q, q̇, q̈, x and τ recomputed by the model (3 values a sample,
/// row-major).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Samples {
    /// joint positions (m, rad, rad)
    pub q: Vec<f64>,
    /// joint rates
    pub qd: Vec<f64>,
    /// joint accelerations
    pub qdd: Vec<f64>,
    /// end-effector positions (m)
    pub x: Vec<f64>,
    /// actuator efforts (N, N·m, N·m)
    pub tau: Vec<f64>,
}

impl TimeLaw {
    /// The law of a bang-bang profile on a grid of s `s` in pieces of `pieces` points, one per
    /// stroke ([`TaskPath`]), with time `t`, ṡ `sd` and s̈ `sdd` at each grid point (as
    /// [`Profile`]), averaged over `window` (s; 0 for none), of total time `duration` (s; the
    /// profile's plus the window per stroke).
    ///
    /// # Panics
    /// If the slices do not hold one value per grid point, or a piece has fewer than two.
    pub fn new(s: &[f64], pieces: &[usize], [t, sd, sdd]: [&[f64]; 3], window: f64, duration: f64) -> TimeLaw {
        let n = s.len();
        assert!(t.len() == n && sd.len() == n && sdd.len() == n, "one value per grid point");
        assert!(pieces.iter().sum::<usize>() == n && pieces.iter().all(|p| *p >= 2), "pieces of the grid");
        let mut start = 0;
        let mut strokes = Vec::with_capacity(pieces.len());
        for &len in pieces {
            let r = start..start + len;
            strokes.push(Law::of(&t[r.clone()], &s[r.clone()], &sd[r.clone()], &sdd[r]));
            start += len;
        }
        let mut ends = Vec::with_capacity(strokes.len());
        for (k, law) in strokes.iter().enumerate() {
            let d = law.duration() + window;
            ends.push(if k == 0 { d } else { ends[k - 1] + d });
        }
        let starts = strokes.iter().zip(&ends).map(|(law, end)| end - (law.duration() + window)).collect();
        TimeLaw { strokes, window, duration, starts, ends }
    }

    /// The law of `profile`, the last plan of a planner on `path`.
    fn of(path: &TaskPath<'_>, profile: &Profile<'_>, window: f64, duration: f64) -> TimeLaw {
        TimeLaw::new(path.s, path.pieces, [profile.t, profile.sd, profile.sdd], window, duration)
    }

    /// The total time (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The smoothing window (s; 0 for a bang-bang plan).
    pub fn window(&self) -> f64 {
        self.window
    }

    /// The time of each stroke (s), its window included.
    pub fn stroke_durations(&self) -> impl Iterator<Item = f64> + '_ {
        self.strokes.iter().map(|law| law.duration() + self.window)
    }

    /// The stroke at time `t` (clipped to [0, duration]).
    fn stroke_at(&self, t: f64) -> usize {
        let t = t.clamp(0.0, self.duration);
        self.ends.partition_point(|e| *e <= t).min(self.strokes.len() - 1)
    }

    /// (stroke, s, ṡ, s̈) at time `t` (s; clipped to [0, duration]).
    pub fn at(&self, t: f64) -> (usize, [f64; 3]) {
        let k = self.stroke_at(t);
        let tau = t.clamp(0.0, self.duration) - self.starts[k];
        let law = &self.strokes[k];
        if self.window > 0.0 {
            (k, law.smoothed(tau, self.window))
        } else {
            let [s, sd, sdd, _] = law.at(tau);
            (k, [s, sd, sdd])
        }
    }

    /// The times of a sampling every `dt` s from 0, plus the final instant.
    pub fn sample_times(&self, dt: f64) -> Result<Vec<f64>, Error> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::InvalidParameter { name: "dt", value: dt, requirement: "finite and > 0" });
        }
        let mut t = grid_times(self.duration, dt);
        if self.duration - t[t.len() - 1] > 1e-12 * self.duration {
            t.push(self.duration);
        }
        Ok(t)
    }

    /// q, q̇, q̈, x and τ (model `model` of `mech`) at the times `t` along `path`, the path
    /// whose grid the law was planned on.
    pub fn states(&self, mech: &Mechanism, model: Model, path: &Path, t: &[f64]) -> Result<Samples, Error> {
        let n = t.len();
        let (mut x, mut xd, mut xdd) = (vec![0.0; 3 * n], vec![0.0; 3 * n], vec![0.0; 3 * n]);
        for (i, &ti) in t.iter().enumerate() {
            let (k, [s, sd, sdd]) = self.at(ti);
            let p = path.evaluate(s, k)?;
            for c in 0..3 {
                x[3 * i + c] = p.x[c];
                xd[3 * i + c] = p.xp[c] * sd;
                xdd[3 * i + c] = p.xp[c] * sdd + p.xpp[c] * (sd * sd);
            }
        }
        let zeros = || vec![0.0; 3 * n];
        let mut out = Samples { q: zeros(), qd: zeros(), qdd: zeros(), x, tau: zeros() };
        mech.inverse_kinematics_batch(&out.x, &mut out.q, Assembly::Working, OnError::Raise)?;
        mech.joint_rates_batch([&out.q, &xd], &mut out.qd, OnError::Raise)?;
        mech.joint_accelerations_batch([&out.q, &out.qd, &xdd], &mut out.qdd, OnError::Raise)?;
        mech.inverse_dynamics_batch(model, [&out.q, &out.qd, &out.qdd], &mut out.tau, OnError::Raise)?;
        Ok(out)
    }
}

/// 0, dt, 2 dt, … up to `duration`, as numpy's arange(floor(duration/dt) + 1)·dt.
fn grid_times(duration: f64, dt: f64) -> Vec<f64> {
    let m = (duration / dt).floor() as usize + 1;
    (0..m).map(|i| i as f64 * dt).collect()
}

/// A smooth plan ([`Planner::plan_smooth`]).
#[derive(Clone, Debug)]
pub struct Smooth {
    /// its time law (the planner's profile holds the bang-bang plan it smooths)
    pub law: TimeLaw,
    /// the bang-bang time without the caps on ṡ, a lower bound on any plan under the extra
    /// limits (s)
    pub optimum: f64,
    /// bang-bang plans made (1: the optimum alone)
    pub attempts: usize,
}

/// max(a, b), the first of equals: `a` unless b > a.
fn first_max(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

/// The largest of |v_j| / limit_j on each row of `values`.
fn ratios(values: &[f64], limit: [f64; 3]) -> impl Iterator<Item = f64> + '_ {
    values.chunks_exact(3).map(move |v| (0..3).map(|j| v[j].abs() / limit[j]).fold(f64::NEG_INFINITY, f64::max))
}

/// The factor on ṡ that brings a use of `r` (> 1) of a limit back to 1 for a quantity that
/// scales as ṡ^`power`.
fn relief(r: f64, power: f64) -> f64 {
    // exactly 1/r for a rate (pow(r, −1) may round otherwise)
    if power == 1.0 {
        1.0 / r
    } else {
        r.powf(-1.0 / power)
    }
}

impl Planner {
    /// The plan under every limit of the planner's [`Limits`](super::Limits): the bang-bang
    /// plan of [`Planner::plan`] when there is neither an effort-rate nor a jerk limit, else
    /// the smooth plan (module `smooth`): the bang-bang law averaged over a window w, under
    /// caps on ṡ where the smoothed plan exceeds a limit on its check grid, planned again
    /// until every limit holds. `path` is the path whose grid `grid` is ([`Path::grid`]);
    /// [`Planner::profile`] gives the bang-bang plan under the caps.
    pub fn plan_smooth(&mut self, path: &Path, grid: &TaskPath<'_>) -> Result<Smooth, Error> {
        let optimum = self.plan(grid)?;
        let (rate, jerk) = (self.limits.tau_rate_max(), self.limits.jerk_max());
        if rate.is_none() && jerk.is_none() {
            let law = TimeLaw::of(grid, &self.profile(), 0.0, optimum);
            return Ok(Smooth { law, optimum, attempts: 1 });
        }
        // a full swing of the efforts (or accelerations) spread over w meets the rate limit
        let mut w = 0.0;
        if let Some(rate) = rate {
            let tau_max = self.limits.tau_max();
            w = first_max(w, (0..3).map(|j| 2.0 * tau_max[j] / rate[j]).fold(f64::NEG_INFINITY, f64::max));
        }
        if let Some(jerk) = jerk {
            let law = TimeLaw::of(grid, &self.profile(), 0.0, optimum);
            let st = law.states(&self.mech, self.model, path, &law.sample_times(optimum / 2000.0)?)?;
            let mut qdd = [f64::NEG_INFINITY; 3];
            for v in st.qdd.chunks_exact(3) {
                for j in 0..3 {
                    qdd[j] = qdd[j].max(v[j].abs());
                }
            }
            w = first_max(w, (0..3).map(|j| 2.0 * qdd[j] / jerk[j]).fold(f64::NEG_INFINITY, f64::max));
        }
        w *= 1.05;
        let mut cap = vec![f64::INFINITY; grid.len()];
        for attempt in 0..ATTEMPTS {
            let base = self.plan(&TaskPath { sd_cap: &cap, ..*grid })?;
            let law = TimeLaw::of(grid, &self.profile(), w, base + w * grid.pieces.len() as f64);
            let over = self.violations(path, &law)?;
            if over.is_empty() {
                return Ok(Smooth { law, optimum, attempts: attempt + 2 });
            }
            // lower the speed of the bang-bang plan over what each violating instant averaged
            let sd = self.profile().sd;
            let first = |k: usize| grid.pieces[..k].iter().sum::<usize>();
            for (t, factor) in over {
                let k = law.stroke_at(t);
                let local = t - law.starts[k];
                let stroke = &law.strokes[k];
                let (lo, hi) = (stroke.at(local - w)[0], stroke.at(local)[0]);
                let start = first(k);
                let s = &grid.s[start..start + grid.pieces[k]];
                let (from, to) = (s.partition_point(|v| *v < lo), s.partition_point(|v| *v <= hi));
                for i in start + from..start + to.max(from) {
                    cap[i] = cap[i].min(sd[i].max(1e-9) * factor * (1.0 - 1e-3));
                }
            }
            if attempt % 10 == 9 {
                w *= 1.25; // the caps alone do not converge: smooth more
            }
        }
        let (name, limit) = match (rate, jerk) {
            (Some(r), _) => ("tau_rate_max", r),
            (None, j) => ("jerk_max", j.expect("a rate or jerk limit")),
        };
        Err(Error::InvalidParameter {
            name,
            value: limit.into_iter().fold(f64::INFINITY, f64::min),
            requirement: "large enough for a smooth plan to meet every limit: raise tau_rate_max or jerk_max",
        })
    }

    /// The instants of the check grid (10 µs, w/100 if finer) where the smooth `law` exceeds a
    /// limit, and for each the factor on ṡ that would bring it back (an effort or
    /// acceleration scales about as ṡ², a rate as ṡ, an effort rate or jerk as ṡ³).
    fn violations(&self, path: &Path, law: &TimeLaw) -> Result<Vec<(f64, f64)>, Error> {
        let dt = CHECK_DT.min(law.window / CHECK_STEPS_PER_WINDOW);
        let t = grid_times(law.duration, dt);
        let st = law.states(&self.mech, self.model, path, &t)?;
        let mut factor = vec![1.0f64; t.len()];
        let mut over = |r: &mut dyn Iterator<Item = f64>, power: f64| {
            for (f, r) in factor.iter_mut().zip(r) {
                *f = (*f).min(if r > 1.0 { relief(r.max(1.0), power) } else { 1.0 });
            }
        };
        let l = &self.limits;
        over(&mut ratios(&st.tau, l.tau_max()), 2.0);
        over(&mut ratios(&st.qd, l.qd_max()), 1.0);
        over(&mut ratios(&st.qdd, l.qdd_max()), 2.0);
        for (values, limit) in [(&st.tau, l.tau_rate_max()), (&st.qdd, l.jerk_max())] {
            let Some(limit) = limit else { continue };
            // each sample takes the larger of its two intervals' rates
            let rates: Vec<f64> = values
                .windows(6)
                .step_by(3)
                .map(|v| (0..3).map(|j| (v[3 + j] - v[j]).abs() / dt / limit[j]).fold(f64::NEG_INFINITY, f64::max))
                .collect();
            let m = rates.len();
            let mut r = (0..=m).map(|i| {
                let ahead = if i < m { rates[i] } else { 0.0 };
                let behind = if i > 0 { rates[i - 1] } else { 0.0 };
                ahead.max(behind)
            });
            over(&mut r, 3.0);
        }
        Ok(t.into_iter().zip(factor).filter(|(_, f)| *f < 1.0).collect())
    }
}
