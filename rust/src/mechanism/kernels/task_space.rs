//! The kernels of the maps between task space and joint space: the task Jacobian, and the
//! joint rates and accelerations of end-effector ones.

use nalgebra::Vector3;

use super::{m9, Kernel};
use crate::dynamics::Coefficients;
use crate::kinematics::{Check, Configuration};
use crate::lanes::Lane;

/// The task Jacobian J = Jx⁻¹·Jq = ∂x/∂q (ẋ = J q̇).
pub(crate) struct TaskJacobian;
impl Kernel<1, 9> for TaskJacobian {
    const CHECK: Check = Check::Full;
    const QUANTITY: &'static str = "J";
    #[inline(always)]
    fn eval<S: Lane>(&self, _: &Coefficients, c: &Configuration<S>, _: &[Vector3<S>; 1]) -> [S; 9] {
        m9(c.jxq())
    }
}

/// q̇ = Jq⁻¹·Jx·ẋ (eq. 2 solved for the joint rates).
pub(crate) struct JointRates;
impl Kernel<2, 3> for JointRates {
    const CHECK: Check = Check::Task;
    const QUANTITY: &'static str = "qd";
    #[inline(always)]
    fn eval<S: Lane>(&self, _: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 2]) -> [S; 3] {
        let xd = &a[1];
        [xd[0], c.u.dot(xd) / c.jq[1], c.w.dot(xd) / c.jq[2]]
    }
}

/// q̈ from (q, q̇, ẍ): eq. 1 differentiated twice, u·(ẍ − C̈) = −|ẋ − Ċ|² with
/// C̈ = ∂C/∂q2 q̈2 + ∂²C/∂q2² q̇2² (and likewise for the right limb), solved for q̈.
pub(crate) struct JointAccelerations;
impl Kernel<3, 3> for JointAccelerations {
    const CHECK: Check = Check::Task;
    const QUANTITY: &'static str = "qdd";
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 3] {
        let (qd, xdd) = (&a[1], &a[2]);
        let [cp, cpp, dp, dpp] = c.elbow_derivatives(k.params());
        let xd = c.jx_solve(&c.jq.component_mul(qd));
        let (vc, vd) = (xd - cp * qd[1], xd - dp * qd[2]);
        [
            xdd[0],
            (c.u.dot(xdd) + vc.dot(&vc) - c.u.dot(&cpp) * qd[1] * qd[1]) / c.jq[1],
            (c.w.dot(xdd) + vd.dot(&vd) - c.w.dot(&dpp) * qd[2] * qd[2]) / c.jq[2],
        ]
    }
}
