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
//! step: a real-time iteration along it, whose replay from the new state and first trials
//! are predicted side by side in SIMD lanes (`warm`).

use std::vec::Vec;

use nalgebra::{SMatrix, Vector3};

use crate::error::{finite, BatchError, Error, Input};

mod problem;
mod solver;
mod warm;

use problem::{row, Linearization, Rollout};
pub use problem::{MpcSettings, Reference, Solution};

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
/// The longest horizon [`Mpc::new`] accepts (about 3.6 kB of work arrays a step).
pub const MAX_HORIZON: usize = 100_000;

/// Model predictive control of the mechanism under effort limits (the module's problem): the
/// settings, and the work arrays sized for the horizon at construction. The last solution is
/// kept as the warm start of the next [`Mpc::step`] until [`Mpc::reset`].
#[derive(Clone, Debug)]
pub struct Mpc {
    settings: MpcSettings,
    /// the current sequence (the solution once an iteration ends)
    cur: Rollout,
    /// the sequence of [`Mpc::cost`] and [`Mpc::gradient`], and the warm step's replay kept
    /// aside during its line search
    trial: Rollout,
    /// the line search's trials, four side by side
    lanes: [Rollout; 4],
    lin: Linearization,
    /// the backward pass's control steps δτ_k and feedback gains K_k (zero rows where a
    /// control is held at a bound)
    step: Vec<Vector3<f64>>,
    gain: Vec<SMatrix<f64, 3, 6>>,
    /// ∂J/∂τ_k
    grad: Vec<Vector3<f64>>,
    /// whether `cur` holds a solution to warm-start from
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
            lanes: core::array::from_fn(|_| Rollout::new(n)),
            lin: Linearization::new(n),
            step: vec![Vector3::zeros(); n],
            gain: vec![SMatrix::<f64, 3, 6>::zeros(); n],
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
    /// [`MpcSettings::step_iterations`] iterations at most, the first along the previous
    /// solution shifted by one step (cold after [`Mpc::reset`], or where the shifted
    /// solution or its replay from (q, q̇) leaves the workspace). Refuses what [`Mpc::solve`]
    /// refuses.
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
        let iterations = self.settings.step_iterations;
        let left = match self.warm.then(|| self.iterate_warm(q, qd, reference)).flatten() {
            Some(true) => iterations - 1,
            // no trial lowered J
            Some(false) => 0,
            None => {
                self.warm = false;
                self.start_cold(q, qd, reference)?;
                iterations
            }
        };
        if left > 0 {
            self.iterate(q, qd, reference, left, DEFAULT_TOL, false)?;
        }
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
