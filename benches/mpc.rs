//! Criterion benchmarks of the model predictive controller on the closed loop of
//! docs/mpc.md (`tests/support/mpc_loop.rs`): the time-optimal Adept cycle planned at 90 %
//! of the limits (60 N, 15 N·m, 15 N·m) for the nominal robot, sampled at 1 kHz, tracked on
//! the distributed plant carrying 0.1 kg the controller does not know. `step` is one control
//! period of that loop at horizon 20 (and the percentiles of every step of whole cycles,
//! printed); `solve` is a cold solve to tol = 1e-10 at horizons 10, 20, 50 and 100 from
//! states 1 mm and 5 mrad off the plan along it. Run with `cargo bench --bench mpc`.

use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::Vector3;

#[path = "../tests/support/adept.rs"]
mod adept;
#[path = "../tests/support/mpc_loop.rs"]
mod mpc_loop;

use mpc_loop::{window, Loop};

fn step(c: &mut Criterion) {
    let mut g = c.benchmark_group("mpc");
    let mut l = Loop::new(20);
    // the percentiles over whole cycles
    let mut times: Vec<Duration> = (0..5 * l.n).map(|_| l.period()).collect();
    times.sort();
    let at = |p: f64| times[((times.len() - 1) as f64 * p).round() as usize].as_secs_f64() * 1e6;
    let mean = times.iter().sum::<Duration>().as_secs_f64() * 1e6 / times.len() as f64;
    eprintln!(
        "mpc step, horizon 20, {} steps: p50 {:.1} us, p99 {:.1} us, max {:.1} us, mean {mean:.1} us",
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
                    let reference = window(&l.r, k, horizon);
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
