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
//! One file per algorithm (inverse dynamics and its tangent, the mass matrix, forward dynamics
//! with its Cholesky factor, the tangents of the kinematics, the derivatives, the regressor, and
//! the models' bases: lumped, distributed, friction); every algorithm is generic over the lane type
//! ([`crate::lanes::Lane`]) and takes a [`Configuration`](crate::kinematics::Configuration) that the caller has checked
//! ([`crate::Mechanism`] does). The checked, public entry points are `Mechanism`'s methods.

pub(crate) mod coefficients;
pub mod derivatives;
mod distributed;
mod forward;
mod friction;
mod inverse;
mod lumped;
mod mass_matrix;
pub(crate) mod regressor;
mod tangent;

use core::fmt;
use core::str::FromStr;

use nalgebra::Vector3;

use crate::lanes::Lane;

pub use coefficients::Coefficients;
pub(crate) use forward::{cholesky, forward_dynamics};
pub(crate) use inverse::{bias_forces, inverse_dynamics};
// the planner's efforts along a path (crate::plan, which needs std) are τ without friction at g = 0
#[cfg(feature = "std")]
pub(crate) use inverse::without_friction;
pub(crate) use mass_matrix::mass_matrix;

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
