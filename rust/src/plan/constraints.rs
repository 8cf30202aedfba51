//! The planner's constraints at one grid point, one type per kind (as toppra's constraint
//! classes): [`Effort`] and [`Acceleration`] are second order, half-planes α u + β x ≤ γ in
//! (u, x) = (s̈, ṡ²) ([`Half`]); [`Rate`] is first order, a cap on ṡ². Each also measures how
//! close a motion comes to it (the profile's `active` and `usage`).

// every check is written so that NaN fails it: !(v > 0.0), not v <= 0.0
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use nalgebra::Vector3;

use super::terms::PathTerms;
use super::topp::Half;
use super::Limits;

/// What the planner knows of one grid point: q′ = dq/ds, q″ and the coefficients of τ.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Point {
    pub qp: Vector3<f64>,
    pub qpp: Vector3<f64>,
    pub terms: PathTerms<f64>,
}

/// Half-planes per grid point at most: two per effort limit, two per finite acceleration
/// limit.
pub(crate) const MAX_ROWS: usize = Effort::ROWS + 6;

/// Which constraint is closest to its limit on an interval ([`Profile::active`]): 0–2 the
/// effort of actuator 1–3, 3–5 its rate, 6–8 its acceleration; [`NONE`] at the last point of
/// a piece.
///
/// [`Profile::active`]: super::Profile::active
pub const NONE: u8 = u8::MAX;

/// |τ_j| ≤ tau_max_j, with τ = a u + b x + c + fv∘q′ √x + τ_c (eq. 6 along the path).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Effort {
    tau_max: [f64; 3],
    /// 1/tau_max
    inverse: [f64; 3],
}

impl Effort {
    /// The code of actuator 1's effort ([`NONE`]).
    const CODE: usize = 0;

    /// Half-planes per grid point.
    const ROWS: usize = 6;

    /// Two half-planes per actuator into `out`, with the viscous term bounded at tangent
    /// point ν: since √x ≤ w = (x + ν²)/(2ν), d √x ≤ max(d, 0)·w and ≥ min(d, 0)·w for
    /// d = fv∘q′, and τ_c ∈ [lo, hi].
    fn halves(&self, pt: &Point, nu: f64, out: &mut [Half]) {
        let t = &pt.terms;
        for j in 0..3 {
            let tau = self.tau_max[j];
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
    }

    /// `Err((joint, effort, limit))` if the limits cannot hold the robot at rest at `pt`
    /// against gravity and the Coulomb friction of a motion along the path.
    pub fn hold_still(&self, pt: &Point) -> Result<(), (usize, f64, f64)> {
        let t = &pt.terms;
        for j in 0..3 {
            let (lo, hi) = (t.c[j] + t.coulomb[0][j], t.c[j] + t.coulomb[1][j]);
            let effort = if hi.abs() >= lo.abs() { hi } else { lo };
            if !(effort.abs() < self.tau_max[j]) {
                return Err((j, effort.abs(), self.tau_max[j]));
            }
        }
        Ok(())
    }

    /// |τ_j|/tau_max_j at (ṡ² = `sd_sq`, s̈ = `u`), the Coulomb term at its worst.
    fn usage(&self, pt: &Point, j: usize, sd_sq: f64, u: f64) -> f64 {
        let t = &pt.terms;
        let tau = t.a[j] * u + t.b[j] * sd_sq + t.c[j] + t.viscous[j] * sd_sq.sqrt();
        let effort = (tau + t.coulomb[1][j]).max(-(tau + t.coulomb[0][j]));
        effort * self.inverse[j]
    }
}

/// |q̇_j| = |q′_j| ṡ ≤ qd_max_j: a cap on ṡ².
#[derive(Clone, Copy, Debug)]
pub(crate) struct Rate {
    qd_max: [f64; 3],
    /// 1/qd_max
    inverse: [f64; 3],
}

impl Rate {
    /// The code of actuator 1's rate ([`NONE`]).
    const CODE: usize = 3;

    /// The largest ṡ² the rate limits allow at `pt` (+∞ for none).
    fn cap(&self, pt: &Point) -> f64 {
        (0..3).fold(f64::INFINITY, |cap, j| {
            let v = self.qd_max[j] / pt.qp[j].abs();
            cap.min(v * v)
        })
    }

    /// |q̇_j|/qd_max_j at ṡ = `sd`.
    fn usage(&self, pt: &Point, j: usize, sd: f64) -> f64 {
        pt.qp[j].abs() * sd * self.inverse[j]
    }
}

/// |q̈_j| = |q′_j u + q″_j x| ≤ qdd_max_j, for the actuators with a finite limit.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Acceleration {
    qdd_max: [f64; 3],
    /// 1/qdd_max
    inverse: [f64; 3],
    /// the limits in force (finite)
    finite: [bool; 3],
}

impl Acceleration {
    /// The code of actuator 1's acceleration ([`NONE`]).
    const CODE: usize = 6;

    /// Half-planes per grid point.
    fn rows(&self) -> usize {
        2 * self.finite.iter().filter(|f| **f).count()
    }

    /// Two half-planes per finite limit into `out`.
    fn halves(&self, pt: &Point, out: &mut [Half]) {
        for (r, j) in (0..3).filter(|&j| self.finite[j]).enumerate() {
            let qdd = self.qdd_max[j];
            out[2 * r] = Half { alpha: pt.qp[j], beta: pt.qpp[j], gamma: qdd };
            out[2 * r + 1] = Half { alpha: -pt.qp[j], beta: -pt.qpp[j], gamma: qdd };
        }
    }

    /// |q̈_j|/qdd_max_j at (ṡ² = `sd_sq`, s̈ = `u`).
    fn usage(&self, pt: &Point, j: usize, sd_sq: f64, u: f64) -> f64 {
        (pt.qp[j] * u + pt.qpp[j] * sd_sq).abs() * self.inverse[j]
    }
}

/// The constraints of one set of [`Limits`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Constraints {
    pub effort: Effort,
    rate: Rate,
    acceleration: Acceleration,
}

impl Constraints {
    pub fn new(limits: &Limits) -> Self {
        let inverse = |l: [f64; 3]| l.map(|v| 1.0 / v);
        let (tau_max, qd_max, qdd_max) = (limits.tau_max(), limits.qd_max(), limits.qdd_max());
        Constraints {
            effort: Effort { tau_max, inverse: inverse(tau_max) },
            rate: Rate { qd_max, inverse: inverse(qd_max) },
            acceleration: Acceleration { qdd_max, inverse: inverse(qdd_max), finite: qdd_max.map(f64::is_finite) },
        }
    }

    /// Half-planes per grid point ([`Constraints::halves`]).
    pub fn rows(&self) -> usize {
        Effort::ROWS + self.acceleration.rows()
    }

    /// The half-planes of grid point `pt` (the first [`Constraints::rows`]), the viscous
    /// term bounded at tangent point ν.
    pub fn halves(&self, pt: &Point, nu: f64) -> [Half; MAX_ROWS] {
        let mut out = [Half::default(); MAX_ROWS];
        self.effort.halves(pt, nu, &mut out[..Effort::ROWS]);
        self.acceleration.halves(pt, &mut out[Effort::ROWS..]);
        out
    }

    /// The largest ṡ² the first-order constraints allow at `pt`.
    pub fn cap(&self, pt: &Point) -> f64 {
        self.rate.cap(pt)
    }

    /// The constraint closest to its limit at `pt` for (ṡ² = `sd_sq`, s̈ = `u`) and its use
    /// (value / limit); the first of equals, actuator by actuator.
    pub fn usage(&self, pt: &Point, sd_sq: f64, u: f64) -> (u8, f64) {
        let sd = sd_sq.sqrt();
        let mut best = (NONE, f64::NEG_INFINITY);
        let mut consider = |code: usize, v: f64| {
            if v > best.1 {
                best = (code as u8, v);
            }
        };
        for j in 0..3 {
            consider(Effort::CODE + j, self.effort.usage(pt, j, sd_sq, u));
            consider(Rate::CODE + j, self.rate.usage(pt, j, sd));
            consider(Acceleration::CODE + j, self.acceleration.usage(pt, j, sd_sq, u));
        }
        best
    }
}
