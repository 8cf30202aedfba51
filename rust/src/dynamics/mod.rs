//! Inverse dynamics by the virtual work principle (section 3), lumped and distributed mass
//! models, and the forms controllers use: τ = M(q)·q̈ + h(q, q̇).
//!
//! Both models reduce to the appendix's structure (eq. 6): generalized forces K_q acting
//! directly on q and F_x acting on x, mapped through J_xq = Jx⁻¹Jq:
//! τ = K_q + J_xqᵀ · F_x, where the appendix has K_q = (K1, K2, K3), F_x = (0, K4 + K5, K6).
//! The distributed model adds its rotational-inertia terms to the same K_q and F_x.

mod distributed;
mod lumped;

use std::str::FromStr;

use nalgebra::{Matrix3, Vector3};

use crate::error::Error;
use crate::kinematics::Configuration;
use crate::lanes::Lane;
use crate::params::Params;

pub(crate) use lumped::MassSums;

/// Which mass model to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Model {
    /// Section 3.1: bar masses lumped at their centres (eq. 3–6, appendix f1–f3).
    Lumped,
    /// Section 3.2: the lumped model plus the bars' rotational inertia (eq. 7–15).
    Distributed,
}

impl FromStr for Model {
    type Err = ();
    fn from_str(s: &str) -> Result<Self, ()> {
        match s {
            "lumped" => Ok(Model::Lumped),
            "distributed" => Ok(Model::Distributed),
            _ => Err(()),
        }
    }
}

/// Generalized inertia-minus-gravity forces: K_q acts on q directly, F_x on x.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Forces<S: Lane> {
    /// (K1, K2, K3) [N, N·m, N·m]
    pub kq: Vector3<S>,
    /// force on the end-effector coordinates (N); the appendix's (0, K4 + K5, K6)
    pub fx: Vector3<S>,
}

/// Actuator forces τ = [τ1 N, τ2 N·m, τ3 N·m] for the motion (q̇, q̈) at configuration `c`
/// (eq. 6: τ = −f), plus the actuator friction of [`Params::friction`] (zero by default).
pub fn inverse_dynamics(
    p: &Params,
    model: Model,
    c: &Configuration,
    qd: &Vector3<f64>,
    qdd: &Vector3<f64>,
) -> Vector3<f64> {
    without_friction(p, model, c, qd, qdd, p.g()) + p.friction(qd)
}

/// τ without friction, with gravity `g` (p.g(), or 0 for the mass matrix), for one sample
/// (`S = f64`) or four ([`F4`](crate::lanes::F4)).
#[inline(always)]
pub(crate) fn without_friction<S: Lane>(
    p: &Params,
    model: Model,
    c: &Configuration<S>,
    qd: &Vector3<S>,
    qdd: &Vector3<S>,
    g: f64,
) -> Vector3<S> {
    let m = c.motion(p, qd, qdd);
    let mut f = lumped::forces(p, c, &m, qd, qdd, g);
    if model == Model::Distributed {
        distributed::add_rotational_inertia(p, c, &m, qdd, &mut f);
    }
    forces_to_tau(c, &f)
}

/// Appendix f1–f3 assembled: τ = K_q + J_xqᵀ·F_x.
/// The paper prints f2 with K6·J_xq33; the transpose product needs K6·J_xq32 (erratum 4).
#[inline(always)]
fn forces_to_tau<S: Lane>(c: &Configuration<S>, f: &Forces<S>) -> Vector3<S> {
    f.kq + c.jxq_tr_mul(&f.fx)
}

/// Gravity forces G(q) = τ(q, 0, 0) [N, N·m, N·m].
pub fn gravity_forces(p: &Params, model: Model, c: &Configuration) -> Vector3<f64> {
    let z = Vector3::zeros();
    inverse_dynamics(p, model, c, &z, &z)
}

/// Bias forces h(q, q̇) = τ(q, q̇, 0): gravity, Coriolis, centrifugal and friction terms.
pub fn bias_forces(p: &Params, model: Model, c: &Configuration, qd: &Vector3<f64>) -> Vector3<f64> {
    inverse_dynamics(p, model, c, qd, &Vector3::zeros())
}

/// Joint-space mass matrix M(q): column j is τ(q, 0, e_j) without gravity (τ is linear in
/// q̈; leaving gravity out rather than subtracting it keeps M exact for any g).
/// Symmetric positive definite away from singularities.
pub fn mass_matrix(p: &Params, model: Model, c: &Configuration) -> Matrix3<f64> {
    let z = Vector3::zeros();
    let columns = [0, 1, 2].map(|j| without_friction(p, model, c, &z, &Vector3::ith(j, 1.0), 0.0));
    Matrix3::from_columns(&columns)
}

/// Forward dynamics: q̈ = M(q)⁻¹ (τ − h(q, q̇)), solved by Cholesky.
pub fn forward_dynamics(
    p: &Params,
    model: Model,
    c: &Configuration,
    qd: &Vector3<f64>,
    tau: &Vector3<f64>,
) -> Result<Vector3<f64>, Error> {
    let mm = mass_matrix(p, model, c);
    let h = bias_forces(p, model, c, qd);
    match mm.cholesky() {
        Some(ch) => Ok(ch.solve(&(tau - h))),
        None => Err(Error::MassMatrixNotPositiveDefinite { det: mm.determinant() }),
    }
}
