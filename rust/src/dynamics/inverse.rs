//! Inverse dynamics by the virtual work principle (section 3): the models' bases contracted
//! with the parameters' sums, τ = K_q + J_xqᵀ·F_x (eq. 6), and its directional derivative
//! along a tangent of the kinematics, the columns of the derivatives and of M(q).

use nalgebra::Vector3;

use super::coefficients::{Coefficients, Contract};
use super::tangent::{Point, Tangent};
use super::{distributed, lumped, Forces, Model, Sink};
use crate::kinematics::{Configuration, Motion};
use crate::lanes::Lane;
use crate::params::Params;

/// The inertial terms of `model`'s basis (everything but friction) at configuration `c`
/// for the motion (q̇, q̈), with gravity `g` (p.g(), or 0 for the mass matrix).
#[inline(always)]
pub(crate) fn basis<S: Lane>(
    p: &Params,
    model: Model,
    c: &Configuration<S>,
    qd: &Vector3<S>,
    qdd: &Vector3<S>,
    g: f64,
    sink: &mut impl Sink<S>,
) {
    basis_of(p, model, c, &c.motion(p, qd, qdd), qd, qdd, g, sink);
}

/// [`basis`] of the motion `m` of (q̇, q̈) at `c`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn basis_of<S: Lane>(
    p: &Params,
    model: Model,
    c: &Configuration<S>,
    m: &Motion<S>,
    qd: &Vector3<S>,
    qdd: &Vector3<S>,
    g: f64,
    sink: &mut impl Sink<S>,
) {
    lumped::basis(p, c, m, qd, qdd, g, sink);
    if model == Model::Distributed {
        distributed::basis(p, c, m, qdd, sink);
    }
}

/// Actuator forces τ = [τ1 N, τ2 N·m, τ3 N·m] for the motion (q̇, q̈) at configuration `c`
/// (eq. 6: τ = −f), plus the actuator friction (zero by default).
#[inline(always)]
pub(crate) fn inverse_dynamics<S: Lane>(
    k: &Coefficients,
    model: Model,
    c: &Configuration<S>,
    qd: &Vector3<S>,
    qdd: &Vector3<S>,
) -> Vector3<S> {
    let tau = without_friction(k, model, c, qd, qdd, k.params.g());
    if !k.friction.on {
        return tau;
    }
    // friction acts on q directly (a K_q term), apart: in the same sum it slows the lumped path
    let mut f = Contract { sums: &k.sums, f: Forces::neutral() };
    k.friction.basis(qd, &mut f);
    tau + f.f.kq
}

/// τ without friction, with gravity `g` (p.g(), or 0 for the planner's path terms).
#[inline(always)]
pub(crate) fn without_friction<S: Lane>(
    k: &Coefficients,
    model: Model,
    c: &Configuration<S>,
    qd: &Vector3<S>,
    qdd: &Vector3<S>,
    g: f64,
) -> Vector3<S> {
    forces_to_tau(c, &forces(k, model, c, &c.motion(&k.params, qd, qdd), qd, qdd, g))
}

/// K_q and F_x of the motion `m` of (q̇, q̈) at `c`, with gravity `g`: the basis contracted
/// with the precomputed sums.
#[inline(always)]
pub(super) fn forces<S: Lane>(
    k: &Coefficients,
    model: Model,
    c: &Configuration<S>,
    m: &Motion<S>,
    qd: &Vector3<S>,
    qdd: &Vector3<S>,
    g: f64,
) -> Forces<S> {
    let mut sum = Contract { sums: &k.sums, f: Forces::neutral() };
    basis_of(&k.params, model, c, m, qd, qdd, g, &mut sum);
    sum.f
}

/// Appendix f1–f3 assembled: τ = K_q + J_xqᵀ·F_x.
/// The paper prints f2 with K6·J_xq33; the transpose product needs K6·J_xq32 (erratum 4).
#[inline(always)]
pub(super) fn forces_to_tau<S: Lane>(c: &Configuration<S>, f: &Forces<S>) -> Vector3<S> {
    f.kq + c.jxq_tr_mul(&f.fx)
}

/// Bias forces h(q, q̇) = τ(q, q̇, 0): gravity, Coriolis, centrifugal and friction terms.
#[inline(always)]
pub(crate) fn bias_forces<S: Lane>(
    k: &Coefficients,
    model: Model,
    c: &Configuration<S>,
    qd: &Vector3<S>,
) -> Vector3<S> {
    inverse_dynamics(k, model, c, qd, &Vector3::zeros())
}

/// What the columns of ∂τ/∂q, ∂τ/∂q̇ and ∂τ/∂q̈ are computed from.
pub(super) struct Columns<'a, S: Lane> {
    pub k: &'a Coefficients,
    pub model: Model,
    pub c: &'a Configuration<S>,
    pub pt: &'a Point<S>,
    pub z: &'a Vector3<S>,
    pub qd: &'a Vector3<S>,
    pub qdd: &'a Vector3<S>,
}

impl<S: Lane> Columns<'_, S> {
    /// δτ along `t` (without friction).
    #[inline(always)]
    pub(super) fn tau(&self, t: &Tangent<S>) -> Vector3<S> {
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
