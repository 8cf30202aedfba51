//! Every batched call's time a sample on one thread at the SIMD level in use (`ASYMBOT_SIMD`
//! forces one), the calls alternating round by round and the best round of each kept, so that
//! a shared, noisy machine can still compare two builds or two levels.
//!
//! `cargo run --release --example batched_calls [-- N ROUNDS]` (default N = 1000 samples of
//! the paper's simulation 2, 200 rounds; from N = 4096 on the batches use every core); prints
//! one line per call, in ns a sample.

use std::time::Instant;

use asymbot::paper::SIMULATION_2;
use asymbot::{Assembly, Mechanism, Model, OnError, Params};

fn main() {
    let mut args = std::env::args().skip(1).map(|a| a.parse::<usize>().expect("N and ROUNDS are integers"));
    let n = args.next().unwrap_or(1000);
    let rounds = args.next().unwrap_or(200);
    let m = Mechanism::new(Params::paper());
    let [q, qd, qdd] = SIMULATION_2.rows((0..n).map(|i| i as f64 / n as f64));
    let mut x = vec![0.0; 3 * n];
    m.forward_kinematics_batch(&q, &mut x, OnError::Raise).unwrap();
    let mut o: Vec<Vec<f64>> = (0..6).map(|_| vec![0.0; 48 * n]).collect();
    let (l, d) = (Model::Lumped, Model::Distributed);
    type Call<'a> = (&'a str, Box<dyn Fn(&mut [Vec<f64>]) + 'a>);
    macro_rules! call {
        ($name:expr, |$o:ident| $body:expr) => {
            (
                $name,
                Box::new(|$o: &mut [Vec<f64>]| {
                    $body.unwrap();
                }) as Box<dyn Fn(&mut [Vec<f64>])>,
            )
        };
    }
    let (q, qd, qdd, x) = (&q[..], &qd[..], &qdd[..], &x[..]);
    let calls: Vec<Call<'_>> = vec![
        call!("forward kinematics", |o| m.forward_kinematics_batch(q, &mut o[0][..3 * n], OnError::Raise)),
        call!("forward kinematics with rates", |o| {
            let [a, b, c, ..] = o else { unreachable!() };
            m.forward_kinematics_motion_batch(
                [q, qd, qdd],
                [&mut a[..3 * n], &mut b[..3 * n], &mut c[..3 * n]],
                OnError::Raise,
            )
        }),
        call!("inverse kinematics", |o| m.inverse_kinematics_batch(
            x,
            &mut o[0][..3 * n],
            Assembly::Working,
            OnError::Raise
        )),
        call!("jacobians", |o| {
            let [a, b, ..] = o else { unreachable!() };
            m.jacobians_batch(q, &mut a[..9 * n], &mut b[..9 * n], OnError::Raise)
        }),
        call!("margins", |o| m.margins_batch(q, &mut o[0][..4 * n], OnError::Raise)),
        call!("task Jacobian", |o| m.task_jacobian_batch(q, &mut o[0][..9 * n], OnError::Raise)),
        call!("inverse dynamics, lumped", |o| m.inverse_dynamics_batch(
            l,
            [q, qd, qdd],
            &mut o[0][..3 * n],
            OnError::Raise
        )),
        call!("inverse dynamics, distributed", |o| m.inverse_dynamics_batch(
            d,
            [q, qd, qdd],
            &mut o[0][..3 * n],
            OnError::Raise
        )),
        call!("mass matrix", |o| m.mass_matrix_batch(l, q, &mut o[0][..9 * n], OnError::Raise)),
        call!("bias forces", |o| m.bias_forces_batch(l, [q, qd], &mut o[0][..3 * n], OnError::Raise)),
        call!("dynamics terms", |o| {
            let [a, b, ..] = o else { unreachable!() };
            m.dynamics_terms_batch(l, [q, qd], [&mut a[..9 * n], &mut b[..3 * n]], OnError::Raise)
        }),
        call!("forward dynamics", |o| m.forward_dynamics_batch(l, [q, qd, qdd], &mut o[0][..3 * n], OnError::Raise)),
        call!("regressor", |o| m.regressor_batch(l, [q, qd, qdd], &mut o[0][..48 * n], OnError::Raise)),
        call!("inverse dynamics derivatives, lumped", |o| {
            let [a, b, c, ..] = o else { unreachable!() };
            m.inverse_dynamics_derivatives_batch(
                l,
                [q, qd, qdd],
                [&mut a[..9 * n], &mut b[..9 * n], &mut c[..9 * n]],
                OnError::Raise,
            )
        }),
        call!("forward dynamics derivatives, lumped", |o| {
            let [a, b, c, ..] = o else { unreachable!() };
            m.forward_dynamics_derivatives_batch(
                l,
                [q, qd, qdd],
                [&mut a[..9 * n], &mut b[..9 * n], &mut c[..9 * n]],
                OnError::Raise,
            )
        }),
        call!("kinematics derivatives", |o| {
            let [a, b, c, d, e, f] = o else { unreachable!() };
            let outs = [a, b, c, d, e, f].map(|v| &mut v[..9 * n]);
            m.kinematics_derivatives_batch([q, qd, qdd], outs, OnError::Raise)
        }),
    ];
    let mut best = vec![f64::INFINITY; calls.len()];
    for _ in 0..rounds {
        for ((_, f), b) in calls.iter().zip(&mut best) {
            let t = Instant::now();
            f(&mut o);
            *b = b.min(t.elapsed().as_secs_f64());
        }
    }
    println!("N = {n}, SIMD level {}, best of {rounds} alternating rounds, ns a sample", m.simd_level());
    for ((name, _), b) in calls.iter().zip(&best) {
        println!("{name:40} {:7.1}", b * 1e9 / n as f64);
    }
}
