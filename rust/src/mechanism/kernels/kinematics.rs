//! The kernels of the kinematics: the position, the motion, the Jacobians of eq. 2, the
//! singularity margins, the branches and the residuals of eq. 1.

use nalgebra::Vector3;

use super::{cat, v3, Kernel};
use crate::dynamics::Coefficients;
use crate::kinematics::{self, Check, Configuration};
use crate::lanes::Lane;

/// Forward kinematics x(q).
pub(crate) struct Position;
impl Kernel<1, 3> for Position {
    const CHECK: Check = Check::Position;
    const QUANTITY: &'static str = "x";
    #[inline(always)]
    fn eval<S: Lane>(&self, _: &Coefficients, c: &Configuration<S>, _: &[Vector3<S>; 1]) -> [S; 3] {
        v3(c.x)
    }
}

/// (x, ẋ, ẍ) from (q, q̇, q̈) (eq. 2 and its time derivative).
pub(crate) struct ForwardKinematicsMotion;
impl Kernel<3, 9> for ForwardKinematicsMotion {
    const CHECK: Check = Check::Full;
    const QUANTITY: &'static str = "xd, xdd";
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 9] {
        let m = c.motion(k.params(), &a[1], &a[2]);
        cat(&[&v3(c.x), &v3(m.xd), &v3(m.xdd)])
    }
}

/// Jx and Jq of eq. 2 (defined up to the singularities).
pub(crate) struct Jacobians;
impl Kernel<1, 18> for Jacobians {
    const CHECK: Check = Check::Position;
    const QUANTITY: &'static str = "Jx, Jq";
    const PAIRED: bool = false;
    #[inline(always)]
    fn eval<S: Lane>(&self, _: &Coefficients, c: &Configuration<S>, _: &[Vector3<S>; 1]) -> [S; 18] {
        let (o, z) = (S::splat(1.0), S::zero());
        let (u, w, jq) = (c.u, c.w, c.jq);
        cat(&[&[o, z, z, u[0], u[1], u[2], w[0], w[1], w[2]], &[jq[0], z, z, z, jq[1], z, z, z, jq[2]]])
    }
}

/// The normalized singularity margins of [`Configuration::margins`].
pub(crate) struct Margins;
impl Kernel<1, 4> for Margins {
    const CHECK: Check = Check::Position;
    const QUANTITY: &'static str = "margins";
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, _: &[Vector3<S>; 1]) -> [S; 4] {
        c.margins(k.params())
    }
}

/// The branches at q: the signs of J_q22 and J_q33 (the elbow branch of each RSS limb, +1
/// out as at home, −1 in) and of det Jx (the assembly mode, +1 the working mode); 0 exactly
/// at the singularity.
pub(crate) struct Branches;
impl Kernel<1, 3> for Branches {
    const CHECK: Check = Check::Position;
    const QUANTITY: &'static str = "branches";
    #[inline(always)]
    fn eval<S: Lane>(&self, _: &Coefficients, c: &Configuration<S>, _: &[Vector3<S>; 1]) -> [S; 3] {
        [c.jq[1].sign(), c.jq[2].sign(), c.det_jx.sign()]
    }
}

/// Eq. 1's residuals φ(q, x) at any finite (q, x) (the configuration's sin and cos of q2, q3).
pub(crate) struct ConstraintResiduals;
impl Kernel<2, 3> for ConstraintResiduals {
    const CHECK: Check = Check::Inputs;
    const QUANTITY: &'static str = "phi";
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 2]) -> [S; 3] {
        kinematics::residuals(k.params(), a[0][0], &a[1], c.sc2, c.sc3)
    }
}
