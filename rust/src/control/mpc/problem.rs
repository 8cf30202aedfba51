//! The problem of [`super::Mpc`]: its settings and their cost terms, the reference, a
//! predicted sequence (the RK4 rollout and J) and the dynamics linearised along it (the exact
//! forward-dynamics derivatives at its stage points chained through the RK4 stages, and the
//! adjoint gradient of J).

use std::vec::Vec;

use nalgebra::{Matrix3, Matrix6, SMatrix, Vector3, Vector6};

use super::super::rk4::{chain, integrate};
use super::super::{check_dt, check_nonnegative};
use super::{DEFAULT_QD_WEIGHT, DEFAULT_Q_WEIGHT, DEFAULT_STEP_ITERATIONS, DEFAULT_TAU_WEIGHT, MAX_HORIZON};
use crate::batch::OnError;
use crate::dynamics::Model;
use crate::error::{BatchError, Error, Input};
use crate::mechanism::Mechanism;

pub(super) type Matrix6x3 = SMatrix<f64, 6, 3>;

/// The settings of an [`Mpc`](super::Mpc): what its pickle carries and what its equality compares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MpcSettings {
    /// the model the controller predicts with
    pub mechanism: Mechanism,
    /// its mass model
    pub model: Model,
    /// the control period, each τ_k held over it (s)
    pub dt: f64,
    /// N, the steps predicted
    pub horizon: usize,
    /// the effort limits (N, N·m, N·m), finite and > 0
    pub tau_max: Vector3<f64>,
    /// w_q, finite and >= 0
    pub q_weight: Vector3<f64>,
    /// w_qd, finite and >= 0
    pub qd_weight: Vector3<f64>,
    /// w_tau, finite and > 0
    pub tau_weight: Vector3<f64>,
    /// iterations of [`Mpc::step`](super::Mpc::step), >= 1
    pub step_iterations: usize,
}

impl MpcSettings {
    /// The settings with the default weights and step iterations ([`DEFAULT_Q_WEIGHT`],
    /// [`DEFAULT_QD_WEIGHT`], [`DEFAULT_TAU_WEIGHT`], [`DEFAULT_STEP_ITERATIONS`]), checked by
    /// [`Mpc::new`](super::Mpc::new).
    pub fn new(mechanism: Mechanism, model: Model, dt: f64, horizon: usize, tau_max: Vector3<f64>) -> Self {
        MpcSettings {
            mechanism,
            model,
            dt,
            horizon,
            tau_max,
            q_weight: DEFAULT_Q_WEIGHT.into(),
            qd_weight: DEFAULT_QD_WEIGHT.into(),
            tau_weight: DEFAULT_TAU_WEIGHT.into(),
            step_iterations: DEFAULT_STEP_ITERATIONS,
        }
    }

    /// Whether the settings are usable (each requirement of the fields' documentation).
    pub fn check(&self) -> Result<(), Error> {
        check_dt(self.dt)?;
        let count = |name, value: usize, max: usize| {
            if (1..=max).contains(&value) {
                Ok(())
            } else {
                let requirement = if max == MAX_HORIZON { ">= 1 and <= 100000" } else { ">= 1" };
                Err(Error::InvalidParameter { name, value: value as f64, requirement })
            }
        };
        count("horizon", self.horizon, MAX_HORIZON)?;
        count("step_iterations", self.step_iterations, usize::MAX)?;
        for (name, v) in [("tau_max", &self.tau_max), ("tau_weight", &self.tau_weight)] {
            if let Some(&value) = v.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                return Err(Error::InvalidParameter { name, value, requirement: "finite and > 0" });
            }
        }
        check_nonnegative("q_weight", &self.q_weight)?;
        check_nonnegative("qd_weight", &self.qd_weight)
    }

    /// τ clipped to the limits.
    pub(super) fn clip(&self, tau: &Vector3<f64>) -> Vector3<f64> {
        tau.zip_map(&self.tau_max, |t, m| t.clamp(-m, m))
    }

    /// The cost of a state: Σ_i w_q,i (q_i − r_i)² + w_qd,i (q̇_i − ṙ_i)².
    pub(super) fn state_cost(&self, q: &Vector3<f64>, qd: &Vector3<f64>, r: &Vector3<f64>, rd: &Vector3<f64>) -> f64 {
        let (e, ed) = (q - r, qd - rd);
        self.q_weight.dot(&e.component_mul(&e)) + self.qd_weight.dot(&ed.component_mul(&ed))
    }

    /// The cost of step k: the state's and Σ_i w_tau,i (τ_i − τ_ref,k,i)².
    pub(super) fn stage_cost(
        &self,
        reference: &Reference<'_>,
        k: usize,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        tau: &Vector3<f64>,
    ) -> f64 {
        let et = tau - reference.tau(k);
        self.state_cost(q, qd, &reference.q(k), &reference.qd(k)) + self.tau_weight.dot(&et.component_mul(&et))
    }

    /// ∂(state cost)/∂(q, q̇).
    pub(super) fn state_gradient(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        r: &Vector3<f64>,
        rd: &Vector3<f64>,
    ) -> Vector6<f64> {
        let (e, ed) = (self.q_weight.component_mul(&(q - r)) * 2.0, self.qd_weight.component_mul(&(qd - rd)) * 2.0);
        Vector6::new(e[0], e[1], e[2], ed[0], ed[1], ed[2])
    }

    /// ∂²(state cost)/∂(q, q̇)²: diagonal, constant.
    pub(super) fn state_hessian(&self) -> Matrix6<f64> {
        let (w, wd) = (self.q_weight * 2.0, self.qd_weight * 2.0);
        Matrix6::from_diagonal(&Vector6::new(w[0], w[1], w[2], wd[0], wd[1], wd[2]))
    }
}

/// The reference from now on: r_k and ṙ_k for k = 0 … N (row-major, 3(N + 1) values each)
/// and the feed-forward τ_ref,k for k = 0 … N − 1 (3N values; zero when `None`).
#[derive(Clone, Copy, Debug)]
pub struct Reference<'a> {
    /// r_k [m, rad, rad]
    pub q: &'a [f64],
    /// ṙ_k
    pub qd: &'a [f64],
    /// τ_ref,k [N, N·m, N·m]
    pub tau: Option<&'a [f64]>,
}

pub(super) fn row(a: &[f64], k: usize) -> Vector3<f64> {
    Vector3::new(a[3 * k], a[3 * k + 1], a[3 * k + 2])
}

impl Reference<'_> {
    pub(super) fn q(&self, k: usize) -> Vector3<f64> {
        row(self.q, k)
    }

    pub(super) fn qd(&self, k: usize) -> Vector3<f64> {
        row(self.qd, k)
    }

    pub(super) fn tau(&self, k: usize) -> Vector3<f64> {
        self.tau.map_or_else(Vector3::zeros, |t| row(t, k))
    }
}

/// The outcome of [`Mpc::solve`](super::Mpc::solve); the sequence and its states are [`Mpc::solution`](super::Mpc::solution).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solution {
    /// J at the returned sequence
    pub cost: f64,
    /// the iterations that lowered J
    pub iterations: usize,
    /// whether the stopping rule held: [`Solution::optimality`] <= tol
    pub converged: bool,
    /// max over k, i of |P∇J|_{k,i}·tau_max,i / J, P∇J the projected gradient (zero where
    /// τ_k,i is at a bound and ∂J/∂τ_k,i points out of the box)
    pub optimality: f64,
    /// the trials rejected because their predicted states left the workspace (or came to a
    /// singularity)
    pub rejected: usize,
}

/// A control sequence, the states it predicts, the points of their RK4 stages (row-major
/// flat, four a step: the batched derivatives' inputs) and its cost.
#[derive(Clone, Debug)]
pub(super) struct Rollout {
    pub(super) tau: Vec<Vector3<f64>>,
    pub(super) q: Vec<Vector3<f64>>,
    pub(super) qd: Vec<Vector3<f64>>,
    pub(super) stage_q: Vec<f64>,
    pub(super) stage_qd: Vec<f64>,
    pub(super) stage_tau: Vec<f64>,
    pub(super) cost: f64,
}

impl Rollout {
    pub(super) fn new(n: usize) -> Self {
        Rollout {
            tau: vec![Vector3::zeros(); n],
            q: vec![Vector3::zeros(); n + 1],
            qd: vec![Vector3::zeros(); n + 1],
            stage_q: vec![0.0; 12 * n],
            stage_qd: vec![0.0; 12 * n],
            stage_tau: vec![0.0; 12 * n],
            cost: f64::NAN,
        }
    }

    /// The predicted state k as one vector (q, q̇).
    pub(super) fn x(&self, k: usize) -> Vector6<f64> {
        let (q, qd) = (self.q[k], self.qd[k]);
        Vector6::new(q[0], q[1], q[2], qd[0], qd[1], qd[2])
    }

    /// Predicts the states from (q0, q̇0) under `control(k, q_k, q̇_k)` (each τ_k written into
    /// the sequence), recording the stage points and J. A stage (or the last state) outside
    /// the workspace or at a singularity stops it with the step and its state q_k.
    pub(super) fn predict<C>(
        &mut self,
        s: &MpcSettings,
        reference: &Reference<'_>,
        q0: &Vector3<f64>,
        qd0: &Vector3<f64>,
        mut control: C,
    ) -> Result<(), BatchError>
    where
        C: FnMut(usize, &Vector3<f64>, &Vector3<f64>) -> Vector3<f64>,
    {
        let n = s.horizon;
        self.q[0] = *q0;
        self.qd[0] = *qd0;
        let mut cost = 0.0;
        for k in 0..n {
            let (q, qd) = (self.q[k], self.qd[k]);
            let tau = control(k, &q, &qd);
            cost += s.stage_cost(reference, k, &q, &qd, &tau);
            self.advance(s, k, &tau).map_err(|error| BatchError {
                index: k,
                input: Some(Input::new("q", &q)),
                error,
            })?;
        }
        let (q, qd) = (self.q[n], self.qd[n]);
        s.mechanism.configuration(&q).map_err(|error| BatchError {
            index: n,
            input: Some(Input::new("q", &q)),
            error,
        })?;
        self.cost = cost + s.state_cost(&q, &qd, &reference.q(n), &reference.qd(n));
        Ok(())
    }

    /// Step k under τ_k = `tau`: the RK4 step from state k to state k + 1, its stage points
    /// recorded; refuses a stage outside the workspace or at a singularity.
    fn advance(&mut self, s: &MpcSettings, k: usize, tau: &Vector3<f64>) -> Result<(), Error> {
        self.tau[k] = *tau;
        let (sq, sqd, st) = (&mut self.stage_q[12 * k..], &mut self.stage_qd[12 * k..], &mut self.stage_tau[12 * k..]);
        let [qn, qdn, _] = integrate(&self.q[k], &self.qd[k], s.dt, |i, q, qd| {
            sq[3 * i..3 * i + 3].copy_from_slice(q.as_slice());
            sqd[3 * i..3 * i + 3].copy_from_slice(qd.as_slice());
            st[3 * i..3 * i + 3].copy_from_slice(tau.as_slice());
            Ok((s.mechanism.forward_dynamics(s.model, q, qd, tau)?, Vector3::zeros()))
        })?;
        self.q[k + 1] = qn;
        self.qd[k + 1] = qdn;
        Ok(())
    }

    /// The sequence shifted by one step, its last control repeated over a step predicted
    /// from its last state: the nominal sequence of the next control period, predicted from
    /// the state this one predicted for it (J is not computed: it holds NaN). Refuses a stage
    /// of the new last step outside the workspace or at a singularity.
    pub(super) fn shift(&mut self, s: &MpcSettings) -> Result<(), Error> {
        let n = s.horizon;
        for v in [&mut self.tau, &mut self.q, &mut self.qd] {
            v.rotate_left(1);
        }
        for v in [&mut self.stage_q, &mut self.stage_qd, &mut self.stage_tau] {
            v.rotate_left(12);
        }
        self.cost = f64::NAN;
        let last = self.tau[n.saturating_sub(2)];
        self.advance(s, n - 1, &last)
    }
}

/// The dynamics linearised along a rollout: the forward dynamics' derivatives at its stage
/// points (row-major 3 × 3 blocks, four a step) and A_k, B_k of every step.
#[derive(Clone, Debug)]
pub(super) struct Linearization {
    pub(super) dq: Vec<f64>,
    pub(super) dqd: Vec<f64>,
    pub(super) dtau: Vec<f64>,
    pub(super) a: Vec<Matrix6<f64>>,
    pub(super) b: Vec<Matrix6x3>,
}

impl Linearization {
    pub(super) fn new(n: usize) -> Self {
        Linearization {
            dq: vec![0.0; 36 * n],
            dqd: vec![0.0; 36 * n],
            dtau: vec![0.0; 36 * n],
            a: vec![Matrix6::zeros(); n],
            b: vec![Matrix6x3::zeros(); n],
        }
    }

    /// A_k, B_k along `r` (whose stage points the rollout checked): one batched call of
    /// [`Mechanism::forward_dynamics_derivatives`] over the 4N stages, then the chain rule
    /// through each step's stages.
    pub(super) fn along(&mut self, s: &MpcSettings, r: &Rollout) -> Result<(), BatchError> {
        s.mechanism
            .forward_dynamics_derivatives_batch(
                s.model,
                [&r.stage_q, &r.stage_qd, &r.stage_tau],
                [&mut self.dq, &mut self.dqd, &mut self.dtau],
                OnError::Raise,
            )
            .map_err(|e| BatchError { index: e.index / 4, input: Some(Input::new("q", &r.q[e.index / 4])), ..e })?;
        let m = |a: &[f64], j: usize| Matrix3::from_row_slice(&a[9 * j..9 * j + 9]);
        for k in 0..s.horizon {
            let stages =
                [0, 1, 2, 3].map(|i| (m(&self.dq, 4 * k + i), m(&self.dqd, 4 * k + i), m(&self.dtau, 4 * k + i)));
            (self.a[k], self.b[k]) = chain(s.dt, &stages);
        }
        Ok(())
    }

    /// The gradient of J along `r` by the adjoint recursion: λ_N = ∂ℓ_N/∂x_N,
    /// λ_k = ∂ℓ_k/∂x_k + A_kᵀ λ_{k+1}, ∂J/∂τ_k = 2 w_tau∘(τ_k − τ_ref,k) + B_kᵀ λ_{k+1}.
    pub(super) fn gradient(&self, s: &MpcSettings, r: &Rollout, reference: &Reference<'_>, grad: &mut [Vector3<f64>]) {
        let n = s.horizon;
        let mut lambda = s.state_gradient(&r.q[n], &r.qd[n], &reference.q(n), &reference.qd(n));
        for k in (0..n).rev() {
            grad[k] = s.tau_weight.component_mul(&(r.tau[k] - reference.tau(k))) * 2.0 + self.b[k].tr_mul(&lambda);
            lambda = s.state_gradient(&r.q[k], &r.qd[k], &reference.q(k), &reference.qd(k)) + self.a[k].tr_mul(&lambda);
        }
    }
}
