//! Exact derivatives of the inverse dynamics, ∂τ/∂(q, q̇, q̈), of the forward dynamics,
//! ∂q̈/∂(q, q̇, τ), and of the motion x, ẋ, ẍ, by a hand-derived tangent (forward-mode) model:
//! for each input direction, the directional derivative of every quantity the dynamics
//! reads, in the lane type itself (f64 or F4), at the primal quantities computed once.
//!
//! Along a direction (δq, δq̇, δq̈):
//! - position: δx = J_xq δq, δC = ∂C/∂q2 δq2, δD = ∂D/∂q3 δq3, δu = δx − δC, δw = δx − δD,
//!   δs = −x2 δx2 / s;
//! - velocity: eq. 1 differentiated once, u·(ẋ − Ċ) = 0, differentiated along the direction:
//!   u·δẋ = u·δĊ − δu·(ẋ − Ċ) (and w, D likewise), δẋ1 = δq̇1;
//! - acceleration: eq. 1 differentiated twice, u·(ẍ − C̈) + |ẋ − Ċ|² = 0:
//!   u·δẍ = u·δC̈ − δu·(ẍ − C̈) − 2 (ẋ − Ċ)·(δẋ − δĊ), δẍ1 = δq̈1;
//! - forces: the product rule on the models' bases, term by term (`lumped::tangent` and
//!   `distributed::tangent`, beside the bases they differentiate), contracted with the same
//!   parameter sums;
//! - τ = K_q + Jq z with Jxᵀ z = F_x: δτ = δK_q + δJq z + Jq Jx⁻ᵀ (δF_x − δu z2 − δw z3).
//!
//! ∂τ/∂q̈ is M(q) (τ is linear in q̈), column j the tangent along q̈_j (only the accelerations
//! move: δẍ = J_xq e_j, δC̈ = ∂C/∂q2 δq̈2, δD̈ = ∂D/∂q3 δq̈3); ∂τ/∂q̇ adds the friction's
//! diagonal. The forward
//! dynamics' derivatives follow from the inverse ones (Carpentier & Mansard 2018):
//! ∂q̈/∂q = −M⁻¹ ∂τ/∂q and ∂q̈/∂q̇ = −M⁻¹ ∂τ/∂q̇ at q̈ = FD(q, q̇, τ), and ∂q̈/∂τ = M⁻¹.
//!
//! Friction: the smooth Coulomb law fc·tanh(q̇/v_eps) differentiates exactly; the exact sign
//! law (v_eps = 0) has derivative zero away from q̇_i = 0 and none at q̇_i = 0, where zero is
//! returned (the viscous term fv remains).
//!
//! Why not dual numbers through the lane-generic code: [`crate::dual::Dual`] runs through it
//! and gives the same derivatives (the tests' second exact method), but costs 12–17 times one
//! batched inverse dynamics (docs/performance.md). The tangent model differentiates the
//! constraints rather than the procedure that solves them (no derivative of 1/det Jx, of the
//! square roots of the forward kinematics), shares the primal quantities between the
//! directions, and skips the directions' structural zeros.

use nalgebra::{Matrix3, Vector3};

use super::{bias_forces, cholesky, distributed, forces, lumped, Coefficients, Contract, Forces, Model};
use crate::kinematics::{Configuration, Motion};
use crate::lanes::Lane;
use crate::params::Params;

/// Three 3×3 matrices of partial derivatives, entry (i, j) = ∂out_i/∂in_j.
pub(crate) type Partials<S> = (Matrix3<S>, Matrix3<S>, Matrix3<S>);

/// The directional derivatives, along q_j, q̇_j or q̈_j, of what the dynamics reads. Each
/// field is the derivative of the field of the same name of [`Configuration`] or [`Motion`];
/// the position-level ones are zero along q̇ and q̈, the rates too along q̈. The direction
/// is known when the code is compiled (every call is inlined with a constant `j`), so that
/// the terms it zeroes are skipped by [`Tangent::along_c`] and the like rather than
/// multiplied by zero.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tangent<S: Lane> {
    /// the direction: along q_j, q̇_j or q̈_j
    j: usize,
    along: Along,
    /// position level: δx, δu, δw, δ(diagonal of Jq), δs, δ(sin q2, cos q2), δ(sin q3, cos q3),
    /// δ(∂C/∂q2), δ(∂D/∂q3)
    pub x: Vector3<S>,
    pub u: Vector3<S>,
    pub w: Vector3<S>,
    pub jq: Vector3<S>,
    pub s: S,
    pub sc2: (S, S),
    pub sc3: (S, S),
    pub tc: Vector3<S>,
    pub td: Vector3<S>,
    /// rates: δẋ, δẍ, δĊ, δḊ, δC̈, δD̈
    pub xd: Vector3<S>,
    pub xdd: Vector3<S>,
    pub cd: Vector3<S>,
    pub dd: Vector3<S>,
    pub cdd: Vector3<S>,
    pub ddd: Vector3<S>,
}

/// Which input a [`Tangent`] moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Along {
    Q,
    Qd,
    Qdd,
}

/// The motion at (q, q̇, q̈) with what every direction's tangent reads: J_xq and the
/// derivatives of the elbows C, D.
struct Point<S: Lane> {
    m: Motion<S>,
    jxq: Matrix3<S>,
    elbow: [Vector3<S>; 4],
}

impl<S: Lane> Point<S> {
    #[inline(always)]
    fn new(p: &Params, c: &Configuration<S>, qd: &Vector3<S>, qdd: &Vector3<S>) -> Self {
        Point { m: c.motion(p, qd, qdd), jxq: c.jxq(), elbow: c.elbow_derivatives(p) }
    }

    /// J_xqᵀ·f from J_xq itself, whose first row is (1, 0, 0) exactly (x1 = q1): 6
    /// multiplications where [`Configuration::jxq_tr_mul`] solves with Jx.
    #[inline(always)]
    fn jxq_tr_mul(&self, f: &Vector3<S>) -> Vector3<S> {
        let j = &self.jxq;
        Vector3::new(
            f[0] + (j[(1, 0)] * f[1] + j[(2, 0)] * f[2]),
            j[(1, 1)] * f[1] + j[(2, 1)] * f[2],
            j[(1, 2)] * f[1] + j[(2, 2)] * f[2],
        )
    }
}

/// Jx⁻¹·(0, r1, r2): what the velocity and acceleration constraints give along q (δẋ1 = δẍ1
/// = 0), without [`Configuration::jx_solve`]'s terms of the first component.
#[inline(always)]
fn jx_solve_rows<S: Lane>(c: &Configuration<S>, r1: S, r2: S) -> Vector3<S> {
    let (u, w, k) = (&c.u, &c.w, c.inv_det_jx);
    Vector3::new(S::zero(), (w[2] * r1 - u[2] * r2) * k, (u[1] * r2 - w[1] * r1) * k)
}

impl<S: Lane> Tangent<S> {
    /// Whether the configuration moves (along q).
    #[inline(always)]
    pub fn moves(&self) -> bool {
        self.along == Along::Q
    }

    /// Whether the rates ẋ, Ċ, Ḋ move (along q and q̇; along q̈ only the accelerations do).
    #[inline(always)]
    pub fn rates_move(&self) -> bool {
        self.along != Along::Qdd
    }

    /// Whether q2 moves, hence C and ∂C/∂q2 (along q2).
    #[inline(always)]
    pub fn along_c(&self) -> bool {
        self.along == Along::Q && self.j == 1
    }

    /// Whether q3 moves, hence D and ∂D/∂q3 (along q3).
    #[inline(always)]
    pub fn along_d(&self) -> bool {
        self.along == Along::Q && self.j == 2
    }

    /// Whether q̇_i moves (along q̇_i, δq̇_i = 1).
    #[inline(always)]
    pub fn along_rate(&self, i: usize) -> bool {
        self.along == Along::Qd && self.j == i
    }

    /// Whether q̈_i moves (along q̈_i, δq̈_i = 1).
    #[inline(always)]
    pub fn along_acceleration(&self, i: usize) -> bool {
        self.along == Along::Qdd && self.j == i
    }

    /// Along q_j (j = 0, 1, 2) at the rates (q̇, q̈) of `pt`.
    #[inline(always)]
    fn along_q(c: &Configuration<S>, pt: &Point<S>, qd: &Vector3<S>, qdd: &Vector3<S>, j: usize) -> Self {
        let (z, zv) = (S::zero(), Vector3::zeros());
        let [tc, tc2, td, td2] = pt.elbow;
        let ((s2, c2), (s3, c3)) = (c.sc2, c.sc3);
        let (vc, vd) = (pt.m.xd - pt.m.cd, pt.m.xd - pt.m.dd);
        let x = pt.jxq.column(j).into_owned();
        let mut t = Tangent {
            j,
            along: Along::Q,
            x,
            u: x,
            w: x,
            jq: Vector3::new(z, x.dot(&tc), x.dot(&td)),
            s: -(c.x[1] * x[1]) / c.s,
            sc2: (z, z),
            sc3: (z, z),
            tc: zv,
            td: zv,
            xd: zv,
            xdd: zv,
            cd: zv,
            dd: zv,
            cdd: zv,
            ddd: zv,
        };
        // velocity constraints: u·δẋ = u·δĊ − δu·(ẋ − Ċ), δẋ1 = 0
        let (mut r1, mut r2) = (-t.u.dot(&vc), -t.w.dot(&vd));
        // q2 moves C and ∂C/∂q2 (q3, D likewise): Ċ = ∂C/∂q2 q̇2, C̈ = ∂C/∂q2 q̈2 +
        // ∂²C/∂q2² q̇2², with ∂³C/∂q2³ = −∂C/∂q2
        if t.along_c() {
            t.sc2 = (c2, -s2);
            t.tc = tc2;
            t.u = x - tc;
            t.jq[1] = t.u.dot(&tc) + c.u.dot(&tc2);
            t.cd = tc2 * qd[1];
            t.cdd = tc2 * qdd[1] - tc * (qd[1] * qd[1]);
            r1 = c.u.dot(&t.cd) - t.u.dot(&vc);
        }
        if t.along_d() {
            t.sc3 = (c3, -s3);
            t.td = td2;
            t.w = x - td;
            t.jq[2] = t.w.dot(&td) + c.w.dot(&td2);
            t.dd = td2 * qd[2];
            t.ddd = td2 * qdd[2] - td * (qd[2] * qd[2]);
            r2 = c.w.dot(&t.dd) - t.w.dot(&vd);
        }
        t.xd = jx_solve_rows(c, r1, r2);
        // acceleration constraints: u·δẍ = u·δC̈ − δu·(ẍ − C̈) − 2 (ẋ − Ċ)·(δẋ − δĊ), δẍ1 = 0
        let two = S::splat(2.0);
        let mut a1 = -t.u.dot(&(pt.m.xdd - pt.m.cdd)) - two * vc.dot(&(t.xd - t.cd));
        let mut a2 = -t.w.dot(&(pt.m.xdd - pt.m.ddd)) - two * vd.dot(&(t.xd - t.dd));
        if t.along_c() {
            a1 += c.u.dot(&t.cdd);
        }
        if t.along_d() {
            a2 += c.w.dot(&t.ddd);
        }
        t.xdd = jx_solve_rows(c, a1, a2);
        t
    }

    /// Along q̇_j (j = 0, 1, 2), from the tangent `tq` along q_j at the same point: the
    /// configuration stays, δẋ = J_xq e_j, and each point's acceleration moves twice as much
    /// as its velocity does along q_j (ṗ = J_p q̇ and p̈ = J_p q̈ + J̇_p q̇ give ∂ṗ/∂q = J̇_p
    /// and ∂p̈/∂q̇ = 2 J̇_p).
    #[inline(always)]
    fn along_qd(pt: &Point<S>, tq: &Self, j: usize) -> Self {
        let (zv, two) = (Vector3::zeros(), S::splat(2.0));
        let [tc, _, td, _] = pt.elbow;
        let rates = [if j == 1 { tc } else { zv }, if j == 2 { td } else { zv }];
        let accelerations = [tq.xd * two, tq.cd * two, tq.dd * two];
        Self::at_rest(j, Along::Qd, pt.jxq.column(j).into_owned(), rates, accelerations)
    }

    /// Along q̈_j (j = 0, 1, 2): only the accelerations move, δẍ = J_xq e_j, δC̈ = ∂C/∂q2 δq̈2,
    /// δD̈ = ∂D/∂q3 δq̈3 (τ is linear in q̈: the tangent's δτ is column j of M(q)).
    #[inline(always)]
    fn along_qdd(pt: &Point<S>, j: usize) -> Self {
        let zv = Vector3::zeros();
        let [tc, _, td, _] = pt.elbow;
        let accelerations = [pt.jxq.column(j).into_owned(), if j == 1 { tc } else { zv }, if j == 2 { td } else { zv }];
        Self::at_rest(j, Along::Qdd, zv, [zv, zv], accelerations)
    }

    /// A direction along which the configuration stays: δẋ = `xd`, (δĊ, δḊ) = `rates`,
    /// (δẍ, δC̈, δD̈) = `accelerations`.
    #[inline(always)]
    fn at_rest(j: usize, along: Along, xd: Vector3<S>, rates: [Vector3<S>; 2], accelerations: [Vector3<S>; 3]) -> Self {
        let (z, zv) = (S::zero(), Vector3::zeros());
        let ([cd, dd], [xdd, cdd, ddd]) = (rates, accelerations);
        Tangent {
            j,
            along,
            x: zv,
            u: zv,
            w: zv,
            jq: zv,
            s: z,
            sc2: (z, z),
            sc3: (z, z),
            tc: zv,
            td: zv,
            xd,
            xdd,
            cd,
            dd,
            cdd,
            ddd,
        }
    }
}

/// (∂τ/∂q, ∂τ/∂q̇) at (q, q̇, q̈), the motion `pt` of (q̇, q̈).
#[inline(always)]
fn tau_q_qd<S: Lane>(
    k: &Coefficients,
    model: Model,
    c: &Configuration<S>,
    pt: &Point<S>,
    qd: &Vector3<S>,
    qdd: &Vector3<S>,
) -> (Matrix3<S>, Matrix3<S>) {
    let z = c.jx_solve_transposed(&forces(k, model, c, &pt.m, qd, qdd, k.params.g()).fx);
    let friction = k.friction.derivative(qd);
    let at = Columns { k, model, c, pt, z: &z, qd, qdd };
    let (a0, a1, a2) = (at.along(0, &friction), at.along(1, &friction), at.along(2, &friction));
    (Matrix3::from_columns(&[a0.0, a1.0, a2.0]), Matrix3::from_columns(&[a0.1, a1.1, a2.1]))
}

/// M(q) = ∂τ/∂q̈ at configuration `c`: column j the tangent along q̈_j, the terms of the
/// models' bases that carry q̈.
#[inline(always)]
pub(crate) fn mass_matrix<S: Lane>(k: &Coefficients, model: Model, c: &Configuration<S>) -> Matrix3<S> {
    let zero = Vector3::zeros();
    mass_matrix_of(k, model, c, &Point::new(&k.params, c, &zero, &zero))
}

/// [`mass_matrix`] at J_xq and the elbows' derivatives of `pt` (its rates are not read).
#[inline(always)]
fn mass_matrix_of<S: Lane>(k: &Coefficients, model: Model, c: &Configuration<S>, pt: &Point<S>) -> Matrix3<S> {
    let zero = Vector3::zeros();
    let at = Columns { k, model, c, pt, z: &zero, qd: &zero, qdd: &zero };
    // no closure for the columns: one not inlined is not compiled for the batch's lanes
    Matrix3::from_columns(&[
        at.tau(&Tangent::along_qdd(pt, 0)),
        at.tau(&Tangent::along_qdd(pt, 1)),
        at.tau(&Tangent::along_qdd(pt, 2)),
    ])
}

/// What the columns of ∂τ/∂q, ∂τ/∂q̇ and ∂τ/∂q̈ are computed from.
struct Columns<'a, S: Lane> {
    k: &'a Coefficients,
    model: Model,
    c: &'a Configuration<S>,
    pt: &'a Point<S>,
    z: &'a Vector3<S>,
    qd: &'a Vector3<S>,
    qdd: &'a Vector3<S>,
}

impl<S: Lane> Columns<'_, S> {
    /// (∂τ/∂q_j, ∂τ/∂q̇_j), with the friction's derivative `friction` (diagonal).
    #[inline(always)]
    fn along(&self, j: usize, friction: &Vector3<S>) -> (Vector3<S>, Vector3<S>) {
        let tq = Tangent::along_q(self.c, self.pt, self.qd, self.qdd, j);
        let mut dqd = self.tau(&Tangent::along_qd(self.pt, &tq, j));
        dqd[j] += friction[j];
        (self.tau(&tq), dqd)
    }

    /// δτ along `t` (without friction).
    #[inline(always)]
    fn tau(&self, t: &Tangent<S>) -> Vector3<S> {
        let (k, c, z) = (self.k, self.c, self.z);
        let p = &k.params;
        let mut sum = Contract { sums: &k.sums, f: Forces::neutral() };
        lumped::tangent(p, c, &self.pt.m, self.qd, self.qdd, p.g(), t, &mut sum);
        if self.model == Model::Distributed {
            distributed::tangent(p, c, &self.pt.m, t, &mut sum);
        }
        let df = sum.f;
        if t.moves() {
            // δ(Jx⁻ᵀ F_x) = Jx⁻ᵀ (δF_x − δJxᵀ z), δJxᵀ z = δu z2 + δw z3 (the first row of Jx
            // is constant)
            df.kq + t.jq.component_mul(z) + self.pt.jxq_tr_mul(&(df.fx - (t.u * z[1] + t.w * z[2])))
        } else {
            df.kq + self.pt.jxq_tr_mul(&df.fx)
        }
    }
}

/// (∂τ/∂q, ∂τ/∂q̇, ∂τ/∂q̈ = M(q)) at (q, q̇, q̈), for the configuration `c` of q.
#[inline(always)]
pub(crate) fn inverse_dynamics_derivatives<S: Lane>(
    k: &Coefficients,
    model: Model,
    c: &Configuration<S>,
    qd: &Vector3<S>,
    qdd: &Vector3<S>,
) -> Partials<S> {
    let pt = Point::new(&k.params, c, qd, qdd);
    let (dq, dqd) = tau_q_qd(k, model, c, &pt, qd, qdd);
    (dq, dqd, mass_matrix_of(k, model, c, &pt))
}

/// (∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ = M⁻¹) at q̈ = M⁻¹(τ − h), for the configuration `c` of q. Where M
/// is not positive definite the result holds NaN (the checked caller reports it).
#[inline(always)]
pub(crate) fn forward_dynamics_derivatives<S: Lane>(
    k: &Coefficients,
    model: Model,
    c: &Configuration<S>,
    qd: &Vector3<S>,
    tau: &Vector3<S>,
) -> Partials<S> {
    let minv = spd_inverse(&mass_matrix(k, model, c));
    let qdd = mul(&minv, &(tau - bias_forces(k, model, c, qd)));
    let (dq, dqd) = tau_q_qd(k, model, c, &Point::new(&k.params, c, qd, &qdd), qd, &qdd);
    (-mul(&minv, &dq), -mul(&minv, &dqd), minv)
}

/// The inverse of a symmetric positive definite 3×3 matrix, M⁻¹ = L⁻ᵀ L⁻¹ from its Cholesky
/// factor L; NaN or ±inf where M is not positive definite.
#[inline(always)]
fn spd_inverse<S: Lane>(m: &Matrix3<S>) -> Matrix3<S> {
    let (l, _) = cholesky(m);
    let one = S::splat(1.0);
    let (i0, i1, i2) = (one / l[(0, 0)], one / l[(1, 1)], one / l[(2, 2)]);
    let i10 = -l[(1, 0)] * i0 * i1;
    let i21 = -l[(2, 1)] * i1 * i2;
    let i20 = -(l[(2, 0)] * i0 + l[(2, 1)] * i10) * i2;
    let z = S::zero();
    let li = Matrix3::new(i0, z, z, i10, i1, z, i20, i21, i2);
    mul(&li.transpose(), &li)
}

/// a·b for 3×3 matrices (or a 3×3 matrix and a column), over any lane type (entry by entry:
/// nalgebra's `from_fn` was left a call, at the baseline instruction set, in the SIMD levels).
#[inline(always)]
fn mul<S: Lane, const C: usize>(a: &Matrix3<S>, b: &nalgebra::SMatrix<S, 3, C>) -> nalgebra::SMatrix<S, 3, C> {
    let mut out = *b;
    for j in 0..C {
        let (b0, b1, b2) = (b[(0, j)], b[(1, j)], b[(2, j)]);
        for i in 0..3 {
            out[(i, j)] = a[(i, 0)] * b0 + a[(i, 1)] * b1 + a[(i, 2)] * b2;
        }
    }
    out
}

/// The derivatives of the motion: ∂x/∂q, ∂ẋ/∂q, ∂ẋ/∂q̇, ∂ẍ/∂q, ∂ẍ/∂q̇, ∂ẍ/∂q̈, where
/// ∂x/∂q = ∂ẋ/∂q̇ = ∂ẍ/∂q̈ = J_xq and ∂ẍ/∂q̇ = 2 ∂ẋ/∂q (= 2 J̇_xq).
#[inline(always)]
pub(crate) fn motion_derivatives<S: Lane>(
    p: &Params,
    c: &Configuration<S>,
    qd: &Vector3<S>,
    qdd: &Vector3<S>,
) -> [Matrix3<S>; 6] {
    let pt = Point::new(p, c, qd, qdd);
    let (q0, q1, q2) = (
        Tangent::along_q(c, &pt, qd, qdd, 0),
        Tangent::along_q(c, &pt, qd, qdd, 1),
        Tangent::along_q(c, &pt, qd, qdd, 2),
    );
    let (j, two) = (pt.jxq, S::splat(2.0));
    let xdd_qd = Matrix3::from_columns(&[q0.xd * two, q1.xd * two, q2.xd * two]);
    [j, Matrix3::from_columns(&[q0.xd, q1.xd, q2.xd]), j, Matrix3::from_columns(&[q0.xdd, q1.xdd, q2.xdd]), xdd_qd, j]
}

#[cfg(test)]
mod tests {
    //! The tangent model against dual numbers run through the lane-generic inverse dynamics,
    //! forward dynamics (Cholesky included, not via −M⁻¹ ∂τ) and motion: two exact methods,
    //! on random parameters (friction included) and states, both models.
    use nalgebra::{Matrix3, Vector3};

    use super::super::{forward_dynamics, inverse_dynamics, Coefficients, Model};
    use super::{forward_dynamics_derivatives, inverse_dynamics_derivatives, motion_derivatives};
    use crate::dual::Dual;
    use crate::kinematics::Configuration;
    use crate::params::{Params, RawParams};
    use crate::Mechanism;

    type D9 = Dual<f64, 9>;

    /// xorshift64*: uniform in [lo, hi)
    struct Rng(u64);
    impl Rng {
        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            let u = (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
            lo + (hi - lo) * u
        }
    }

    fn params(r: &mut Rng, sign_law: bool) -> Params {
        let mut p = RawParams::default();
        for (name, v) in RawParams::default().fields() {
            let scale = match name {
                "L" | "l" | "a1" | "a2" | "a5" => r.uniform(0.9, 1.1),
                "g" | "a4" | "a6" => 1.0,
                _ => r.uniform(0.3, 2.0),
            };
            p.set(name, v * scale);
        }
        p.M = r.uniform(0.0, 0.5);
        (p.fv1, p.fv2, p.fv3) = (r.uniform(0.0, 2.0), r.uniform(0.0, 0.5), r.uniform(0.0, 0.5));
        (p.fc1, p.fc2, p.fc3) = (r.uniform(0.0, 3.0), r.uniform(0.0, 1.0), r.uniform(0.0, 1.0));
        p.v_eps = if sign_law { 0.0 } else { r.uniform(0.05, 0.5) };
        Params::new(p).unwrap()
    }

    /// Random valid (q, q̇, q̈, τ) for `m`: q inside the workspace, away from singularities.
    fn state(r: &mut Rng, m: &Mechanism) -> [Vector3<f64>; 4] {
        loop {
            let q = Vector3::new(r.uniform(-0.08, 0.08), r.uniform(0.3, 1.3), r.uniform(0.3, 1.3));
            let ok = m.margins(&q).is_ok_and(|mg| mg[0] > 0.05 && mg[3] > 0.1) && m.configuration(&q).is_ok();
            if ok {
                let v = |r: &mut Rng, a: f64| Vector3::new(r.uniform(-a, a), r.uniform(-a, a), r.uniform(-a, a));
                return [q, v(r, 3.0), v(r, 30.0), v(r, 5.0)];
            }
        }
    }

    fn seeded(v: &Vector3<f64>, first: usize) -> Vector3<D9> {
        Vector3::from_fn(|i, _| D9::seed(v[i], first + i))
    }

    /// Columns 3k..3k + 3 of the partials of `t`.
    fn block(t: &Vector3<D9>, k: usize) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| t[i].d[3 * k + j])
    }

    /// max |a − b| / |b| (Frobenius), the agreement of two exact methods
    fn rel(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
        (a - b).norm() / b.norm()
    }

    #[test]
    fn tangents_equal_duals() {
        let mut r = Rng(0x9E37_79B9_7F4A_7C15);
        let mut worst = [0.0f64; 4];
        for case in 0..60 {
            let p = params(&mut r, case % 3 == 0);
            let (m, k) = (Mechanism::new(p), Coefficients::new(p));
            let [q, qd, qdd, tau] = state(&mut r, &m);
            let c = m.configuration(&q).unwrap();
            let (cd, _) = Configuration::<D9>::compute(&p, &seeded(&q, 0));
            for model in Model::ALL {
                let (dq, dqd, dqdd) = inverse_dynamics_derivatives(&k, model, &c, &qd, &qdd);
                let t = inverse_dynamics(&k, model, &cd, &seeded(&qd, 3), &seeded(&qdd, 6));
                let (fq, fqd, ftau) = forward_dynamics_derivatives(&k, model, &c, &qd, &tau);
                let a = forward_dynamics(&k, model, &cd, &seeded(&qd, 3), &seeded(&tau, 6));
                let errs = [
                    rel(&dq, &block(&t, 0)).max(rel(&dqd, &block(&t, 1))),
                    rel(&dqdd, &block(&t, 2)),
                    rel(&fq, &block(&a, 0)).max(rel(&fqd, &block(&a, 1))),
                    rel(&ftau, &block(&a, 2)),
                ];
                for (w, e) in worst.iter_mut().zip(errs) {
                    assert!(e < 1e-12, "{model}, case {case}: {errs:?} at q = {q}, qd = {qd}");
                    *w = w.max(e);
                }
            }
        }
        println!("worst relative differences (dtau_dq|qd, M, dqdd_dq|qd, M^-1): {worst:?}");
    }

    #[test]
    fn motion_tangents_equal_duals() {
        let mut r = Rng(7);
        for _ in 0..40 {
            let p = params(&mut r, false);
            let m = Mechanism::new(p);
            let [q, qd, qdd, _] = state(&mut r, &m);
            let c = m.configuration(&q).unwrap();
            let d = motion_derivatives(&p, &c, &qd, &qdd);
            let (cd, _) = Configuration::<D9>::compute(&p, &seeded(&q, 0));
            let mo = cd.motion(&p, &seeded(&qd, 3), &seeded(&qdd, 6));
            let want = [
                block(&cd.x, 0),
                block(&mo.xd, 0),
                block(&mo.xd, 1),
                block(&mo.xdd, 0),
                block(&mo.xdd, 1),
                block(&mo.xdd, 2),
            ];
            for (got, want) in d.iter().zip(&want) {
                assert!(rel(got, want) < 1e-12, "{got} vs {want}");
            }
        }
    }
}
