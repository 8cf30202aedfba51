//! Embedding in a control loop: the controllers, each in a file of its own, and the
//! fixed-step RK4 integrator they and the simulated plant share. Every controller is
//! allocation-free per step.
//!
//! - [`ComputedTorque`] (`computed_torque`): τ = M(q)(q̈_d + K_d ė + K_p e) + h(q, q̇), and
//!   [`track`], its closed loop on a simulated plant;
//! - [`rk4_step`], [`simulate`] and [`rk4_step_derivatives`] (`rk4`): the classical RK4 step
//!   of q̈ = FD(q, q̇, τ) under a torque held over the step, the open-loop plant, and the exact
//!   derivatives of one step through its four stages, all on [`rk4_integrate`], the step of
//!   any q̈ = a(q, q̇) given stage by stage;
//! - [`Mpc`] (`mpc`, with `std`): model predictive control with the torque limits in the
//!   problem, on the RK4 step and its exact derivatives (docs/mpc.md).

use nalgebra::Vector3;

use crate::error::Error;

mod computed_torque;
#[cfg(feature = "std")]
mod mpc;
mod rk4;

pub use computed_torque::{track, ComputedTorque};
#[cfg(feature = "std")]
pub use mpc::{
    Mpc, MpcSettings, Reference, Solution, DEFAULT_QD_WEIGHT, DEFAULT_Q_WEIGHT, DEFAULT_STEP_ITERATIONS,
    DEFAULT_TAU_WEIGHT,
};
pub use rk4::{rk4_integrate, rk4_step, rk4_step_derivatives, simulate, PlantState, StepDerivatives, RK4_NODES};

/// A time step must be finite and > 0.
pub fn check_dt(dt: f64) -> Result<(), Error> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter { name: "dt", value: dt, requirement: "finite and > 0" })
    }
}

/// Gains and weights must be finite and >= 0 (a negative gain destabilizes the error
/// dynamics, a negative weight rewards an error).
fn check_nonnegative(name: &'static str, k: &Vector3<f64>) -> Result<(), Error> {
    match k.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
        Some(&value) => Err(Error::InvalidParameter { name, value, requirement: "finite and >= 0" }),
        None => Ok(()),
    }
}
