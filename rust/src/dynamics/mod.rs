//! Inverse dynamics by the virtual work principle (section 3), lumped and distributed mass
//! models, and the forms controllers use: τ = M(q)·q̈ + h(q, q̇).
//!
//! Both models reduce to the appendix's structure (eq. 6): generalized forces K_q acting
//! directly on q and F_x acting on x, mapped through J_xq = Jx⁻¹Jq:
//! τ = K_q + J_xqᵀ · F_x, where the appendix has K_q = (K1, K2, K3), F_x = (0, K4 + K5, K6).
//! The distributed model adds its rotational-inertia terms to the same K_q and F_x.
//!
//! One file per algorithm; every algorithm is generic over the lane type
//! ([`crate::lanes::Lane`]) and takes a [`Configuration`] that the caller has checked
//! ([`crate::Mechanism`] does). The checked, public entry points are `Mechanism`'s methods.

pub mod derivatives;
mod distributed;
mod friction;
mod lumped;
// the efforts along a path, for the planner (which needs std)
#[cfg(feature = "std")]
mod path;

use core::fmt;
use core::str::FromStr;

use nalgebra::{Matrix3, Vector3};

use crate::kinematics::{axis, Configuration, Motion};
use crate::lanes::Lane;
use crate::params::Params;

#[cfg(feature = "std")]
pub(crate) use path::{path_terms, PathTerms};

/// Which mass model to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Model {
    /// Section 3.1: bar masses lumped at their centres (eq. 3–6, appendix f1–f3).
    Lumped,
    /// Section 3.2: the lumped model plus the bars' rotational inertia (eq. 7–15).
    Distributed,
}

impl Model {
    /// Both models, in the order of their names.
    pub const ALL: [Model; 2] = [Model::Lumped, Model::Distributed];

    /// "lumped" or "distributed".
    pub fn name(self) -> &'static str {
        match self {
            Model::Lumped => "lumped",
            Model::Distributed => "distributed",
        }
    }
}

impl fmt::Display for Model {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A model name that is neither "lumped" nor "distributed".
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParseModelError;

impl fmt::Display for ParseModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("model must be 'lumped' or 'distributed'")
    }
}

impl core::error::Error for ParseModelError {}

impl FromStr for Model {
    type Err = ParseModelError;
    /// "lumped" or "distributed", in any case.
    fn from_str(s: &str) -> Result<Self, ParseModelError> {
        Model::ALL.into_iter().find(|m| m.name().eq_ignore_ascii_case(s)).ok_or(ParseModelError)
    }
}

/// The parameters with what the algorithms precompute from them once (the mass sums of
/// K1…K6 and the friction law), built when a [`crate::Mechanism`] is made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    params: Params,
    sums: lumped::MassSums,
    friction: friction::Friction,
}

impl Coefficients {
    /// Precomputes the coefficients of `params`.
    pub fn new(params: Params) -> Self {
        Coefficients { params, sums: lumped::MassSums::new(&params), friction: friction::Friction::new(&params) }
    }

    /// The physical parameters.
    pub fn params(&self) -> &Params {
        &self.params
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
/// (eq. 6: τ = −f), plus the actuator friction (zero by default).
#[inline(always)]
pub(crate) fn inverse_dynamics<S: Lane>(
    k: &Coefficients,
    model: Model,
    c: &Configuration<S>,
    qd: &Vector3<S>,
    qdd: &Vector3<S>,
) -> Vector3<S> {
    without_friction(k, model, c, qd, qdd, k.params.g()) + k.friction.eval(qd)
}

/// τ without friction, with gravity `g` (p.g(), or 0 for the mass matrix).
#[inline(always)]
fn without_friction<S: Lane>(
    k: &Coefficients,
    model: Model,
    c: &Configuration<S>,
    qd: &Vector3<S>,
    qdd: &Vector3<S>,
    g: f64,
) -> Vector3<S> {
    let m = c.motion(&k.params, qd, qdd);
    forces_to_tau(c, &forces(k, model, c, &m, qd, qdd, g))
}

/// K_q and F_x of the motion `m` of (q̇, q̈), with gravity `g`.
#[inline(always)]
fn forces<S: Lane>(
    k: &Coefficients,
    model: Model,
    c: &Configuration<S>,
    m: &Motion<S>,
    qd: &Vector3<S>,
    qdd: &Vector3<S>,
    g: f64,
) -> Forces<S> {
    let p = &k.params;
    let mut f = lumped::forces(p, &k.sums, c, m, qd, qdd, g);
    if model == Model::Distributed {
        distributed::add_rotational_inertia(p, c, m, qdd, &mut f);
    }
    f
}

/// Appendix f1–f3 assembled: τ = K_q + J_xqᵀ·F_x.
/// The paper prints f2 with K6·J_xq33; the transpose product needs K6·J_xq32 (erratum 4).
#[inline(always)]
fn forces_to_tau<S: Lane>(c: &Configuration<S>, f: &Forces<S>) -> Vector3<S> {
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

/// Joint-space mass matrix M(q): column j is τ(q, 0, e_j) without gravity (τ is linear in
/// q̈; leaving gravity out rather than subtracting it keeps M exact for any g), the forces of
/// the motion of (q̇, q̈) = (0, e_j): ẋ = Ċ = Ḋ = 0, ẍ = J_xq e_j, C̈ = ∂C/∂q2 (j = 2),
/// D̈ = ∂D/∂q3 (j = 3).
/// Symmetric positive definite away from singularities when every body has mass.
#[inline(always)]
pub(crate) fn mass_matrix<S: Lane>(k: &Coefficients, model: Model, c: &Configuration<S>) -> Matrix3<S> {
    let jxq = c.jxq();
    let [tc, _, td, _] = c.elbow_derivatives(&k.params);
    let column = |j: usize| mass_matrix_column(k, model, c, &jxq, (tc, td), j);
    Matrix3::from_columns(&[column(0), column(1), column(2)])
}

/// Column j of M(q), given J_xq, ∂C/∂q2 and ∂D/∂q3.
#[inline(always)]
fn mass_matrix_column<S: Lane>(
    k: &Coefficients,
    model: Model,
    c: &Configuration<S>,
    jxq: &Matrix3<S>,
    (tc, td): (Vector3<S>, Vector3<S>),
    j: usize,
) -> Vector3<S> {
    let z = Vector3::zeros();
    let only = |v: Vector3<S>, i: usize| if i == j { v } else { z };
    let xdd = jxq.column(j).into_owned();
    let m = Motion { xd: z, xdd, tc, td, cd: z, dd: z, cdd: only(tc, 1), ddd: only(td, 2) };
    forces_to_tau(c, &forces(k, model, c, &m, &z, &axis(j, S::splat(1.0)), 0.0))
}

/// The Cholesky factor L of a symmetric 3×3 matrix (lower triangle read), M = L·Lᵀ, and the
/// three pivots (squared diagonal of L): M is positive definite iff all pivots are > 0. A
/// non-positive pivot leaves NaN or ±inf in L.
#[inline(always)]
pub(crate) fn cholesky<S: Lane>(m: &Matrix3<S>) -> (Matrix3<S>, [S; 3]) {
    let d1 = m[(0, 0)];
    let l11 = d1.sqrt();
    let (l21, l31) = (m[(1, 0)] / l11, m[(2, 0)] / l11);
    let d2 = m[(1, 1)] - l21 * l21;
    let l22 = d2.sqrt();
    let l32 = (m[(2, 1)] - l31 * l21) / l22;
    let d3 = m[(2, 2)] - l31 * l31 - l32 * l32;
    let z = S::zero();
    (Matrix3::new(l11, z, z, l21, l22, z, l31, l32, d3.sqrt()), [d1, d2, d3])
}

/// Forward dynamics: q̈ = M(q)⁻¹ (τ − h(q, q̇)), solved by Cholesky. Where M is not
/// positive definite the result holds NaN or ±inf (the checked caller reports it).
#[inline(always)]
pub(crate) fn forward_dynamics<S: Lane>(
    k: &Coefficients,
    model: Model,
    c: &Configuration<S>,
    qd: &Vector3<S>,
    tau: &Vector3<S>,
) -> Vector3<S> {
    let (l, _) = cholesky(&mass_matrix(k, model, c));
    let b = tau - bias_forces(k, model, c, qd);
    // L y = b, then Lᵀ q̈ = y
    let y0 = b[0] / l[(0, 0)];
    let y1 = (b[1] - l[(1, 0)] * y0) / l[(1, 1)];
    let y2 = (b[2] - l[(2, 0)] * y0 - l[(2, 1)] * y1) / l[(2, 2)];
    let a2 = y2 / l[(2, 2)];
    let a1 = (y1 - l[(2, 1)] * a2) / l[(1, 1)];
    let a0 = (y0 - l[(1, 0)] * a1 - l[(2, 0)] * a2) / l[(0, 0)];
    Vector3::new(a0, a1, a2)
}
