//! A 10 kHz computed-torque loop over the paper's simulation 2 (eq. 16–18, k = 10, 25, 35,
//! 1 s) against a simulated plant (distributed-mass model, RK4, zero-order hold).
//! Prints the controller step's p50, p99 and worst time and the tracking error, for a
//! controller built on the lumped model and one built on the distributed model.
//!
//! `cargo run --release --example control_loop`

use std::f64::consts::PI;
use std::time::Instant;

use asymbot::control::{rk4_step, ComputedTorque, PlantState};
use asymbot::nalgebra::Vector3;
use asymbot::paper::SIMULATION_2;
use asymbot::{Mechanism, Model, Params};

fn main() -> Result<(), asymbot::Error> {
    let rate = 10_000.0;
    let dt = 1.0 / rate;
    let steps = rate as usize; // 1 s
    let mech = Mechanism::new(Params::paper());
    println!("computed-torque loop at {rate} Hz over simulation 2 (1 s), plant: distributed model, RK4");
    println!("| controller model | p50 step [ns] | p99 step [ns] | worst step [ns] | max |e| q1 [m] | max |e| q2 [rad] | max |e| q3 [rad] | max eq.1 drift [m^2] |");
    println!("|---|---|---|---|---|---|---|---|");
    for ctrl_model in [Model::Lumped, Model::Distributed] {
        let ctrl = ComputedTorque::critically_damped(mech, ctrl_model, 2.0 * PI * 20.0)?;
        let (q0, qd0, _) = SIMULATION_2.at(0.0);
        let mut plant = PlantState::new(&mech, q0, qd0)?;
        let mut times = Vec::with_capacity(steps);
        let (mut err, mut drift) = (Vector3::<f64>::zeros(), 0.0f64);
        for i in 0..steps {
            let (qr, qdr, qddr) = SIMULATION_2.at(i as f64 * dt);
            err = err.sup(&(plant.q - qr).abs());
            drift = drift.max(plant.residual(&mech));
            let start = Instant::now();
            let tau = ctrl.step(&plant.q, &plant.qd, &qr, &qdr, &qddr)?;
            times.push(start.elapsed().as_nanos() as u64);
            plant = rk4_step(&mech, Model::Distributed, &plant, &tau, dt)?;
        }
        times.sort_unstable();
        println!(
            "| {ctrl_model:?} | {} | {} | {} | {:.3e} | {:.3e} | {:.3e} | {:.1e} |",
            times[times.len() / 2],
            times[times.len() * 99 / 100],
            times[times.len() - 1],
            err[0],
            err[1],
            err[2],
            drift
        );
    }
    Ok(())
}
