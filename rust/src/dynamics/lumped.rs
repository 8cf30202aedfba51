//! Lumped-mass model (section 3.1): the appendix's K1…K6, with its misprints corrected.
//!
//! Masses sit at the bar centres (eq. 3a–3b): m1 at (A+C)/2 and (B+D)/2, m2 at (C+E)/2 and
//! (D+F)/2, m3 + M at x, m4 at H, m5 (the total parallelogram mass) at (H+I)/2, m6 at I.

use nalgebra::Vector3;

use super::Forces;
use crate::kinematics::{Configuration, Motion};
use crate::params::Params;

/// K1…K6 of the appendix, as K_q = (K1, K2, K3) and F_x = (0, K4 + K5, K6), with gravity
/// `g` (p.g(), or 0 for the mass matrix).
pub(crate) fn forces(p: &Params, c: &Configuration, m: &Motion, qd: &Vector3<f64>, qdd: &Vector3<f64>, g: f64) -> Forces {
    let a1 = p.a1();
    let (m1, m2, m3, m4, m5, m6, load) = (p.m1(), p.m2(), p.m3(), p.m4(), p.m5(), p.m6(), p.M());
    let (s2, c2) = c.sc2;
    let (s3, c3) = c.sc3;
    let (x2, s) = (c.x[1], c.s);
    let (xd2, xdd) = (m.xd[1], m.xdd);
    let (q2d2, q3d2) = (qd[1] * qd[1], qd[2] * qd[2]);

    // Erratum 3: the distal bars contribute m2/2 (two bars, a quarter each); printed m2/4.
    let k1 = (0.5 * m2 + m3 + m4 + m5 + m6 + load) * qdd[0];
    let k2 = (m1 + m2) * (0.25 * a1 * a1 * qdd[1] - 0.5 * g * a1 * c2)
        + 0.25 * m2 * a1 * (xdd[1] * s2 + xdd[2] * c2);
    // Erratum 5: printed as a second "K2".
    let k3 = (m1 + m2) * (0.25 * a1 * a1 * qdd[2] - 0.5 * g * a1 * c3)
        + 0.25 * m2 * a1 * (-xdd[1] * s3 + xdd[2] * c3);
    let k4 = 0.25 * m2 * a1 * (qdd[1] * s2 + q2d2 * c2 - qdd[2] * s3 - q3d2 * c3)
        + (0.5 * m2 + m3 + 0.25 * m5 + m6 + load) * xdd[1];
    let inv_s = 1.0 / s;
    let k5 = ((0.25 * m5 + m6) * ((xd2 * xd2 + x2 * xdd[1]) + (x2 * xd2).powi(2) * inv_s * inv_s) * inv_s
        + (0.5 * m5 + m6) * g)
        * x2
        * inv_s;
    let k6 = 0.25 * m2 * a1 * (qdd[1] * c2 - q2d2 * s2 + qdd[2] * c3 - q3d2 * s3)
        + (0.5 * m2 + m3 + load) * xdd[2]
        - (m2 + m3 + load) * g;
    Forces { kq: Vector3::new(k1, k2, k3), fx: Vector3::new(0.0, k4 + k5, k6) }
}
