//! Computed-torque control and its closed loop on a simulated plant (allocation-free per
//! step).

use nalgebra::Vector3;

use super::{check_dt, check_nonnegative, rk4_step, PlantState};
use crate::dynamics::Model;
use crate::error::{finite, BatchError, Error, Input};
use crate::mechanism::Mechanism;

/// Computed-torque control τ = M(q)(q̈_d + K_d ė + K_p e) + h(q, q̇), e = q_d − q, built on
/// one of the two mass models. Since τ is linear in q̈, this is one inverse-dynamics call
/// with the commanded acceleration: τ = ID(q, q̇, q̈_d + K_d ė + K_p e).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComputedTorque {
    /// the model the controller believes in
    pub mechanism: Mechanism,
    /// its mass model
    pub model: Model,
    /// proportional gains [1/s²]
    pub kp: Vector3<f64>,
    /// derivative gains [1/s]
    pub kd: Vector3<f64>,
}

impl ComputedTorque {
    /// A controller with the given gains, which must be finite and >= 0.
    pub fn new(mechanism: Mechanism, model: Model, kp: Vector3<f64>, kd: Vector3<f64>) -> Result<Self, Error> {
        check_nonnegative("kp", &kp)?;
        check_nonnegative("kd", &kd)?;
        Ok(ComputedTorque { mechanism, model, kp, kd })
    }

    /// Critically damped gains for a closed-loop natural frequency ω (rad/s, finite and
    /// >= 0): K_p = ω², K_d = 2ω on every joint.
    pub fn critically_damped(mechanism: Mechanism, model: Model, omega: f64) -> Result<Self, Error> {
        if !(omega.is_finite() && omega >= 0.0) {
            return Err(Error::InvalidParameter { name: "omega", value: omega, requirement: "finite and >= 0" });
        }
        Self::new(mechanism, model, Vector3::repeat(omega * omega), Vector3::repeat(2.0 * omega))
    }

    /// Whether the desired state can be tracked: finite, with q_d inside the workspace and
    /// clear of the singularities (as the controller's mechanism checks them for the
    /// dynamics).
    pub fn check_reference(
        &self,
        q_des: &Vector3<f64>,
        qd_des: &Vector3<f64>,
        qdd_des: &Vector3<f64>,
    ) -> Result<(), Error> {
        finite("qd_des", qd_des)?;
        finite("qdd_des", qdd_des)?;
        self.mechanism.configuration(q_des).map(|_| ()).map_err(|e| match e {
            Error::NonFinite { component, value, .. } => Error::NonFinite { argument: "q_des", component, value },
            e => e,
        })
    }

    /// The actuator command for measured (q, q̇) and desired (q_d, q̇_d, q̈_d). Refuses a
    /// desired state that [`ComputedTorque::check_reference`] refuses.
    pub fn step(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        q_des: &Vector3<f64>,
        qd_des: &Vector3<f64>,
        qdd_des: &Vector3<f64>,
    ) -> Result<Vector3<f64>, Error> {
        finite("q", q)?;
        finite("qd", qd)?;
        self.check_reference(q_des, qd_des, qdd_des)?;
        self.command(q, qd, q_des, qd_des, qdd_des)
    }

    /// [`ComputedTorque::step`] with the reference already checked.
    fn command(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        q_des: &Vector3<f64>,
        qd_des: &Vector3<f64>,
        qdd_des: &Vector3<f64>,
    ) -> Result<Vector3<f64>, Error> {
        let a = qdd_des + self.kd.component_mul(&(qd_des - qd)) + self.kp.component_mul(&(q_des - q));
        self.mechanism.inverse_dynamics(self.model, q, qd, &a)
    }
}

/// Closed-loop tracking: at each of the N samples of the reference (row-major 3N slices),
/// the controller computes τ from the current plant state, and the plant advances `dt`
/// under it (zero-order hold). Writes the plant's q, q̇, the commands τ and the eq. 1
/// residual of each sample (before the step). The plant starts at `start`. Every sample of
/// the reference is checked first ([`ComputedTorque::check_reference`]): an error names the
/// first bad one and its q_d, or the sample and plant state q at which the loop failed.
///
/// # Panics
/// If the slices do not all hold N samples (N = `residual_out.len()`).
#[allow(clippy::too_many_arguments)]
pub fn track(
    controller: &ComputedTorque,
    plant: &Mechanism,
    plant_model: Model,
    start: PlantState,
    dt: f64,
    [q_des, qd_des, qdd_des]: [&[f64]; 3],
    [q_out, qd_out, tau_out]: [&mut [f64]; 3],
    residual_out: &mut [f64],
) -> Result<(), BatchError> {
    let n = residual_out.len();
    check_dt(dt).map_err(|error| BatchError { index: 0, input: None, error })?;
    assert!([q_des, qd_des, qdd_des].iter().all(|s| s.len() == 3 * n));
    assert!([&*q_out, &*qd_out, &*tau_out].iter().all(|s| s.len() == 3 * n));
    let row = |s: &[f64], i: usize| Vector3::new(s[3 * i], s[3 * i + 1], s[3 * i + 2]);
    for i in 0..n {
        let q = row(q_des, i);
        controller.check_reference(&q, &row(qd_des, i), &row(qdd_des, i)).map_err(|error| BatchError {
            index: i,
            input: Some(Input::new("q_des", &q)),
            error,
        })?;
    }
    let mut s = start;
    for i in 0..n {
        let at = |error| BatchError { index: i, input: Some(Input::new("q", &s.q)), error };
        let tau = controller.command(&s.q, &s.qd, &row(q_des, i), &row(qd_des, i), &row(qdd_des, i)).map_err(at)?;
        q_out[3 * i..3 * i + 3].copy_from_slice(s.q.as_slice());
        qd_out[3 * i..3 * i + 3].copy_from_slice(s.qd.as_slice());
        tau_out[3 * i..3 * i + 3].copy_from_slice(tau.as_slice());
        residual_out[i] = s.residual(plant);
        if i + 1 < n {
            s = rk4_step(plant, plant_model, &s, &tau, dt).map_err(at)?;
        }
    }
    Ok(())
}
