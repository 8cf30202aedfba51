//! Lumped-mass model (section 3.1): the appendix's K1…K6, with its misprints corrected, as
//! kinematic terms times the mass sums they carry (τ is linear in the masses).
//!
//! Masses sit at the bar centres (eq. 3a–3b): m1 at (A+C)/2 and (B+D)/2, m2 at (C+E)/2 and
//! (D+F)/2, m3 + M at x, m4 at H, m5 (the total parallelogram mass) at (H+I)/2, m6 at I.

use nalgebra::Vector3;

use super::tangent::Tangent;
use super::{Sink, Sum};
use crate::kinematics::{Configuration, Motion};
use crate::lanes::Lane;
use crate::params::pi::{LOAD, M1, M2, M3, M4, M5, M6};
use crate::params::Params;

/// K1's mass: m2/2 + m3 + m4 + m5 + m6 + M (erratum 3: printed m2/4; two distal bars, a quarter each).
pub(super) const K1: Sum = Sum { id: 0, terms: &[(M2, 0.5), (M3, 1.0), (LOAD, 1.0), (M4, 1.0), (M5, 1.0), (M6, 1.0)] };
/// The arms' mass in K2 and K3: m1 + m2.
pub(super) const ARMS: Sum = Sum { id: 1, terms: &[(M1, 1.0), (M2, 1.0)] };
/// The distal bars' coupling of the elbows and the platform: m2 (times a1/4).
pub(super) const DISTAL: Sum = Sum { id: 2, terms: &[(M2, 1.0)] };
/// K4's mass on ẍ2: m2/2 + m3 + m5/4 + m6 + M.
pub(super) const K4: Sum = Sum { id: 3, terms: &[(M2, 0.5), (M3, 1.0), (LOAD, 1.0), (M5, 0.25), (M6, 1.0)] };
/// K5's inertial mass m5/4 + m6 and gravitational mass m5/2 + m6.
pub(super) const K5: (Sum, Sum) =
    (Sum { id: 4, terms: &[(M5, 0.25), (M6, 1.0)] }, Sum { id: 5, terms: &[(M5, 0.5), (M6, 1.0)] });
/// K6's inertial mass m2/2 + m3 + M and gravitational mass m2 + m3 + M.
pub(super) const K6: (Sum, Sum) = (
    Sum { id: 6, terms: &[(M2, 0.5), (M3, 1.0), (LOAD, 1.0)] },
    Sum { id: 7, terms: &[(M2, 1.0), (M3, 1.0), (LOAD, 1.0)] },
);

/// K1…K6 of the appendix, term by term into K_q = (K1, K2, K3) and F_x = (0, K4 + K5, K6),
/// with gravity `g` (p.g(), or 0 for the mass matrix).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn basis<S: Lane>(
    p: &Params,
    c: &Configuration<S>,
    m: &Motion<S>,
    qd: &Vector3<S>,
    qdd: &Vector3<S>,
    g: f64,
    sink: &mut impl Sink<S>,
) {
    let k = S::splat;
    let (s2, c2) = c.sc2;
    let (s3, c3) = c.sc3;
    let (x2, s) = (c.x[1], c.s);
    let (xd2, xdd) = (m.xd[1], m.xdd);
    let (q2d2, q3d2) = (qd[1] * qd[1], qd[2] * qd[2]);
    let a1 = p.a1();
    let (a1sq_4, ga1_2, a1_4) = (0.25 * a1 * a1, 0.5 * g * a1, 0.25 * a1);

    sink.kq(&K1, 0, 1.0, qdd[0]);
    // K2: (m1 + m2)(a1²/4 q̈2 − g a1/2 cos q2) + m2 a1/4 (ẍ2 sin q2 + ẍ3 cos q2)
    sink.kq(&ARMS, 1, a1sq_4, qdd[1]);
    sink.kq(&ARMS, 1, -ga1_2, c2);
    sink.kq(&DISTAL, 1, a1_4, xdd[1] * s2 + xdd[2] * c2);
    // K3, likewise (erratum 5: printed as a second "K2")
    sink.kq(&ARMS, 2, a1sq_4, qdd[2]);
    sink.kq(&ARMS, 2, -ga1_2, c3);
    sink.kq(&DISTAL, 2, a1_4, xdd[2] * c3 - xdd[1] * s3);
    // K4 + K5 on x2
    sink.fx(&DISTAL, 1, a1_4, qdd[1] * s2 + q2d2 * c2 - qdd[2] * s3 - q3d2 * c3);
    sink.fx(&K4, 1, 1.0, xdd[1]);
    let inv_s = k(1.0) / s;
    let x2xd2 = x2 * xd2;
    let x2_s = x2 * inv_s;
    sink.fx(&K5.0, 1, 1.0, ((xd2 * xd2 + x2 * xdd[1]) + x2xd2 * x2xd2 * inv_s * inv_s) * inv_s * x2_s);
    sink.fx(&K5.1, 1, g, x2_s);
    // K6 on x3
    sink.fx(&DISTAL, 2, a1_4, qdd[1] * c2 - q2d2 * s2 + qdd[2] * c3 - q3d2 * s3);
    sink.fx(&K6.0, 2, 1.0, xdd[2]);
    sink.fx(&K6.1, 2, -g, k(1.0));
}

/// The directional derivative of [`basis`] along the tangent `t` (along q_j, q̇_j or q̈_j):
/// the same terms, each value replaced by its derivative (the product rule, term by term: a
/// change above must be mirrored here, which the derivative tests check), without the terms
/// that do not move along `t` (gravity's on x3, and those of q̈ but along it).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn tangent<S: Lane>(
    p: &Params,
    c: &Configuration<S>,
    m: &Motion<S>,
    qd: &Vector3<S>,
    qdd: &Vector3<S>,
    g: f64,
    t: &Tangent<S>,
    sink: &mut impl Sink<S>,
) {
    let (k, two) = (S::splat, S::splat(2.0));
    let ((s2, c2), (s3, c3)) = (c.sc2, c.sc3);
    let (x2, s, xd2, xdd) = (c.x[1], c.s, m.xd[1], m.xdd);
    let (dxd2, dxdd) = (t.xd[1], t.xdd);
    let (q2d2, q3d2) = (qd[1] * qd[1], qd[2] * qd[2]);
    let a1 = p.a1();
    let (ga1_2, a1_4) = (0.5 * g * a1, 0.25 * a1);

    // through ẍ, in every direction
    sink.kq(&DISTAL, 1, a1_4, dxdd[1] * s2 + dxdd[2] * c2);
    sink.kq(&DISTAL, 2, a1_4, dxdd[2] * c3 - dxdd[1] * s3);
    sink.fx(&K4, 1, 1.0, dxdd[1]);
    sink.fx(&K6.0, 2, 1.0, dxdd[2]);
    // through (sin q2, cos q2), (sin q3, cos q3)
    if t.along_c() {
        let (ds2, dc2) = t.sc2;
        sink.kq(&ARMS, 1, -ga1_2, dc2);
        sink.kq(&DISTAL, 1, a1_4, xdd[1] * ds2 + xdd[2] * dc2);
        sink.fx(&DISTAL, 1, a1_4, qdd[1] * ds2 + q2d2 * dc2);
        sink.fx(&DISTAL, 2, a1_4, qdd[1] * dc2 - q2d2 * ds2);
    }
    if t.along_d() {
        let (ds3, dc3) = t.sc3;
        sink.kq(&ARMS, 2, -ga1_2, dc3);
        sink.kq(&DISTAL, 2, a1_4, xdd[2] * dc3 - xdd[1] * ds3);
        sink.fx(&DISTAL, 1, a1_4, -(qdd[2] * ds3 + q3d2 * dc3));
        sink.fx(&DISTAL, 2, a1_4, qdd[2] * dc3 - q3d2 * ds3);
    }
    // through q̈ (δq̈ = e_j)
    if t.along_acceleration(0) {
        sink.kq(&K1, 0, 1.0, k(1.0));
    }
    if t.along_acceleration(1) {
        sink.kq(&ARMS, 1, 0.25 * a1 * a1, k(1.0));
        sink.fx(&DISTAL, 1, a1_4, s2);
        sink.fx(&DISTAL, 2, a1_4, c2);
    }
    if t.along_acceleration(2) {
        sink.kq(&ARMS, 2, 0.25 * a1 * a1, k(1.0));
        sink.fx(&DISTAL, 1, a1_4, -s3);
        sink.fx(&DISTAL, 2, a1_4, c3);
    }
    // through q̇2², q̇3² (δq̇ = e_j)
    if t.along_rate(1) {
        let dq2d2 = two * qd[1];
        sink.fx(&DISTAL, 1, a1_4, dq2d2 * c2);
        sink.fx(&DISTAL, 2, a1_4, -(dq2d2 * s2));
    }
    if t.along_rate(2) {
        let dq3d2 = two * qd[2];
        sink.fx(&DISTAL, 1, a1_4, -(dq3d2 * c3));
        sink.fx(&DISTAL, 2, a1_4, -(dq3d2 * s3));
    }
    // K5 = K5i·a/s·x2/s + K5g·g·x2/s with a = ẋ2² + x2 ẍ2 + (x2 ẋ2)²/s²; x2 and s move with
    // the configuration only
    let inv_s = k(1.0) / s;
    let (pp, x2_s) = (x2 * xd2, x2 * inv_s);
    let a = (xd2 * xd2 + x2 * xdd[1]) + pp * pp * inv_s * inv_s;
    // (along q̈ the rates stay)
    let da = if t.rates_move() {
        two * xd2 * dxd2 + x2 * dxdd[1] + two * pp * inv_s * inv_s * x2 * dxd2
    } else {
        x2 * dxdd[1]
    };
    sink.fx(&K5.0, 1, 1.0, da * inv_s * x2_s);
    if t.moves() {
        let (dx2, d_inv_s) = (t.x[1], -inv_s * inv_s * t.s);
        let da = dx2 * xdd[1] + two * pp * inv_s * (dx2 * xd2 * inv_s + pp * d_inv_s);
        let d_x2_s = dx2 * inv_s + x2 * d_inv_s;
        sink.fx(&K5.0, 1, 1.0, da * inv_s * x2_s + a * (d_inv_s * x2_s + inv_s * d_x2_s));
        sink.fx(&K5.1, 1, g, d_x2_s);
    }
}
