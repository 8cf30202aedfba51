//! Criterion benchmarks of the time-optimal planner on the Adept cycle of README.md (1000
//! grid points, `asymbot::plan::path`): building the path and its grid, one plan (inverse
//! kinematics, Jacobians and three inverse-dynamics evaluations per grid point, TOPP-RA), and
//! a batch of translated copies as the cycle-time map plans them. Run with
//! `cargo bench --bench plan`.

use std::hint::black_box;

use asymbot::plan::path::{adept_cycle, Axis, BLEND_SHARE};
use asymbot::plan::{durations, Limits, MarginLimits, Planner};
use asymbot::{Mechanism, Model, OnError, Params};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use nalgebra::Vector3;

#[path = "../tests/support/adept.rs"]
mod adept;

fn plan(c: &mut Criterion) {
    let f = adept::fixture();
    let mech = Mechanism::new(Params::paper());
    let mut g = c.benchmark_group("plan");
    let at = Vector3::new(-0.1525, 0.0, 0.32);
    g.bench_function("adept_cycle_and_grid_1000", |b| {
        b.iter(|| adept_cycle(black_box(at), Axis::X1, 0.025, 0.305, 0.01).unwrap().grid(1000, BLEND_SHARE).unwrap())
    });
    for model in [Model::Lumped, Model::Distributed] {
        let limits = Limits::efforts(f.tau_max).unwrap();
        let mut p = Planner::new(mech, model, limits, MarginLimits::default());
        g.bench_function(format!("adept_cycle_1000_{model}"), |b| b.iter(|| p.plan(black_box(&f.path())).unwrap()));
    }
    let p = Planner::new(mech, Model::Distributed, Limits::efforts(f.tau_max).unwrap(), MarginLimits::default());
    g.sample_size(10);
    for k in [64usize, 1024] {
        // copies of the cycle 0.1 mm apart along x2
        let offsets: Vec<f64> = (0..k).flat_map(|i| [0.0, 1e-4 * i as f64, 0.0]).collect();
        let mut times = vec![0.0; k];
        g.throughput(Throughput::Elements(k as u64));
        g.bench_with_input(BenchmarkId::new("durations", k), &k, |b, _| {
            b.iter(|| durations(&p, &f.path(), &offsets, &mut times, OnError::Raise).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, plan);
criterion_main!(benches);
