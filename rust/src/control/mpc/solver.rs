//! One iteration of box-constrained iLQR on [`super::Mpc`]'s work arrays: the backward pass
//! with its 3-unknown box QPs, the stopping measure, the forward pass with its line search,
//! and the loop of iterations.

use nalgebra::{Matrix3, Matrix3x4, Vector3, Vector6};

use super::super::rk4::integrate;
use super::problem::{Reference, Solution};
use super::Mpc;
use crate::batch::OnError;
use crate::error::{BatchError, ErrorCode};
#[cfg(doc)]
use crate::mechanism::Mechanism;

type Matrix3x6 = nalgebra::SMatrix<f64, 3, 6>;

/// The step lengths the line search tries, in order.
const STEP_LENGTHS: [f64; 10] = [1.0, 0.5, 0.25, 0.125, 0.0625, 0.03125, 0.015625, 0.0078125, 0.00390625, 1.0 / 512.0];
/// The fraction of the predicted decrease of J a trial must achieve (Armijo).
const ARMIJO: f64 = 1e-4;
/// The rounding of J relative to J (its residuals are differences of states of order 1, each
/// rounded to 1e-16): a predicted decrease below it cannot be seen in J, and a full step is
/// then accepted unless J grows by more.
const ROUNDING: f64 = 1e-12;
/// Iterations of the projected-Newton box QP at most (3 unknowns: two or three suffice).
const BOX_QP_ITERATIONS: usize = 16;

/// H with the rows and columns of the components not `free` replaced by those of the
/// identity: the Newton system of the free components alone.
fn masked(h: &Matrix3<f64>, free: [bool; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| match (free[i] && free[j], i == j) {
        (true, _) => h[(i, j)],
        (false, true) => 1.0,
        (false, false) => 0.0,
    })
}

/// The components of δ in [lo, hi] not held at a bound by the gradient `g` of the QP there
/// (at lo with g > 0 or at hi with g < 0).
fn free_components(d: &Vector3<f64>, g: &Vector3<f64>, lo: &Vector3<f64>, hi: &Vector3<f64>) -> [bool; 3] {
    core::array::from_fn(|i| !((d[i] <= lo[i] && g[i] > 0.0) || (d[i] >= hi[i] && g[i] < 0.0)))
}

/// argmin ½ δᵀHδ + gᵀδ over lo ≤ δ ≤ hi (lo ≤ 0 ≤ hi, H symmetric positive definite), by
/// projected Newton (Bertsekas 1982; Tassa et al. 2014, Algorithm 2) from δ = 0: a Newton step
/// on the free components, projected on the box, with an Armijo search along the projection
/// arc. Returns δ and the free components at δ.
fn box_qp(h: &Matrix3<f64>, g: &Vector3<f64>, lo: &Vector3<f64>, hi: &Vector3<f64>) -> (Vector3<f64>, [bool; 3]) {
    let project = |d: Vector3<f64>| Vector3::from_fn(|i, _| d[i].clamp(lo[i], hi[i]));
    let value = |d: &Vector3<f64>| 0.5 * d.dot(&(h * d)) + g.dot(d);
    let scale = hi.sup(&-lo).amax();
    let mut d = Vector3::zeros();
    for _ in 0..BOX_QP_ITERATIONS {
        let grad = g + h * d;
        let free = free_components(&d, &grad, lo, hi);
        let masked_grad = Vector3::from_fn(|i, _| if free[i] { grad[i] } else { 0.0 });
        let Some(step) = masked(h, free).cholesky().map(|c| -c.solve(&masked_grad)) else { break };
        if step.amax() <= 1e-15 * scale {
            break;
        }
        let f0 = value(&d);
        let mut length = 1.0;
        let moved = loop {
            let trial = project(d + step * length);
            if value(&trial) <= f0 + 0.1 * grad.dot(&(trial - d)) {
                d = trial;
                break true;
            }
            length *= 0.5;
            if length < 1e-12 {
                break false;
            }
        };
        if !moved {
            break;
        }
    }
    (d, free_components(&d, &(g + h * d), lo, hi))
}

impl Mpc {
    /// The backward pass along `cur` (linearised in `lin`): the control steps
    /// and gains of box-constrained iLQR. Returns the predicted change of J along the step,
    /// ΔJ(α) = α·d1 + α²/2·d2, as (d1, d2).
    pub(super) fn backward(&mut self, reference: &Reference<'_>) -> (f64, f64) {
        let (s, r, lin) = (&self.settings, &self.cur, &self.lin);
        let n = s.horizon;
        let lxx = s.state_hessian();
        let luu = Matrix3::from_diagonal(&(s.tau_weight * 2.0));
        let mut vx = s.state_gradient(&r.q[n], &r.qd[n], &reference.q(n), &reference.qd(n));
        let mut vxx = lxx;
        let (mut d1, mut d2) = (0.0, 0.0);
        for k in (0..n).rev() {
            let (a, b) = (&lin.a[k], &lin.b[k]);
            let tau = r.tau[k];
            let qx = s.state_gradient(&r.q[k], &r.qd[k], &reference.q(k), &reference.qd(k)) + a.tr_mul(&vx);
            let qu = s.tau_weight.component_mul(&(tau - reference.tau(k))) * 2.0 + b.tr_mul(&vx);
            let (va, vb) = (vxx * a, vxx * b);
            let qxx = lxx + a.tr_mul(&va);
            let quu = luu + b.tr_mul(&vb);
            let qux = b.tr_mul(&va);
            let (lo, hi) = (-s.tau_max - tau, s.tau_max - tau);
            let (du, free) = box_qp(&quu, &qu, &lo, &hi);
            let masked_qux = Matrix3x6::from_fn(|i, j| if free[i] { qux[(i, j)] } else { 0.0 });
            let gain = masked(&quu, free).cholesky().map_or_else(Matrix3x6::zeros, |c| -c.solve(&masked_qux));
            self.step[k] = du;
            self.gain[k] = gain;
            // V_x = Q_x + Kᵀ(Q_uu δ + Q_u) + Q_uxᵀ δ and V_xx = Q_xx + Kᵀ(Q_uu K + Q_ux) + Q_uxᵀ K,
            // where Kᵀ(Q_uu δ + Q_u) and Kᵀ(Q_uu K + Q_ux) vanish: K is zero on the clamped rows,
            // and on the free rows Q_uu δ + Q_u (the box QP's optimality) and Q_uu K + Q_ux are
            // zero
            let v = qxx + qux.tr_mul(&gain);
            vx = qx + qux.tr_mul(&du);
            vxx = (v + v.transpose()) * 0.5;
            d1 += du.dot(&qu);
            d2 += du.dot(&(quu * du));
        }
        (d1, d2)
    }

    /// The stopping measure at `cur` with `grad` its gradient ([`Solution::optimality`]).
    pub(super) fn optimality(&self) -> f64 {
        let (t, m) = (&self.cur.tau, &self.settings.tau_max);
        let mut worst = 0.0f64;
        for (tau, g) in t.iter().zip(&self.grad) {
            for i in 0..3 {
                let outward = (tau[i] <= -m[i] && g[i] > 0.0) || (tau[i] >= m[i] && g[i] < 0.0);
                if !outward {
                    worst = worst.max(g[i].abs() * m[i]);
                }
            }
        }
        if worst == 0.0 {
            0.0
        } else {
            worst / self.cur.cost
        }
    }

    /// The forward passes τ_k = clip(τ̄_k + α_l δτ_k + K_k (x_k − x̄_k)) along `cur` from
    /// (q, q̇) for the four step lengths α_l side by side, lane l of the forward dynamics'
    /// batched call ([`Mechanism::forward_dynamics_batch`], which gives the bits of the
    /// scalar call in every lane) into `lanes[l]`, each with its J. Whether each stayed in
    /// the workspace and clear of the singularities (a lane that did not is carried on with a
    /// live lane's inputs, so that the others stay in the SIMD kernel).
    fn forward(
        &mut self,
        q0: &Vector3<f64>,
        qd0: &Vector3<f64>,
        reference: &Reference<'_>,
        alpha: [f64; 4],
    ) -> [bool; 4] {
        let (s, nominal, step, gain, lanes) = (&self.settings, &self.cur, &self.step, &self.gain, &mut self.lanes);
        let (m, n) = (&s.mechanism, s.horizon);
        let (mut q, mut qd) = (Matrix3x4::from_columns(&[*q0; 4]), Matrix3x4::from_columns(&[*qd0; 4]));
        let (mut live, mut cost, mut codes) = ([true; 4], [0.0; 4], [0u8; 4]);
        for k in 0..n {
            let mut tau = Matrix3x4::zeros();
            for (l, r) in lanes.iter_mut().enumerate() {
                let (ql, qdl) = (q.column(l).into_owned(), qd.column(l).into_owned());
                let dx = Vector6::new(ql[0], ql[1], ql[2], qdl[0], qdl[1], qdl[2]) - nominal.x(k);
                let t = s.clip(&(nominal.tau[k] + step[k] * alpha[l] + gain[k] * dx));
                cost[l] += s.stage_cost(reference, k, &ql, &qdl, &t);
                (r.q[k], r.qd[k], r.tau[k]) = (ql, qdl, t);
                tau.set_column(l, &t);
            }
            let stages = integrate(&q, &qd, s.dt, |i, qi, qdi| {
                let mut inputs = [*qi, *qdi, tau];
                for (l, r) in lanes.iter_mut().enumerate() {
                    let at = 12 * k + 3 * i..12 * k + 3 * i + 3;
                    for (stage, v) in [&mut r.stage_q, &mut r.stage_qd, &mut r.stage_tau].into_iter().zip(&inputs) {
                        stage[at.clone()].copy_from_slice(v.column(l).as_slice());
                    }
                }
                let src = live.iter().position(|&l| l).unwrap_or(0);
                for v in &mut inputs {
                    for l in (0..4).filter(|&l| !live[l]) {
                        let c = v.column(src).into_owned();
                        v.set_column(l, &c);
                    }
                }
                let mut qdd = Matrix3x4::zeros();
                let [a, b, c] = &inputs;
                // with OnError::Mask the call does not fail: a lane that does is named in `codes`
                let _ = m.forward_dynamics_batch(
                    s.model,
                    [a.as_slice(), b.as_slice(), c.as_slice()],
                    qdd.as_mut_slice(),
                    OnError::Mask(&mut codes),
                );
                for (l, c) in live.iter_mut().zip(&codes) {
                    *l &= *c == ErrorCode::Ok as u8;
                }
                Ok((qdd, Matrix3x4::zeros()))
            });
            // the closure does not fail
            let Ok([qn, qdn, _]) = stages else { unreachable!() };
            (q, qd) = (qn, qdn);
            if !live.iter().any(|&l| l) {
                return live;
            }
        }
        for (l, r) in lanes.iter_mut().enumerate() {
            let (ql, qdl) = (q.column(l).into_owned(), qd.column(l).into_owned());
            (r.q[n], r.qd[n]) = (ql, qdl);
            r.cost = cost[l] + s.state_cost(&ql, &qdl, &reference.q(n), &reference.qd(n));
            live[l] &= m.configuration(&ql).is_ok();
        }
        live
    }

    /// The line search along `cur` (linearised, with the backward pass's steps and gains):
    /// the step lengths α in order, four at a time ([`Mpc::forward`]), until J falls by at
    /// least [`ARMIJO`] of the predicted decrease ΔJ(α) = α·d1 + α²/2·d2 (or, where that is
    /// below J's [`ROUNDING`], does not grow beyond it); a trial whose states leave the
    /// workspace is rejected (counted in `rejected`). The accepted trial becomes `cur`.
    /// With `replay`, `cur` is the shifted previous solution, not predicted from (q, q̇): its
    /// replay through the gains (α = 0) goes first, and is the J to lower, and `cur` if no
    /// trial lowers it. Whether a trial was accepted, or `None` where the replay left the
    /// workspace.
    pub(super) fn line_search(
        &mut self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        reference: &Reference<'_>,
        (d1, d2): (f64, f64),
        replay: bool,
        rejected: &mut usize,
    ) -> Option<bool> {
        let first = usize::from(replay);
        let total = first + STEP_LENGTHS.len();
        let length = |j: usize| if j < first { 0.0 } else { STEP_LENGTHS[j - first] };
        let mut base = self.cur.cost;
        for j in (0..total).step_by(4) {
            // the last group padded with its last step length
            let alpha = core::array::from_fn(|l| length((j + l).min(total - 1)));
            let live = self.forward(q, qd, reference, alpha);
            for l in 0..4.min(total - j) {
                if j + l < first {
                    if !live[l] {
                        return None;
                    }
                    base = self.lanes[l].cost;
                    continue;
                }
                let predicted = -(alpha[l] * d1 + 0.5 * alpha[l] * alpha[l] * d2);
                let (decrease, rounding) = (base - self.lanes[l].cost, ROUNDING * base);
                let lower = decrease > 0.0 && decrease >= ARMIJO * predicted;
                if !live[l] {
                    *rejected += 1;
                } else if lower || (predicted <= rounding && decrease >= -rounding) {
                    core::mem::swap(&mut self.cur, &mut self.lanes[l]);
                    return Some(true);
                }
            }
            if j == 0 && replay {
                // kept aside while the shorter steps are tried along `cur`
                core::mem::swap(&mut self.trial, &mut self.lanes[0]);
            }
        }
        if replay {
            core::mem::swap(&mut self.cur, &mut self.trial);
        }
        Some(false)
    }

    /// Iterates from `cur` (a predicted sequence) at most `max_iterations` times, until the
    /// stopping rule holds or no trial lowers J; `last_check`: also linearise at the
    /// sequence returned after the last iteration (for the stopping rule and the gains).
    pub(super) fn iterate(
        &mut self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        reference: &Reference<'_>,
        max_iterations: usize,
        tol: f64,
        last_check: bool,
    ) -> Result<Solution, BatchError> {
        let (mut iterations, mut rejected) = (0, 0);
        let mut optimality = f64::NAN;
        loop {
            if iterations == max_iterations && !last_check {
                break;
            }
            self.lin.along(&self.settings, &self.cur)?;
            self.lin.gradient(&self.settings, &self.cur, reference, &mut self.grad);
            let predicted = self.backward(reference);
            optimality = self.optimality();
            if optimality <= tol
                || iterations == max_iterations
                || self.line_search(q, qd, reference, predicted, false, &mut rejected) != Some(true)
            {
                break;
            }
            iterations += 1;
        }
        Ok(Solution { cost: self.cur.cost, iterations, converged: optimality <= tol, optimality, rejected })
    }
}
