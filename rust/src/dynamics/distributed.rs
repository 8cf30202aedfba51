//! Distributed-mass model (section 3.2): the bars' rotational inertia about their centres,
//! added to the lumped K_q and F_x, per unit of each inertia.

use nalgebra::Vector3;

use super::tangent::Tangent;
use super::{Sink, Sum};
use crate::kinematics::{dot_plane, Configuration, Motion};
use crate::lanes::Lane;
use crate::params::{pi, Params};

/// Each proximal bar's inertia I_AC.
pub(super) const I_AC: Sum = Sum { id: 8, terms: &[(pi::I_AC, 1.0)] };
/// Each distal bar's transverse inertia I_CE.
pub(super) const I_CE: Sum = Sum { id: 9, terms: &[(pi::I_CE, 1.0)] };
/// The parallelogram's inertia I_par.
pub(super) const I_PAR: Sum = Sum { id: 10, terms: &[(pi::I_PAR, 1.0)] };

/// The rotational-inertia terms of section 3.2, per unit of I_AC, I_CE and I_par.
///
/// - AC, BD: I_AC·q̈2 and I_AC·q̈3 on q2, q3.
/// - parallelogram: I_par·θ̈_H·∂θ_H/∂x2 on x2, with x2 = −a5 cos θ_H, s = a5 sin θ_H, so
///   θ̇_H = ẋ2/s, θ̈_H = (ẍ2 + x2 ẋ2²/s²)/s and ∂θ_H/∂x2 = 1/s (the paper's δx2/(a5 sin θ_H)).
/// - CE, DF (eq. 7–15): with r = E − C, ω = r × ṙ/a2² (eq. 9 corrected: the paper omits the 1/a2², erratum 7 of docs/errata.md; no spin about the bar) and
///   ω̇ = r × r̈/a2² (not printed in the paper). ω ⊥ r makes I·ω = I_CE·ω and the gyroscopic
///   term ω × (I·ω) vanish, and eq. 15's J_ωᵀ I_CE ω̇ reduces to (∂r/∂q)ᵀ·(I_CE/a2²)·r̈⊥,
///   where r̈⊥ = r̈ − r (r·r̈)/a2² = r̈ + r |ṙ|²/a2² is r̈ without its component along the bar.
///   ∂r/∂q = J_xq − ∂C/∂q, so the force goes to F_x and, with a minus sign, to K2 (K3 for DF).
#[inline(always)]
pub(crate) fn basis<S: Lane>(
    p: &Params,
    c: &Configuration<S>,
    m: &Motion<S>,
    qdd: &Vector3<S>,
    sink: &mut impl Sink<S>,
) {
    let inv_a22 = S::splat(p.inv_a2_sq());
    let (x2, s) = (c.x[1], c.s);
    let xd2 = m.xd[1];
    let inv_s = S::splat(1.0) / s;
    let theta_dd = (m.xdd[1] + x2 * xd2 * xd2 * inv_s * inv_s) * inv_s;

    let f_ce = distal(inv_a22, &c.u, m.xd - m.cd, m.xdd - m.cdd);
    let f_df = distal(inv_a22, &c.w, m.xd - m.dd, m.xdd - m.ddd);

    sink.kq(&I_AC, 1, 1.0, qdd[1]);
    sink.kq(&I_AC, 2, 1.0, qdd[2]);
    // ∂C/∂q2 and ∂D/∂q3 lie in the plane x1 = 0; the minus sign in the factor (exact)
    sink.kq(&I_CE, 1, -1.0, dot_plane(&m.tc, &f_ce));
    sink.kq(&I_CE, 2, -1.0, dot_plane(&m.td, &f_df));
    for i in 0..3 {
        sink.fx(&I_CE, i, 1.0, f_ce[i] + f_df[i]);
    }
    sink.fx(&I_PAR, 1, 1.0, theta_dd * inv_s);
}

/// The distal bar's (r̈ + r |ṙ|²/a2²)/a2² (r̈⊥/a2², see [`basis`]) for r = E − C (or F − D).
/// A function, not a closure: a closure is not always inlined, and then not compiled for
/// the batch's instruction set.
#[inline(always)]
fn distal<S: Lane>(inv_a22: S, r: &Vector3<S>, rd: Vector3<S>, rdd: Vector3<S>) -> Vector3<S> {
    (rdd + r * (rd.dot(&rd) * inv_a22)) * inv_a22
}

/// The directional derivative of [`basis`] along the tangent `t` (along q_j, q̇_j or q̈_j): the
/// same terms, each value replaced by its derivative (the product rule; a change above must
/// be mirrored here), without the terms that do not move along `t`.
#[inline(always)]
pub(crate) fn tangent<S: Lane>(
    p: &Params,
    c: &Configuration<S>,
    m: &Motion<S>,
    t: &Tangent<S>,
    sink: &mut impl Sink<S>,
) {
    let (inv_a22, two) = (S::splat(p.inv_a2_sq()), S::splat(2.0));
    let (x2, s, xd2, dxd2) = (c.x[1], c.s, m.xd[1], t.xd[1]);
    let inv_s = S::splat(1.0) / s;
    // θ̈_H = num/s, num = ẍ2 + x2 ẋ2²/s²; the term on x2 is θ̈_H/s
    let num = m.xdd[1] + x2 * xd2 * xd2 * inv_s * inv_s;
    let theta_dd = num * inv_s;
    // (along q̈ the rates stay)
    let mut d_par = if t.rates_move() {
        (t.xdd[1] + x2 * two * xd2 * dxd2 * inv_s * inv_s) * inv_s * inv_s
    } else {
        t.xdd[1] * inv_s * inv_s
    };

    let (vc, vd) = (m.xd - m.cd, m.xd - m.dd);
    let (mut df_ce, mut df_df) = if t.rates_move() {
        (
            d_distal(inv_a22, &c.u, &vc, t.xd - t.cd, t.xdd - t.cdd),
            d_distal(inv_a22, &c.w, &vd, t.xd - t.dd, t.xdd - t.ddd),
        )
    } else {
        // along q̈ the rates stay
        ((t.xdd - t.cdd) * inv_a22, (t.xdd - t.ddd) * inv_a22)
    };
    if t.moves() {
        let (dx2, d_inv_s) = (t.x[1], -inv_s * inv_s * t.s);
        let d_num = dx2 * xd2 * xd2 * inv_s * inv_s + x2 * xd2 * xd2 * two * inv_s * d_inv_s;
        d_par += (d_num * inv_s + num * d_inv_s) * inv_s + theta_dd * d_inv_s;
        df_ce += t.u * (vc.dot(&vc) * inv_a22 * inv_a22);
        df_df += t.w * (vd.dot(&vd) * inv_a22 * inv_a22);
    }
    if t.along_acceleration(1) {
        sink.kq(&I_AC, 1, 1.0, S::splat(1.0));
    }
    if t.along_acceleration(2) {
        sink.kq(&I_AC, 2, 1.0, S::splat(1.0));
    }
    sink.kq(&I_CE, 1, -1.0, dot_plane(&m.tc, &df_ce));
    sink.kq(&I_CE, 2, -1.0, dot_plane(&m.td, &df_df));
    if t.along_c() {
        sink.kq(&I_CE, 1, -1.0, dot_plane(&t.tc, &distal(inv_a22, &c.u, vc, m.xdd - m.cdd)));
    }
    if t.along_d() {
        sink.kq(&I_CE, 2, -1.0, dot_plane(&t.td, &distal(inv_a22, &c.w, vd, m.xdd - m.ddd)));
    }
    for i in 0..3 {
        sink.fx(&I_CE, i, 1.0, df_ce[i] + df_df[i]);
    }
    sink.fx(&I_PAR, 1, 1.0, d_par);
}

/// δ of [`distal`] without its δr term: (δr̈ + r 2 ṙ·δṙ/a2²)/a2² (a function, as [`distal`]).
#[inline(always)]
fn d_distal<S: Lane>(inv_a22: S, r: &Vector3<S>, rd: &Vector3<S>, drd: Vector3<S>, drdd: Vector3<S>) -> Vector3<S> {
    (drdd + r * (S::splat(2.0) * rd.dot(&drd) * inv_a22)) * inv_a22
}
