//! Embedding in a control loop: a computed-torque controller and a fixed-step RK4 plant
//! simulation. Both are allocation-free per step.

use nalgebra::Vector3;

use crate::dynamics::Model;
use crate::error::{finite, BatchError, Error, Input};
use crate::kinematics;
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

/// A time step must be finite and > 0.
pub fn check_dt(dt: f64) -> Result<(), Error> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter { name: "dt", value: dt, requirement: "finite and > 0" })
    }
}

/// Gains must be finite and >= 0 (a negative gain destabilizes the error dynamics).
fn check_gains(name: &'static str, k: &Vector3<f64>) -> Result<(), Error> {
    match k.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
        Some(&value) => Err(Error::InvalidParameter { name, value, requirement: "finite and >= 0" }),
        None => Ok(()),
    }
}

impl ComputedTorque {
    /// A controller with the given gains, which must be finite and >= 0.
    pub fn new(mechanism: Mechanism, model: Model, kp: Vector3<f64>, kd: Vector3<f64>) -> Result<Self, Error> {
        check_gains("kp", &kp)?;
        check_gains("kd", &kd)?;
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

/// State of the simulated plant: actuator coordinates, their rates, and the end-effector
/// position integrated alongside (ẋ = J_xq q̇), whose eq. 1 residual measures the drift.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantState {
    /// q [m, rad, rad]
    pub q: Vector3<f64>,
    /// q̇
    pub qd: Vector3<f64>,
    /// x integrated from ẋ (m)
    pub x: Vector3<f64>,
}

impl PlantState {
    /// At rest or moving, with x from the forward kinematics of q.
    pub fn new(plant: &Mechanism, q: Vector3<f64>, qd: Vector3<f64>) -> Result<Self, Error> {
        Ok(PlantState { q, qd, x: plant.forward_kinematics(&q)? })
    }

    /// Largest |eq. 1 residual| of (q, x): how far integration has drifted off the
    /// constraints (m for the first row, m² for the other two).
    pub fn residual(&self, plant: &Mechanism) -> f64 {
        kinematics::constraint_residuals(plant.params(), &self.q, &self.x).amax()
    }
}

/// One classical RK4 step of length `dt` of the plant under a torque held constant over it.
pub fn rk4_step(
    plant: &Mechanism,
    model: Model,
    s: &PlantState,
    tau: &Vector3<f64>,
    dt: f64,
) -> Result<PlantState, Error> {
    check_dt(dt)?;
    let f = |q: &Vector3<f64>, qd: &Vector3<f64>| -> Result<(Vector3<f64>, Vector3<f64>), Error> {
        let (_, xd, _) = plant.forward_kinematics_motion(q, qd, &Vector3::zeros())?;
        Ok((plant.forward_dynamics(model, q, qd, tau)?, xd))
    };
    let (a1, v1) = f(&s.q, &s.qd)?;
    let (q2, qd2) = (s.q + s.qd * (0.5 * dt), s.qd + a1 * (0.5 * dt));
    let (a2, v2) = f(&q2, &qd2)?;
    let (q3, qd3) = (s.q + qd2 * (0.5 * dt), s.qd + a2 * (0.5 * dt));
    let (a3, v3) = f(&q3, &qd3)?;
    let (q4, qd4) = (s.q + qd3 * dt, s.qd + a3 * dt);
    let (a4, v4) = f(&q4, &qd4)?;
    let w = dt / 6.0;
    Ok(PlantState {
        q: s.q + (s.qd + qd2 * 2.0 + qd3 * 2.0 + qd4) * w,
        qd: s.qd + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * w,
        x: s.x + (v1 + v2 * 2.0 + v3 * 2.0 + v4) * w,
    })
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

/// Open-loop simulation under a torque sequence (row-major 3N, each held over one step):
/// writes the N + 1 states from `start` on (q, q̇: 3(N + 1) each) and their eq. 1 residuals.
///
/// # Panics
/// If the output slices do not hold N + 1 samples.
pub fn simulate(
    plant: &Mechanism,
    model: Model,
    start: PlantState,
    dt: f64,
    tau: &[f64],
    [q_out, qd_out]: [&mut [f64]; 2],
    residual_out: &mut [f64],
) -> Result<(), BatchError> {
    let n = tau.len() / 3;
    check_dt(dt).map_err(|error| BatchError { index: 0, input: None, error })?;
    assert!(q_out.len() == 3 * (n + 1) && qd_out.len() == 3 * (n + 1) && residual_out.len() == n + 1);
    let mut s = start;
    for i in 0..=n {
        q_out[3 * i..3 * i + 3].copy_from_slice(s.q.as_slice());
        qd_out[3 * i..3 * i + 3].copy_from_slice(s.qd.as_slice());
        residual_out[i] = s.residual(plant);
        if i < n {
            let t = Vector3::new(tau[3 * i], tau[3 * i + 1], tau[3 * i + 2]);
            s = rk4_step(plant, model, &s, &t, dt).map_err(|error| BatchError {
                index: i,
                input: Some(Input::new("q", &s.q)),
                error,
            })?;
        }
    }
    Ok(())
}
