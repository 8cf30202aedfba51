//! Lumped-mass model (section 3.1): the appendix's K1…K6, with its misprints corrected.
//!
//! Masses sit at the bar centres (eq. 3a–3b): m1 at (A+C)/2 and (B+D)/2, m2 at (C+E)/2 and
//! (D+F)/2, m3 + M at x, m4 at H, m5 (the total parallelogram mass) at (H+I)/2, m6 at I.

use nalgebra::Vector3;

use super::derivatives::Tangent;
use super::Forces;
use crate::kinematics::{Configuration, Motion};
use crate::lanes::Lane;
use crate::params::Params;

/// The sums of masses and lengths in K1…K6, computed once per parameter set (when a
/// `Mechanism` is made) rather than per sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct MassSums {
    /// K1's mass: m2/2 + m3 + m4 + m5 + m6 + M (erratum 3: printed m2/4)
    k1: f64,
    /// m1 + m2
    m12: f64,
    /// a1²/4
    a1sq_4: f64,
    /// m2·a1/4
    m2a1_4: f64,
    /// K4's mass on ẍ2: m2/2 + m3 + m5/4 + m6 + M
    k4: f64,
    /// K5's inertial mass m5/4 + m6 and gravitational mass m5/2 + m6
    k5: (f64, f64),
    /// K6's inertial mass m2/2 + m3 + M and gravitational mass m2 + m3 + M
    k6: (f64, f64),
}

impl MassSums {
    pub(crate) fn new(p: &Params) -> Self {
        let r = p.raw();
        MassSums {
            k1: 0.5 * r.m2 + r.m3 + r.m4 + r.m5 + r.m6 + r.M,
            m12: r.m1 + r.m2,
            a1sq_4: 0.25 * r.a1 * r.a1,
            m2a1_4: 0.25 * r.m2 * r.a1,
            k4: 0.5 * r.m2 + r.m3 + 0.25 * r.m5 + r.m6 + r.M,
            k5: (0.25 * r.m5 + r.m6, 0.5 * r.m5 + r.m6),
            k6: (0.5 * r.m2 + r.m3 + r.M, r.m2 + r.m3 + r.M),
        }
    }
}

/// K1…K6 of the appendix, as K_q = (K1, K2, K3) and F_x = (0, K4 + K5, K6), with gravity
/// `g` (p.g(), or 0 for the mass matrix).
#[inline(always)]
pub(crate) fn forces<S: Lane>(
    p: &Params,
    ms: &MassSums,
    c: &Configuration<S>,
    m: &Motion<S>,
    qd: &Vector3<S>,
    qdd: &Vector3<S>,
    g: f64,
) -> Forces<S> {
    let k = S::splat;
    let (s2, c2) = c.sc2;
    let (s3, c3) = c.sc3;
    let (x2, s) = (c.x[1], c.s);
    let (xd2, xdd) = (m.xd[1], m.xdd);
    let (q2d2, q3d2) = (qd[1] * qd[1], qd[2] * qd[2]);
    let (m2a1_4, ga1_2) = (k(ms.m2a1_4), k(0.5 * g * p.a1()));

    // Erratum 3 (in ms.k1): the distal bars contribute m2/2 (two bars, a quarter each); printed m2/4.
    let k1 = k(ms.k1) * qdd[0];
    let k2 = k(ms.m12) * (k(ms.a1sq_4) * qdd[1] - ga1_2 * c2) + m2a1_4 * (xdd[1] * s2 + xdd[2] * c2);
    // Erratum 5: printed as a second "K2".
    let k3 = k(ms.m12) * (k(ms.a1sq_4) * qdd[2] - ga1_2 * c3) + m2a1_4 * (xdd[2] * c3 - xdd[1] * s3);
    let k4 = m2a1_4 * (qdd[1] * s2 + q2d2 * c2 - qdd[2] * s3 - q3d2 * c3) + k(ms.k4) * xdd[1];
    let inv_s = k(1.0) / s;
    let x2xd2 = x2 * xd2;
    let k5 = (k(ms.k5.0) * ((xd2 * xd2 + x2 * xdd[1]) + x2xd2 * x2xd2 * inv_s * inv_s) * inv_s + k(ms.k5.1 * g))
        * x2
        * inv_s;
    let k6 = m2a1_4 * (qdd[1] * c2 - q2d2 * s2 + qdd[2] * c3 - q3d2 * s3) + k(ms.k6.0) * xdd[2] - k(ms.k6.1 * g);
    Forces { kq: Vector3::new(k1, k2, k3), fx: Vector3::new(S::zero(), k4 + k5, k6) }
}

/// The directional derivative of [`forces`] along the tangent `t` (along q_j or q̇_j, q̈
/// fixed), term by term (the product rule on K1…K6 as written above, a change there must be
/// mirrored here, which the derivative tests check), skipping the terms that do not move
/// along `t`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn tangent<S: Lane>(
    p: &Params,
    ms: &MassSums,
    c: &Configuration<S>,
    m: &Motion<S>,
    qd: &Vector3<S>,
    qdd: &Vector3<S>,
    g: f64,
    t: &Tangent<S>,
) -> Forces<S> {
    let k = S::splat;
    let ((s2, c2), (s3, c3)) = (c.sc2, c.sc3);
    let (x2, s, xd2, xdd) = (c.x[1], c.s, m.xd[1], m.xdd);
    let (dxd2, dxdd) = (t.xd[1], t.xdd);
    let (q2d2, q3d2) = (qd[1] * qd[1], qd[2] * qd[2]);
    let (m2a1_4, gm12a1_2, two) = (k(ms.m2a1_4), k(ms.m12 * 0.5 * g * p.a1()), k(2.0));

    // K1 = K1m·q̈1 does not move; through ẍ, in every direction
    let mut dk2 = m2a1_4 * (dxdd[1] * s2 + dxdd[2] * c2);
    let mut dk3 = m2a1_4 * (dxdd[2] * c3 - dxdd[1] * s3);
    let mut dk4 = k(ms.k4) * dxdd[1];
    let mut dk6 = k(ms.k6.0) * dxdd[2];
    // through (sin q2, cos q2) and (sin q3, cos q3)
    if t.along_c() {
        let (ds2, dc2) = t.sc2;
        dk2 += m2a1_4 * (xdd[1] * ds2 + xdd[2] * dc2) - gm12a1_2 * dc2;
        dk4 += m2a1_4 * (qdd[1] * ds2 + q2d2 * dc2);
        dk6 += m2a1_4 * (qdd[1] * dc2 - q2d2 * ds2);
    }
    if t.along_d() {
        let (ds3, dc3) = t.sc3;
        dk3 += m2a1_4 * (xdd[2] * dc3 - xdd[1] * ds3) - gm12a1_2 * dc3;
        dk4 -= m2a1_4 * (qdd[2] * ds3 + q3d2 * dc3);
        dk6 += m2a1_4 * (qdd[2] * dc3 - q3d2 * ds3);
    }
    // through q̇2², q̇3² (δq̇ = e_j)
    if t.along_rate(1) {
        let dq2d2 = two * qd[1];
        dk4 += m2a1_4 * dq2d2 * c2;
        dk6 -= m2a1_4 * dq2d2 * s2;
    }
    if t.along_rate(2) {
        let dq3d2 = two * qd[2];
        dk4 -= m2a1_4 * dq3d2 * c3;
        dk6 -= m2a1_4 * dq3d2 * s3;
    }
    // K5 = b·x2/s with b = k5i·a/s + k5g·g and a = ẋ2² + x2 ẍ2 + (x2 ẋ2)²/s²; x2 and s move
    // with the configuration only
    let inv_s = k(1.0) / s;
    let pp = x2 * xd2;
    let a = (xd2 * xd2 + x2 * xdd[1]) + pp * pp * inv_s * inv_s;
    let b = k(ms.k5.0) * a * inv_s + k(ms.k5.1 * g);
    let mut da = two * xd2 * dxd2 + x2 * dxdd[1] + two * pp * inv_s * inv_s * x2 * dxd2;
    let mut dk5 = S::zero();
    if t.moves() {
        let (dx2, d_inv_s) = (t.x[1], -inv_s * inv_s * t.s);
        da += dx2 * xdd[1] + two * pp * inv_s * (dx2 * xd2 * inv_s + pp * d_inv_s);
        dk5 = k(ms.k5.0) * a * d_inv_s * x2 * inv_s + b * (dx2 * inv_s + x2 * d_inv_s);
    }
    let dk5 = dk5 + k(ms.k5.0) * da * inv_s * x2 * inv_s;
    Forces { kq: Vector3::new(S::zero(), dk2, dk3), fx: Vector3::new(S::zero(), dk4 + dk5, dk6) }
}
