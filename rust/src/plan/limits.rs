//! The actuators' limits and the singularity margins a planned path must keep.

// every check is written so that NaN fails it: !(v > 0.0), not v <= 0.0
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::error::{Error, Singularity};
use crate::Limb;

/// The actuators' limits: |τ_i| ≤ tau_max\[i\] (N, N·m, N·m), |q̇_i| ≤ qd_max\[i\] (m/s,
/// rad/s, rad/s) and |q̈_i| ≤ qdd_max\[i\] (m/s², rad/s², rad/s²), each +∞ for none; and,
/// for a smooth plan ([`Planner::plan_smooth`](super::Planner::plan_smooth)), optionally
/// |τ̇_i| ≤ tau_rate_max\[i\] (N/s, N·m/s, N·m/s) and |q⃛_i| ≤ jerk_max\[i\] (m/s³, rad/s³,
/// rad/s³).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    tau_max: [f64; 3],
    qd_max: [f64; 3],
    qdd_max: [f64; 3],
    tau_rate_max: Option<[f64; 3]>,
    jerk_max: Option<[f64; 3]>,
}

/// One of the actuators' limits, a value per actuator: the vocabulary of [`Limits`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limit {
    /// |τ_i| (N, N·m, N·m)
    TauMax,
    /// |q̇_i| (m/s, rad/s, rad/s)
    QdMax,
    /// |q̈_i| (m/s², rad/s², rad/s²)
    QddMax,
    /// |τ̇_i| (N/s, N·m/s, N·m/s)
    TauRateMax,
    /// |q⃛_i| (m/s³, rad/s³, rad/s³)
    JerkMax,
}

impl Limit {
    /// Every limit, in the order of [`Limits`].
    pub const ALL: [Limit; 5] = [Limit::TauMax, Limit::QdMax, Limit::QddMax, Limit::TauRateMax, Limit::JerkMax];

    /// The limit's name: `tau_max`, `qd_max`, `qdd_max`, `tau_rate_max` or `jerk_max`.
    pub fn name(self) -> &'static str {
        self.components()[0].split('[').next().unwrap_or_default()
    }

    /// The names of its components, `tau_max[0]` to `tau_max[2]`.
    fn components(self) -> [&'static str; 3] {
        match self {
            Limit::TauMax => ["tau_max[0]", "tau_max[1]", "tau_max[2]"],
            Limit::QdMax => ["qd_max[0]", "qd_max[1]", "qd_max[2]"],
            Limit::QddMax => ["qdd_max[0]", "qdd_max[1]", "qdd_max[2]"],
            Limit::TauRateMax => ["tau_rate_max[0]", "tau_rate_max[1]", "tau_rate_max[2]"],
            Limit::JerkMax => ["jerk_max[0]", "jerk_max[1]", "jerk_max[2]"],
        }
    }

    /// `v` if each component is > 0 (+∞: no limit for that actuator, unless `finite`), else
    /// `Err(InvalidParameter)` naming the first component that is not.
    pub fn check(self, v: [f64; 3], finite: bool) -> Result<[f64; 3], Error> {
        let requirement = if finite { "finite and > 0" } else { "> 0 (inf for no limit)" };
        match self.components().into_iter().zip(v).find(|(_, x)| !(*x > 0.0 && (x.is_finite() || !finite))) {
            Some((name, value)) => Err(Error::InvalidParameter { name, value, requirement }),
            None => Ok(v),
        }
    }
}

impl Limits {
    /// Effort, rate and acceleration limits, each > 0 (+∞ for none); some effort or
    /// acceleration limit must be finite, since without one nothing bounds s̈ and the motion
    /// would take no time.
    pub fn new(tau_max: [f64; 3], qd_max: [f64; 3], qdd_max: [f64; 3]) -> Result<Self, Error> {
        for (limit, v) in [(Limit::TauMax, tau_max), (Limit::QdMax, qd_max), (Limit::QddMax, qdd_max)] {
            limit.check(v, false)?;
        }
        if !tau_max.iter().chain(&qdd_max).any(|v| v.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "tau_max",
                value: f64::INFINITY,
                requirement: "finite for some actuator (or some qdd_max finite): with no limit on the accelerations the motion takes no time",
            });
        }
        Ok(Limits { tau_max, qd_max, qdd_max, tau_rate_max: None, jerk_max: None })
    }

    /// These limits with an effort-rate limit and a jerk limit for a smooth plan (each > 0,
    /// +∞ for none; `None`: no such limit).
    pub fn with_smoothness(self, tau_rate_max: Option<[f64; 3]>, jerk_max: Option<[f64; 3]>) -> Result<Self, Error> {
        for (limit, v) in [(Limit::TauRateMax, tau_rate_max), (Limit::JerkMax, jerk_max)] {
            v.map(|v| limit.check(v, false)).transpose()?;
        }
        Ok(Limits { tau_rate_max, jerk_max, ..self })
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

    /// |τ̇| limits of a smooth plan, if any.
    pub fn tau_rate_max(&self) -> Option<[f64; 3]> {
        self.tau_rate_max
    }

    /// Joint jerk limits |q⃛| of a smooth plan, if any.
    pub fn jerk_max(&self) -> Option<[f64; 3]> {
        self.jerk_max
    }
}

/// The smallest singularity margins ([`Mechanism::margins`](crate::Mechanism::margins)) a
/// path may come to: det Jx/a2², |J_q22|/(a1 a2) and |J_q33|/(a1 a2), and sin θ_H of the
/// parallelogram; [`DEFAULT_MARGINS`] by default (Python's `asymbot_rs.DEFAULT_MARGINS`, the
/// defaults of `asymbot.trajectories.Tolerances`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarginLimits {
    /// det Jx/a2² (working mode: > 0)
    pub det_jx: f64,
    /// |J_q22|/(a1 a2) and |J_q33|/(a1 a2)
    pub jq: f64,
    /// sin θ_H
    pub parallelogram: f64,
}

/// The default margins: det Jx/a2² ≥ 0.05, |J_q22|, |J_q33|/(a1 a2) ≥ 0.05, sin θ_H ≥ 0.3.
pub const DEFAULT_MARGINS: MarginLimits = MarginLimits { det_jx: 0.05, jq: 0.05, parallelogram: 0.3 };

impl Default for MarginLimits {
    fn default() -> Self {
        DEFAULT_MARGINS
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
    pub(crate) fn at_least(&self, tol: f64) -> Self {
        MarginLimits { det_jx: self.det_jx.max(tol), jq: self.jq.max(tol), parallelogram: self.parallelogram.max(tol) }
    }

    /// The first margin of `m` ([`Mechanism::margins`](crate::Mechanism::margins): det
    /// Jx/a2², J_q22 and J_q33/(a1 a2), sin θ_H) below its limit, by its place in `m`, if any;
    /// the arms' margins count by their magnitude and NaN is below every limit.
    pub fn below(&self, m: &[f64; 4]) -> Option<usize> {
        let limits = [self.det_jx, self.jq, self.jq, self.parallelogram];
        measures(m).into_iter().zip(limits).position(|(v, tol)| !(v >= tol))
    }

    /// Batched [`below`](Self::below): m (4N, N samples of 4 margins) → `first[i]`, the first
    /// margin of sample i below its limit, or −1 where every margin holds.
    pub fn below_batch(&self, m: &[f64], first: &mut [i8]) {
        for (f, m) in first.iter_mut().zip(m.chunks_exact(4)) {
            let m: &[f64; 4] = m.try_into().unwrap_or_else(|_| unreachable!("chunks of 4"));
            // at most 3: fits an i8
            *f = self.below(m).map_or(-1, |k| k as i8);
        }
    }

    /// `Err(Singular)` naming the first margin of `m` (in the order of
    /// [`Mechanism::margins`](crate::Mechanism::margins)) below its limit.
    pub(crate) fn check(&self, m: &[f64; 4]) -> Result<(), Error> {
        const KINDS: [Singularity; 4] = [
            Singularity::DetJx,
            Singularity::Arm(Limb::Left),
            Singularity::Arm(Limb::Right),
            Singularity::Parallelogram,
        ];
        let limits = [self.det_jx, self.jq, self.jq, self.parallelogram];
        match self.below(m) {
            Some(k) => Err(Error::Singular { kind: KINDS[k], value: measures(m)[k], tol: limits[k] }),
            None => Ok(()),
        }
    }
}

/// The measures the margins limit: det Jx/a2², |J_q22|/(a1 a2), |J_q33|/(a1 a2), sin θ_H.
fn measures(m: &[f64; 4]) -> [f64; 4] {
    [m[0], m[1].abs(), m[2].abs(), m[3]]
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let mut first = [0; 4];
        let m = [[0.9, -0.9, 0.9, 1.0], [0.01, 0.9, 0.9, 0.1], [0.9, 0.9, -0.01, 0.1], [0.9, 0.9, 0.9, f64::NAN]];
        DEFAULT_MARGINS.below_batch(m.as_flattened(), &mut first);
        assert_eq!(first, [-1, 0, 2, 3]);
        assert!(matches!(
            DEFAULT_MARGINS.check(&m[2]),
            Err(Error::Singular { kind: Singularity::Arm(Limb::Right), tol: 0.05, .. })
        ));
        assert_eq!(Limits::efforts([2.0; 3]).unwrap().tau_max(), [2.0; 3]);
        let smooth = Limits::efforts([2.0; 3]).unwrap();
        assert!(matches!(
            smooth.with_smoothness(Some([1.0, f64::NAN, 1.0]), None),
            Err(Error::InvalidParameter { name: "tau_rate_max[1]", .. })
        ));
        assert!(matches!(
            smooth.with_smoothness(None, Some([1.0, 1.0, 0.0])),
            Err(Error::InvalidParameter { name: "jerk_max[2]", .. })
        ));
        let s = smooth.with_smoothness(None, Some([f64::INFINITY, 1.0, 1.0])).unwrap();
        assert!(matches!(
            Limit::TauMax.check([1.0, 1.0, f64::INFINITY], true),
            Err(Error::InvalidParameter { name: "tau_max[2]", requirement: "finite and > 0", .. })
        ));
        assert_eq!(Limit::ALL.map(Limit::name), ["tau_max", "qd_max", "qdd_max", "tau_rate_max", "jerk_max"]);
        assert_eq!((s.tau_rate_max(), s.jerk_max()), (None, Some([f64::INFINITY, 1.0, 1.0])));
    }
}
