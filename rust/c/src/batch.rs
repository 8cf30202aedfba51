//! The batched calls: n samples in rows (3 values a row for a vector, 9 for a row-major
//! 3×3 matrix) of C arrays, computed four or eight at a time at the mechanism's SIMD level
//! and on the calling thread (unless the mechanism was made with
//! `asymbot_mechanism_with_threads`), the same bits as the scalar calls. Bad arguments
//! (NULL, the model, a misaligned buffer, an output overlapping another buffer) are refused
//! first, before any sample. `codes` NULL: the call stops at the first bad sample and
//! returns its status (its index in the message; the outputs are then partly written);
//! otherwise each sample's status goes to `codes[i]` (0 where it was computed), the rows
//! of a bad sample are NaN, and the call returns 0.

// the paper's names of the outputs (M, J, G, Jx, Jq)
#![allow(non_snake_case)]

use std::ffi::c_int;

use asymbot::Assembly;

use crate::mechanism::AsymbotMechanism;
use crate::table;

/// `asymbot_forward_kinematics` of n samples: q (3n) → x (3n).
#[no_mangle]
pub unsafe extern "C" fn asymbot_forward_kinematics_batch(
    m: *const AsymbotMechanism,
    n: usize,
    q: *const f64,
    x: *mut f64,
    codes: *mut u8,
) -> c_int {
    unsafe { table::forward_kinematics_batch(call!(), m, n, [q], [x], codes) }
}

/// `asymbot_forward_kinematics_motion` of n samples: (q, q̇, q̈) → (x, ẋ, ẍ), 3n each.
#[no_mangle]
pub unsafe extern "C" fn asymbot_forward_kinematics_motion_batch(
    m: *const AsymbotMechanism,
    n: usize,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
    x: *mut f64,
    xd: *mut f64,
    xdd: *mut f64,
    codes: *mut u8,
) -> c_int {
    unsafe { table::forward_kinematics_motion_batch(call!(), m, n, [q, qd, qdd], [x, xd, xdd], codes) }
}

/// `asymbot_inverse_kinematics` of n samples: x (3n) → q (3n).
#[no_mangle]
pub unsafe extern "C" fn asymbot_inverse_kinematics_batch(
    m: *const AsymbotMechanism,
    n: usize,
    x: *const f64,
    q: *mut f64,
    codes: *mut u8,
) -> c_int {
    batch!(m, n, [x: 3] -> [q: 3], codes, e => m.inverse_kinematics_batch(x, q, Assembly::Working, e))
}

/// `asymbot_jacobians` of n samples: q (3n) → Jx, Jq (9n each).
#[no_mangle]
pub unsafe extern "C" fn asymbot_jacobians_batch(
    m: *const AsymbotMechanism,
    n: usize,
    q: *const f64,
    Jx: *mut f64,
    Jq: *mut f64,
    codes: *mut u8,
) -> c_int {
    unsafe { table::jacobians_batch(call!(), m, n, [q], [Jx, Jq], codes) }
}

/// `asymbot_margins` of n samples: q (3n) → margins (4n).
#[no_mangle]
pub unsafe extern "C" fn asymbot_margins_batch(
    m: *const AsymbotMechanism,
    n: usize,
    q: *const f64,
    margins: *mut f64,
    codes: *mut u8,
) -> c_int {
    unsafe { table::margins_batch(call!(), m, n, [q], [margins], codes) }
}

/// `asymbot_constraint_residuals` of n samples: (q, x) (3n each) → φ (3n).
#[no_mangle]
pub unsafe extern "C" fn asymbot_constraint_residuals_batch(
    m: *const AsymbotMechanism,
    n: usize,
    q: *const f64,
    x: *const f64,
    phi: *mut f64,
    codes: *mut u8,
) -> c_int {
    unsafe { table::constraint_residuals_batch(call!(), m, n, [q, x], [phi], codes) }
}

/// `asymbot_task_jacobian` of n samples: q (3n) → J (9n).
#[no_mangle]
pub unsafe extern "C" fn asymbot_task_jacobian_batch(
    m: *const AsymbotMechanism,
    n: usize,
    q: *const f64,
    J: *mut f64,
    codes: *mut u8,
) -> c_int {
    unsafe { table::task_jacobian_batch(call!(), m, n, [q], [J], codes) }
}

/// `asymbot_joint_rates` of n samples: (q, ẋ) → q̇ (3n).
#[no_mangle]
pub unsafe extern "C" fn asymbot_joint_rates_batch(
    m: *const AsymbotMechanism,
    n: usize,
    q: *const f64,
    xd: *const f64,
    qd: *mut f64,
    codes: *mut u8,
) -> c_int {
    unsafe { table::joint_rates_batch(call!(), m, n, [q, xd], [qd], codes) }
}

/// `asymbot_joint_accelerations` of n samples: (q, q̇, ẍ) → q̈ (3n).
#[no_mangle]
pub unsafe extern "C" fn asymbot_joint_accelerations_batch(
    m: *const AsymbotMechanism,
    n: usize,
    q: *const f64,
    qd: *const f64,
    xdd: *const f64,
    qdd: *mut f64,
    codes: *mut u8,
) -> c_int {
    unsafe { table::joint_accelerations_batch(call!(), m, n, [q, qd, xdd], [qdd], codes) }
}

/// `asymbot_inverse_dynamics` of n samples: (q, q̇, q̈) → τ (3n).
#[no_mangle]
pub unsafe extern "C" fn asymbot_inverse_dynamics_batch(
    m: *const AsymbotMechanism,
    model: c_int,
    n: usize,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
    tau: *mut f64,
    codes: *mut u8,
) -> c_int {
    unsafe { table::inverse_dynamics_batch(call!(), m, model, n, [q, qd, qdd], [tau], codes) }
}

/// `asymbot_forward_dynamics` of n samples: (q, q̇, τ) → q̈ (3n).
#[no_mangle]
pub unsafe extern "C" fn asymbot_forward_dynamics_batch(
    m: *const AsymbotMechanism,
    model: c_int,
    n: usize,
    q: *const f64,
    qd: *const f64,
    tau: *const f64,
    qdd: *mut f64,
    codes: *mut u8,
) -> c_int {
    unsafe { table::forward_dynamics_batch(call!(), m, model, n, [q, qd, tau], [qdd], codes) }
}

/// `asymbot_mass_matrix` of n samples: q (3n) → M (9n).
#[no_mangle]
pub unsafe extern "C" fn asymbot_mass_matrix_batch(
    m: *const AsymbotMechanism,
    model: c_int,
    n: usize,
    q: *const f64,
    M: *mut f64,
    codes: *mut u8,
) -> c_int {
    unsafe { table::mass_matrix_batch(call!(), m, model, n, [q], [M], codes) }
}

/// `asymbot_bias_forces` of n samples: (q, q̇) → h (3n).
#[no_mangle]
pub unsafe extern "C" fn asymbot_bias_forces_batch(
    m: *const AsymbotMechanism,
    model: c_int,
    n: usize,
    q: *const f64,
    qd: *const f64,
    h: *mut f64,
    codes: *mut u8,
) -> c_int {
    unsafe { table::bias_forces_batch(call!(), m, model, n, [q, qd], [h], codes) }
}

/// `asymbot_gravity_forces` of n samples: q (3n) → G (3n).
#[no_mangle]
pub unsafe extern "C" fn asymbot_gravity_forces_batch(
    m: *const AsymbotMechanism,
    model: c_int,
    n: usize,
    q: *const f64,
    G: *mut f64,
    codes: *mut u8,
) -> c_int {
    unsafe { table::gravity_forces_batch(call!(), m, model, n, [q], [G], codes) }
}

/// `asymbot_dynamics_terms` of n samples: (q, q̇) → M (9n), h (3n).
#[no_mangle]
pub unsafe extern "C" fn asymbot_dynamics_terms_batch(
    m: *const AsymbotMechanism,
    model: c_int,
    n: usize,
    q: *const f64,
    qd: *const f64,
    M: *mut f64,
    h: *mut f64,
    codes: *mut u8,
) -> c_int {
    unsafe { table::dynamics_terms_batch(call!(), m, model, n, [q, qd], [M, h], codes) }
}

/// `asymbot_inverse_dynamics_derivatives` of n samples: (q, q̇, q̈) → ∂τ/∂q, ∂τ/∂q̇, ∂τ/∂q̈ (9n each).
#[no_mangle]
pub unsafe extern "C" fn asymbot_inverse_dynamics_derivatives_batch(
    m: *const AsymbotMechanism,
    model: c_int,
    n: usize,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
    dtau_dq: *mut f64,
    dtau_dqd: *mut f64,
    dtau_dqdd: *mut f64,
    codes: *mut u8,
) -> c_int {
    unsafe {
        table::inverse_dynamics_derivatives_batch(
            call!(),
            m,
            model,
            n,
            [q, qd, qdd],
            [dtau_dq, dtau_dqd, dtau_dqdd],
            codes,
        )
    }
}

/// `asymbot_forward_dynamics_derivatives` of n samples: (q, q̇, τ) → ∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ (9n each).
#[no_mangle]
pub unsafe extern "C" fn asymbot_forward_dynamics_derivatives_batch(
    m: *const AsymbotMechanism,
    model: c_int,
    n: usize,
    q: *const f64,
    qd: *const f64,
    tau: *const f64,
    dqdd_dq: *mut f64,
    dqdd_dqd: *mut f64,
    dqdd_dtau: *mut f64,
    codes: *mut u8,
) -> c_int {
    unsafe {
        table::forward_dynamics_derivatives_batch(
            call!(),
            m,
            model,
            n,
            [q, qd, tau],
            [dqdd_dq, dqdd_dqd, dqdd_dtau],
            codes,
        )
    }
}
