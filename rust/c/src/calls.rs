//! The scalar calls: one sample, vectors of 3 values, row-major 3×3 matrices of 9 values
//! ([3*i+j] = entry (i, j), of a derivative ∂out_i/∂in_j). Each returns its status; on a
//! refusal the outputs are left as they were. Outputs may alias inputs (the inputs are read
//! first). Units: q = (q1 m, q2 rad, q3 rad), x in m, τ = (τ1 N, τ2 N·m, τ3 N·m).

// the paper's names of the outputs (M, J, G, Jx, Jq)
#![allow(non_snake_case)]

use std::ffi::c_int;

use crate::mechanism::AsymbotMechanism;
use crate::table;

/// Forward kinematics: the platform position x(q), in the working mode (det Jx > 0).
#[no_mangle]
pub unsafe extern "C" fn asymbot_forward_kinematics(m: *const AsymbotMechanism, q: *const f64, x: *mut f64) -> c_int {
    unsafe { table::forward_kinematics(call!(), m, [q], [x]) }
}

/// Forward kinematics with rates: x, ẋ and ẍ from (q, q̇, q̈) (eq. 2 and its time derivative).
#[no_mangle]
pub unsafe extern "C" fn asymbot_forward_kinematics_motion(
    m: *const AsymbotMechanism,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
    x: *mut f64,
    xd: *mut f64,
    xdd: *mut f64,
) -> c_int {
    unsafe { table::forward_kinematics_motion(call!(), m, [q, qd, qdd], [x, xd, xdd]) }
}

/// Inverse kinematics: q(x) on the elbow branch of the home pose, angles in (−π, π];
/// refuses an x reachable only in the other assembly mode (det Jx < 0).
#[no_mangle]
pub unsafe extern "C" fn asymbot_inverse_kinematics(m: *const AsymbotMechanism, x: *const f64, q: *mut f64) -> c_int {
    scalar!(m, [x] -> [q], m.inverse_kinematics(&x))
}

/// Eq. 2: the Jacobians Jx and Jq at q (Jx ẋ = Jq q̇).
#[no_mangle]
pub unsafe extern "C" fn asymbot_jacobians(
    m: *const AsymbotMechanism,
    q: *const f64,
    Jx: *mut f64,
    Jq: *mut f64,
) -> c_int {
    unsafe { table::jacobians(call!(), m, [q], [Jx, Jq]) }
}

/// The normalized singularity margins at q (4 values): det Jx/a2² (signed), J_q22/(a1 a2),
/// J_q33/(a1 a2) and the parallelogram's sin θ_H.
#[no_mangle]
pub unsafe extern "C" fn asymbot_margins(m: *const AsymbotMechanism, q: *const f64, margins: *mut f64) -> c_int {
    unsafe { table::margins(call!(), m, [q], [margins]) }
}

/// Eq. 1: the constraint residuals φ(q, x) at any (q, x) (3 values: m, m², m²), zero on the
/// mechanism.
#[no_mangle]
pub unsafe extern "C" fn asymbot_constraint_residuals(
    m: *const AsymbotMechanism,
    q: *const f64,
    x: *const f64,
    phi: *mut f64,
) -> c_int {
    unsafe { table::constraint_residuals(call!(), m, [q, x], [phi]) }
}

/// The task Jacobian J = Jx⁻¹ Jq = ∂x/∂q at q (ẋ = J q̇).
#[no_mangle]
pub unsafe extern "C" fn asymbot_task_jacobian(m: *const AsymbotMechanism, q: *const f64, J: *mut f64) -> c_int {
    unsafe { table::task_jacobian(call!(), m, [q], [J]) }
}

/// Joint rates q̇ = Jq⁻¹ Jx ẋ for the platform velocity ẋ at q; refuses an arm stretched or
/// folded (`ASYMBOT_STATUS_SINGULAR_JQ`).
#[no_mangle]
pub unsafe extern "C" fn asymbot_joint_rates(
    m: *const AsymbotMechanism,
    q: *const f64,
    xd: *const f64,
    qd: *mut f64,
) -> c_int {
    unsafe { table::joint_rates(call!(), m, [q, xd], [qd]) }
}

/// Joint accelerations q̈ for the platform acceleration ẍ at (q, q̇) (eq. 1 differentiated
/// twice); refuses what `asymbot_joint_rates` refuses.
#[no_mangle]
pub unsafe extern "C" fn asymbot_joint_accelerations(
    m: *const AsymbotMechanism,
    q: *const f64,
    qd: *const f64,
    xdd: *const f64,
    qdd: *mut f64,
) -> c_int {
    unsafe { table::joint_accelerations(call!(), m, [q, qd, xdd], [qdd]) }
}

/// Inverse dynamics τ(q, q̇, q̈) of the model `model` (eq. 6, appendix f1–f3 corrected).
#[no_mangle]
pub unsafe extern "C" fn asymbot_inverse_dynamics(
    m: *const AsymbotMechanism,
    model: c_int,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
    tau: *mut f64,
) -> c_int {
    unsafe { table::inverse_dynamics(call!(), m, model, [q, qd, qdd], [tau]) }
}

/// Forward dynamics q̈ = M⁻¹(τ − h).
#[no_mangle]
pub unsafe extern "C" fn asymbot_forward_dynamics(
    m: *const AsymbotMechanism,
    model: c_int,
    q: *const f64,
    qd: *const f64,
    tau: *const f64,
    qdd: *mut f64,
) -> c_int {
    unsafe { table::forward_dynamics(call!(), m, model, [q, qd, tau], [qdd]) }
}

/// The joint-space mass matrix M(q), row-major (SPD; units mix kg, kg·m, kg·m²).
#[no_mangle]
pub unsafe extern "C" fn asymbot_mass_matrix(
    m: *const AsymbotMechanism,
    model: c_int,
    q: *const f64,
    M: *mut f64,
) -> c_int {
    unsafe { table::mass_matrix(call!(), m, model, [q], [M]) }
}

/// Bias forces h(q, q̇) = τ(q, q̇, 0).
#[no_mangle]
pub unsafe extern "C" fn asymbot_bias_forces(
    m: *const AsymbotMechanism,
    model: c_int,
    q: *const f64,
    qd: *const f64,
    h: *mut f64,
) -> c_int {
    unsafe { table::bias_forces(call!(), m, model, [q, qd], [h]) }
}

/// Gravity forces G(q) = τ(q, 0, 0): what the actuators exert to hold the robot still.
#[no_mangle]
pub unsafe extern "C" fn asymbot_gravity_forces(
    m: *const AsymbotMechanism,
    model: c_int,
    q: *const f64,
    G: *mut f64,
) -> c_int {
    unsafe { table::gravity_forces(call!(), m, model, [q], [G]) }
}

/// M(q) and h(q, q̇) from one kinematics evaluation (τ = M q̈ + h).
#[no_mangle]
pub unsafe extern "C" fn asymbot_dynamics_terms(
    m: *const AsymbotMechanism,
    model: c_int,
    q: *const f64,
    qd: *const f64,
    M: *mut f64,
    h: *mut f64,
) -> c_int {
    unsafe { table::dynamics_terms(call!(), m, model, [q, qd], [M, h]) }
}

/// The derivatives of the inverse dynamics at (q, q̇, q̈): ∂τ/∂q, ∂τ/∂q̇ and ∂τ/∂q̈ = M,
/// exact to round-off, [3*i+j] = ∂τ_i/∂in_j.
#[no_mangle]
pub unsafe extern "C" fn asymbot_inverse_dynamics_derivatives(
    m: *const AsymbotMechanism,
    model: c_int,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
    dtau_dq: *mut f64,
    dtau_dqd: *mut f64,
    dtau_dqdd: *mut f64,
) -> c_int {
    unsafe { table::inverse_dynamics_derivatives(call!(), m, model, [q, qd, qdd], [dtau_dq, dtau_dqd, dtau_dqdd]) }
}

/// The derivatives of the forward dynamics at (q, q̇, τ): ∂q̈/∂q, ∂q̈/∂q̇ and ∂q̈/∂τ = M⁻¹,
/// [3*i+j] = ∂q̈_i/∂in_j.
#[no_mangle]
pub unsafe extern "C" fn asymbot_forward_dynamics_derivatives(
    m: *const AsymbotMechanism,
    model: c_int,
    q: *const f64,
    qd: *const f64,
    tau: *const f64,
    dqdd_dq: *mut f64,
    dqdd_dqd: *mut f64,
    dqdd_dtau: *mut f64,
) -> c_int {
    unsafe { table::forward_dynamics_derivatives(call!(), m, model, [q, qd, tau], [dqdd_dq, dqdd_dqd, dqdd_dtau]) }
}
