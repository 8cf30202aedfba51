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
//!   `distributed::tangent`, beside the bases they differentiate, along the tangents of
//!   `dynamics::tangent`), contracted with the same parameter sums (`inverse::Columns`);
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

use super::coefficients::Coefficients;
use super::forward::cholesky;
use super::inverse::{bias_forces, forces, Columns};
use super::mass_matrix::{mass_matrix, mass_matrix_of};
use super::tangent::{Point, Tangent};
use super::Model;
use crate::kinematics::Configuration;
use crate::lanes::Lane;
use crate::params::Params;

/// Three 3×3 matrices of partial derivatives, entry (i, j) = ∂out_i/∂in_j.
pub(crate) type Partials<S> = (Matrix3<S>, Matrix3<S>, Matrix3<S>);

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
    let (a0, a1, a2) = (along(&at, 0, &friction), along(&at, 1, &friction), along(&at, 2, &friction));
    (Matrix3::from_columns(&[a0.0, a1.0, a2.0]), Matrix3::from_columns(&[a0.1, a1.1, a2.1]))
}

/// (∂τ/∂q_j, ∂τ/∂q̇_j) of the columns `at`, with the friction's derivative `friction` (diagonal).
#[inline(always)]
fn along<S: Lane>(at: &Columns<'_, S>, j: usize, friction: &Vector3<S>) -> (Vector3<S>, Vector3<S>) {
    let tq = Tangent::along_q(at.c, at.pt, at.qd, at.qdd, j);
    let mut dqd = at.tau(&Tangent::along_qd(at.pt, &tq, j));
    dqd[j] += friction[j];
    (at.tau(&tq), dqd)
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
