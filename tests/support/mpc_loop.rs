//! The closed loop of docs/mpc.md, shared by `benches/mpc.rs` and
//! `examples/mpc_instructions.rs`: the time-optimal Adept cycle planned at 90 % of the limits
//! (60 N, 15 N·m, 15 N·m) for the nominal robot, sampled at 1 kHz, tracked by the MPC at
//! horizon `horizon` on the distributed plant carrying 0.1 kg the controller does not know.
//! Needs `adept` (tests/support/adept.rs) as a module of the crate root.

use std::time::{Duration, Instant};

use asymbot::control::{rk4_step, Mpc, MpcSettings, PlantState, Reference};
use asymbot::plan::{Limits, MarginLimits, Planner};
use asymbot::{Mechanism, Model, Params, RawParams};
use nalgebra::Vector3;

use crate::adept;

/// The control period (s).
pub const DT: f64 = 1e-3;
/// The payload the controller does not know (kg).
pub const PAYLOAD: f64 = 0.1;

/// The plan sampled at 1 kHz (q, q̇, τ, row-major), with `extra` samples held after its end,
/// and its samples within the cycle.
fn reference(mech: &Mechanism, extra: usize) -> ([Vec<f64>; 3], usize) {
    let f = adept::fixture();
    let limits = Limits::efforts(f.tau_max.map(|t| 0.9 * t)).unwrap();
    let mut p = Planner::new(*mech, Model::Distributed, limits, MarginLimits::default());
    let duration = p.plan(&f.path()).unwrap();
    let n = (duration / DT).ceil() as usize + 1;
    (adept::sampled(&f, mech, Model::Distributed, &p, DT, n + extra), n)
}

/// The reference `r` (q, q̇, τ row-major) from sample k on, for horizon h.
pub fn window(r: &[Vec<f64>; 3], k: usize, h: usize) -> Reference<'_> {
    Reference {
        q: &r[0][3 * k..3 * (k + h + 1)],
        qd: &r[1][3 * k..3 * (k + h + 1)],
        tau: Some(&r[2][3 * k..3 * (k + h)]),
    }
}

/// One [`Mpc::step`], not inlined so that callgrind can count its instructions
/// (`--toggle-collect='*mpc_loop::step*'`).
#[inline(never)]
pub fn step(mpc: &mut Mpc, q: &Vector3<f64>, qd: &Vector3<f64>, reference: &Reference<'_>) -> Vector3<f64> {
    mpc.step(q, qd, reference).unwrap()
}

/// The closed loop: the MPC's state and the plant's, along the reference.
pub struct Loop {
    pub mpc: Mpc,
    plant: Mechanism,
    /// the reference (q, q̇, τ row-major), held `horizon + 1` samples after the cycle
    pub r: [Vec<f64>; 3],
    /// the samples of the cycle
    pub n: usize,
    k: usize,
    s: PlantState,
}

impl Loop {
    pub fn new(horizon: usize) -> Self {
        let mech = Mechanism::new(Params::paper());
        let plant = Mechanism::new(Params::new(RawParams { M: PAYLOAD, ..Params::paper().raw() }).unwrap());
        let (r, n) = reference(&mech, horizon + 1);
        let settings = MpcSettings::new(mech, Model::Distributed, DT, horizon, Vector3::new(60.0, 15.0, 15.0));
        let mpc = Mpc::new(settings).unwrap();
        let s = PlantState::new(&plant, Vector3::from_row_slice(&r[0][..3]), Vector3::zeros()).unwrap();
        Loop { mpc, plant, r, n, k: 0, s }
    }

    /// One control period: the MPC's step (timed) and the plant's; back to the start, at
    /// rest and with the warm start forgotten, after the cycle.
    pub fn period(&mut self) -> Duration {
        if self.k == self.n {
            self.k = 0;
            self.mpc.reset();
            self.s = PlantState::new(&self.plant, Vector3::from_row_slice(&self.r[0][..3]), Vector3::zeros()).unwrap();
        }
        let (k, h) = (self.k, self.mpc.settings().horizon);
        let reference = window(&self.r, k, h);
        let start = Instant::now();
        let tau = step(&mut self.mpc, &self.s.q, &self.s.qd, &reference);
        let took = start.elapsed();
        self.s = rk4_step(&self.plant, Model::Distributed, &self.s, &tau, DT).unwrap();
        self.k += 1;
        took
    }
}
