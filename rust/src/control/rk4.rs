//! The classical fourth-order Runge–Kutta step of q̈ = FD(q, q̇, τ) under a torque held
//! constant over the step: the one integrator of the control layer (the simulated plant, the
//! MPC's prediction), its exact derivatives through the four stages, and the open-loop plant.

use core::ops::{Add, Mul};

use nalgebra::{Matrix3, Matrix6, SMatrix, Vector3};

use super::check_dt;
use crate::dynamics::Model;
use crate::error::{BatchError, Error, Input};
use crate::kinematics;
use crate::mechanism::{DynamicsDerivatives, Mechanism};

/// ∂q or ∂q̇ of an RK4 stage or step with respect to (q, q̇, τ) of the step's start, as its
/// three 3 × 3 blocks (∂/∂q, ∂/∂q̇, ∂/∂τ).
type Blocks = [Matrix3<f64>; 3];

/// The nodes of the classical RK4: stage i is evaluated at t + `RK4_NODES[i]`·dt.
pub const RK4_NODES: [f64; 4] = [0.0, 0.5, 0.5, 1.0];

/// The stage factors of the classical RK4: stage i + 1 starts at x + C[i]·k_i.
const fn stage_factors(dt: f64) -> [f64; 3] {
    [RK4_NODES[1] * dt, RK4_NODES[2] * dt, RK4_NODES[3] * dt]
}

/// One classical RK4 step of length `dt` from (q, q̇) of q̈ = a(q, q̇), and of a quantity y
/// integrated alongside, ẏ = v(q, q̇): `f(i, q_i, q̇_i)` gives (a, v) at stage i (0..4, at
/// the time `RK4_NODES[i]`·dt into the step) and may record the stage's point. Returns
/// (q, q̇) at the step's end and the increment of y, or the first error of `f`. `V` is a
/// 3-vector, or several side by side (a 3 × L matrix, one column a sample: the same
/// operations column by column). Checks nothing of `dt` (see [`check_dt`]): the one
/// integrator under [`rk4_step`], [`rk4_step_derivatives`], the MPC's prediction and the
/// Python bindings' `rk4_step` of any q̈.
#[inline]
pub fn rk4_integrate<V, E, F>(q: &V, qd: &V, dt: f64, mut f: F) -> Result<[V; 3], E>
where
    V: Copy + Add<Output = V> + Mul<f64, Output = V>,
    F: FnMut(usize, &V, &V) -> Result<(V, V), E>,
{
    let (q, qd) = (*q, *qd);
    let c = stage_factors(dt);
    let (a1, v1) = f(0, &q, &qd)?;
    let (q2, qd2) = (q + qd * c[0], qd + a1 * c[0]);
    let (a2, v2) = f(1, &q2, &qd2)?;
    let (q3, qd3) = (q + qd2 * c[1], qd + a2 * c[1]);
    let (a3, v3) = f(2, &q3, &qd3)?;
    let (q4, qd4) = (q + qd3 * c[2], qd + a3 * c[2]);
    let (a4, v4) = f(3, &q4, &qd4)?;
    let w = dt / 6.0;
    Ok([
        q + (qd + qd2 * 2.0 + qd3 * 2.0 + qd4) * w,
        qd + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * w,
        (v1 + v2 * 2.0 + v3 * 2.0 + v4) * w,
    ])
}

/// [`rk4_integrate`] with the crate's errors (so that its callers' `?` need no annotation).
#[inline]
pub(crate) fn integrate<V, F>(q: &V, qd: &V, dt: f64, f: F) -> Result<[V; 3], Error>
where
    V: Copy + Add<Output = V> + Mul<f64, Output = V>,
    F: FnMut(usize, &V, &V) -> Result<(V, V), Error>,
{
    rk4_integrate(q, qd, dt, f)
}

/// The derivatives of one RK4 step, A = ∂(q, q̇)_{k+1}/∂(q, q̇)_k (6 × 6) and
/// B = ∂(q, q̇)_{k+1}/∂τ (6 × 3), τ held over the step, from the forward dynamics' derivatives
/// (F, G, H) = (∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ) at its four stages: the chain rule through the
/// stages, D q̈_i = F_i D q_i + G_i D q̇_i + H_i Dτ, D(q, q̇)_{i+1} = D(q, q̇) + c_i D(q̇_i, q̈_i),
/// D(q, q̇)_{k+1} = D(q, q̇) + dt/6 Σ_i w_i D(q̇_i, q̈_i) (w = 1, 2, 2, 1). D(q, q̇) of the
/// step's start is ((I, 0, 0), (0, I, 0)); the first two stages are written out with the
/// identity and zero blocks this leaves.
pub(crate) fn chain(dt: f64, stages: &[DynamicsDerivatives; 4]) -> (Matrix6<f64>, SMatrix<f64, 6, 3>) {
    let c = stage_factors(dt);
    let i3 = Matrix3::identity();
    // stage 1: D q_1 = (I, 0, 0), D q̇_1 = (0, I, 0)
    let (f1, g1, h1) = &stages[0];
    let a1: Blocks = [*f1, *g1, *h1];
    // stage 2: D q_2 = (I, c0 I, 0)
    let v2: Blocks = [f1 * c[0], i3 + g1 * c[0], h1 * c[0]];
    let (f2, g2, h2) = &stages[1];
    let a2: Blocks = [f2 + g2 * v2[0], f2 * c[0] + g2 * v2[1], g2 * v2[2] + h2];
    // stages 3 and 4: D q_i = D q_1 + c D q̇_{i−1}, D q̇_i = D q̇_1 + c D q̈_{i−1}
    let next = |v: &Blocks, a: &Blocks, c: f64| -> (Blocks, Blocks) {
        ([i3 + v[0] * c, v[1] * c, v[2] * c], [a[0] * c, i3 + a[1] * c, a[2] * c])
    };
    let acceleration = |(f, g, h): &DynamicsDerivatives, p: &Blocks, v: &Blocks| -> Blocks {
        [f * p[0] + g * v[0], f * p[1] + g * v[1], f * p[2] + g * v[2] + h]
    };
    let (p3, v3) = next(&v2, &a2, c[1]);
    let a3 = acceleration(&stages[2], &p3, &v3);
    let (p4, v4) = next(&v3, &a3, c[2]);
    let a4 = acceleration(&stages[3], &p4, &v4);
    let w = dt / 6.0;
    let sum =
        |b1: &Matrix3<f64>, b2: &Matrix3<f64>, b3: &Matrix3<f64>, b4: &Matrix3<f64>| (b1 + (b2 + b3) * 2.0 + b4) * w;
    let dq = [
        i3 + sum(&Matrix3::zeros(), &v2[0], &v3[0], &v4[0]),
        sum(&i3, &v2[1], &v3[1], &v4[1]),
        sum(&Matrix3::zeros(), &v2[2], &v3[2], &v4[2]),
    ];
    let dqd = [
        sum(&a1[0], &a2[0], &a3[0], &a4[0]),
        i3 + sum(&a1[1], &a2[1], &a3[1], &a4[1]),
        sum(&a1[2], &a2[2], &a3[2], &a4[2]),
    ];
    let mut a = Matrix6::zeros();
    let mut b = SMatrix::<f64, 6, 3>::zeros();
    for (rows, blocks) in [(0, &dq), (3, &dqd)] {
        a.fixed_view_mut::<3, 3>(rows, 0).copy_from(&blocks[0]);
        a.fixed_view_mut::<3, 3>(rows, 3).copy_from(&blocks[1]);
        b.fixed_view_mut::<3, 3>(rows, 0).copy_from(&blocks[2]);
    }
    (a, b)
}

/// One RK4 step and its exact derivatives ([`rk4_step_derivatives`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepDerivatives {
    /// q at the step's end
    pub q: Vector3<f64>,
    /// q̇ at the step's end
    pub qd: Vector3<f64>,
    /// A = ∂(q, q̇)_{k+1}/∂(q, q̇)_k, entry (i, j) = ∂out_i/∂in_j, states ordered (q, q̇)
    pub a: Matrix6<f64>,
    /// B = ∂(q, q̇)_{k+1}/∂τ
    pub b: SMatrix<f64, 6, 3>,
}

/// One RK4 step of length `dt` of q̈ = FD(q, q̇, τ) of `model`, τ held over it, and its exact
/// derivatives (the forward dynamics' derivatives at each stage, chained through the stages).
/// Refuses what [`Mechanism::forward_dynamics`] refuses at any of the four stages.
pub fn rk4_step_derivatives(
    plant: &Mechanism,
    model: Model,
    q: &Vector3<f64>,
    qd: &Vector3<f64>,
    tau: &Vector3<f64>,
    dt: f64,
) -> Result<StepDerivatives, Error> {
    check_dt(dt)?;
    let mut stages = [(Matrix3::zeros(), Matrix3::zeros(), Matrix3::zeros()); 4];
    let [qn, qdn, _] = integrate(q, qd, dt, |i, q, qd| {
        stages[i] = plant.forward_dynamics_derivatives(model, q, qd, tau)?;
        Ok((plant.forward_dynamics(model, q, qd, tau)?, Vector3::zeros()))
    })?;
    let (a, b) = chain(dt, &stages);
    Ok(StepDerivatives { q: qn, qd: qdn, a, b })
}

/// State of the simulated plant: actuator coordinates, their rates, and the end-effector
/// position integrated alongside (ẋ = J_xq q̇), whose eq. 1 residual measures the drift.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantState {
    /// q [m, rad, rad]
    pub q: Vector3<f64>,
    /// q̇
    pub qd: Vector3<f64>,
    /// x integrated from ẋ (m)
    pub x: Vector3<f64>,
}

impl PlantState {
    /// At rest or moving, with x from the forward kinematics of q.
    pub fn new(plant: &Mechanism, q: Vector3<f64>, qd: Vector3<f64>) -> Result<Self, Error> {
        Ok(PlantState { q, qd, x: plant.forward_kinematics(&q)? })
    }

    /// Largest |eq. 1 residual| of (q, x): how far integration has drifted off the
    /// constraints (m for the first row, m² for the other two).
    pub fn residual(&self, plant: &Mechanism) -> f64 {
        kinematics::constraint_residuals(plant.params(), &self.q, &self.x).amax()
    }
}

/// One classical RK4 step of length `dt` of the plant under a torque held constant over it.
pub fn rk4_step(
    plant: &Mechanism,
    model: Model,
    s: &PlantState,
    tau: &Vector3<f64>,
    dt: f64,
) -> Result<PlantState, Error> {
    check_dt(dt)?;
    let [q, qd, dx] = integrate(&s.q, &s.qd, dt, |_, q, qd| {
        let (_, xd, _) = plant.forward_kinematics_motion(q, qd, &Vector3::zeros())?;
        Ok((plant.forward_dynamics(model, q, qd, tau)?, xd))
    })?;
    Ok(PlantState { q, qd, x: s.x + dx })
}

/// Open-loop simulation under a torque sequence (row-major 3N, each held over one step):
/// writes the N + 1 states from `start` on (q, q̇: 3(N + 1) each) and their eq. 1 residuals.
///
/// # Panics
/// If the output slices do not hold N + 1 samples.
pub fn simulate(
    plant: &Mechanism,
    model: Model,
    start: PlantState,
    dt: f64,
    tau: &[f64],
    [q_out, qd_out]: [&mut [f64]; 2],
    residual_out: &mut [f64],
) -> Result<(), BatchError> {
    let n = tau.len() / 3;
    check_dt(dt).map_err(|error| BatchError { index: 0, input: None, error })?;
    assert!(q_out.len() == 3 * (n + 1) && qd_out.len() == 3 * (n + 1) && residual_out.len() == n + 1);
    let mut s = start;
    for i in 0..=n {
        q_out[3 * i..3 * i + 3].copy_from_slice(s.q.as_slice());
        qd_out[3 * i..3 * i + 3].copy_from_slice(s.qd.as_slice());
        residual_out[i] = s.residual(plant);
        if i < n {
            let t = Vector3::new(tau[3 * i], tau[3 * i + 1], tau[3 * i + 2]);
            s = rk4_step(plant, model, &s, &t, dt).map_err(|error| BatchError {
                index: i,
                input: Some(Input::new("q", &s.q)),
                error,
            })?;
        }
    }
    Ok(())
}
