//! Criterion benchmarks of the model predictive controller on the closed loop of
//! docs/mpc.md: the time-optimal Adept cycle of `tests/support/adept.rs` planned at 90 %
//! of the limits (60 N, 15 N·m, 15 N·m) for the nominal robot, sampled at 1 kHz, tracked on
//! the distributed plant carrying 0.1 kg the controller does not know. `step` is one control
//! period of that loop at horizon 20 (and the percentiles of every step of whole cycles,
//! printed); `solve` is a cold solve to tol = 1e-10 at horizons 10, 20, 50 and 100 from
//! states 1 mm and 5 mrad off the plan along it. Run with `cargo bench --bench mpc`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use asymbot::control::{rk4_step, Mpc, MpcSettings, PlantState, Reference};
use asymbot::plan::{Limits, MarginLimits, Planner};
use asymbot::{Mechanism, Model, Params, RawParams};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::Vector3;

#[path = "../tests/support/adept.rs"]
mod adept;

const DT: f64 = 1e-3;
const PAYLOAD: f64 = 0.1;

/// The plan sampled at 1 kHz (q, q̇, τ, row-major), with `extra` samples held after its end.
fn reference(mech: &Mechanism, extra: usize) -> ([Vec<f64>; 3], usize) {
    let f = adept::fixture();
    let limits = Limits::efforts(f.tau_max.map(|t| 0.9 * t)).unwrap();
    let mut p = Planner::new(*mech, Model::Distributed, limits, MarginLimits::default());
    let duration = p.plan(&f.path()).unwrap();
    let n = (duration / DT).ceil() as usize + 1;
    (adept::sampled(&f, mech, Model::Distributed, &p, DT, n + extra), n)
}

/// The closed loop: the MPC's state and the plant's, along the reference.
struct Loop {
    mpc: Mpc,
    plant: Mechanism,
    r: [Vec<f64>; 3],
    n: usize,
    k: usize,
    s: PlantState,
}

impl Loop {
    fn new(horizon: usize) -> Self {
        let mech = Mechanism::new(Params::paper());
        let plant = Mechanism::new(Params::new(RawParams { M: PAYLOAD, ..Params::paper().raw() }).unwrap());
        let (r, n) = reference(&mech, horizon + 1);
        let settings = MpcSettings::new(mech, Model::Distributed, DT, horizon, Vector3::new(60.0, 15.0, 15.0));
        let mpc = Mpc::new(settings).unwrap();
        let s = PlantState::new(&plant, Vector3::from_row_slice(&r[0][..3]), Vector3::zeros()).unwrap();
        Loop { mpc, plant, r, n, k: 0, s }
    }

    /// One control period: the MPC's step (timed) and the plant's; back to the start after
    /// the cycle.
    fn period(&mut self) -> Duration {
        if self.k == self.n {
            self.k = 0;
            self.mpc.reset();
            self.s = PlantState::new(&self.plant, Vector3::from_row_slice(&self.r[0][..3]), Vector3::zeros()).unwrap();
        }
        let (k, h) = (self.k, self.mpc.settings().horizon);
        let reference = Reference {
            q: &self.r[0][3 * k..3 * (k + h + 1)],
            qd: &self.r[1][3 * k..3 * (k + h + 1)],
            tau: Some(&self.r[2][3 * k..3 * (k + h)]),
        };
        let start = Instant::now();
        let tau = self.mpc.step(black_box(&self.s.q), black_box(&self.s.qd), &reference).unwrap();
        let took = start.elapsed();
        self.s = rk4_step(&self.plant, Model::Distributed, &self.s, &tau, DT).unwrap();
        self.k += 1;
        took
    }
}

fn step(c: &mut Criterion) {
    let mut g = c.benchmark_group("mpc");
    let mut l = Loop::new(20);
    // the percentiles over whole cycles
    let mut times: Vec<Duration> = (0..5 * l.n).map(|_| l.period()).collect();
    times.sort();
    let at = |p: f64| times[((times.len() - 1) as f64 * p).round() as usize].as_secs_f64() * 1e6;
    eprintln!(
        "mpc step, horizon 20, {} steps: p50 {:.1} us, p99 {:.1} us, max {:.1} us",
        times.len(),
        at(0.5),
        at(0.99),
        at(1.0)
    );
    g.bench_function("step/horizon_20", |b| b.iter_custom(|iters| (0..iters).map(|_| l.period()).sum()));
    g.finish();
}

fn solve(c: &mut Criterion) {
    let mut g = c.benchmark_group("mpc/solve");
    g.sample_size(20);
    for horizon in [10usize, 20, 50, 100] {
        let l = Loop::new(horizon);
        let mut mpc = l.mpc.clone();
        let starts = [50, 150, 250, 350];
        let off = Vector3::new(1e-3, 5e-3, -5e-3);
        let mut iterations = Vec::new();
        g.bench_with_input(BenchmarkId::from_parameter(horizon), &horizon, |b, _| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for i in 0..iters as usize {
                    let k = starts[i % starts.len()];
                    let reference = Reference {
                        q: &l.r[0][3 * k..3 * (k + horizon + 1)],
                        qd: &l.r[1][3 * k..3 * (k + horizon + 1)],
                        tau: Some(&l.r[2][3 * k..3 * (k + horizon)]),
                    };
                    let q = Vector3::from_row_slice(&l.r[0][3 * k..3 * k + 3]) + off;
                    let qd = Vector3::from_row_slice(&l.r[1][3 * k..3 * k + 3]);
                    let start = Instant::now();
                    let sol = mpc.solve(&q, &qd, &reference, 100, 1e-10).unwrap();
                    total += start.elapsed();
                    iterations.push((sol.iterations, sol.converged));
                }
                total
            })
        });
        if iterations.is_empty() {
            continue; // filtered out on the command line: nothing was solved
        }
        let converged = iterations.iter().filter(|(_, c)| *c).count();
        let mean = iterations.iter().map(|(i, _)| *i as f64).sum::<f64>() / iterations.len() as f64;
        eprintln!(
            "mpc solve, horizon {horizon}: {mean:.1} iterations on average, {converged} of {} converged",
            iterations.len()
        );
    }
    g.finish();
}

criterion_group!(benches, step, solve);
criterion_main!(benches);
