//! The kernels of the inverse dynamics and its terms: τ, M, h, (M, h), G and the regressor
//! Y of τ = Y·π.

use nalgebra::Vector3;

use super::{cat, m9, v3, Kernel};
use crate::dynamics::{self, regressor, Coefficients, Model};
use crate::kinematics::{Check, Configuration};
use crate::lanes::Lane;

/// τ(q, q̇, q̈) (eq. 6, appendix f1–f3 corrected).
pub(crate) struct InverseDynamics(pub Model);
impl Kernel<3, 3> for InverseDynamics {
    const CHECK: Check = Check::Full;
    const QUANTITY: &'static str = "tau";
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 3] {
        v3(dynamics::inverse_dynamics(k, self.0, c, &a[1], &a[2]))
    }
}

/// M(q).
pub(crate) struct MassMatrix(pub Model);
impl Kernel<1, 9> for MassMatrix {
    const CHECK: Check = Check::Full;
    const QUANTITY: &'static str = "M";
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, _: &[Vector3<S>; 1]) -> [S; 9] {
        m9(dynamics::mass_matrix(k, self.0, c))
    }
}

/// h(q, q̇) = τ(q, q̇, 0).
pub(crate) struct BiasForces(pub Model);
impl Kernel<2, 3> for BiasForces {
    const CHECK: Check = Check::Full;
    const QUANTITY: &'static str = "h";
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 2]) -> [S; 3] {
        v3(dynamics::bias_forces(k, self.0, c, &a[1]))
    }
}

/// (M(q), h(q, q̇)) from one kinematics evaluation.
pub(crate) struct DynamicsTerms(pub Model);
impl Kernel<2, 12> for DynamicsTerms {
    const CHECK: Check = Check::Full;
    const QUANTITY: &'static str = "M, h";
    const PAIRED: bool = false;
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 2]) -> [S; 12] {
        cat(&[&m9(dynamics::mass_matrix(k, self.0, c)), &v3(dynamics::bias_forces(k, self.0, c, &a[1]))])
    }
}

/// G(q) = τ(q, 0, 0): the actuator forces that hold the robot still.
pub(crate) struct GravityForces(pub Model);
impl Kernel<1, 3> for GravityForces {
    const CHECK: Check = Check::Full;
    const QUANTITY: &'static str = "G";
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, _: &[Vector3<S>; 1]) -> [S; 3] {
        let z = Vector3::zeros();
        v3(dynamics::inverse_dynamics(k, self.0, c, &z, &z))
    }
}

/// Y(q, q̇, q̈) with τ = Y·π (row-major 3 × P).
pub(crate) struct RegressorKernel(pub Model);
impl Kernel<3, 48> for RegressorKernel {
    const CHECK: Check = Check::Full;
    const QUANTITY: &'static str = "Y";
    const PAIRED: bool = false;
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 48] {
        regressor::regressor(k, self.0, c, &a[1], &a[2])
    }
}
