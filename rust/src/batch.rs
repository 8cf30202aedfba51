//! Batched calls over N samples stored row-major in flat slices (N×3 → 3N values), as numpy
//! lays out (N, 3) arrays. With the `parallel` feature, large batches are split over all
//! cores (unless the mechanism keeps them on the calling thread:
//! [`Mechanism::with_parallel`]). Samples are computed four or eight at a time through the
//! lane-generic kernels of [`crate::Mechanism`], compiled for the SIMD level chosen at run time
//! ([`crate::simd`]);
//! a group with a sample the lanes cannot vouch for goes through the scalar path sample by
//! sample, which computes it or names its error, so the batched results equal the scalar
//! calls' exactly, at every level.
//!
//! What happens at a failing sample is the caller's choice ([`OnError`]): stop with the
//! index of the first bad sample, or mask it (NaN outputs and an [`ErrorCode`] per sample)
//! and go on.
//!
//! # Panics
//! Every batched call panics if its slices do not all hold N samples (3N values, 9N for
//! 3×3 matrices, N codes): a caller bug, not a data error.

use core::marker::PhantomData;

use nalgebra::Vector3;

use crate::error::{BatchError, Error, ErrorCode, Input};
use crate::kinematics::{self, Assembly, Branch, Configuration, Fk};
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
use crate::lanes::{F4Avx, F8Avx512, Pair};
use crate::lanes::{Lanes, F4};
use crate::mechanism::{Kernel, Mechanism};
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
use crate::simd::{Avx2, Avx512};
use crate::simd::{Baseline, Isa, Job, SimdLevel};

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
    drive::<NI, W, 1, 1, Baseline, _, _>(inputs, [out], &[W], None, OnError::Raise, true, NoGroups, |i| {
        f(inputs.map(|a| row(a, i)))
    })
    .map(|_| ())
}

/// The batch driver: rows `i` of the inputs go in groups of `L` through `group(i, outs, r)`,
/// which writes them into rows r.. of the chunk's outputs `outs` or declines with `false`
/// (writing nothing), and otherwise one by one through `one(i)`, each chunk compiled for the
/// instruction set `I`. Each row of `W` values is the concatenation of the `K` outputs, of
/// `widths` values each. A [`BatchError`] names the failing sample's first input as `name`.
/// With `parallel` (and the `parallel` feature), a batch of [`PARALLEL_THRESHOLD`] samples
/// or more is split over rayon's threads.
#[allow(clippy::too_many_arguments)]
fn drive<const NI: usize, const W: usize, const K: usize, const L: usize, I: Isa, G, R>(
    inputs: [&[f64]; NI],
    outs: [&mut [f64]; K],
    widths: &[usize],
    name: Option<&'static str>,
    on_error: OnError<'_>,
    parallel: bool,
    group: G,
    one: R,
) -> Result<usize, BatchError>
where
    G: Group<K>,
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
    // one chunk of consecutive rows, from row `start` on, compiled for the instruction set I
    let run = |start: usize, outs: [&mut [f64]; K], codes: Option<&mut [u8]>| -> Result<usize, BatchError> {
        I::run(Chunk::<NI, W, K, L, G, R> { start, outs, codes, inputs, widths, name, group: &group, one: &one })
    };
    #[cfg(not(feature = "parallel"))]
    let _ = parallel;
    #[cfg(feature = "parallel")]
    if parallel && n >= PARALLEL_THRESHOLD && rayon::current_num_threads() > 1 {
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

/// One chunk of the driver's rows, from row `start` on, into `outs` (and `codes`): a struct
/// whose [`Job::run`] is inlined into the target-feature function of [`Isa::run`] (a closure
/// was not always, and then the lanes' operations were not compiled for the instruction set).
struct Chunk<'a, 'b, const NI: usize, const W: usize, const K: usize, const L: usize, G, R> {
    start: usize,
    outs: [&'a mut [f64]; K],
    codes: Option<&'a mut [u8]>,
    inputs: [&'b [f64]; NI],
    widths: &'b [usize],
    name: Option<&'static str>,
    group: &'b G,
    one: &'b R,
}

impl<const NI: usize, const W: usize, const K: usize, const L: usize, G, R> Job for Chunk<'_, '_, NI, W, K, L, G, R>
where
    G: Group<K>,
    R: Fn(usize) -> Result<[f64; W], Error>,
{
    type Output = Result<usize, BatchError>;
    #[inline(always)]
    fn run(self) -> Result<usize, BatchError> {
        let Chunk { start, mut outs, mut codes, inputs, widths, name, group, one } = self;
        // row r of the chunk's outputs from the flat row `v`
        let put = |outs: &mut [&mut [f64]; K], r: usize, v: &[f64; W]| {
            let mut at = 0;
            for (o, &w) in outs.iter_mut().zip(widths) {
                o[w * r..w * (r + 1)].copy_from_slice(&v[at..at + w]);
                at += w;
            }
        };
        let rows = outs[0].len() / widths[0];
        let (mut r, mut failed) = (0, 0);
        while r < rows {
            let done = if L > 1 { group.group(start + r, &mut outs, r, rows - r) } else { 0 };
            if done > 0 {
                if let Some(c) = codes.as_deref_mut() {
                    c[r..r + done].fill(ErrorCode::Ok as u8);
                }
                r += done;
                continue;
            }
            let end = if r + L <= rows { r + L } else { r + 1 };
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
    }
}

/// How the driver computes rows from row `i` on at once into rows r.. of the chunk's `K`
/// outputs, at most `left` of them: the number written, or 0 where it declines (writing
/// nothing). A trait rather than a closure, so that the group evaluation is inlined into the
/// driver's chunk loop (a closure was not always), where the instruction set of the chunk
/// applies.
trait Group<const K: usize>: Sync {
    /// Rows i.. into rows r.. (at most `left`): how many, or 0.
    fn group(&self, i: usize, outs: &mut [&mut [f64]; K], r: usize, left: usize) -> usize;
}

/// No groups: every row through the scalar path.
struct NoGroups;
impl<const K: usize> Group<K> for NoGroups {
    #[inline(always)]
    fn group(&self, _: usize, _: &mut [&mut [f64]; K], _: usize, _: usize) -> usize {
        0
    }
}

/// The groups of `R` in lanes `S` of `L` samples, at the instruction set `I`.
struct InLanes<'a, R, S, I, const L: usize, const W: usize>(&'a R, PhantomData<fn() -> (S, I)>);
impl<R: Batched<W>, S: Lanes<L>, I: Isa, const L: usize, const W: usize, const K: usize> Group<K>
    for InLanes<'_, R, S, I, L, W>
{
    #[inline(always)]
    fn group(&self, i: usize, outs: &mut [&mut [f64]; K], r: usize, left: usize) -> usize {
        if left >= L && self.0.group::<S, I, L, K>(i, outs, r) {
            L
        } else {
            0
        }
    }
}

/// A batched call as the driver sees it: the `L` samples from sample `i` on at once in lanes
/// `S`, written into rows r..r + L of the chunk's `K` outputs, or `false` (nothing written)
/// where the lanes cannot vouch for them; one sample through the scalar path.
trait Batched<const W: usize>: Sync {
    /// Samples i..i + L in lanes into rows r.., or `false`.
    fn group<S: Lanes<L>, I: Isa, const L: usize, const K: usize>(
        &self,
        i: usize,
        outs: &mut [&mut [f64]; K],
        r: usize,
    ) -> bool;
    /// Sample i through the scalar path, or its error.
    fn one(&self, i: usize) -> Result<[f64; W], Error>;
    /// [`Kernel::PAIRED`]
    const PAIRED: bool;
}

/// A [`Kernel`] over the `NI` inputs.
struct KernelRows<'a, Kn, const NI: usize> {
    mechanism: &'a Mechanism,
    kernel: &'a Kn,
    inputs: [&'a [f64]; NI],
}

impl<Kn: Kernel<NI, W>, const NI: usize, const W: usize> Batched<W> for KernelRows<'_, Kn, NI> {
    const PAIRED: bool = Kn::PAIRED;
    #[inline(always)]
    fn group<S: Lanes<L>, I: Isa, const L: usize, const K: usize>(
        &self,
        i: usize,
        outs: &mut [&mut [f64]; K],
        r: usize,
    ) -> bool {
        self.mechanism.lanes::<S, I, Kn, NI, W, K, L>(self.kernel, self.inputs.map(|a| &a[3 * i..3 * (i + L)]), outs, r)
    }
    // one scalar copy shared by every level's driver (not inlined into each: compile time)
    #[inline(never)]
    fn one(&self, i: usize) -> Result<[f64; W], Error> {
        self.mechanism.run(self.kernel, self.inputs.map(|a| row(a, i)))
    }
}

/// Inverse kinematics of x on the branches `branch` (one, or one per sample).
struct InverseKinematicsRows<'a> {
    mechanism: &'a Mechanism,
    x: &'a [f64],
    branch: &'a [Branch],
    assembly: Assembly,
}

impl InverseKinematicsRows<'_> {
    #[inline(always)]
    fn branch(&self, i: usize) -> Branch {
        self.branch[if self.branch.len() == 1 { 0 } else { i }]
    }
}

impl Batched<3> for InverseKinematicsRows<'_> {
    const PAIRED: bool = true;
    #[inline(always)]
    fn group<S: Lanes<L>, I: Isa, const L: usize, const K: usize>(
        &self,
        i: usize,
        outs: &mut [&mut [f64]; K],
        r: usize,
    ) -> bool {
        let mut branch = [Branch::default(); L];
        for (j, b) in branch.iter_mut().enumerate() {
            *b = self.branch(i + j);
        }
        match self.mechanism.inverse_kinematics_lanes::<S, L>(&self.x[3 * i..3 * (i + L)], &branch, self.assembly) {
            Some(q) => {
                outs[0][3 * r..3 * (r + L)].copy_from_slice(q.as_flattened());
                true
            }
            None => false,
        }
    }
    #[inline(never)]
    fn one(&self, i: usize) -> Result<[f64; 3], Error> {
        let q = self.mechanism.inverse_kinematics_on(&row(self.x, i), self.branch(i), self.assembly)?;
        Ok([q[0], q[1], q[2]])
    }
}

impl Mechanism {
    /// Runs `rows` over a batch into the `K` outputs of `widths` values a row, at the SIMD
    /// level of [`Mechanism::simd_level`]: [`F4`] or [`F8`] lanes compiled for its
    /// instruction set, the scalar path for any group the lanes cannot vouch for (and for
    /// every sample at [`SimdLevel::Scalar`]).
    fn dispatch<R: Batched<W>, const NI: usize, const W: usize, const K: usize>(
        &self,
        rows: &R,
        inputs: [&[f64]; NI],
        outs: [&mut [f64]; K],
        widths: &[usize],
        name: &'static str,
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        let one = |i| rows.one(i);
        // the driver at `L` rows a step and the instruction set `I`: `at!(@drive L, I, groups)`
        // with the groups given; `at!(S, L, I)` in lanes `S`, `L` samples a step
        macro_rules! at {
            (@drive $l:literal, $isa:ty, $groups:expr) => {
                drive::<NI, W, K, $l, $isa, _, _>(inputs, outs, widths, Some(name), on_error, self.parallel(), $groups, one)
            };
            ($s:ty, $l:literal, $isa:ty) => {
                at!(@drive $l, $isa, InLanes::<R, $s, $isa, $l, W>(rows, PhantomData))
            };
        }
        // `R::PAIRED` is a constant: only the arm taken is compiled for a kernel. A paired
        // kernel's last rows (fewer than a pair) and a pair with a sample the lanes cannot
        // vouch for go through the scalar path, not through one register's lanes: a third
        // and fourth copy of every paired kernel cost more build time than those few samples
        // cost time (docs/performance.md, "Build")
        match self.simd_level() {
            SimdLevel::Scalar => at!(@drive 1, Baseline, NoGroups),
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            SimdLevel::Avx2 if R::PAIRED => at!(Pair<F4Avx>, 8, Avx2),
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            SimdLevel::Avx2 => at!(F4Avx, 4, Avx2),
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            SimdLevel::Avx512 if R::PAIRED => at!(Pair<F8Avx512>, 16, Avx512),
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            SimdLevel::Avx512 => at!(F8Avx512, 8, Avx512),
            // Sse2, and elsewhere than on x86 the levels that never are available
            _ => at!(F4, 4, Baseline),
        }
    }

    /// Runs `kernel` over a batch into the `K` outputs of its widths (see
    /// [`Mechanism::dispatch`]): the body of every `*_batch` method of the call table.
    pub(crate) fn batch<Kn, const NI: usize, const W: usize, const K: usize>(
        &self,
        kernel: &Kn,
        inputs: [&[f64]; NI],
        outs: [&mut [f64]; K],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError>
    where
        Kn: Kernel<NI, W>,
    {
        let rows = KernelRows { mechanism: self, kernel, inputs };
        self.dispatch(&rows, inputs, outs, Kn::WIDTHS, Kn::INPUTS[0], on_error)
    }

    /// Inverse kinematics of the `L` positions of `block` (3L values) on `branch` at once, or
    /// `None` if any of them needs the scalar path: a non-finite x, a limb that does not
    /// reach, or (with [`Assembly::Working`]) a forward kinematics that fails or lands
    /// elsewhere (the other assembly mode). The same arithmetic as the scalar
    /// [`crate::kinematics::inverse_kinematics_on`].
    #[inline(always)]
    fn inverse_kinematics_lanes<S: Lanes<L>, const L: usize>(
        &self,
        block: &[f64],
        branch: &[Branch; L],
        assembly: Assembly,
    ) -> Option<[[f64; 3]; L]> {
        let p = self.params();
        let (mut x, mut ok) = ([Vector3::zeros(); L], true);
        for (j, xj) in x.iter_mut().enumerate() {
            *xj = row(block, j);
            ok &= xj[0].is_finite() & xj[1].is_finite() & xj[2].is_finite();
        }
        if !ok {
            return None;
        }
        let ([q2, q3], [left, right]) = kinematics::limb_angles(p, &x, branch);
        let mut rows = [[0.0; 3]; L];
        for j in 0..L {
            ok &= kinematics::reaches(left[j]) & kinematics::reaches(right[j]);
            rows[j] = [x[j][0], q2[j], q3[j]];
        }
        if !ok {
            return None;
        }
        if assembly == Assembly::Working {
            let flat = rows.as_flattened();
            let q = Vector3::from(S::load3(flat));
            let (c, fk) = Configuration::<S>::compute(p, &q);
            let (r2, h2, d2) = (fk.r2.to_array(), fk.h2.to_array(), fk.d2.to_array());
            let fx = [c.x[0].to_array(), c.x[1].to_array(), c.x[2].to_array()];
            for j in 0..L {
                let distance = (Vector3::new(fx[0][j], fx[1][j], fx[2][j]) - x[j]).norm();
                // the negation of the scalar call's refusal, `distance > tol`
                #[allow(clippy::neg_cmp_op_on_partial_ord)]
                let near = !(distance > kinematics::OTHER_MODE_TOL * (1.0 + x[j].norm()));
                ok &= Fk { r2: r2[j], h2: h2[j], d2: d2[j] }.check(p).is_ok() && near;
            }
        }
        ok.then_some(rows)
    }

    /// `kernel` on the `L` samples of `block` (3L values per input) at once, written into rows
    /// `r..r + L` of `outs`; `false` (and nothing written) if any of them needs the scalar
    /// path: a non-finite input or result, or a configuration that fails the checks of
    /// [`Kernel::CHECK`].
    #[inline(always)]
    fn lanes<S, I, Kn, const NI: usize, const W: usize, const K: usize, const L: usize>(
        &self,
        kernel: &Kn,
        block: [&[f64]; NI],
        outs: &mut [&mut [f64]; K],
        r: usize,
    ) -> bool
    where
        S: Lanes<L>,
        I: Isa,
        Kn: Kernel<NI, W>,
    {
        let (mut loaded, mut args) = ([[S::zero(); 3]; NI], [Vector3::zeros(); NI]);
        for ((l, a), b) in loaded.iter_mut().zip(&mut args).zip(block) {
            *l = S::load3(b);
            *a = Vector3::from(*l);
        }
        // the inputs' finiteness on the loaded lanes, which hold every value of the block
        if !S::all_finite(loaded.as_flattened().iter().copied()) {
            return false;
        }
        let (c, fk) = Configuration::<S>::compute(self.params(), &args[0]);
        if !c.lanes_pass(self.params(), &fk, Kn::CHECK, self.singular_tol()) {
            return false;
        }
        let out = kernel.eval_at::<S, I>(self.coefficients(), &c, &args);
        if !S::all_finite(out) {
            return false;
        }
        let mut at = 0;
        for (o, &w) in outs.iter_mut().zip(Kn::WIDTHS) {
            S::store(&out[at..at + w], &mut o[w * r..w * (r + L)]);
            at += w;
        }
        true
    }

    /// Batched [`Mechanism::inverse_kinematics_in`]: x (3N) → q (3N).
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
    /// for every sample (length 1) or one per sample (length N).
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
        let rows = InverseKinematicsRows { mechanism: self, x, branch, assembly };
        self.dispatch(&rows, [x], [q], &[3], "x", on_error)
    }

    /// Batched [`Mechanism::branches_at`]: (q, x) (3N each) → signs (3N), one sample at a time.
    pub fn branches_at_batch(
        &self,
        [q, x]: [&[f64]; 2],
        signs: &mut [f64],
        on_error: OnError<'_>,
    ) -> Result<usize, BatchError> {
        drive::<2, 3, 1, 1, Baseline, _, _>(
            [q, x],
            [signs],
            &[3],
            Some("q"),
            on_error,
            self.parallel(),
            NoGroups,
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
        drive::<2, 4, 1, 1, Baseline, _, _>(
            [q, x],
            [margins],
            &[4],
            Some("q"),
            on_error,
            self.parallel(),
            NoGroups,
            |i| self.margins_at(&row(q, i), &row(x, i)),
        )
    }
}
