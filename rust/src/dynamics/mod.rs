//! Inverse dynamics by the virtual work principle (section 3), lumped and distributed mass
//! models, and the forms controllers use: τ = M(q)·q̈ + h(q, q̇).
//!
//! Both models reduce to the appendix's structure (eq. 6): generalized forces K_q acting
//! directly on q and F_x acting on x, mapped through J_xq = Jx⁻¹Jq:
//! τ = K_q + J_xqᵀ · F_x, where the appendix has K_q = (K1, K2, K3), F_x = (0, K4 + K5, K6).
//! The distributed model adds its rotational-inertia terms to the same K_q and F_x.
//!
//! τ is linear in the standard parameters π ([`crate::params::PI_NAMES`]): each model is
//! written once, as its basis, the terms of K_q and F_x each with the `Sum` of parameters
//! it carries (the appendix's K1…K6 read term by term), handed to a `Sink`. Inverse
//! dynamics contracts the basis with π's precomputed sums; the regressor
//! (`dynamics::regressor`) spreads each term over the columns of its parameters.
//!
//! One file per algorithm; every algorithm is generic over the lane type
//! ([`crate::lanes::Lane`]) and takes a [`Configuration`] that the caller has checked
//! ([`crate::Mechanism`] does). The checked, public entry points are `Mechanism`'s methods.

pub mod derivatives;
mod distributed;
mod friction;
mod lumped;
pub(crate) mod regressor;

use core::fmt;
use core::str::FromStr;

use nalgebra::{Matrix3, Vector3};

use crate::kinematics::{Configuration, Motion};
use crate::lanes::Lane;
use crate::params::Params;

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

/// A linear combination Σ c·π_j of standard parameters, as (j, c) pairs: the mass sums of
/// the appendix's K1…K6, for example (m1 + m2). `id` is its place in [`SUMS`], where the
/// weights of a parameter set are precomputed.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sum {
    pub id: usize,
    pub terms: &'static [(usize, f64)],
}

/// Every sum the models' bases are written with, each at the place of its `id`.
const SUMS: [&Sum; 17] = [
    &lumped::K1,
    &lumped::ARMS,
    &lumped::DISTAL,
    &lumped::K4,
    &lumped::K5.0,
    &lumped::K5.1,
    &lumped::K6.0,
    &lumped::K6.1,
    &distributed::I_AC,
    &distributed::I_CE,
    &distributed::I_PAR,
    &friction::FV[0],
    &friction::FV[1],
    &friction::FV[2],
    &friction::FC[0],
    &friction::FC[1],
    &friction::FC[2],
];

const _: () = {
    let mut i = 0;
    while i < SUMS.len() {
        assert!(SUMS[i].id == i, "a sum's id is its place in SUMS");
        i += 1;
    }
};

/// The parameters with what the algorithms precompute from them once (the value of every
/// `Sum` for this π, and the friction law), built when a [`crate::Mechanism`] is made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    params: Params,
    /// Σ c·π_j of each of [`SUMS`]
    sums: [f64; SUMS.len()],
    /// the friction law (skipped when every coefficient is zero)
    pub(crate) friction: friction::Friction,
}

impl Coefficients {
    /// Precomputes the coefficients of `params`.
    pub fn new(params: Params) -> Self {
        let pi = params.pi();
        let sums = SUMS.map(|s| s.terms.iter().map(|&(j, c)| c * pi[j]).sum());
        Coefficients { params, sums, friction: friction::Friction::new(&params) }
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

impl<S: Lane> Forces<S> {
    /// All −0.0, the neutral element of addition (−0.0 + v = v for every v, which the
    /// compiler folds; +0.0 + v is not v for v = −0.0, so it is not folded).
    #[inline(always)]
    pub(crate) fn neutral() -> Self {
        let z = Vector3::repeat(S::splat(-0.0));
        Forces { kq: z, fx: z }
    }
}

/// Where a model's basis goes: each term is `factor`·`value`·Σ c·π_j, a share of K_q[i] or
/// F_x[i], with `factor` a number of the geometry or g (multiplied into the sum once per
/// sample group rather than lane by lane) and `value` the kinematic term.
pub(crate) trait Sink<S: Lane> {
    /// adds `factor`·`value`·`sum` to K_q[i]
    fn kq(&mut self, sum: &Sum, i: usize, factor: f64, value: S);
    /// adds `factor`·`value`·`sum` to F_x[i]
    fn fx(&mut self, sum: &Sum, i: usize, factor: f64, value: S);
}

/// The basis contracted with the precomputed sums of one parameter set: its forces.
struct Contract<'a, S: Lane> {
    sums: &'a [f64; SUMS.len()],
    f: Forces<S>,
}

impl<S: Lane> Sink<S> for Contract<'_, S> {
    #[inline(always)]
    fn kq(&mut self, sum: &Sum, i: usize, factor: f64, value: S) {
        self.f.kq[i] += S::splat(self.sums[sum.id] * factor) * value;
    }
    #[inline(always)]
    fn fx(&mut self, sum: &Sum, i: usize, factor: f64, value: S) {
        self.f.fx[i] += S::splat(self.sums[sum.id] * factor) * value;
    }
}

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
fn forces<S: Lane>(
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

/// Joint-space mass matrix M(q) = ∂τ/∂q̈ (τ is linear in q̈): column j the directional
/// derivative of the models' bases along q̈_j ([`derivatives::mass_matrix`]), the terms that
/// carry q̈ only, so gravity and the velocity terms never enter (M is exact for any g).
/// Symmetric positive definite away from singularities when every body has mass.
#[inline(always)]
pub(crate) fn mass_matrix<S: Lane>(k: &Coefficients, model: Model, c: &Configuration<S>) -> Matrix3<S> {
    derivatives::mass_matrix(k, model, c)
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
