//! Batched calls over N samples stored row-major in flat slices (N×3 → 3N values), as numpy
//! lays out (N, 3) arrays. With the `parallel` feature, large batches are split over all
//! cores. Samples are computed four at a time through the lane-generic kernels of
//! [`crate::mechanism`]; a group with a sample the four-lane path cannot vouch for goes
//! through the scalar path sample by sample, which computes it or names its error, so the
//! batched results equal the scalar calls' exactly.
//!
//! What happens at a failing sample is the caller's choice ([`OnError`]): stop with the
//! index of the first bad sample, or mask it (NaN outputs and an [`ErrorCode`] per sample)
//! and go on.
//!
//! # Panics
//! Every batched call panics if its slices do not all hold N samples (3N values, 9N for
//! 3×3 matrices, N codes): a caller bug, not a data error.

use nalgebra::Vector3;

use crate::dynamics::Model;
use crate::error::{BatchError, Error, ErrorCode, Input};
use crate::kinematics::{Assembly, Branch, Configuration};
use crate::lanes::{Lanes, F4};
use crate::mechanism::{
    BiasForces, Branches, DynamicsTerms, ForwardDynamics, ForwardDynamicsDerivatives, GravityForces, InverseDynamics,
    InverseDynamicsDerivatives, Jacobians, JointAccelerations, JointRates, Kernel, KinematicsDerivativesKernel,
    Margins, MassMatrix, Mechanism, Motion, Position, RegressorKernel, TaskJacobian,
};

/// Below this many samples a batch runs on the calling thread only.
pub const PARALLEL_THRESHOLD: usize = 4096;

/// What a batched call does with a sample that fails.
#[derive(Debug)]
pub enum OnError<'a> {
    /// Stop at the first failing sample and return its [`BatchError`]; the outputs are then
    /// partly written.
    Raise,
    /// Write NaN into the failing sample's outputs and its [`ErrorCode`] into `codes[i]`
    /// (`ErrorCode::Ok`, 0, where the sample was computed), and go on. The call returns the
    /// number of failed samples.
    Mask(&'a mut [u8]),
}

/// Row `i` of a row-major slice of 3-vectors.
#[inline(always)]
fn row(a: &[f64], i: usize) -> Vector3<f64> {
    Vector3::new(a[3 * i], a[3 * i + 1], a[3 * i + 2])
}

/// Applies `f` to every row of the `NI` inputs (3 values a row) and writes its `W` output
/// values a row into `out`, stopping at the first error. Panics if the slice lengths
/// disagree (a caller bug).
pub fn map_rows<const NI: usize, const W: usize, F>(
    inputs: [&[f64]; NI],
    out: &mut [f64],
    f: F,
) -> Result<(), BatchError>
where
    F: Fn([Vector3<f64>; NI]) -> Result<[f64; W], Error> + Sync,
{
    drive::<NI, W, 1, 1, _, _>(
        inputs,
        [out],
        &[W],
        None,
        OnError::Raise,
        |_, _, _| false,
        |i| f(inputs.map(|a| row(a, i))),
    )
    .map(|_| ())
}

/// The batch driver: rows `i` of the inputs go in groups of `L` through `group(i, outs, r)`,
/// which writes them into rows r.. of the chunk's outputs `outs` or declines with `false`
/// (writing nothing), and otherwise one by one through `one(i)`. Each row of `W` values is
/// the concatenation of the `K` outputs, of `widths` values each. A [`BatchError`] names the
/// failing sample's first input as `name`.
fn drive<const NI: usize, const W: usize, const K: usize, const L: usize, G, R>(
    inputs: [&[f64]; NI],
    outs: [&mut [f64]; K],
    widths: &[usize],
    name: Option<&'static str>,
    on_error: OnError<'_>,
    group: G,
    one: R,
) -> Result<usize, BatchError>
where
    G: Fn(usize, &mut [&mut [f64]; K], usize) -> bool + Sync,
    R: Fn(usize) -> Result<[f64; W], Error> + Sync,
{
    assert!(widths.len() == K && widths.iter().sum::<usize>() == W, "the outputs' widths make up a row");
    let n = inputs.first().map_or_else(|| outs[0].len() / widths[0], |i| i.len() / 3);
    assert!(inputs.iter().all(|i| i.len() == 3 * n) && outs.iter().zip(widths).all(|(o, w)| o.len() == w * n));
    let codes = match on_error {
        OnError::Raise => None,
        OnError::Mask(codes) => {
            assert_eq!(codes.len(), n, "one error code per sample");
            Some(codes)
        }
    };
    // row r of a chunk's outputs from the flat row `v`
    let put = |outs: &mut [&mut [f64]; K], r: usize, v: &[f64; W]| {
        let mut at = 0;
        for (o, &w) in outs.iter_mut().zip(widths) {
            o[w * r..w * (r + 1)].copy_from_slice(&v[at..at + w]);
            at += w;
        }
    };
    // one chunk of consecutive rows, from row `start` on
    let run = |start: usize, mut outs: [&mut [f64]; K], mut codes: Option<&mut [u8]>| -> Result<usize, BatchError> {
        let rows = outs[0].len() / widths[0];
        let (mut r, mut failed) = (0, 0);
        while r < rows {
            let whole = L > 1 && r + L <= rows;
            if whole && group(start + r, &mut outs, r) {
                if let Some(c) = codes.as_deref_mut() {
                    c[r..r + L].fill(ErrorCode::Ok as u8);
                }
                r += L;
                continue;
            }
            let end = if whole { r + L } else { r + 1 };
            for r in r..end {
                let (res, code) = match one(start + r) {
                    Ok(res) => (res, ErrorCode::Ok),
                    Err(error) => match codes {
                        None => {
                            let input = name.zip(inputs.first()).map(|(n, a)| Input::new(n, &row(a, start + r)));
                            return Err(BatchError { index: start + r, input, error });
                        }
                        Some(_) => ([f64::NAN; W], error.code()),
                    },
                };
                put(&mut outs, r, &res);
                if let Some(c) = codes.as_deref_mut() {
                    c[r] = code as u8;
                    failed += usize::from(code != ErrorCode::Ok);
                }
            }
            r = end;
        }
        Ok(failed)
    };
    #[cfg(feature = "parallel")]
    if n >= PARALLEL_THRESHOLD && rayon::current_num_threads() > 1 {
        use rayon::prelude::*;
        // whole groups in every chunk but the last
        let chunk = n.div_ceil(8 * rayon::current_num_threads()).max(1024).next_multiple_of(L);
        let mut iters = {
            let mut k = 0;
            outs.map(|o| {
                k += 1;
                o.chunks_mut(widths[k - 1] * chunk)
            })
        };
        let mut code_chunks = codes.map(|c| c.chunks_mut(chunk));
        // (first row, outputs, codes) of each chunk
        type Task<'a, const K: usize> = (usize, [&'a mut [f64]; K], Option<&'a mut [u8]>);
        let tasks: Vec<Task<'_, K>> = (0..n.div_ceil(chunk))
            .map(|c| {
                let o = iters.each_mut().map(|it| it.next().expect("chunk count"));
                (c * chunk, o, code_chunks.as_mut().and_then(|it| it.next()))
            })
            .collect();
        return tasks.into_par_iter().map(|(start, o, c)| run(start, o, c)).reduce(
            || Ok(0),
            |a, b| match (a, b) {
                (Err(x), Err(y)) => Err(if x.index <= y.index { x } else { y }),
                (Err(x), _) | (_, Err(x)) => Err(x),
                (Ok(x), Ok(y)) => Ok(x + y),
            },
        );
    }
    run(0, outs, codes)
}

impl Mechanism {
    /// Runs `kernel` over a batch into the `K` outputs of its [`Kernel::WIDTHS`]: four
    /// samples at a time in [`F4`] lanes, the scalar [`Mechanism::run`] for any group the
    /// lanes cannot vouch for.
    fn batch<Kn, const NI: usize, const W: usize, const K: usize>(
        &self,
        kernel: &Kn,
        inputs: [&[f64]; NI],
        outs: [&mut [f64]; K],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError>
    where
        Kn: Kernel<NI, W>,
    {
        drive::<NI, W, K, 4, _, _>(
            inputs,
            outs,
            Kn::WIDTHS,
            Some(Kn::INPUTS[0]),
            on_error,
            |i, outs, r| self.lanes::<F4, Kn, NI, W, K, 4>(kernel, inputs.map(|a| &a[3 * i..3 * (i + 4)]), outs, r),
            |i| self.run(kernel, inputs.map(|a| row(a, i))),
        )
    }

    /// `kernel` on the `L` samples of `block` (3L values per input) at once, written into rows
    /// `r..r + L` of `outs`; `false` (and nothing written) if any of them needs the scalar
    /// path: a non-finite input or result, or a configuration that fails the checks of
    /// [`Kernel::LEVEL`].
    #[inline(always)]
    fn lanes<S, Kn, const NI: usize, const W: usize, const K: usize, const L: usize>(
        &self,
        kernel: &Kn,
        block: [&[f64]; NI],
        outs: &mut [&mut [f64]; K],
        r: usize,
    ) -> bool
    where
        S: Lanes<L>,
        Kn: Kernel<NI, W>,
    {
        if !block.iter().all(|b| b.iter().all(|v| v.is_finite())) {
            return false;
        }
        let args = block.map(|b| Vector3::from_fn(|k, _| S::load(b, 3, k)));
        let (c, fk) = Configuration::<S>::compute(self.params(), &args[0]);
        if !c.lanes_pass(self.params(), &fk, Kn::LEVEL, self.singular_tol()) {
            return false;
        }
        let out = kernel.eval(self.coefficients(), &c, &args);
        if !out.iter().all(|v| v.to_array().iter().all(|x| x.is_finite())) {
            return false;
        }
        // lanes to rows
        let mut at = 0;
        for (o, &w) in outs.iter_mut().zip(Kn::WIDTHS) {
            let rows = &mut o[w * r..w * (r + L)];
            for (k, v) in out[at..at + w].iter().enumerate() {
                for (j, x) in v.to_array().into_iter().enumerate() {
                    rows[w * j + k] = x;
                }
            }
            at += w;
        }
        true
    }

    /// Batched [`Mechanism::forward_kinematics`]: q (3N) → x (3N).
    pub fn forward_kinematics_batch(
        &self,
        q: &[f64],
        x: &mut [f64],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        self.batch(&Position, [q], [x], on_error)
    }

    /// Batched [`Mechanism::forward_kinematics_motion`]: (q, q̇, q̈) → (x, ẋ, ẍ).
    pub fn forward_kinematics_motion_batch(
        &self,
        [q, qd, qdd]: [&[f64]; 3],
        outs: [&mut [f64]; 3],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        self.batch(&Motion, [q, qd, qdd], outs, on_error)
    }

    /// Batched [`Mechanism::inverse_kinematics_in`]: x (3N) → q (3N), one sample at a time.
    pub fn inverse_kinematics_batch(
        &self,
        x: &[f64],
        q: &mut [f64],
        assembly: Assembly,
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        self.inverse_kinematics_on_batch(x, &[Branch::default()], q, assembly, on_error)
    }

    /// Batched [`Mechanism::inverse_kinematics_on`]: x (3N) → q (3N) on `branch`, one branch
    /// for every sample (length 1) or one per sample (length N), one sample at a time.
    ///
    /// # Panics
    /// Also if `branch` holds neither 1 nor N branches.
    pub fn inverse_kinematics_on_batch(
        &self,
        x: &[f64],
        branch: &[Branch],
        q: &mut [f64],
        assembly: Assembly,
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        assert!(branch.len() == 1 || 3 * branch.len() == x.len(), "one branch, or one per sample");
        let at = |i: usize| branch[if branch.len() == 1 { 0 } else { i }];
        drive::<1, 3, 1, 1, _, _>(
            [x],
            [q],
            &[3],
            Some("x"),
            on_error,
            |_, _, _| false,
            |i| self.inverse_kinematics_on(&row(x, i), at(i), assembly).map(|q| [q[0], q[1], q[2]]),
        )
    }

    /// Batched [`Mechanism::branches`]: q (3N) → the signs of J_q22, J_q33 and det Jx (3N).
    pub fn branches_batch(&self, q: &[f64], signs: &mut [f64], on_error: OnError<'_>) -> Result<usize, BatchError> {
        self.batch(&Branches, [q], [signs], on_error)
    }

    /// Batched [`Mechanism::branches_at`]: (q, x) (3N each) → signs (3N), one sample at a time.
    pub fn branches_at_batch(
        &self,
        [q, x]: [&[f64]; 2],
        signs: &mut [f64],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        drive::<2, 3, 1, 1, _, _>(
            [q, x],
            [signs],
            &[3],
            Some("q"),
            on_error,
            |_, _, _| false,
            |i| self.branches_at(&row(q, i), &row(x, i)),
        )
    }

    /// Batched [`Mechanism::margins_at`]: (q, x) (3N each) → margins (4N), one sample at a
    /// time.
    pub fn margins_at_batch(
        &self,
        [q, x]: [&[f64]; 2],
        margins: &mut [f64],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        drive::<2, 4, 1, 1, _, _>(
            [q, x],
            [margins],
            &[4],
            Some("q"),
            on_error,
            |_, _, _| false,
            |i| self.margins_at(&row(q, i), &row(x, i)),
        )
    }

    /// Batched [`Mechanism::jacobians`]: q (3N) → Jx, Jq (9N each, row-major 3×3 blocks).
    pub fn jacobians_batch(
        &self,
        q: &[f64],
        jx: &mut [f64],
        jq: &mut [f64],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        self.batch(&Jacobians, [q], [jx, jq], on_error)
    }

    /// Batched [`Mechanism::margins`]: q (3N) → margins (4N: det Jx/a2², J_q22/(a1·a2),
    /// J_q33/(a1·a2), sin θ_H per sample).
    pub fn margins_batch(&self, q: &[f64], margins: &mut [f64], on_error: OnError<'_>) -> Result<usize, BatchError> {
        self.batch(&Margins, [q], [margins], on_error)
    }

    /// Batched [`Mechanism::inverse_dynamics`]: (q, q̇, q̈) → τ (3N).
    pub fn inverse_dynamics_batch(
        &self,
        model: Model,
        [q, qd, qdd]: [&[f64]; 3],
        tau: &mut [f64],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        self.batch(&InverseDynamics(model), [q, qd, qdd], [tau], on_error)
    }

    /// Batched [`Mechanism::regressor`]: (q, q̇, q̈) → Y (48N, row-major 3 × 16 blocks).
    pub fn regressor_batch(
        &self,
        model: Model,
        [q, qd, qdd]: [&[f64]; 3],
        y: &mut [f64],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        self.batch(&RegressorKernel(model), [q, qd, qdd], [y], on_error)
    }

    /// Batched [`Mechanism::task_jacobian`]: q (3N) → J (9N, row-major 3×3 blocks).
    pub fn task_jacobian_batch(&self, q: &[f64], j: &mut [f64], on_error: OnError<'_>) -> Result<usize, BatchError> {
        self.batch(&TaskJacobian, [q], [j], on_error)
    }

    /// Batched [`Mechanism::joint_rates`]: (q, ẋ) → q̇ (3N).
    pub fn joint_rates_batch(
        &self,
        [q, xd]: [&[f64]; 2],
        qd: &mut [f64],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        self.batch(&JointRates, [q, xd], [qd], on_error)
    }

    /// Batched [`Mechanism::joint_accelerations`]: (q, q̇, ẍ) → q̈ (3N).
    pub fn joint_accelerations_batch(
        &self,
        [q, qd, xdd]: [&[f64]; 3],
        qdd: &mut [f64],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        self.batch(&JointAccelerations, [q, qd, xdd], [qdd], on_error)
    }

    /// Batched [`Mechanism::dynamics_terms`]: (q, q̇) → M (9N), h (3N).
    pub fn dynamics_terms_batch(
        &self,
        model: Model,
        [q, qd]: [&[f64]; 2],
        [m, h]: [&mut [f64]; 2],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        self.batch(&DynamicsTerms(model), [q, qd], [m, h], on_error)
    }

    /// Batched [`Mechanism::mass_matrix`]: q (3N) → M (9N, row-major 3×3 blocks).
    pub fn mass_matrix_batch(
        &self,
        model: Model,
        q: &[f64],
        m: &mut [f64],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        self.batch(&MassMatrix(model), [q], [m], on_error)
    }

    /// Batched [`Mechanism::bias_forces`]: (q, q̇) → h (3N).
    pub fn bias_forces_batch(
        &self,
        model: Model,
        [q, qd]: [&[f64]; 2],
        h: &mut [f64],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        self.batch(&BiasForces(model), [q, qd], [h], on_error)
    }

    /// Batched [`Mechanism::gravity_forces`]: q (3N) → G (3N).
    pub fn gravity_forces_batch(
        &self,
        model: Model,
        q: &[f64],
        g: &mut [f64],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        self.batch(&GravityForces(model), [q], [g], on_error)
    }

    /// Batched [`Mechanism::forward_dynamics`]: (q, q̇, τ) → q̈ (3N).
    pub fn forward_dynamics_batch(
        &self,
        model: Model,
        [q, qd, tau]: [&[f64]; 3],
        qdd: &mut [f64],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        self.batch(&ForwardDynamics(model), [q, qd, tau], [qdd], on_error)
    }

    /// Batched [`Mechanism::inverse_dynamics_derivatives`]: (q, q̇, q̈) → ∂τ/∂q, ∂τ/∂q̇,
    /// ∂τ/∂q̈ (9N each, row-major 3×3 blocks).
    pub fn inverse_dynamics_derivatives_batch(
        &self,
        model: Model,
        [q, qd, qdd]: [&[f64]; 3],
        outs: [&mut [f64]; 3],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        self.batch(&InverseDynamicsDerivatives(model), [q, qd, qdd], outs, on_error)
    }

    /// Batched [`Mechanism::forward_dynamics_derivatives`]: (q, q̇, τ) → ∂q̈/∂q, ∂q̈/∂q̇,
    /// ∂q̈/∂τ (9N each, row-major 3×3 blocks).
    pub fn forward_dynamics_derivatives_batch(
        &self,
        model: Model,
        [q, qd, tau]: [&[f64]; 3],
        outs: [&mut [f64]; 3],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        self.batch(&ForwardDynamicsDerivatives(model), [q, qd, tau], outs, on_error)
    }

    /// Batched [`Mechanism::kinematics_derivatives`]: (q, q̇, q̈) → ∂x/∂q, ∂ẋ/∂q, ∂ẋ/∂q̇,
    /// ∂ẍ/∂q, ∂ẍ/∂q̇, ∂ẍ/∂q̈ (9N each, row-major 3×3 blocks).
    pub fn kinematics_derivatives_batch(
        &self,
        [q, qd, qdd]: [&[f64]; 3],
        outs: [&mut [f64]; 6],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        self.batch(&KinematicsDerivativesKernel, [q, qd, qdd], outs, on_error)
    }
}
