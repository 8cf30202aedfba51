//! Model predictive control with the torque limits in the problem (docs/mpc.md).
//!
//! The problem: from the state (q_0, q̇_0), the controls τ_0 … τ_{N−1}, each held over one
//! step of length dt, predict the states by the classical RK4 step of q̈ = FD(q, q̇, τ)
//! ([`super::rk4`]) and minimise
//! J = Σ_{k<N} [Σ_i w_q,i (q_k,i − r_k,i)² + w_qd,i (q̇_k,i − ṙ_k,i)² + w_tau,i (τ_k,i − τ_ref,k,i)²]
//!     + Σ_i w_q,i (q_N,i − r_N,i)² + w_qd,i (q̇_N,i − ṙ_N,i)²
//! subject to |τ_k,i| ≤ tau_max,i.
//!
//! The method: box-constrained iLQR (Tassa, Mansard & Todorov 2014, "Control-limited
//! differential dynamic programming"): the dynamics linearised along the current sequence
//! (the exact forward-dynamics derivatives at the four stages of every step, chained through
//! the RK4 stages), a Gauss–Newton backward pass whose control step at each k solves a
//! 3-dimensional box QP by projected Newton, then a forward pass with the feedback gains of
//! the free controls and a backtracking line search. A trial whose predicted states leave the
//! workspace (or come to a singularity) is rejected like one that does not lower J. The exact
//! gradient of J, by the adjoint recursion through the same step derivatives, gives the
//! stopping rule: the projected gradient scaled by tau_max, over J.
//!
//! [`Mpc`] owns every array it needs, sized for the horizon when it is built: a step
//! allocates nothing. [`Mpc::step`] warm-starts from the previous solution shifted by one
//! step, its controls replayed through the previous feedback gains from the new state.

use std::vec::Vec;

use nalgebra::{Matrix3, Matrix6, SMatrix, Vector3, Vector6};

use super::rk4::{chain, integrate};
use super::{check_dt, check_nonnegative};
use crate::batch::OnError;
use crate::dynamics::Model;
use crate::error::{finite, BatchError, Error, Input};
use crate::mechanism::Mechanism;

type Matrix3x6 = SMatrix<f64, 3, 6>;
type Matrix6x3 = SMatrix<f64, 6, 3>;

/// Default weights on the joint errors, per m² (q1) and rad² (q2, q3): an error of 10 µm on
/// q1 or of 32 µrad on q2, q3 (6 µm at the end effector) weighs as much as 1 N or 1 N·m off
/// the feed-forward (docs/mpc.md, "Weights and horizon").
pub const DEFAULT_Q_WEIGHT: [f64; 3] = [1e10, 1e9, 1e9];
/// Default weights on the joint-rate errors, per (m/s)² and (rad/s)²: the error weights times
/// (20 ms)², so that a rate error weighs as much as the error it makes in 20 ms.
pub const DEFAULT_QD_WEIGHT: [f64; 3] = [4e6, 4e5, 4e5];
/// Default weights on the efforts off the feed-forward, per N² and (N·m)².
pub const DEFAULT_TAU_WEIGHT: [f64; 3] = [1.0, 1.0, 1.0];
/// Default number of iterations of one [`Mpc::step`].
pub const DEFAULT_STEP_ITERATIONS: usize = 1;
/// The stopping rule of [`Mpc::step`] (and the default of [`Mpc::solve`]'s `tol`).
pub const DEFAULT_TOL: f64 = 1e-10;
/// The longest horizon [`Mpc::new`] accepts (about 2.2 kB of work arrays a step).
pub const MAX_HORIZON: usize = 100_000;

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

/// The settings of an [`Mpc`]: what its pickle carries and what its equality compares.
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
    /// iterations of [`Mpc::step`], >= 1
    pub step_iterations: usize,
}

impl MpcSettings {
    /// The settings with the default weights and step iterations ([`DEFAULT_Q_WEIGHT`],
    /// [`DEFAULT_QD_WEIGHT`], [`DEFAULT_TAU_WEIGHT`], [`DEFAULT_STEP_ITERATIONS`]), checked by
    /// [`Mpc::new`].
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
    fn clip(&self, tau: &Vector3<f64>) -> Vector3<f64> {
        tau.zip_map(&self.tau_max, |t, m| t.clamp(-m, m))
    }

    /// The cost of a state: Σ_i w_q,i (q_i − r_i)² + w_qd,i (q̇_i − ṙ_i)².
    fn state_cost(&self, q: &Vector3<f64>, qd: &Vector3<f64>, r: &Vector3<f64>, rd: &Vector3<f64>) -> f64 {
        let (e, ed) = (q - r, qd - rd);
        self.q_weight.dot(&e.component_mul(&e)) + self.qd_weight.dot(&ed.component_mul(&ed))
    }

    /// ∂(state cost)/∂(q, q̇).
    fn state_gradient(&self, q: &Vector3<f64>, qd: &Vector3<f64>, r: &Vector3<f64>, rd: &Vector3<f64>) -> Vector6<f64> {
        let (e, ed) = (self.q_weight.component_mul(&(q - r)) * 2.0, self.qd_weight.component_mul(&(qd - rd)) * 2.0);
        Vector6::new(e[0], e[1], e[2], ed[0], ed[1], ed[2])
    }

    /// ∂²(state cost)/∂(q, q̇)²: diagonal, constant.
    fn state_hessian(&self) -> Matrix6<f64> {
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

fn row(a: &[f64], k: usize) -> Vector3<f64> {
    Vector3::new(a[3 * k], a[3 * k + 1], a[3 * k + 2])
}

impl Reference<'_> {
    fn q(&self, k: usize) -> Vector3<f64> {
        row(self.q, k)
    }

    fn qd(&self, k: usize) -> Vector3<f64> {
        row(self.qd, k)
    }

    fn tau(&self, k: usize) -> Vector3<f64> {
        self.tau.map_or_else(Vector3::zeros, |t| row(t, k))
    }
}

/// The outcome of [`Mpc::solve`]; the sequence and its states are [`Mpc::solution`].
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
struct Rollout {
    tau: Vec<Vector3<f64>>,
    q: Vec<Vector3<f64>>,
    qd: Vec<Vector3<f64>>,
    stage_q: Vec<f64>,
    stage_qd: Vec<f64>,
    stage_tau: Vec<f64>,
    cost: f64,
}

impl Rollout {
    fn new(n: usize) -> Self {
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
    fn x(&self, k: usize) -> Vector6<f64> {
        let (q, qd) = (self.q[k], self.qd[k]);
        Vector6::new(q[0], q[1], q[2], qd[0], qd[1], qd[2])
    }

    /// Predicts the states from (q0, q̇0) under `control(k, q_k, q̇_k)` (each τ_k written into
    /// the sequence), recording the stage points and J. A stage (or the last state) outside
    /// the workspace or at a singularity stops it with the step and its state q_k.
    fn predict<C>(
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
        let (m, n) = (&s.mechanism, s.horizon);
        self.q[0] = *q0;
        self.qd[0] = *qd0;
        let mut cost = 0.0;
        for k in 0..n {
            let (q, qd) = (self.q[k], self.qd[k]);
            let tau = control(k, &q, &qd);
            self.tau[k] = tau;
            let et = tau - reference.tau(k);
            cost += s.state_cost(&q, &qd, &reference.q(k), &reference.qd(k)) + s.tau_weight.dot(&et.component_mul(&et));
            let (sq, sqd, st) =
                (&mut self.stage_q[12 * k..], &mut self.stage_qd[12 * k..], &mut self.stage_tau[12 * k..]);
            let [qn, qdn, _] = integrate(&q, &qd, s.dt, |i, q, qd| {
                sq[3 * i..3 * i + 3].copy_from_slice(q.as_slice());
                sqd[3 * i..3 * i + 3].copy_from_slice(qd.as_slice());
                st[3 * i..3 * i + 3].copy_from_slice(tau.as_slice());
                Ok((m.forward_dynamics(s.model, q, qd, &tau)?, Vector3::zeros()))
            })
            .map_err(|error| BatchError { index: k, input: Some(Input::new("q", &q)), error })?;
            self.q[k + 1] = qn;
            self.qd[k + 1] = qdn;
        }
        let (q, qd) = (self.q[n], self.qd[n]);
        m.configuration(&q).map_err(|error| BatchError { index: n, input: Some(Input::new("q", &q)), error })?;
        self.cost = cost + s.state_cost(&q, &qd, &reference.q(n), &reference.qd(n));
        Ok(())
    }
}

/// The dynamics linearised along a rollout: the forward dynamics' derivatives at its stage
/// points (row-major 3 × 3 blocks, four a step) and A_k, B_k of every step.
#[derive(Clone, Debug)]
struct Linearization {
    dq: Vec<f64>,
    dqd: Vec<f64>,
    dtau: Vec<f64>,
    a: Vec<Matrix6<f64>>,
    b: Vec<Matrix6x3>,
}

impl Linearization {
    fn new(n: usize) -> Self {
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
    fn along(&mut self, s: &MpcSettings, r: &Rollout) -> Result<(), BatchError> {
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
    fn gradient(&self, s: &MpcSettings, r: &Rollout, reference: &Reference<'_>, grad: &mut [Vector3<f64>]) {
        let n = s.horizon;
        let mut lambda = s.state_gradient(&r.q[n], &r.qd[n], &reference.q(n), &reference.qd(n));
        for k in (0..n).rev() {
            grad[k] = s.tau_weight.component_mul(&(r.tau[k] - reference.tau(k))) * 2.0 + self.b[k].tr_mul(&lambda);
            lambda = s.state_gradient(&r.q[k], &r.qd[k], &reference.q(k), &reference.qd(k)) + self.a[k].tr_mul(&lambda);
        }
    }
}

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

/// Model predictive control of the mechanism under effort limits (the module's problem): the
/// settings, and the work arrays sized for the horizon at construction. The last solution is
/// kept as the warm start of the next [`Mpc::step`] until [`Mpc::reset`].
#[derive(Clone, Debug)]
pub struct Mpc {
    settings: MpcSettings,
    /// the current sequence (the solution once an iteration ends)
    cur: Rollout,
    /// a candidate sequence of the line search, of [`Mpc::cost`] and [`Mpc::gradient`]
    trial: Rollout,
    lin: Linearization,
    /// the backward pass's control steps δτ_k and feedback gains K_k (zero rows where a
    /// control is held at a bound)
    step: Vec<Vector3<f64>>,
    gain: Vec<Matrix3x6>,
    /// ∂J/∂τ_k
    grad: Vec<Vector3<f64>>,
    /// whether `cur` and `gain` hold a solution to warm-start from
    warm: bool,
}

impl Mpc {
    /// A controller with `settings` (refused unless [`MpcSettings::check`] passes), its work
    /// arrays allocated for the horizon.
    pub fn new(settings: MpcSettings) -> Result<Self, Error> {
        settings.check()?;
        let n = settings.horizon;
        Ok(Mpc {
            settings,
            cur: Rollout::new(n),
            trial: Rollout::new(n),
            lin: Linearization::new(n),
            step: vec![Vector3::zeros(); n],
            gain: vec![Matrix3x6::zeros(); n],
            grad: vec![Vector3::zeros(); n],
            warm: false,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &MpcSettings {
        &self.settings
    }

    /// Whether a solution is held for the next [`Mpc::step`] to warm-start from.
    pub fn is_warm(&self) -> bool {
        self.warm
    }

    /// Forgets the warm start: the next [`Mpc::step`] starts cold, as [`Mpc::solve`] does.
    pub fn reset(&mut self) {
        self.warm = false;
    }

    /// The last solution: τ_k (N), and the predicted q_k and q̇_k (N + 1 each).
    pub fn solution(&self) -> [&[Vector3<f64>]; 3] {
        [&self.cur.tau, &self.cur.q, &self.cur.qd]
    }

    /// Checks the current state (sample 0, as "q") and the reference (sample k, as "q_ref",
    /// "qd_ref" or "tau_ref"): finite, with q and every r_k inside the workspace and clear of
    /// the singularities.
    ///
    /// # Panics
    /// If the reference does not hold N + 1 (N for τ_ref) rows.
    fn check(&self, q: &Vector3<f64>, qd: &Vector3<f64>, reference: &Reference<'_>) -> Result<(), BatchError> {
        let (m, n) = (&self.settings.mechanism, self.settings.horizon);
        assert!(reference.q.len() == 3 * (n + 1) && reference.qd.len() == 3 * (n + 1));
        assert!(reference.tau.is_none_or(|t| t.len() == 3 * n));
        let at = |index, name, v: &Vector3<f64>| {
            let input = Some(Input::new(name, v));
            move |error| BatchError { index, input, error }
        };
        m.configuration(q).map_err(at(0, "q", q))?;
        finite("qd", qd).map_err(at(0, "q", q))?;
        for k in 0..=n {
            let r = reference.q(k);
            m.configuration(&r)
                .map_err(|e| match e {
                    Error::NonFinite { component, value, .. } => {
                        Error::NonFinite { argument: "q_ref", component, value }
                    }
                    e => e,
                })
                .map_err(at(k, "q_ref", &r))?;
            finite("qd_ref", &reference.qd(k)).map_err(at(k, "q_ref", &r))?;
            if k < n {
                finite("tau_ref", &reference.tau(k)).map_err(at(k, "q_ref", &r))?;
            }
        }
        Ok(())
    }

    /// The cold start: τ_ref clipped to the limits, or without a feed-forward the gravity
    /// forces at the reference, clipped.
    fn start_cold(&mut self, q: &Vector3<f64>, qd: &Vector3<f64>, reference: &Reference<'_>) -> Result<(), BatchError> {
        let s = &self.settings;
        self.cur.predict(s, reference, q, qd, |k, _, _| match reference.tau {
            Some(_) => s.clip(&reference.tau(k)),
            // the reference is checked: its gravity forces exist
            None => s.clip(&s.mechanism.gravity_forces(s.model, &reference.q(k)).unwrap_or_default()),
        })
    }

    /// The warm start: the previous solution shifted by one step, τ_k = τ̄_{k+1} +
    /// K_{k+1}(x_k − x̄_{k+1}) clipped (the last control repeated), from the new state.
    /// Whether its prediction stays in the workspace.
    fn start_warm(&mut self, q: &Vector3<f64>, qd: &Vector3<f64>, reference: &Reference<'_>) -> bool {
        let (s, prev, gain) = (&self.settings, &self.cur, &self.gain);
        let n = s.horizon;
        let shifted = self.trial.predict(s, reference, q, qd, |k, q, qd| {
            if k + 1 < n {
                let dx = Vector6::new(q[0], q[1], q[2], qd[0], qd[1], qd[2]) - prev.x(k + 1);
                s.clip(&(prev.tau[k + 1] + gain[k + 1] * dx))
            } else {
                prev.tau[n - 1]
            }
        });
        if shifted.is_ok() {
            core::mem::swap(&mut self.cur, &mut self.trial);
        }
        shifted.is_ok()
    }

    /// The backward pass along `cur` (linearised in `lin`): the gradient, the control steps
    /// and gains of box-constrained iLQR. Returns the predicted change of J along the step,
    /// ΔJ(α) = α·d1 + α²/2·d2, as (d1, d2).
    fn backward(&mut self, reference: &Reference<'_>) -> (f64, f64) {
        let (s, r, lin) = (&self.settings, &self.cur, &self.lin);
        let n = s.horizon;
        lin.gradient(s, r, reference, &mut self.grad);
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
    fn optimality(&self) -> f64 {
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

    /// The forward pass: τ_k = clip(τ̄_k + α δτ_k + K_k (x_k − x̄_k)) for the step lengths α
    /// of the line search until J falls by at least [`ARMIJO`] of the predicted decrease (or,
    /// where that is below J's [`ROUNDING`], does not grow beyond it); a trial whose states
    /// leave the workspace is rejected (counted in `rejected`). Whether one was accepted.
    fn line_search(
        &mut self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        reference: &Reference<'_>,
        (d1, d2): (f64, f64),
        rejected: &mut usize,
    ) -> bool {
        for alpha in STEP_LENGTHS {
            let (s, prev, step, gain) = (&self.settings, &self.cur, &self.step, &self.gain);
            let trial = self.trial.predict(s, reference, q, qd, |k, q, qd| {
                let dx = Vector6::new(q[0], q[1], q[2], qd[0], qd[1], qd[2]) - prev.x(k);
                s.clip(&(prev.tau[k] + step[k] * alpha + gain[k] * dx))
            });
            let predicted = -(alpha * d1 + 0.5 * alpha * alpha * d2);
            let (decrease, rounding) = (self.cur.cost - self.trial.cost, ROUNDING * self.cur.cost);
            let lower = decrease > 0.0 && decrease >= ARMIJO * predicted;
            if trial.is_err() {
                *rejected += 1;
            } else if lower || (predicted <= rounding && decrease >= -rounding) {
                core::mem::swap(&mut self.cur, &mut self.trial);
                return true;
            }
        }
        false
    }

    /// Iterates from `cur` (a predicted sequence) at most `max_iterations` times, until the
    /// stopping rule holds or no trial lowers J; `last_check`: also linearise at the
    /// sequence returned after the last iteration (for the stopping rule and the gains).
    fn iterate(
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
            let predicted = self.backward(reference);
            optimality = self.optimality();
            if optimality <= tol
                || iterations == max_iterations
                || !self.line_search(q, qd, reference, predicted, &mut rejected)
            {
                break;
            }
            iterations += 1;
        }
        Ok(Solution { cost: self.cur.cost, iterations, converged: optimality <= tol, optimality, rejected })
    }

    /// Solves the problem from (q, q̇) for `reference` from the cold start (τ_ref clipped, or
    /// the gravity forces at the reference without one), at most `max_iterations` iterations
    /// until the stopping rule ([`Solution::optimality`] <= `tol`) holds. The sequence and its
    /// states are then [`Mpc::solution`], and the warm start of the next [`Mpc::step`].
    /// Refuses a current state or reference outside the workspace, at a singularity or not
    /// finite (sample k: the reference's row k, the current state as sample 0), and a `tol`
    /// that is not finite and >= 0 (no input); a cold start whose prediction leaves the
    /// workspace fails with the predicted state q_k of the step k at fault.
    ///
    /// # Panics
    /// If the reference does not hold N + 1 rows (N for τ_ref).
    pub fn solve(
        &mut self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        reference: &Reference<'_>,
        max_iterations: usize,
        tol: f64,
    ) -> Result<Solution, BatchError> {
        if !(tol.is_finite() && tol >= 0.0) {
            let error = Error::InvalidParameter { name: "tol", value: tol, requirement: "finite and >= 0" };
            return Err(BatchError { index: 0, input: None, error });
        }
        self.check(q, qd, reference)?;
        self.warm = false;
        self.start_cold(q, qd, reference)?;
        let solution = self.iterate(q, qd, reference, max_iterations, tol, true)?;
        self.warm = true;
        Ok(solution)
    }

    /// The first control of the problem from (q, q̇) for `reference`, for one control period:
    /// warm-started from the previous solution shifted by one step (cold after
    /// [`Mpc::reset`], or where the shifted prediction leaves the workspace), then at most
    /// [`MpcSettings::step_iterations`] iterations. Refuses what [`Mpc::solve`] refuses.
    ///
    /// # Panics
    /// If the reference does not hold N + 1 rows (N for τ_ref).
    pub fn step(
        &mut self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        reference: &Reference<'_>,
    ) -> Result<Vector3<f64>, BatchError> {
        self.check(q, qd, reference)?;
        if !(self.warm && self.start_warm(q, qd, reference)) {
            self.warm = false;
            self.start_cold(q, qd, reference)?;
        }
        self.iterate(q, qd, reference, self.settings.step_iterations, DEFAULT_TOL, false)?;
        self.warm = true;
        Ok(self.cur.tau[0])
    }

    /// Predicts the states of the sequence `tau` (row-major 3N) from (q, q̇), into the trial
    /// rollout (the warm start is left alone).
    fn predict_given(
        &mut self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        tau: &[f64],
        reference: &Reference<'_>,
    ) -> Result<(), BatchError> {
        self.check(q, qd, reference)?;
        let n = self.settings.horizon;
        assert_eq!(tau.len(), 3 * n, "one control a step");
        for k in 0..n {
            let t = row(tau, k);
            finite("tau", &t).map_err(|error| BatchError { index: k, input: Some(Input::new("tau", &t)), error })?;
        }
        self.trial.predict(&self.settings, reference, q, qd, |k, _, _| row(tau, k))
    }

    /// J of the sequence `tau` (row-major 3N, within the limits or not) from (q, q̇) for
    /// `reference`. Refuses what [`Mpc::solve`] refuses, a τ_k that is not finite, and a
    /// sequence whose predicted states leave the workspace (the step k at fault and its q_k).
    /// Leaves the warm start alone.
    ///
    /// # Panics
    /// If `tau` does not hold N rows, or the reference N + 1 (N for τ_ref).
    pub fn cost(
        &mut self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        tau: &[f64],
        reference: &Reference<'_>,
    ) -> Result<f64, BatchError> {
        self.predict_given(q, qd, tau, reference)?;
        Ok(self.trial.cost)
    }

    /// J and its exact gradient ∂J/∂τ_k (row-major 3N into `grad`) at the sequence `tau`, by
    /// the adjoint recursion through the RK4 steps' derivatives. Refuses what [`Mpc::cost`]
    /// refuses; leaves the warm start alone.
    ///
    /// # Panics
    /// If `tau` or `grad` does not hold N rows, or the reference N + 1 (N for τ_ref).
    pub fn gradient(
        &mut self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        tau: &[f64],
        reference: &Reference<'_>,
        grad: &mut [f64],
    ) -> Result<f64, BatchError> {
        assert_eq!(grad.len(), tau.len(), "one gradient row a control");
        self.predict_given(q, qd, tau, reference)?;
        self.lin.along(&self.settings, &self.trial)?;
        self.lin.gradient(&self.settings, &self.trial, reference, &mut self.grad);
        for (k, g) in self.grad.iter().enumerate() {
            grad[3 * k..3 * k + 3].copy_from_slice(g.as_slice());
        }
        Ok(self.trial.cost)
    }
}
