//! Computed-torque control τ = M(q)(q̈_d + K_d ė + K_p e) + h(q, q̇), e = q_d − q, as one
//! inverse-dynamics call: the controller's step for a real-time loop.

use std::ffi::c_int;
use std::ops::Deref;

use asymbot::control::ComputedTorque;
use asymbot::nalgebra::Vector3;

use crate::boundary::{free, get, object, to_model, Refusal};
use crate::mechanism::AsymbotMechanism;

/// A computed-torque controller: a copy of its mechanism, its model and its gains.
/// Immutable: any number of threads may call it at once.
pub struct AsymbotComputedTorque(ComputedTorque);

impl Deref for AsymbotComputedTorque {
    type Target = ComputedTorque;
    fn deref(&self) -> &ComputedTorque {
        &self.0
    }
}

/// A controller on the mechanism `m` (copied) and its model `model`, with the gains `kp`
/// (1/s²) and `kd` (1/s), 3 values each, finite and >= 0. NULL on a refusal, whose status
/// goes to `*status` (unless NULL).
#[no_mangle]
pub unsafe extern "C" fn asymbot_computed_torque_new(
    m: *const AsymbotMechanism,
    model: c_int,
    kp: *const f64,
    kd: *const f64,
    status: *mut c_int,
) -> *mut AsymbotComputedTorque {
    unsafe {
        object(call!(), status, || {
            let m = get("m", m)?;
            let gains = [("kp", kp), ("kd", kd)].map(|(name, k)| match k.is_null() {
                true => Err(Refusal::Null(name)),
                // SAFETY: k holds 3 values (the contract)
                false => Ok(Vector3::from(k.cast::<[f64; 3]>().read_unaligned())),
            });
            let [kp, kd] = gains;
            Ok(AsymbotComputedTorque(ComputedTorque::new(**m, to_model(model)?, kp?, kd?)?))
        })
    }
}

/// The actuator command τ for the measured (q, q̇) and the desired (q_d, q̇_d, q̈_d); refuses
/// a desired state outside the workspace or near a singularity, and non-finite inputs.
#[no_mangle]
pub unsafe extern "C" fn asymbot_computed_torque_step(
    c: *const AsymbotComputedTorque,
    q: *const f64,
    qd: *const f64,
    q_des: *const f64,
    qd_des: *const f64,
    qdd_des: *const f64,
    tau: *mut f64,
) -> c_int {
    scalar!(c, [q, qd, q_des, qd_des, qdd_des] -> [tau], c.step(&q, &qd, &q_des, &qd_des, &qdd_des))
}

/// Frees a controller (NULL: nothing).
#[no_mangle]
pub unsafe extern "C" fn asymbot_computed_torque_free(c: *mut AsymbotComputedTorque) {
    unsafe { free(c) }
}
