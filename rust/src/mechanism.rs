//! `Mechanism`: validated parameters plus the singularity threshold, with checked,
//! allocation-free calls on single samples.

use nalgebra::{Matrix3, Vector3};

use crate::dynamics::{self, Model};
use crate::error::{finite, Error};
use crate::kinematics::{self, Configuration, DEFAULT_SINGULAR_TOL};
use crate::params::Params;

/// The mechanism: immutable [`Params`] and the singularity threshold in force.
/// Every method checks its inputs for NaN/inf and returns a typed [`Error`]; none allocates
/// (the batched calls of [`crate::batch`] allocate only a short task list when they run in
/// parallel).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mechanism {
    params: Params,
    singular_tol: f64,
}


/// (x, ẋ, ẍ) of the end effector.
pub type PositionVelocityAcceleration = (Vector3<f64>, Vector3<f64>, Vector3<f64>);

/// Refuses a non-finite result (overflow from huge but finite inputs).
fn checked<T: AsRef<[f64]>>(quantity: &'static str, v: T) -> Result<T, Error> {
    if v.as_ref().iter().all(|c| c.is_finite()) {
        Ok(v)
    } else {
        Err(Error::NonFiniteResult { quantity })
    }
}

impl Mechanism {
    /// A mechanism with the default singularity threshold
    /// ([`DEFAULT_SINGULAR_TOL`] on |det Jx|/a2² and on sin θ_H of the parallelogram).
    pub fn new(params: Params) -> Self {
        Mechanism { params, singular_tol: DEFAULT_SINGULAR_TOL }
    }

    /// The same mechanism with another singularity threshold (finite, ≥ 0).
    pub fn with_singular_tol(self, tol: f64) -> Result<Self, Error> {
        if !(tol.is_finite() && tol >= 0.0) {
            return Err(Error::InvalidParameter { name: "singular_tol", value: tol, requirement: "finite and >= 0" });
        }
        Ok(Mechanism { singular_tol: tol, ..self })
    }

    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The singularity threshold in force.
    pub fn singular_tol(&self) -> f64 {
        self.singular_tol
    }

    /// Position-level state at q, checked for workspace and singularity.
    pub fn configuration(&self, q: &Vector3<f64>) -> Result<Configuration, Error> {
        finite("q", q)?;
        Configuration::new(&self.params, q, self.singular_tol)
    }

    /// Forward kinematics x(q) (m) (working mode of NOTES.md).
    pub fn forward_kinematics(&self, q: &Vector3<f64>) -> Result<Vector3<f64>, Error> {
        finite("q", q)?;
        kinematics::forward_kinematics(&self.params, q)
    }

    /// x, ẋ, ẍ from (q, q̇, q̈) (eq. 2 and its time derivative).
    pub fn forward_kinematics_motion(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        qdd: &Vector3<f64>,
    ) -> Result<PositionVelocityAcceleration, Error> {
        finite("q", q)?;
        finite("qd", qd)?;
        finite("qdd", qdd)?;
        let c = Configuration::new(&self.params, q, self.singular_tol)?;
        let m = c.motion(&self.params, qd, qdd);
        Ok((c.x, checked("xd", m.xd)?, checked("xdd", m.xdd)?))
    }

    /// Inverse kinematics q(x) on the branch of the home pose.
    pub fn inverse_kinematics(&self, x: &Vector3<f64>) -> Result<Vector3<f64>, Error> {
        finite("x", x)?;
        kinematics::inverse_kinematics(&self.params, x)
    }

    /// Eq. 2: (Jx, Jq) at q. Defined up to and including singular configurations.
    pub fn jacobians(&self, q: &Vector3<f64>) -> Result<(Matrix3<f64>, Matrix3<f64>), Error> {
        let x = self.forward_kinematics(q)?;
        Ok(kinematics::jacobians(&self.params, q, &x))
    }

    /// Inverse dynamics τ = [τ1 N, τ2 N·m, τ3 N·m] (eq. 6, appendix f1–f3 corrected).
    pub fn inverse_dynamics(
        &self,
        model: Model,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        qdd: &Vector3<f64>,
    ) -> Result<Vector3<f64>, Error> {
        finite("q", q)?;
        finite("qd", qd)?;
        finite("qdd", qdd)?;
        let c = Configuration::new(&self.params, q, self.singular_tol)?;
        checked("tau", dynamics::inverse_dynamics(&self.params, model, &c, qd, qdd))
    }

    /// Joint-space mass matrix M(q) (SPD; units mix kg, kg·m, kg·m²).
    pub fn mass_matrix(&self, model: Model, q: &Vector3<f64>) -> Result<Matrix3<f64>, Error> {
        checked("M", dynamics::mass_matrix(&self.params, model, &self.configuration(q)?))
    }

    /// Bias forces h(q, q̇) = τ(q, q̇, 0).
    pub fn bias_forces(&self, model: Model, q: &Vector3<f64>, qd: &Vector3<f64>) -> Result<Vector3<f64>, Error> {
        finite("q", q)?;
        finite("qd", qd)?;
        let c = Configuration::new(&self.params, q, self.singular_tol)?;
        checked("h", dynamics::bias_forces(&self.params, model, &c, qd))
    }

    /// Forward dynamics q̈ = M⁻¹(τ − h).
    pub fn forward_dynamics(
        &self,
        model: Model,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        tau: &Vector3<f64>,
    ) -> Result<Vector3<f64>, Error> {
        finite("q", q)?;
        finite("qd", qd)?;
        finite("tau", tau)?;
        let c = Configuration::new(&self.params, q, self.singular_tol)?;
        checked("qdd", dynamics::forward_dynamics(&self.params, model, &c, qd, tau)?)
    }
}
