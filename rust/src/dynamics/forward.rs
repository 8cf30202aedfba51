//! Forward dynamics q̈ = M(q)⁻¹ (τ − h(q, q̇)), by the Cholesky factor of M(q).

use nalgebra::{Matrix3, Vector3};

use super::coefficients::Coefficients;
use super::inverse::bias_forces;
use super::mass_matrix::mass_matrix;
use super::Model;
use crate::kinematics::Configuration;
use crate::lanes::Lane;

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
