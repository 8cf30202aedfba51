//! `Mechanism`: validated parameters, what the algorithms precompute from them, and the
//! singularity threshold, with checked, allocation-free calls on single samples.
//!
//! Each algorithm appears here once, as a [`Kernel`]: its inputs, the level of checks its
//! configuration needs, and its evaluation, generic over the lane type. The scalar methods
//! below and the batched calls of [`crate::batch`] both run these kernels, so the two can
//! only agree.

use nalgebra::{Matrix3, SMatrix, Vector3};

use crate::dynamics::{self, regressor, Coefficients, Model};
use crate::error::{finite, Error};
use crate::kinematics::{self, Assembly, Branch, Configuration, Level, DEFAULT_SINGULAR_TOL};
use crate::lanes::Lane;
use crate::params::{Params, P};
use crate::simd::{self, Isa};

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
    simd: Option<simd::Level>,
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

/// One algorithm as the checked calls see it: `NI` inputs of three values per sample (the
/// first is q) and `W` output values per sample, at a configuration checked to
/// [`Kernel::LEVEL`]. The output row is the concatenation of the call's outputs, of widths
/// [`Kernel::WIDTHS`] (3 for a vector, 9 for a row-major 3×3 matrix).
pub(crate) trait Kernel<const NI: usize, const W: usize>: Sync {
    /// the checks the configuration must pass
    const LEVEL: Level;
    /// the inputs' names, for the errors
    const INPUTS: [&'static str; NI];
    /// the widths of the outputs in a row (they add up to `W`)
    const WIDTHS: &'static [usize];
    /// what is computed, for the errors
    const QUANTITY: &'static str;
    /// Whether the `avx2` and `avx512` levels compute this kernel on two registers of lanes
    /// a step (`lanes::Pair`: 8 or 16 samples), which hides the latency of its divisions and
    /// square roots; `false` for the kernels with so many live values that the second
    /// register's spills cost more (measured with examples/batched_calls: the derivatives,
    /// the regressor, the Jacobians and the dynamics terms; docs/performance.md).
    const PAIRED: bool = true;
    /// The output row at the unchecked-but-valid configuration `c` of `args[0]` (on the
    /// register lanes of the `avx2` and `avx512` levels too, `lanes::F4Avx` and
    /// `lanes::F8Avx512`, whose operations are calls in any function not inlined into code
    /// compiled for the level: no closure or nalgebra `from_fn`/`map` on its path, which are
    /// not always inlined).
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, args: &[Vector3<S>; NI]) -> [S; W];
    /// [`Kernel::eval`] in the chunk loop of the batched calls, compiled for the instruction
    /// set `I` (default: inlined into the loop).
    #[inline(always)]
    fn eval_at<S: Lane, I: Isa>(&self, k: &Coefficients, c: &Configuration<S>, args: &[Vector3<S>; NI]) -> [S; W] {
        self.eval(k, c, args)
    }
    /// Why finite inputs gave a non-finite result at a valid configuration (default: overflow).
    fn diagnose(&self, _k: &Coefficients, _c: &Configuration, _args: &[Vector3<f64>; NI]) -> Error {
        Error::NonFiniteResult { quantity: Self::QUANTITY }
    }
}

fn v3<S: Lane>(v: Vector3<S>) -> [S; 3] {
    [v[0], v[1], v[2]]
}

/// Row-major flattening of a 3×3 matrix (numpy's (3, 3) layout).
fn m9<S: Lane>(m: Matrix3<S>) -> [S; 9] {
    [m[(0, 0)], m[(0, 1)], m[(0, 2)], m[(1, 0)], m[(1, 1)], m[(1, 2)], m[(2, 0)], m[(2, 1)], m[(2, 2)]]
}

/// `W` values from the concatenation of `parts`.
fn cat<S: Lane, const W: usize>(parts: &[&[S]]) -> [S; W] {
    let mut out = [S::zero(); W];
    let mut i = 0;
    for part in parts {
        out[i..i + part.len()].copy_from_slice(part);
        i += part.len();
    }
    out
}

fn vec(v: &[f64]) -> Vector3<f64> {
    Vector3::from_row_slice(&v[..3])
}

fn mat(m: &[f64]) -> Matrix3<f64> {
    Matrix3::from_row_slice(&m[..9])
}

/// Forward kinematics x(q).
pub(crate) struct Position;
impl Kernel<1, 3> for Position {
    const LEVEL: Level = Level::Position;
    const INPUTS: [&'static str; 1] = ["q"];
    const WIDTHS: &'static [usize] = &[3];
    const QUANTITY: &'static str = "x";
    #[inline(always)]
    fn eval<S: Lane>(&self, _: &Coefficients, c: &Configuration<S>, _: &[Vector3<S>; 1]) -> [S; 3] {
        v3(c.x)
    }
}

/// (x, ẋ, ẍ) from (q, q̇, q̈) (eq. 2 and its time derivative).
pub(crate) struct Motion;
impl Kernel<3, 9> for Motion {
    const LEVEL: Level = Level::Full;
    const INPUTS: [&'static str; 3] = ["q", "qd", "qdd"];
    const WIDTHS: &'static [usize] = &[3, 3, 3];
    const QUANTITY: &'static str = "xd, xdd";
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 9] {
        let m = c.motion(k.params(), &a[1], &a[2]);
        cat(&[&v3(c.x), &v3(m.xd), &v3(m.xdd)])
    }
}

/// Jx and Jq of eq. 2 (defined up to the singularities).
pub(crate) struct Jacobians;
impl Kernel<1, 18> for Jacobians {
    const LEVEL: Level = Level::Position;
    const INPUTS: [&'static str; 1] = ["q"];
    const WIDTHS: &'static [usize] = &[9, 9];
    const QUANTITY: &'static str = "Jx, Jq";
    const PAIRED: bool = false;
    #[inline(always)]
    fn eval<S: Lane>(&self, _: &Coefficients, c: &Configuration<S>, _: &[Vector3<S>; 1]) -> [S; 18] {
        let (o, z) = (S::splat(1.0), S::zero());
        let (u, w, jq) = (c.u, c.w, c.jq);
        cat(&[&[o, z, z, u[0], u[1], u[2], w[0], w[1], w[2]], &[jq[0], z, z, z, jq[1], z, z, z, jq[2]]])
    }
}

/// The normalized singularity margins of [`Configuration::margins`].
pub(crate) struct Margins;
impl Kernel<1, 4> for Margins {
    const LEVEL: Level = Level::Position;
    const INPUTS: [&'static str; 1] = ["q"];
    const WIDTHS: &'static [usize] = &[4];
    const QUANTITY: &'static str = "margins";
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, _: &[Vector3<S>; 1]) -> [S; 4] {
        c.margins(k.params())
    }
}

/// The branches at q: the signs of J_q22 and J_q33 (the elbow branch of each RSS limb, +1
/// out as at home, −1 in) and of det Jx (the assembly mode, +1 the working mode); 0 exactly
/// at the singularity.
pub(crate) struct Branches;
impl Kernel<1, 3> for Branches {
    const LEVEL: Level = Level::Position;
    const INPUTS: [&'static str; 1] = ["q"];
    const WIDTHS: &'static [usize] = &[3];
    const QUANTITY: &'static str = "branches";
    #[inline(always)]
    fn eval<S: Lane>(&self, _: &Coefficients, c: &Configuration<S>, _: &[Vector3<S>; 1]) -> [S; 3] {
        [c.jq[1].sign(), c.jq[2].sign(), c.det_jx.sign()]
    }
}

/// The task Jacobian J = Jx⁻¹·Jq = ∂x/∂q (ẋ = J q̇).
pub(crate) struct TaskJacobian;
impl Kernel<1, 9> for TaskJacobian {
    const LEVEL: Level = Level::Full;
    const INPUTS: [&'static str; 1] = ["q"];
    const WIDTHS: &'static [usize] = &[9];
    const QUANTITY: &'static str = "J";
    #[inline(always)]
    fn eval<S: Lane>(&self, _: &Coefficients, c: &Configuration<S>, _: &[Vector3<S>; 1]) -> [S; 9] {
        m9(c.jxq())
    }
}

/// q̇ = Jq⁻¹·Jx·ẋ (eq. 2 solved for the joint rates).
pub(crate) struct JointRates;
impl Kernel<2, 3> for JointRates {
    const LEVEL: Level = Level::Task;
    const INPUTS: [&'static str; 2] = ["q", "xd"];
    const WIDTHS: &'static [usize] = &[3];
    const QUANTITY: &'static str = "qd";
    #[inline(always)]
    fn eval<S: Lane>(&self, _: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 2]) -> [S; 3] {
        let xd = &a[1];
        [xd[0], c.u.dot(xd) / c.jq[1], c.w.dot(xd) / c.jq[2]]
    }
}

/// q̈ from (q, q̇, ẍ): eq. 1 differentiated twice, u·(ẍ − C̈) = −|ẋ − Ċ|² with
/// C̈ = ∂C/∂q2 q̈2 + ∂²C/∂q2² q̇2² (and likewise for the right limb), solved for q̈.
pub(crate) struct JointAccelerations;
impl Kernel<3, 3> for JointAccelerations {
    const LEVEL: Level = Level::Task;
    const INPUTS: [&'static str; 3] = ["q", "qd", "xdd"];
    const WIDTHS: &'static [usize] = &[3];
    const QUANTITY: &'static str = "qdd";
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 3] {
        let (qd, xdd) = (&a[1], &a[2]);
        let [cp, cpp, dp, dpp] = c.elbow_derivatives(k.params());
        let xd = c.jx_solve(&c.jq.component_mul(qd));
        let (vc, vd) = (xd - cp * qd[1], xd - dp * qd[2]);
        [
            xdd[0],
            (c.u.dot(xdd) + vc.dot(&vc) - c.u.dot(&cpp) * qd[1] * qd[1]) / c.jq[1],
            (c.w.dot(xdd) + vd.dot(&vd) - c.w.dot(&dpp) * qd[2] * qd[2]) / c.jq[2],
        ]
    }
}

/// τ(q, q̇, q̈) (eq. 6, appendix f1–f3 corrected).
pub(crate) struct InverseDynamics(pub Model);
impl Kernel<3, 3> for InverseDynamics {
    const LEVEL: Level = Level::Full;
    const INPUTS: [&'static str; 3] = ["q", "qd", "qdd"];
    const WIDTHS: &'static [usize] = &[3];
    const QUANTITY: &'static str = "tau";
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 3] {
        v3(dynamics::inverse_dynamics(k, self.0, c, &a[1], &a[2]))
    }
}

/// M(q).
pub(crate) struct MassMatrix(pub Model);
impl Kernel<1, 9> for MassMatrix {
    const LEVEL: Level = Level::Full;
    const INPUTS: [&'static str; 1] = ["q"];
    const WIDTHS: &'static [usize] = &[9];
    const QUANTITY: &'static str = "M";
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, _: &[Vector3<S>; 1]) -> [S; 9] {
        m9(dynamics::mass_matrix(k, self.0, c))
    }
}

/// h(q, q̇) = τ(q, q̇, 0).
pub(crate) struct BiasForces(pub Model);
impl Kernel<2, 3> for BiasForces {
    const LEVEL: Level = Level::Full;
    const INPUTS: [&'static str; 2] = ["q", "qd"];
    const WIDTHS: &'static [usize] = &[3];
    const QUANTITY: &'static str = "h";
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 2]) -> [S; 3] {
        v3(dynamics::bias_forces(k, self.0, c, &a[1]))
    }
}

/// (M(q), h(q, q̇)) from one kinematics evaluation.
pub(crate) struct DynamicsTerms(pub Model);
impl Kernel<2, 12> for DynamicsTerms {
    const LEVEL: Level = Level::Full;
    const INPUTS: [&'static str; 2] = ["q", "qd"];
    const WIDTHS: &'static [usize] = &[9, 3];
    const QUANTITY: &'static str = "M, h";
    const PAIRED: bool = false;
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 2]) -> [S; 12] {
        cat(&[&m9(dynamics::mass_matrix(k, self.0, c)), &v3(dynamics::bias_forces(k, self.0, c, &a[1]))])
    }
}

/// G(q) = τ(q, 0, 0): the actuator forces that hold the robot still.
pub(crate) struct GravityForces(pub Model);
impl Kernel<1, 3> for GravityForces {
    const LEVEL: Level = Level::Full;
    const INPUTS: [&'static str; 1] = ["q"];
    const WIDTHS: &'static [usize] = &[3];
    const QUANTITY: &'static str = "G";
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, _: &[Vector3<S>; 1]) -> [S; 3] {
        let z = Vector3::zeros();
        v3(dynamics::inverse_dynamics(k, self.0, c, &z, &z))
    }
}

/// Y(q, q̇, q̈) with τ = Y·π (row-major 3 × P).
pub(crate) struct RegressorKernel(pub Model);
impl Kernel<3, 48> for RegressorKernel {
    const LEVEL: Level = Level::Full;
    const INPUTS: [&'static str; 3] = ["q", "qd", "qdd"];
    const WIDTHS: &'static [usize] = &[48];
    const QUANTITY: &'static str = "Y";
    const PAIRED: bool = false;
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 48] {
        regressor::regressor(k, self.0, c, &a[1], &a[2])
    }
}

/// q̈ = M⁻¹(τ − h).
pub(crate) struct ForwardDynamics(pub Model);
impl Kernel<3, 3> for ForwardDynamics {
    const LEVEL: Level = Level::Full;
    const INPUTS: [&'static str; 3] = ["q", "qd", "tau"];
    const WIDTHS: &'static [usize] = &[3];
    const QUANTITY: &'static str = "qdd";
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 3] {
        v3(dynamics::forward_dynamics(k, self.0, c, &a[1], &a[2]))
    }
    fn diagnose(&self, k: &Coefficients, c: &Configuration, _: &[Vector3<f64>; 3]) -> Error {
        mass_matrix_error(k, self.0, c, Self::QUANTITY)
    }
}

/// (∂τ/∂q, ∂τ/∂q̇, ∂τ/∂q̈ = M) (the tangent model of [`dynamics::derivatives`]).
pub(crate) struct InverseDynamicsDerivatives(pub Model);
impl Kernel<3, 27> for InverseDynamicsDerivatives {
    const LEVEL: Level = Level::Full;
    const INPUTS: [&'static str; 3] = ["q", "qd", "qdd"];
    const WIDTHS: &'static [usize] = &[9, 9, 9];
    const QUANTITY: &'static str = "dtau_dq, dtau_dqd, dtau_dqdd";
    const PAIRED: bool = false;
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 27] {
        let (dq, dqd, dqdd) = dynamics::derivatives::inverse_dynamics_derivatives(k, self.0, c, &a[1], &a[2]);
        cat(&[&m9(dq), &m9(dqd), &m9(dqdd)])
    }
    // a function of its own at the level's instruction set: inlined, the chunk loop's group
    // closure once grew too large to be inlined into the loop's target-feature function and
    // ran at the baseline (167 against 119 ns, lumped, N = 1e3, avx2); with the loop a
    // `simd::Job` and the register lanes, inlined whole it is compiled for the level but was
    // slower still (57-64 against 50-51 ns)
    #[inline(always)]
    fn eval_at<S: Lane, I: Isa>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 27] {
        I::apart(
            #[inline(always)]
            || self.eval(k, c, a),
        )
    }
}

/// (∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ = M⁻¹) from the inverse dynamics' derivatives.
pub(crate) struct ForwardDynamicsDerivatives(pub Model);
impl Kernel<3, 27> for ForwardDynamicsDerivatives {
    const LEVEL: Level = Level::Full;
    const INPUTS: [&'static str; 3] = ["q", "qd", "tau"];
    const WIDTHS: &'static [usize] = &[9, 9, 9];
    const QUANTITY: &'static str = "dqdd_dq, dqdd_dqd, dqdd_dtau";
    const PAIRED: bool = false;
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 27] {
        let (dq, dqd, dtau) = dynamics::derivatives::forward_dynamics_derivatives(k, self.0, c, &a[1], &a[2]);
        cat(&[&m9(dq), &m9(dqd), &m9(dtau)])
    }
    // as InverseDynamicsDerivatives::eval_at
    #[inline(always)]
    fn eval_at<S: Lane, I: Isa>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 27] {
        I::apart(
            #[inline(always)]
            || self.eval(k, c, a),
        )
    }
    fn diagnose(&self, k: &Coefficients, c: &Configuration, _: &[Vector3<f64>; 3]) -> Error {
        mass_matrix_error(k, self.0, c, Self::QUANTITY)
    }
}

/// ∂x/∂q, ∂ẋ/∂q, ∂ẋ/∂q̇, ∂ẍ/∂q, ∂ẍ/∂q̇, ∂ẍ/∂q̈ (the tangent model of
/// [`dynamics::derivatives`]).
pub(crate) struct KinematicsDerivativesKernel;
impl Kernel<3, 54> for KinematicsDerivativesKernel {
    const LEVEL: Level = Level::Full;
    const INPUTS: [&'static str; 3] = ["q", "qd", "qdd"];
    const WIDTHS: &'static [usize] = &[9, 9, 9, 9, 9, 9];
    const QUANTITY: &'static str = "kinematics derivatives";
    const PAIRED: bool = false;
    #[inline(always)]
    fn eval<S: Lane>(&self, k: &Coefficients, c: &Configuration<S>, a: &[Vector3<S>; 3]) -> [S; 54] {
        let d = dynamics::derivatives::motion_derivatives(k.params(), c, &a[1], &a[2]);
        cat(&d.map(m9).each_ref().map(|m| m.as_slice()))
    }
}

/// Why the forward dynamics (or its derivatives) of finite inputs at a valid configuration is
/// not finite: a mass matrix that is not positive definite, or else an overflow.
fn mass_matrix_error(k: &Coefficients, model: Model, c: &Configuration, quantity: &'static str) -> Error {
    let mm = dynamics::mass_matrix(k, model, c);
    let (_, pivots) = dynamics::cholesky(&mm);
    if pivots.iter().all(|d| *d > 0.0) {
        Error::NonFiniteResult { quantity }
    } else {
        Error::MassMatrixNotPositiveDefinite { det: mm.determinant() }
    }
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
    pub fn with_simd_level(self, level: simd::Level) -> Result<Self, simd::Unavailable> {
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
    pub fn simd_level(&self) -> simd::Level {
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
        c.check(self.params(), &fk, Kn::LEVEL, self.singular_tol)?;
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

    /// Forward kinematics x(q) (m), in the working mode (det Jx > 0).
    pub fn forward_kinematics(&self, q: &Vector3<f64>) -> Result<Vector3<f64>, Error> {
        self.run(&Position, [*q]).map(|x| vec(&x))
    }

    /// x, ẋ, ẍ from (q, q̇, q̈) (eq. 2 and its time derivative).
    pub fn forward_kinematics_motion(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        qdd: &Vector3<f64>,
    ) -> Result<PositionVelocityAcceleration, Error> {
        self.run(&Motion, [*q, *qd, *qdd]).map(|o| (vec(&o), vec(&o[3..]), vec(&o[6..])))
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

    /// The branches at q: the signs of J_q22 and J_q33, the elbow branch of each RSS limb (+1
    /// out, as at the home pose; −1 in; see [`crate::Elbow`]), and of det Jx, the assembly mode
    /// (+1, the working mode, which the forward kinematics of q always takes); 0 exactly at
    /// the singularity. Defined up to the singularities.
    pub fn branches(&self, q: &Vector3<f64>) -> Result<[f64; 3], Error> {
        self.run(&Branches, [*q])
    }

    /// The branches of [`Mechanism::branches`] at a given assembly (q, x), in either mode
    /// (det Jx < 0, sign −1, in the other one). (q, x) must satisfy eq. 1 to
    /// [`kinematics::ASSEMBLY_TOL`].
    pub fn branches_at(&self, q: &Vector3<f64>, x: &Vector3<f64>) -> Result<[f64; 3], Error> {
        let [det, j2, j3, _] = self.margins_at(q, x)?;
        Ok([j2, j3, det].map(Lane::sign))
    }

    /// Eq. 2: (Jx, Jq) at q. Defined up to and including singular configurations.
    pub fn jacobians(&self, q: &Vector3<f64>) -> Result<(Matrix3<f64>, Matrix3<f64>), Error> {
        self.run(&Jacobians, [*q]).map(|o| (mat(&o), mat(&o[9..])))
    }

    /// The normalized singularity margins at q: det Jx/a2² (signed), J_q22/(a1·a2),
    /// J_q33/(a1·a2) and sin θ_H (see [`Configuration::margins`]). Defined up to the
    /// singularities.
    pub fn margins(&self, q: &Vector3<f64>) -> Result<[f64; 4], Error> {
        self.run(&Margins, [*q])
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

    /// The task Jacobian J = Jx⁻¹·Jq = ∂x/∂q at q (ẋ = J q̇).
    pub fn task_jacobian(&self, q: &Vector3<f64>) -> Result<Matrix3<f64>, Error> {
        self.run(&TaskJacobian, [*q]).map(|j| mat(&j))
    }

    /// Joint rates q̇ = Jq⁻¹·Jx·ẋ for an end-effector velocity ẋ at q. Refuses an arm
    /// stretched or folded (|J_q22| or |J_q33| / (a1 a2) below the threshold).
    pub fn joint_rates(&self, q: &Vector3<f64>, xd: &Vector3<f64>) -> Result<Vector3<f64>, Error> {
        self.run(&JointRates, [*q, *xd]).map(|v| vec(&v))
    }

    /// Joint accelerations q̈ for an end-effector acceleration ẍ at (q, q̇) (eq. 1
    /// differentiated twice). Refuses what [`Mechanism::joint_rates`] refuses.
    pub fn joint_accelerations(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        xdd: &Vector3<f64>,
    ) -> Result<Vector3<f64>, Error> {
        self.run(&JointAccelerations, [*q, *qd, *xdd]).map(|v| vec(&v))
    }

    /// Inverse dynamics τ = [τ1 N, τ2 N·m, τ3 N·m] (eq. 6, appendix f1–f3 corrected).
    pub fn inverse_dynamics(
        &self,
        model: Model,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        qdd: &Vector3<f64>,
    ) -> Result<Vector3<f64>, Error> {
        self.run(&InverseDynamics(model), [*q, *qd, *qdd]).map(|t| vec(&t))
    }

    /// The regressor Y(q, q̇, q̈) (3 × 16) of the standard parameters π
    /// ([`crate::params::PI_NAMES`]): τ = Y·π for this mechanism's geometry, g and v_eps, and
    /// any π (`inverse_dynamics` of [`Params::with_pi`]`(π)`). In the lumped model the inertia
    /// columns are zero.
    pub fn regressor(
        &self,
        model: Model,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        qdd: &Vector3<f64>,
    ) -> Result<Regressor, Error> {
        self.run(&RegressorKernel(model), [*q, *qd, *qdd]).map(|y| Regressor::from_row_slice(&y))
    }

    /// Joint-space mass matrix M(q) (SPD; units mix kg, kg·m, kg·m²).
    pub fn mass_matrix(&self, model: Model, q: &Vector3<f64>) -> Result<Matrix3<f64>, Error> {
        self.run(&MassMatrix(model), [*q]).map(|m| mat(&m))
    }

    /// Bias forces h(q, q̇) = τ(q, q̇, 0).
    pub fn bias_forces(&self, model: Model, q: &Vector3<f64>, qd: &Vector3<f64>) -> Result<Vector3<f64>, Error> {
        self.run(&BiasForces(model), [*q, *qd]).map(|h| vec(&h))
    }

    /// (M(q), h(q, q̇)), τ = M q̈ + h, from one kinematics evaluation.
    pub fn dynamics_terms(
        &self,
        model: Model,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
    ) -> Result<(Matrix3<f64>, Vector3<f64>), Error> {
        self.run(&DynamicsTerms(model), [*q, *qd]).map(|o| (mat(&o), vec(&o[9..])))
    }

    /// Gravity forces G(q) = τ(q, 0, 0) [N, N·m, N·m]: what the actuators must exert to hold
    /// the robot still.
    pub fn gravity_forces(&self, model: Model, q: &Vector3<f64>) -> Result<Vector3<f64>, Error> {
        self.run(&GravityForces(model), [*q]).map(|g| vec(&g))
    }

    /// Forward dynamics q̈ = M⁻¹(τ − h).
    pub fn forward_dynamics(
        &self,
        model: Model,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        tau: &Vector3<f64>,
    ) -> Result<Vector3<f64>, Error> {
        self.run(&ForwardDynamics(model), [*q, *qd, *tau]).map(|a| vec(&a))
    }

    /// The derivatives of the inverse dynamics at (q, q̇, q̈): (∂τ/∂q, ∂τ/∂q̇, ∂τ/∂q̈ = M(q)),
    /// exact to round-off (a tangent model, see [`crate::dynamics::derivatives`]), friction
    /// included. With the exact Coulomb law (v_eps = 0), ∂τ_i/∂q̇_i has no Coulomb part: its
    /// derivative is zero away from q̇_i = 0, and undefined at q̇_i = 0, where zero is
    /// returned. Refuses what [`Mechanism::inverse_dynamics`] refuses.
    pub fn inverse_dynamics_derivatives(
        &self,
        model: Model,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        qdd: &Vector3<f64>,
    ) -> Result<DynamicsDerivatives, Error> {
        self.run(&InverseDynamicsDerivatives(model), [*q, *qd, *qdd]).map(|o| (mat(&o), mat(&o[9..]), mat(&o[18..])))
    }

    /// The derivatives of the forward dynamics at (q, q̇, τ): (∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ = M⁻¹),
    /// from those of the inverse dynamics at q̈ = FD(q, q̇, τ) (Carpentier & Mansard 2018):
    /// ∂q̈/∂q = −M⁻¹ ∂τ/∂q, ∂q̈/∂q̇ = −M⁻¹ ∂τ/∂q̇. Refuses what
    /// [`Mechanism::forward_dynamics`] refuses.
    pub fn forward_dynamics_derivatives(
        &self,
        model: Model,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        tau: &Vector3<f64>,
    ) -> Result<DynamicsDerivatives, Error> {
        self.run(&ForwardDynamicsDerivatives(model), [*q, *qd, *tau]).map(|o| (mat(&o), mat(&o[9..]), mat(&o[18..])))
    }

    /// The derivatives of the end effector's motion (x, ẋ, ẍ) at (q, q̇, q̈), for task-space
    /// costs. Refuses what [`Mechanism::forward_kinematics_motion`] refuses.
    pub fn kinematics_derivatives(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        qdd: &Vector3<f64>,
    ) -> Result<KinematicsDerivatives, Error> {
        self.run(&KinematicsDerivativesKernel, [*q, *qd, *qdd]).map(|o| KinematicsDerivatives {
            dx_dq: mat(&o),
            dxd_dq: mat(&o[9..]),
            dxd_dqd: mat(&o[18..]),
            dxdd_dq: mat(&o[27..]),
            dxdd_dqd: mat(&o[36..]),
            dxdd_dqdd: mat(&o[45..]),
        })
    }
}
