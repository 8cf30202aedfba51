//! Distributed-mass model (section 3.2): the bars' rotational inertia about their centres,
//! added to the lumped K_q and F_x.

use nalgebra::Vector3;

use super::Forces;
use crate::kinematics::{Configuration, Motion};
use crate::params::Params;

/// Adds the rotational-inertia terms of section 3.2.
///
/// - AC, BD: I_AC·q̈2 and I_AC·q̈3 on q2, q3.
/// - parallelogram: I_par·θ̈_H·∂θ_H/∂x2 on x2, with x2 = −a5 cos θ_H, s = a5 sin θ_H, so
///   θ̇_H = ẋ2/s, θ̈_H = (ẍ2 + x2 ẋ2²/s²)/s and ∂θ_H/∂x2 = 1/s (the paper's δx2/(a5 sin θ_H)).
/// - CE, DF (eq. 7–15): with r = E − C, ω = r × ṙ/a2² (eq. 9, no spin about the bar) and
///   ω̇ = r × r̈/a2² (not printed in the paper). ω ⊥ r makes I·ω = I_CE·ω and the gyroscopic
///   term ω × (I·ω) vanish, and eq. 15's J_ωᵀ I_CE ω̇ reduces to (∂r/∂q)ᵀ·(I_CE/a2²)·r̈⊥,
///   where r̈⊥ = r̈ − r (r·r̈)/a2² = r̈ + r |ṙ|²/a2² is r̈ without its component along the bar.
///   ∂r/∂q = J_xq − ∂C/∂q, so the force goes to F_x and, with a minus sign, to K2 (K3 for DF).
pub(crate) fn add_rotational_inertia(p: &Params, c: &Configuration, m: &Motion, qdd: &Vector3<f64>, f: &mut Forces) {
    let inv_a22 = 1.0 / (p.a2() * p.a2());
    let (x2, s) = (c.x[1], c.s);
    let xd2 = m.xd[1];
    let theta_dd = (m.xdd[1] + x2 * xd2 * xd2 / (s * s)) / s;

    let distal = |r: &Vector3<f64>, rd: Vector3<f64>, rdd: Vector3<f64>| {
        (rdd + r * (rd.norm_squared() * inv_a22)) * (p.I_CE() * inv_a22)
    };
    let f_ce = distal(&c.u, m.xd - m.cd, m.xdd - m.cdd);
    let f_df = distal(&c.w, m.xd - m.dd, m.xdd - m.ddd);

    f.kq[1] += p.I_AC() * qdd[1] - m.tc.dot(&f_ce);
    f.kq[2] += p.I_AC() * qdd[2] - m.td.dot(&f_df);
    f.fx += f_ce + f_df;
    f.fx[1] += p.I_par() * theta_dd / s;
}
