//! The cost of the derivatives relative to one batched inverse dynamics, measured so that a
//! shared, noisy machine can still give it: the two calls alternate, and the best of each is
//! kept (a ratio of medians from runs minutes apart drifts with the other jobs' load).
//!
//! `cargo run --release --example derivative_ratios [-- N ROUNDS]` (default N = 1000 samples of
//! the paper's simulation 2, 300 rounds), for both models.

use std::time::Instant;

use asymbot::paper::SIMULATION_2;
use asymbot::{Mechanism, Model, OnError, Params};

fn main() {
    let mut args = std::env::args().skip(1).map(|a| a.parse::<usize>().expect("N and ROUNDS are integers"));
    let n = args.next().unwrap_or(1000);
    let rounds = args.next().unwrap_or(300);
    let m = Mechanism::new(Params::paper());
    let [q, qd, qdd] = SIMULATION_2.rows((0..n).map(|i| i as f64 / n as f64));
    let mut tau = vec![0.0; 3 * n];
    let [mut a, mut b, mut c] = [vec![0.0; 9 * n], vec![0.0; 9 * n], vec![0.0; 9 * n]];
    println!("N = {n}, best of {rounds} alternating rounds, per sample");
    for model in Model::ALL {
        let mut best = [f64::INFINITY; 3];
        for _ in 0..rounds {
            let t = Instant::now();
            m.inverse_dynamics_batch(model, [&q, &qd, &qdd], &mut tau, OnError::Raise).unwrap();
            best[0] = best[0].min(t.elapsed().as_secs_f64());
            let t = Instant::now();
            m.inverse_dynamics_derivatives_batch(model, [&q, &qd, &qdd], [&mut a, &mut b, &mut c], OnError::Raise)
                .unwrap();
            best[1] = best[1].min(t.elapsed().as_secs_f64());
            // q̈ read as torques: any finite τ has a forward dynamics
            let t = Instant::now();
            m.forward_dynamics_derivatives_batch(model, [&q, &qd, &qdd], [&mut a, &mut b, &mut c], OnError::Raise)
                .unwrap();
            best[2] = best[2].min(t.elapsed().as_secs_f64());
        }
        let ns = |s: f64| s * 1e9 / n as f64;
        println!(
            "{model}: inverse dynamics {:.1} ns, its derivatives {:.1} ns ({:.2} x), the forward dynamics' {:.1} ns ({:.2} x)",
            ns(best[0]),
            ns(best[1]),
            best[1] / best[0],
            ns(best[2]),
            best[2] / best[0],
        );
    }
}
