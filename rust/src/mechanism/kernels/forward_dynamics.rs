//! The kernel of the forward dynamics, and why it fails at a valid configuration.

use nalgebra::Vector3;

use super::{v3, Kernel};
use crate::dynamics::{self, Coefficients, Model};
use crate::error::Error;
use crate::kinematics::{Check, Configuration};
use crate::lanes::Lane;

/// q̈ = M⁻¹(τ − h).
pub(crate) struct ForwardDynamics(pub Model);
impl Kernel<3, 3> for ForwardDynamics {
    const CHECK: Check = Check::Full;
    const QUANTITY: &'static str = "qdd";
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 3] {
        v3(dynamics::forward_dynamics(k, self.0, c, &a[1], &a[2]))
    }
    fn diagnose(&self, k: &Coefficients, c: &Configuration, _: &[Vector3<f64>; 3]) -> Error {
        mass_matrix_error(k, self.0, c, Self::QUANTITY)
    }
}

/// Why the forward dynamics (or its derivatives) of finite inputs at a valid configuration is
/// not finite: a mass matrix that is not positive definite, or else an overflow.
pub(super) fn mass_matrix_error(k: &Coefficients, model: Model, c: &Configuration, quantity: &'static str) -> Error {
    let mm = dynamics::mass_matrix(k, model, c);
    let (_, pivots) = dynamics::cholesky(&mm);
    if pivots.iter().all(|d| *d > 0.0) {
        Error::NonFiniteResult { quantity }
    } else {
        Error::MassMatrixNotPositiveDefinite { det: mm.determinant() }
    }
}
