//! The kernels of [`crate::Mechanism`], one family a file: each algorithm once, as a
//! [`Kernel`] (the level of checks its configuration needs and its evaluation, generic over
//! the lane type). Its inputs and output shapes are its line of the call table
//! ([`crate::for_each_call`]), which implements [`Signature`] for it; the scalar methods,
//! the batched calls of [`crate::batch`] and the bindings all run these kernels, so they can
//! only agree.

mod derivatives;
mod forward_dynamics;
mod inverse_dynamics;
mod kinematics;
mod task_space;

use nalgebra::{Matrix3, Vector3};

use crate::dynamics::Coefficients;
use crate::error::Error;
use crate::kinematics::{Check, Configuration};
use crate::lanes::Lane;
use crate::mechanism::{KinematicsDerivatives, Regressor};
use crate::simd::Isa;

pub(crate) use derivatives::{ForwardDynamicsDerivatives, InverseDynamicsDerivatives, KinematicsDerivativesKernel};
pub(crate) use forward_dynamics::ForwardDynamics;
pub(crate) use inverse_dynamics::{
    BiasForces, DynamicsTerms, GravityForces, InverseDynamics, MassMatrix, RegressorKernel,
};
pub(crate) use kinematics::{Branches, ConstraintResiduals, ForwardKinematicsMotion, Jacobians, Margins, Position};
pub(crate) use task_space::{JointAccelerations, JointRates, TaskJacobian};

/// What the call table says of a kernel: `NI` inputs of three values per sample (the first
/// is q) and `W` output values per sample, the concatenation of the call's outputs.
pub(crate) trait Signature<const NI: usize, const W: usize> {
    /// the inputs' names, for the errors
    const INPUTS: [&'static str; NI];
    /// the widths of the outputs in a row (they add up to `W`: 3 for a vector, 9 for a
    /// row-major 3×3 matrix)
    const WIDTHS: &'static [usize];
}

/// One algorithm as the checked calls see it: the [`Signature`] of its line in the call
/// table, at a configuration checked to [`Kernel::CHECK`].
pub(crate) trait Kernel<const NI: usize, const W: usize>: Signature<NI, W> + Sync {
    /// the checks the configuration must pass
    const CHECK: Check;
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

/// A scalar method's result from a kernel's output row of `W` values.
pub(crate) trait FromRow<const W: usize> {
    /// The result of the row `o`.
    fn from_row(o: [f64; W]) -> Self;
}

fn vec(v: &[f64]) -> Vector3<f64> {
    Vector3::from_row_slice(&v[..3])
}

fn mat(m: &[f64]) -> Matrix3<f64> {
    Matrix3::from_row_slice(&m[..9])
}

impl<const W: usize> FromRow<W> for [f64; W] {
    fn from_row(o: [f64; W]) -> Self {
        o
    }
}

impl FromRow<3> for Vector3<f64> {
    fn from_row(o: [f64; 3]) -> Self {
        vec(&o)
    }
}

impl FromRow<9> for Matrix3<f64> {
    fn from_row(o: [f64; 9]) -> Self {
        mat(&o)
    }
}

impl FromRow<9> for (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    fn from_row(o: [f64; 9]) -> Self {
        (vec(&o), vec(&o[3..]), vec(&o[6..]))
    }
}

impl FromRow<12> for (Matrix3<f64>, Vector3<f64>) {
    fn from_row(o: [f64; 12]) -> Self {
        (mat(&o), vec(&o[9..]))
    }
}

impl FromRow<18> for (Matrix3<f64>, Matrix3<f64>) {
    fn from_row(o: [f64; 18]) -> Self {
        (mat(&o), mat(&o[9..]))
    }
}

impl FromRow<27> for (Matrix3<f64>, Matrix3<f64>, Matrix3<f64>) {
    fn from_row(o: [f64; 27]) -> Self {
        (mat(&o), mat(&o[9..]), mat(&o[18..]))
    }
}

impl FromRow<48> for Regressor {
    fn from_row(o: [f64; 48]) -> Self {
        Regressor::from_row_slice(&o)
    }
}

impl FromRow<54> for KinematicsDerivatives {
    fn from_row(o: [f64; 54]) -> Self {
        KinematicsDerivatives {
            dx_dq: mat(&o),
            dxd_dq: mat(&o[9..]),
            dxd_dqd: mat(&o[18..]),
            dxdd_dq: mat(&o[27..]),
            dxdd_dqd: mat(&o[36..]),
            dxdd_dqdd: mat(&o[45..]),
        }
    }
}
