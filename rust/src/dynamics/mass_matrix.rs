//! The joint-space mass matrix M(q) = ∂τ/∂q̈, column by column the directional derivative of
//! inverse dynamics along q̈_j.

use nalgebra::{Matrix3, Vector3};

use super::coefficients::Coefficients;
use super::inverse::Columns;
use super::tangent::{Point, Tangent};
use super::Model;
use crate::kinematics::Configuration;
use crate::lanes::Lane;

/// Joint-space mass matrix M(q) = ∂τ/∂q̈ (τ is linear in q̈): column j the directional
/// derivative of the models' bases along q̈_j, the terms that
/// carry q̈ only, so gravity and the velocity terms never enter (M is exact for any g).
/// Symmetric positive definite away from singularities when every body has mass.
#[inline(always)]
pub(crate) fn mass_matrix<S: Lane>(k: &Coefficients, model: Model, c: &Configuration<S>) -> Matrix3<S> {
    let zero = Vector3::zeros();
    mass_matrix_of(k, model, c, &Point::new(&k.params, c, &zero, &zero))
}

/// [`mass_matrix`] at J_xq and the elbows' derivatives of `pt` (its rates are not read).
#[inline(always)]
pub(super) fn mass_matrix_of<S: Lane>(
    k: &Coefficients,
    model: Model,
    c: &Configuration<S>,
    pt: &Point<S>,
) -> Matrix3<S> {
    let zero = Vector3::zeros();
    let at = Columns { k, model, c, pt, z: &zero, qd: &zero, qdd: &zero };
    // no closure for the columns: one not inlined is not compiled for the batch's lanes
    Matrix3::from_columns(&[
        at.tau(&Tangent::along_qdd(pt, 0)),
        at.tau(&Tangent::along_qdd(pt, 1)),
        at.tau(&Tangent::along_qdd(pt, 2)),
    ])
}
