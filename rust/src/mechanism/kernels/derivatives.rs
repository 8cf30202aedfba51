//! The kernels of the derivatives: of the inverse and forward dynamics, and of the end
//! effector's motion (the tangent model of [`crate::dynamics::derivatives`]).

use nalgebra::Vector3;

use super::forward_dynamics::mass_matrix_error;
use super::{cat, m9, Kernel};
use crate::dynamics::{self, Coefficients, Model};
use crate::error::Error;
use crate::kinematics::{Check, Configuration};
use crate::lanes::Lane;
use crate::simd::Isa;

/// (∂τ/∂q, ∂τ/∂q̇, ∂τ/∂q̈ = M) (the tangent model of [`dynamics::derivatives`]).
pub(crate) struct InverseDynamicsDerivatives(pub Model);
impl Kernel<3, 27> for InverseDynamicsDerivatives {
    const CHECK: Check = Check::Full;
    const QUANTITY: &'static str = "dtau_dq, dtau_dqd, dtau_dqdd";
    const PAIRED: bool = false;
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 27] {
        let (dq, dqd, dqdd) = dynamics::derivatives::inverse_dynamics_derivatives(k, self.0, c, &a[1], &a[2]);
        cat(&[&m9(dq), &m9(dqd), &m9(dqdd)])
    }
    // a function of its own at the level's instruction set: inlined, the chunk loop's group
    // closure once grew too large to be inlined into the loop's target-feature function and
    // ran at the baseline (167 against 119 ns, lumped, N = 1e3, avx2); with the loop a
    // `simd::Job` and the register lanes, inlined whole it is compiled for the level but was
    // slower still (57-64 against 50-51 ns)
    #[inline(always)]
    fn eval_at<S: Lane, I: Isa>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 27] {
        I::apart(
            #[inline(always)]
            || self.eval(k, c, a),
        )
    }
}

/// (∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ = M⁻¹) from the inverse dynamics' derivatives.
pub(crate) struct ForwardDynamicsDerivatives(pub Model);
impl Kernel<3, 27> for ForwardDynamicsDerivatives {
    const CHECK: Check = Check::Full;
    const QUANTITY: &'static str = "dqdd_dq, dqdd_dqd, dqdd_dtau";
    const PAIRED: bool = false;
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 27] {
        let (dq, dqd, dtau) = dynamics::derivatives::forward_dynamics_derivatives(k, self.0, c, &a[1], &a[2]);
        cat(&[&m9(dq), &m9(dqd), &m9(dtau)])
    }
    // as InverseDynamicsDerivatives::eval_at
    #[inline(always)]
    fn eval_at<S: Lane, I: Isa>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 27] {
        I::apart(
            #[inline(always)]
            || self.eval(k, c, a),
        )
    }
    fn diagnose(&self, k: &Coefficients, c: &Configuration, _: &[Vector3<f64>; 3]) -> Error {
        mass_matrix_error(k, self.0, c, Self::QUANTITY)
    }
}

/// ∂x/∂q, ∂ẋ/∂q, ∂ẋ/∂q̇, ∂ẍ/∂q, ∂ẍ/∂q̇, ∂ẍ/∂q̈ (the tangent model of
/// [`dynamics::derivatives`]).
pub(crate) struct KinematicsDerivativesKernel;
impl Kernel<3, 54> for KinematicsDerivativesKernel {
    const CHECK: Check = Check::Full;
    const QUANTITY: &'static str = "kinematics derivatives";
    const PAIRED: bool = false;
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 54] {
        let d = dynamics::derivatives::motion_derivatives(k.params(), c, &a[1], &a[2]);
        cat(&d.map(m9).each_ref().map(|m| m.as_slice()))
    }
}
