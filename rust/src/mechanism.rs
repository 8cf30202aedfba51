//! `Mechanism`: validated parameters, what the algorithms precompute from them, and the
//! singularity threshold, with checked, allocation-free calls on single samples.
//!
//! Each algorithm appears once, as a kernel of [`kernels`] (one file per family); its line
//! in the call table ([`crate::for_each_call`], `table.rs`) makes its scalar method here and
//! its batched method (run by [`crate::batch`]), so the two can only agree. The calls that
//! are not kernels (the inverse kinematics, the margins and branches at a given assembly)
//! are written below.

pub(crate) mod kernels;
mod table;

use nalgebra::{Matrix3, SMatrix, Vector3};

use crate::dynamics::Coefficients;
use crate::error::{finite, Error};
use crate::kinematics::{self, Assembly, Branch, Configuration, DEFAULT_SINGULAR_TOL};
use crate::lanes::Lane;
use crate::params::{Params, P};
use crate::simd;

// the joint-rate and joint-acceleration kernels, for the planner (which needs std)
pub(crate) use kernels::Kernel;
#[cfg(feature = "std")]
pub(crate) use kernels::{JointAccelerations, JointRates};

/// The regressor Y of [`Mechanism::regressor`]: 3 actuators × [`P`] standard parameters.
pub type Regressor = SMatrix<f64, 3, P>;

/// The mechanism: immutable [`Params`], the coefficients the dynamics precomputes from them,
/// and the singularity threshold in force. Every method checks its inputs for NaN/inf and
/// returns a typed [`Error`]; none allocates (the batched calls of [`crate::batch`] allocate
/// only a short task list when they run in parallel).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mechanism {
    coefficients: Coefficients,
    singular_tol: f64,
    /// the SIMD level of the batched calls, if not [`simd::level`]
    simd: Option<simd::SimdLevel>,
    /// whether large batches may spread over rayon's threads (see [`Mechanism::with_parallel`])
    parallel: bool,
}

/// (x, ẋ, ẍ) of the end effector.
pub type PositionVelocityAcceleration = (Vector3<f64>, Vector3<f64>, Vector3<f64>);

/// Three 3×3 matrices of partial derivatives, entry (i, j) = ∂out_i/∂in_j: (∂τ/∂q, ∂τ/∂q̇,
/// ∂τ/∂q̈) or (∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ).
pub type DynamicsDerivatives = (Matrix3<f64>, Matrix3<f64>, Matrix3<f64>);

/// The derivatives of the end effector's motion (x, ẋ, ẍ) with respect to (q, q̇, q̈), entry
/// (i, j) = ∂out_i/∂in_j. ẋ = J q̇ and ẍ = J q̈ + J̇ q̇ with J = ∂x/∂q the task Jacobian, so
/// that ∂ẋ/∂q̇ = ∂ẍ/∂q̈ = J, ∂ẋ/∂q = J̇ and ∂ẍ/∂q̇ = 2 J̇.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KinematicsDerivatives {
    /// ∂x/∂q = J
    pub dx_dq: Matrix3<f64>,
    /// ∂ẋ/∂q
    pub dxd_dq: Matrix3<f64>,
    /// ∂ẋ/∂q̇ = J
    pub dxd_dqd: Matrix3<f64>,
    /// ∂ẍ/∂q
    pub dxdd_dq: Matrix3<f64>,
    /// ∂ẍ/∂q̇
    pub dxdd_dqd: Matrix3<f64>,
    /// ∂ẍ/∂q̈ = J
    pub dxdd_dqdd: Matrix3<f64>,
}

impl Mechanism {
    /// A mechanism with the default singularity threshold
    /// ([`DEFAULT_SINGULAR_TOL`] on |det Jx|/a2² and on sin θ_H of the parallelogram).
    pub fn new(params: Params) -> Self {
        Mechanism {
            coefficients: Coefficients::new(params),
            singular_tol: DEFAULT_SINGULAR_TOL,
            simd: None,
            parallel: true,
        }
    }

    /// The same mechanism with another singularity threshold (finite, ≥ 0).
    pub fn with_singular_tol(self, tol: f64) -> Result<Self, Error> {
        if !(tol.is_finite() && tol >= 0.0) {
            return Err(Error::InvalidParameter { name: "singular_tol", value: tol, requirement: "finite and >= 0" });
        }
        Ok(Mechanism { singular_tol: tol, ..self })
    }

    /// The same mechanism with its batched calls at SIMD level `level` (see [`crate::simd`]),
    /// if the CPU has it: how the tests compare the levels within one process.
    pub fn with_simd_level(self, level: simd::SimdLevel) -> Result<Self, simd::Unavailable> {
        if !level.available() {
            return Err(simd::Unavailable(level));
        }
        Ok(Mechanism { simd: Some(level), ..self })
    }

    /// The same mechanism with its batched calls spread over rayon's threads from
    /// [`crate::batch::PARALLEL_THRESHOLD`] samples on (`true`, the default; with the
    /// `parallel` feature only), or always on the calling thread (`false`: no hand-off to a
    /// pool, no allocation, as a real-time caller needs whatever features cargo unified).
    pub fn with_parallel(self, parallel: bool) -> Self {
        Mechanism { parallel, ..self }
    }

    /// Whether large batches may spread over rayon's threads ([`Mechanism::with_parallel`]).
    pub fn parallel(&self) -> bool {
        self.parallel
    }

    /// The SIMD level of the batched calls: the one given to [`Mechanism::with_simd_level`],
    /// else [`simd::level`] (`ASYMBOT_SIMD` or [`simd::best`]).
    pub fn simd_level(&self) -> simd::SimdLevel {
        self.simd.unwrap_or_else(simd::level)
    }

    /// The parameters.
    pub fn params(&self) -> &Params {
        self.coefficients.params()
    }

    /// The parameters with what the dynamics precomputes from them.
    pub fn coefficients(&self) -> &Coefficients {
        &self.coefficients
    }

    /// The singularity threshold in force.
    pub fn singular_tol(&self) -> f64 {
        self.singular_tol
    }

    /// Runs `kernel` on one sample: checks the inputs, the configuration of `args[0]` and
    /// the result.
    #[inline(always)]
    pub(crate) fn run<Kn: Kernel<NI, W>, const NI: usize, const W: usize>(
        &self,
        kernel: &Kn,
        args: [Vector3<f64>; NI],
    ) -> Result<[f64; W], Error> {
        for (name, a) in Kn::INPUTS.iter().zip(&args) {
            finite(name, a)?;
        }
        let (c, fk) = Configuration::compute(self.params(), &args[0]);
        c.check(self.params(), &fk, Kn::CHECK, self.singular_tol)?;
        let out = kernel.eval(&self.coefficients, &c, &args);
        if out.iter().all(|v| v.is_finite()) {
            Ok(out)
        } else {
            Err(kernel.diagnose(&self.coefficients, &c, &args))
        }
    }

    /// Position-level state at q, checked for workspace and singularity (as the dynamics
    /// needs it).
    pub fn configuration(&self, q: &Vector3<f64>) -> Result<Configuration, Error> {
        finite("q", q)?;
        Configuration::new(self.params(), q, self.singular_tol)
    }

    /// Inverse kinematics q(x) on the elbow branch of the home pose, in the working mode.
    pub fn inverse_kinematics(&self, x: &Vector3<f64>) -> Result<Vector3<f64>, Error> {
        self.inverse_kinematics_in(x, Assembly::Working)
    }

    /// Inverse kinematics q(x) on the elbow branch of the home pose, accepting the assembly
    /// modes of `assembly`.
    pub fn inverse_kinematics_in(&self, x: &Vector3<f64>, assembly: Assembly) -> Result<Vector3<f64>, Error> {
        self.inverse_kinematics_on(x, Branch::default(), assembly)
    }

    /// Inverse kinematics q(x) with the elbows on `branch` (angles in (−π, π]), accepting the
    /// assembly modes of `assembly`. With the branch of [`Mechanism::branches`] at q, it
    /// inverts the forward kinematics of q.
    pub fn inverse_kinematics_on(
        &self,
        x: &Vector3<f64>,
        branch: Branch,
        assembly: Assembly,
    ) -> Result<Vector3<f64>, Error> {
        finite("x", x)?;
        kinematics::inverse_kinematics_on(self.params(), x, branch, assembly)
    }

    /// The branches of [`Mechanism::branches`] at a given assembly (q, x), in either mode
    /// (det Jx < 0, sign −1, in the other one). (q, x) must satisfy eq. 1 to
    /// [`kinematics::ASSEMBLY_TOL`].
    pub fn branches_at(&self, q: &Vector3<f64>, x: &Vector3<f64>) -> Result<[f64; 3], Error> {
        let [det, j2, j3, _] = self.margins_at(q, x)?;
        Ok([j2, j3, det].map(Lane::sign))
    }

    /// The normalized singularity margins of [`Mechanism::margins`] at a given assembly
    /// (q, x), in either mode (det Jx/a2² is negative in the other one). (q, x) must satisfy
    /// eq. 1 to [`kinematics::ASSEMBLY_TOL`].
    pub fn margins_at(&self, q: &Vector3<f64>, x: &Vector3<f64>) -> Result<[f64; 4], Error> {
        finite("q", q)?;
        finite("x", x)?;
        kinematics::check_assembly(self.params(), q, x)?;
        Ok(Configuration::assemble(self.params(), q, x).margins(self.params()))
    }
}
