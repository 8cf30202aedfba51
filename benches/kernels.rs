//! Criterion benchmarks of the core: scalar calls and batched kernels per sample (inverse
//! dynamics, the regressor of identification, the derivatives of the inverse and forward
//! dynamics, side by side), and a floor (read a sample, the unavoidable sin/cos and square
//! roots, write three outputs); per SIMD level (`simd/<level>/...`), batched inverse
//! dynamics at N = 1e3 on one thread and N = 1e6 on one and on all threads, the floor
//! vectorised at that level, and inverse kinematics.
//! Run with `cargo bench`; per-sample figures are the reported time divided by N
//! (criterion prints them as throughput in elements/s).

use std::f64::consts::FRAC_PI_4;
use std::hint::black_box;
use std::time::Duration;

use asymbot::batch::{map_rows, PARALLEL_THRESHOLD};
use asymbot::paper::SIMULATION_2;
use asymbot::simd::SimdLevel;
use asymbot::trig::sin_cos;
use asymbot::{Assembly, Mechanism, Model, OnError, Params};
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

/// The floor on `L` lanes: per group of L samples, load q, q̇, q̈, the lanes' sin/cos of q2
/// and q3, two square roots, store three outputs (the same arithmetic as [`floor`]).
#[inline(always)]
fn floor_lanes<const L: usize>(q: &[f64], qd: &[f64], qdd: &[f64], out: &mut [f64]) {
    for (i, o) in out.chunks_exact_mut(3 * L).enumerate() {
        let at = |a: &[f64], k: usize| -> [f64; L] { std::array::from_fn(|j| a[3 * (L * i + j) + k]) };
        let (q0, q1, q2) = (at(q, 0), at(q, 1), at(q, 2));
        let ((s2, c2), (s3, c3)) = (sin_cos(q1), sin_cos(q2));
        for j in 0..L {
            let h = (0.09 - q0[j] * q0[j] - 0.25 * (c2[j] - c3[j]) * (c2[j] - c3[j])).sqrt();
            let s = (0.0625 - (s2[j] - s3[j]) * (s2[j] - s3[j])).sqrt();
            let r = 3 * (L * i + j);
            o[3 * j] = h + qd[r] + qdd[r];
            o[3 * j + 1] = s2[j] * c3[j] + qd[r + 1] + qdd[r + 1];
            o[3 * j + 2] = s3[j] * c2[j] * s + qd[r + 2] + qdd[r + 2];
        }
    }
}

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
#[target_feature(enable = "avx2,fma")]
unsafe fn floor_avx2(q: &[f64], qd: &[f64], qdd: &[f64], out: &mut [f64]) {
    floor_lanes::<4>(q, qd, qdd, out)
}

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
#[target_feature(enable = "avx2,fma,avx512f,avx512dq,avx512vl")]
unsafe fn floor_avx512(q: &[f64], qd: &[f64], qdd: &[f64], out: &mut [f64]) {
    floor_lanes::<8>(q, qd, qdd, out)
}

/// The floor vectorised at `level` (N a multiple of 8).
fn floor_at(level: SimdLevel, q: &[f64], qd: &[f64], qdd: &[f64], out: &mut [f64]) {
    assert!(level.available());
    match level {
        SimdLevel::Scalar => floor_lanes::<1>(q, qd, qdd, out),
        // SAFETY: the CPU has AVX2 and FMA (SimdLevel::available's run-time detection, asserted)
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        SimdLevel::Avx2 => unsafe { floor_avx2(q, qd, qdd, out) },
        // SAFETY: the CPU has AVX-512F/DQ/VL, AVX2 and FMA (SimdLevel::available, asserted)
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        SimdLevel::Avx512 => unsafe { floor_avx512(q, qd, qdd, out) },
        // Sse2, and elsewhere than on x86 the levels that never are available
        _ => floor_lanes::<4>(q, qd, qdd, out),
    }
}

/// Per SIMD level: batched inverse dynamics at N = 1e3 (one thread) and N = 1e6 (one thread
/// and all threads), the floor vectorised at that level, and batched inverse kinematics.
fn levels(c: &mut Criterion) {
    let one_thread = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let mut g = c.benchmark_group("simd");
    g.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    for level in SimdLevel::ALL.into_iter().filter(|l| l.available()) {
        let m = Mechanism::new(Params::paper()).with_simd_level(level).unwrap();
        for n in [1_000usize, 1_000_000] {
            let (q, qd, qdd) = sim2(n);
            let mut out = vec![0.0; 3 * n];
            g.throughput(Throughput::Elements(n as u64));
            g.bench_with_input(BenchmarkId::new(format!("{level}/floor"), n), &n, |b, _| {
                b.iter(|| floor_at(level, &q, &qd, &qdd, &mut out))
            });
            for (name, model) in [("lumped", Model::Lumped), ("distributed", Model::Distributed)] {
                let id =
                    |out: &mut [f64]| m.inverse_dynamics_batch(model, [&q, &qd, &qdd], out, OnError::Raise).unwrap();
                // below PARALLEL_THRESHOLD the call stays on this thread (no hand-off to a pool)
                g.bench_with_input(BenchmarkId::new(format!("{level}/{name}_1_thread"), n), &n, |b, _| {
                    if n < PARALLEL_THRESHOLD {
                        b.iter(|| id(&mut out))
                    } else {
                        b.iter(|| one_thread.install(|| id(&mut out)))
                    }
                });
                if n >= PARALLEL_THRESHOLD {
                    g.bench_with_input(BenchmarkId::new(format!("{level}/{name}_all_threads"), n), &n, |b, _| {
                        b.iter(|| id(&mut out))
                    });
                }
            }
            if n == 1_000 {
                let mut x = vec![0.0; 3 * n];
                m.forward_kinematics_batch(&q, &mut x, OnError::Raise).unwrap();
                g.bench_with_input(BenchmarkId::new(format!("{level}/inverse_kinematics"), n), &n, |b, _| {
                    b.iter(|| m.inverse_kinematics_batch(&x, &mut out, Assembly::Working, OnError::Raise).unwrap())
                });
            }
        }
    }
    g.finish();
}

criterion_group!(benches, scalar, batched, levels);
criterion_main!(benches);
