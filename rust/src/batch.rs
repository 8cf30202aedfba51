//! Batched calls over N samples stored row-major in flat slices (N×3 → 3N values), as numpy
//! lays out (N, 3) arrays. With the `parallel` feature, large batches are split over all
//! cores. A failing sample stops the call with the index of the first bad sample.
//!
//! # Panics
//! Every batched call panics if its slices do not all hold N samples (3N values, 9N for
//! 3×3 matrices): a caller bug, not a data error.

use nalgebra::{Matrix3, Vector3};

use crate::dynamics::{without_friction, Model};
use crate::error::{BatchError, Error};
use crate::kinematics::{check_configuration, check_fk, fk_raw, Configuration};
use crate::lanes::F4;
use crate::mechanism::Mechanism;

/// Below this many samples a batch runs on the calling thread only.
pub const PARALLEL_THRESHOLD: usize = 4096;

/// Applies `f` to every row of the `NI` inputs (3 values a row) and writes its `K` outputs
/// of `W` values a row into `outs`. Panics if the slice lengths disagree (a caller bug).
pub fn map_rows<const NI: usize, const K: usize, const W: usize, F>(
    inputs: [&[f64]; NI],
    outs: [&mut [f64]; K],
    f: F,
) -> Result<(), BatchError>
where
    F: Fn([Vector3<f64>; NI]) -> Result<[[f64; W]; K], Error> + Sync,
{
    map_groups::<NI, K, W, 1, _, _>(inputs, outs, |_| None, f)
}

/// [`map_rows`] that first tries `fast` on groups of `L` consecutive rows (its inputs: the
/// 3L values of each input); where `fast` declines (`None`: a sample it cannot vouch for),
/// the group's rows go through `f` one by one, which computes them or names the error.
fn map_groups<const NI: usize, const K: usize, const W: usize, const L: usize, G, F>(
    inputs: [&[f64]; NI],
    outs: [&mut [f64]; K],
    fast: G,
    f: F,
) -> Result<(), BatchError>
where
    G: Fn([&[f64]; NI]) -> Option<[[[f64; W]; L]; K]> + Sync,
    F: Fn([Vector3<f64>; NI]) -> Result<[[f64; W]; K], Error> + Sync,
{
    let n = outs.first().map_or(inputs.first().map_or(0, |i| i.len() / 3), |o| o.len() / W);
    assert!(inputs.iter().all(|i| i.len() == 3 * n) && outs.iter().all(|o| o.len() == W * n));
    let run = |start: usize, outs: [&mut [f64]; K]| -> Result<(), BatchError> {
        let rows = outs.first().map_or(0, |o| o.len() / W);
        let mut outs = outs;
        let mut r = 0;
        while r < rows {
            let i = start + r;
            if L > 1 && r + L <= rows {
                if let Some(res) = fast(inputs.map(|a| &a[3 * i..3 * (i + L)])) {
                    for (o, v) in outs.iter_mut().zip(res.iter()) {
                        o[W * r..W * (r + L)].copy_from_slice(v.as_flattened());
                    }
                    r += L;
                    continue;
                }
            }
            let end = if L > 1 && r + L <= rows { r + L } else { r + 1 };
            for r in r..end {
                let i = start + r;
                let args = inputs.map(|a| Vector3::new(a[3 * i], a[3 * i + 1], a[3 * i + 2]));
                let res = f(args).map_err(|error| BatchError { index: i, error })?;
                for (o, v) in outs.iter_mut().zip(res.iter()) {
                    o[W * r..W * (r + 1)].copy_from_slice(v);
                }
            }
            r = end;
        }
        Ok(())
    };
    #[cfg(feature = "parallel")]
    if n >= PARALLEL_THRESHOLD && rayon::current_num_threads() > 1 {
        use rayon::prelude::*;
        // whole groups in every chunk but the last
        let chunk = n.div_ceil(8 * rayon::current_num_threads()).max(1024).next_multiple_of(L);
        let mut iters = outs.map(|o| o.chunks_mut(W * chunk));
        let tasks: Vec<(usize, [&mut [f64]; K])> = (0..n.div_ceil(chunk))
            .map(|c| (c * chunk, iters.each_mut().map(|it| it.next().expect("chunk count"))))
            .collect();
        return tasks
            .into_par_iter()
            .map(|(start, o)| run(start, o))
            .reduce(|| Ok(()), |a, b| match (a, b) {
                (Err(x), Err(y)) => Err(if x.index <= y.index { x } else { y }),
                (Err(x), _) | (_, Err(x)) => Err(x),
                _ => Ok(()),
            });
    }
    run(0, outs)
}

fn v3(v: Vector3<f64>) -> [f64; 3] {
    [v[0], v[1], v[2]]
}

/// Row-major flattening of a 3×3 matrix (numpy's (3, 3) layout).
fn m9(m: Matrix3<f64>) -> [f64; 9] {
    [m[(0, 0)], m[(0, 1)], m[(0, 2)], m[(1, 0)], m[(1, 1)], m[(1, 2)], m[(2, 0)], m[(2, 1)], m[(2, 2)]]
}

impl Mechanism {
    /// Batched [`Mechanism::forward_kinematics`]: q (3N) → x (3N).
    pub fn forward_kinematics_batch(&self, q: &[f64], x: &mut [f64]) -> Result<(), BatchError> {
        map_rows([q], [x], |[q]| Ok([v3(self.forward_kinematics(&q)?)]))
    }

    /// Batched [`Mechanism::forward_kinematics_motion`]: (q, q̇, q̈) → (x, ẋ, ẍ).
    pub fn forward_kinematics_motion_batch(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        [x, xd, xdd]: [&mut [f64]; 3],
    ) -> Result<(), BatchError> {
        map_rows([q, qd, qdd], [x, xd, xdd], |[q, qd, qdd]| {
            let (x, xd, xdd) = self.forward_kinematics_motion(&q, &qd, &qdd)?;
            Ok([v3(x), v3(xd), v3(xdd)])
        })
    }

    /// Batched [`Mechanism::inverse_kinematics`]: x (3N) → q (3N).
    pub fn inverse_kinematics_batch(&self, x: &[f64], q: &mut [f64]) -> Result<(), BatchError> {
        map_rows([x], [q], |[x]| Ok([v3(self.inverse_kinematics(&x)?)]))
    }

    /// Batched [`Mechanism::jacobians`]: q (3N) → Jx, Jq (9N each, row-major 3×3 blocks).
    pub fn jacobians_batch(&self, q: &[f64], jx: &mut [f64], jq: &mut [f64]) -> Result<(), BatchError> {
        map_rows([q], [jx, jq], |[q]| {
            let (a, b) = self.jacobians(&q)?;
            Ok([m9(a), m9(b)])
        })
    }

    /// Batched [`Mechanism::inverse_dynamics`]: (q, q̇, q̈) → τ (3N). Four samples are
    /// computed at a time through the same code (see [`crate::lanes`]); the results equal the
    /// scalar call's.
    pub fn inverse_dynamics_batch(
        &self,
        model: Model,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    ) -> Result<(), BatchError> {
        let fast = |[q, qd, qdd]: [&[f64]; 3]| self.inverse_dynamics_4(model, q, qd, qdd).map(|t| [t]);
        map_groups::<3, 1, 3, 4, _, _>([q, qd, qdd], [tau], fast, |[q, qd, qdd]| {
            Ok([v3(self.inverse_dynamics(model, &q, &qd, &qdd)?)])
        })
    }

    /// Inverse dynamics of four samples (12 values each of q, q̇, q̈, row-major), or `None`
    /// if any of them needs the scalar path: friction on, a non-finite input or result, or
    /// a sample outside the workspace or too near a singularity.
    #[inline(always)]
    fn inverse_dynamics_4(&self, model: Model, q: &[f64], qd: &[f64], qdd: &[f64]) -> Option<[[f64; 3]; 4]> {
        let p = self.params();
        if p.has_friction() || !q.iter().chain(qd).chain(qdd).all(|v| v.is_finite()) {
            return None;
        }
        let lanes = |a: &[f64]| Vector3::from_fn(|k, _| F4([a[k], a[3 + k], a[6 + k], a[9 + k]]));
        let (q4, qd4, qdd4) = (lanes(q), lanes(qd), lanes(qdd));
        let sc = |k: usize| {
            let t = [0, 1, 2, 3].map(|j| q[3 * j + k].sin_cos());
            (F4(t.map(|v| v.0)), F4(t.map(|v| v.1)))
        };
        let (sc2, sc3) = (sc(1), sc(2));
        let (x, r2, h2, d2) = fk_raw(p, q4[0], sc2.0, sc2.1, sc3.0, sc3.1);
        let c = Configuration::from_trig(p, &q4, &x, sc2, sc3);
        // the checks of Configuration::new, lane by lane
        let tol = self.singular_tol();
        let ok = (0..4).all(|j| {
            check_fk(p, r2.0[j], h2.0[j], d2.0[j]).is_ok()
                && check_configuration(p, tol, x[1].0[j], c.det_jx.0[j], c.s.0[j]).is_ok()
        });
        if !ok {
            return None;
        }
        let tau = without_friction(p, model, &c, &qd4, &qdd4, p.g());
        let out = [0, 1, 2, 3].map(|j| [tau[0].0[j], tau[1].0[j], tau[2].0[j]]);
        out.as_flattened().iter().all(|v| v.is_finite()).then_some(out)
    }

    /// Batched [`Mechanism::mass_matrix`]: q (3N) → M (9N, row-major 3×3 blocks).
    pub fn mass_matrix_batch(&self, model: Model, q: &[f64], m: &mut [f64]) -> Result<(), BatchError> {
        map_rows([q], [m], |[q]| Ok([m9(self.mass_matrix(model, &q)?)]))
    }

    /// Batched [`Mechanism::bias_forces`]: (q, q̇) → h (3N).
    pub fn bias_forces_batch(&self, model: Model, q: &[f64], qd: &[f64], h: &mut [f64]) -> Result<(), BatchError> {
        map_rows([q, qd], [h], |[q, qd]| Ok([v3(self.bias_forces(model, &q, &qd)?)]))
    }

    /// Batched [`Mechanism::forward_dynamics`]: (q, q̇, τ) → q̈ (3N).
    pub fn forward_dynamics_batch(
        &self,
        model: Model,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), BatchError> {
        map_rows([q, qd, tau], [qdd], |[q, qd, tau]| Ok([v3(self.forward_dynamics(model, &q, &qd, &tau)?)]))
    }
}
