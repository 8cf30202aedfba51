//! One batched call of N = 4000 samples of the paper's simulation 2 on one thread, at a given
//! SIMD level, for counting its instructions per sample with callgrind
//! (docs/performance.md):
//!
//! ```text
//! cargo build --release --example simd_instructions
//! valgrind --tool=callgrind --toggle-collect='*simd_instructions::call*' \
//!     target/release/examples/simd_instructions avx2 lumped
//! ```
//!
//! and divide the instructions collected by 4000. Calls: `lumped`, `distributed` (inverse
//! dynamics), `lumped-did`, `distributed-did` (the inverse dynamics' derivatives),
//! `lumped-fdd`, `distributed-fdd` (the forward dynamics', at q̈ read as torques), `ik`
//! (inverse kinematics), `floor` (read, sin/cos of q2 and q3, two square roots, write; scalar).

use std::hint::black_box;

use asymbot::paper::SIMULATION_2;
use asymbot::simd::SimdLevel;
use asymbot::trig::sin_cos;
use asymbot::{Assembly, Mechanism, Model, OnError, Params};

const N: usize = 4000;

/// The call measured (not inlined, so that callgrind can toggle on it).
#[inline(never)]
fn call(m: &Mechanism, what: &str, [q, qd, qdd]: [&[f64]; 3], x: &[f64], out: &mut [f64]) {
    let model = |name: &str| if name.starts_with("lumped") { Model::Lumped } else { Model::Distributed };
    let (a, rest) = out.split_at_mut(9 * N);
    let (b, c) = rest.split_at_mut(9 * N);
    match what {
        "lumped" | "distributed" => {
            m.inverse_dynamics_batch(model(what), [q, qd, qdd], &mut a[..3 * N], OnError::Raise).map(drop)
        }
        "lumped-did" | "distributed-did" => {
            m.inverse_dynamics_derivatives_batch(model(what), [q, qd, qdd], [a, b, c], OnError::Raise).map(drop)
        }
        "lumped-fdd" | "distributed-fdd" => {
            m.forward_dynamics_derivatives_batch(model(what), [q, qd, qdd], [a, b, c], OnError::Raise).map(drop)
        }
        "ik" => m.inverse_kinematics_batch(x, &mut a[..3 * N], Assembly::Working, OnError::Raise).map(drop),
        "floor" => {
            floor([q, qd, qdd], &mut a[..3 * N]);
            Ok(())
        }
        _ => panic!("unknown call {what}"),
    }
    .unwrap()
}

/// The floor: per sample, read q, q̇, q̈, sin/cos of q2 and q3 (the lanes' polynomial), two
/// square roots, write three values (scalar code, whatever the level: its count is the
/// scalar floor's).
fn floor([q, qd, qdd]: [&[f64]; 3], out: &mut [f64]) {
    for i in 0..q.len() / 3 {
        let r = 3 * i;
        let ([s2, s3], [c2, c3]) = sin_cos([q[r + 1], q[r + 2]]);
        let h = (0.09 - q[r] * q[r] - 0.25 * (c2 - c3) * (c2 - c3)).sqrt();
        let s = (0.0625 - (s2 - s3) * (s2 - s3)).sqrt();
        out[r] = h + qd[r] + qdd[r];
        out[r + 1] = s2 * c3 + qd[r + 1] + qdd[r + 1];
        out[r + 2] = s3 * c2 * s + qd[r + 2] + qdd[r + 2];
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let level: SimdLevel = args.next().expect("a level").parse().expect("scalar, sse2, avx2 or avx512");
    let what = args.next().unwrap_or_else(|| "lumped".into());
    let m = Mechanism::new(Params::paper()).with_simd_level(level).expect("a level this CPU has");
    let [q, qd, qdd] = SIMULATION_2.rows((0..N).map(|i| i as f64 / N as f64));
    let mut x = vec![0.0; 3 * N];
    m.forward_kinematics_batch(&q, &mut x, OnError::Raise).unwrap();
    let mut out = vec![0.0; 27 * N];
    call(&m, &what, [&q, &qd, &qdd], &x, &mut out);
    black_box(&out);
}
