//! Criterion benchmarks of the core: scalar calls and batched kernels per sample (inverse
//! dynamics, the regressor of identification, the derivatives of the inverse and forward
//! dynamics, side by side), and a floor (read a sample, the unavoidable sin/cos and square
//! roots, write three outputs).
//! Run with `cargo bench`; per-sample figures are the reported time divided by N
//! (criterion prints them as throughput in elements/s).

use std::f64::consts::FRAC_PI_4;
use std::hint::black_box;

use asymbot::paper::SIMULATION_2;
use asymbot::{batch::map_rows, Mechanism, Model, OnError, Params};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use nalgebra::Vector3;

/// N samples of simulation 2 of the paper (eq. 16–18, k = 10, 25, 35), t over 1 s.
fn sim2(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let [q, qd, qdd] = SIMULATION_2.rows((0..n).map(|i| i as f64 / n as f64));
    (q, qd, qdd)
}

/// The floor: per sample, read q, q̇, q̈, compute sin and cos of q2 and q3, the square root
/// of the forward kinematics and that of the parallelogram, write three outputs.
fn floor(q: &[f64], qd: &[f64], qdd: &[f64], out: &mut [f64]) {
    map_rows([q, qd, qdd], out, |[q, qd, qdd]| {
        let (s2, c2) = q[1].sin_cos();
        let (s3, c3) = q[2].sin_cos();
        let h = (0.09 - q[0] * q[0] - 0.25 * (c2 - c3) * (c2 - c3)).sqrt();
        let s = (0.0625 - (s2 - s3) * (s2 - s3)).sqrt();
        Ok([h + qd[0] + qdd[0], s2 * c3 + qd[1] + qdd[1], s3 * c2 * s + qd[2] + qdd[2]])
    })
    .unwrap()
}

fn scalar(c: &mut Criterion) {
    let m = Mechanism::new(Params::paper());
    let q = Vector3::new(0.05, FRAC_PI_4 + 0.1, FRAC_PI_4 - 0.2);
    let (qd, qdd) = (Vector3::new(0.3, -1.0, 2.0), Vector3::new(-3.0, 40.0, -60.0));
    let mut g = c.benchmark_group("scalar");
    g.bench_function("forward_kinematics", |b| b.iter(|| m.forward_kinematics(black_box(&q)).unwrap()));
    for (name, model) in [("lumped", Model::Lumped), ("distributed", Model::Distributed)] {
        g.bench_function(format!("inverse_dynamics_{name}"), |b| {
            b.iter(|| m.inverse_dynamics(model, black_box(&q), black_box(&qd), black_box(&qdd)).unwrap())
        });
    }
    g.bench_function("mass_matrix_lumped", |b| b.iter(|| m.mass_matrix(Model::Lumped, black_box(&q)).unwrap()));
    g.bench_function("inverse_dynamics_derivatives_lumped", |b| {
        b.iter(|| {
            m.inverse_dynamics_derivatives(Model::Lumped, black_box(&q), black_box(&qd), black_box(&qdd)).unwrap()
        })
    });
    g.finish();
}

fn batched(c: &mut Criterion) {
    let m = Mechanism::new(Params::paper());
    let mut g = c.benchmark_group("batched");
    g.sample_size(10);
    for n in [1_000usize, 100_000, 1_000_000] {
        let (q, qd, qdd) = sim2(n);
        let mut out = vec![0.0; 3 * n];
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("floor", n), &n, |b, _| b.iter(|| floor(&q, &qd, &qdd, &mut out)));
        g.bench_with_input(BenchmarkId::new("forward_kinematics", n), &n, |b, _| {
            b.iter(|| m.forward_kinematics_batch(&q, &mut out, OnError::Raise).unwrap())
        });
        let mut y = vec![0.0; 48 * n];
        for (name, model) in [("lumped", Model::Lumped), ("distributed", Model::Distributed)] {
            g.bench_with_input(BenchmarkId::new(format!("inverse_dynamics_{name}"), n), &n, |b, _| {
                b.iter(|| m.inverse_dynamics_batch(model, [&q, &qd, &qdd], &mut out, OnError::Raise).unwrap())
            });
            g.bench_with_input(BenchmarkId::new(format!("regressor_{name}"), n), &n, |b, _| {
                b.iter(|| m.regressor_batch(model, [&q, &qd, &qdd], &mut y, OnError::Raise).unwrap())
            });
            if n == 100_000 {
                continue;
            }
            // all the derivatives: ∂τ/∂q, ∂τ/∂q̇, ∂τ/∂q̈ (and ∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ at τ = the
            // inputs' q̈ read as torques)
            let mut d = [vec![0.0; 9 * n], vec![0.0; 9 * n], vec![0.0; 9 * n]];
            g.bench_with_input(BenchmarkId::new(format!("inverse_dynamics_derivatives_{name}"), n), &n, |b, _| {
                b.iter(|| {
                    let [x, y, z] = &mut d;
                    m.inverse_dynamics_derivatives_batch(model, [&q, &qd, &qdd], [x, y, z], OnError::Raise).unwrap()
                })
            });
            g.bench_with_input(BenchmarkId::new(format!("forward_dynamics_derivatives_{name}"), n), &n, |b, _| {
                b.iter(|| {
                    let [x, y, z] = &mut d;
                    m.forward_dynamics_derivatives_batch(model, [&q, &qd, &qdd], [x, y, z], OnError::Raise).unwrap()
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, scalar, batched);
criterion_main!(benches);
