//! The regressor Y(q, q̇, q̈) of the actuator efforts in the standard parameters π
//! ([`crate::params::PI_NAMES`]): τ = Y·π exactly, for both models, with friction (viscous,
//! and Coulomb at the mechanism's v_eps).
//!
//! Column j is the model's basis for π_j (the same basis that inverse dynamics contracts with
//! π, [`super::basis`]) mapped to the actuators by eq. 6: Y_j = K_q,j + J_xqᵀ·F_x,j. In the
//! lumped model the three inertia columns are zero; m3's and M's columns are equal (the
//! platform and the load move together: every sum that holds one holds the other).

use nalgebra::Vector3;

use super::inverse::{basis, forces_to_tau};
use super::{Coefficients, Forces, Model, Sink, Sum};
use crate::kinematics::Configuration;
use crate::lanes::Lane;
use crate::params::{pi, P};

/// Rows of Y: one per actuator.
pub(crate) const ROWS: usize = 3;

/// The basis column by column.
struct Columns<S: Lane> {
    kq: [Vector3<S>; P],
    fx: [Vector3<S>; P],
}

impl<S: Lane> Sink<S> for Columns<S> {
    #[inline(always)]
    fn kq(&mut self, sum: &Sum, i: usize, factor: f64, value: S) {
        for &(j, c) in sum.terms {
            self.kq[j][i] += S::splat(c * factor) * value;
        }
    }
    #[inline(always)]
    fn fx(&mut self, sum: &Sum, i: usize, factor: f64, value: S) {
        for &(j, c) in sum.terms {
            self.fx[j][i] += S::splat(c * factor) * value;
        }
    }
}

/// Y at configuration `c` for the motion (q̇, q̈), row-major (3 × P): entry (i, j) at
/// i·P + j is ∂τ_i/∂π_j.
#[inline(always)]
pub(crate) fn regressor<S: Lane>(
    k: &Coefficients,
    model: Model,
    c: &Configuration<S>,
    qd: &Vector3<S>,
    qdd: &Vector3<S>,
) -> [S; ROWS * P] {
    let p = k.params();
    let Forces { kq, fx } = Forces::neutral();
    let mut cols = Columns { kq: [kq; P], fx: [fx; P] };
    basis(p, model, c, qd, qdd, p.g(), &mut cols);
    k.friction.basis(qd, &mut cols);
    let mut y = [S::zero(); ROWS * P];
    for j in 0..P {
        // friction acts on q directly: no F_x share
        let tau = if j < pi::FV { forces_to_tau(c, &Forces { kq: cols.kq[j], fx: cols.fx[j] }) } else { cols.kq[j] };
        for i in 0..ROWS {
            // + 0 turns the −0.0 of untouched entries into 0.0
            y[i * P + j] = tau[i] + S::zero();
        }
    }
    y
}
