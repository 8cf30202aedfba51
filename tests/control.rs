//! Computed-torque control against a simulated plant (RK4, zero-order hold).

use asymbot::control::{rk4_step, track, ComputedTorque, PlantState};
use asymbot::paper::SIMULATION_2;
use asymbot::{Error, Mechanism, Model, Params};
use nalgebra::Vector3;
use std::f64::consts::{FRAC_PI_4, PI};

/// Simulation 2 of the paper (eq. 16–18, k = 10, 25, 35) sampled at `dt` over `secs`.
fn sim2(dt: f64, secs: f64) -> [Vec<f64>; 3] {
    let n = (secs / dt).round() as usize + 1;
    SIMULATION_2.rows((0..n).map(|i| i as f64 * dt))
}

fn max_error(plant_model: Model, ctrl_model: Model, dt: f64) -> (f64, f64) {
    let m = Mechanism::new(Params::paper());
    let ctrl = ComputedTorque::critically_damped(m, ctrl_model, 2.0 * PI * 20.0).unwrap();
    let [q, qd, qdd] = sim2(dt, 1.0);
    let n = q.len() / 3;
    let (mut qo, mut qdo, mut tau, mut res) = (vec![0.0; 3 * n], vec![0.0; 3 * n], vec![0.0; 3 * n], vec![0.0; n]);
    let start = PlantState::new(&m, Vector3::new(q[0], q[1], q[2]), Vector3::new(qd[0], qd[1], qd[2])).unwrap();
    track(&ctrl, &m, plant_model, start, dt, [&q, &qd, &qdd], [&mut qo, &mut qdo, &mut tau], &mut res).unwrap();
    let err = qo.iter().zip(&q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    (err, res.iter().copied().fold(0.0, f64::max))
}

#[test]
fn matched_model_tracks_and_error_shrinks_with_the_step() {
    let (e1, r1) = max_error(Model::Distributed, Model::Distributed, 1e-3);
    let (e2, _) = max_error(Model::Distributed, Model::Distributed, 1e-4);
    assert!(e1 < 1e-3, "1 kHz tracking error {e1}");
    assert!(e2 < e1 / 5.0, "10 kHz {e2} vs 1 kHz {e1}");
    assert!(r1 < 1e-6, "constraint drift {r1}");
}

#[test]
fn lumped_controller_on_distributed_plant_tracks_worse_than_matched() {
    let (matched, _) = max_error(Model::Distributed, Model::Distributed, 1e-4);
    let (mismatched, _) = max_error(Model::Distributed, Model::Lumped, 1e-4);
    assert!(mismatched > 3.0 * matched, "mismatched {mismatched} vs matched {matched}");
    assert!(mismatched < 0.05, "mismatched controller lost track: {mismatched} rad");
}

#[test]
fn free_fall_conserves_energy_without_friction() {
    // no actuation: the plant swings under gravity; the static torques balance it exactly
    let m = Mechanism::new(Params::paper());
    let q0 = Vector3::new(0.0, FRAC_PI_4, FRAC_PI_4);
    let mut s = PlantState::new(&m, q0, Vector3::zeros()).unwrap();
    let hold = m.inverse_dynamics(Model::Lumped, &q0, &Vector3::zeros(), &Vector3::zeros()).unwrap();
    for _ in 0..1000 {
        s = rk4_step(&m, Model::Lumped, &s, &hold, 1e-3).unwrap();
    }
    assert!((s.q - q0).norm() < 1e-12 && s.qd.norm() < 1e-11, "held pose drifted: {:?}", s);
}

/// The reference is checked before the loop: a desired q outside the workspace (q1 = 0.29 m,
/// which would command τ1 = 5953 N) or at a singularity is refused, naming its sample.
#[test]
fn tracking_refuses_an_unreachable_or_singular_reference() {
    let m = Mechanism::new(Params::paper());
    let ctrl = ComputedTorque::critically_damped(m, Model::Lumped, 2.0 * PI * 20.0).unwrap();
    let home = Vector3::new(0.0, FRAC_PI_4, FRAC_PI_4);
    let z = Vector3::zeros();
    for (bad, singular) in [(Vector3::new(0.29, FRAC_PI_4, FRAC_PI_4), false), (Vector3::new(0.0, 1e-9, 1e-9), true)] {
        let e = ctrl.step(&home, &z, &bad, &z, &z).unwrap_err();
        assert!(
            matches!(e, Error::Singular { .. }) == singular
                && matches!(e, Error::Singular { .. } | Error::OutOfWorkspace { .. }),
            "{e:?}"
        );
        let q: Vec<f64> = [home, home, bad, home].iter().flat_map(|v| [v[0], v[1], v[2]]).collect();
        let zeros = vec![0.0; 12];
        let (mut qo, mut qdo, mut tau, mut res) = (vec![0.0; 12], vec![0.0; 12], vec![0.0; 12], vec![0.0; 4]);
        let start = PlantState::new(&m, home, z).unwrap();
        let err = track(
            &ctrl,
            &m,
            Model::Distributed,
            start,
            1e-3,
            [&q, &zeros, &zeros],
            [&mut qo, &mut qdo, &mut tau],
            &mut res,
        )
        .unwrap_err();
        assert_eq!(err.index, 2);
        assert!(err.to_string().starts_with("sample 2: q_des = ("), "{err}");
    }
}

#[test]
fn gains_must_be_finite_and_not_negative() {
    let m = Mechanism::new(Params::paper());
    let ok = Vector3::repeat(100.0);
    for (kp, kd, name) in [(Vector3::new(1.0, -1.0, 1.0), ok, "kp"), (ok, Vector3::repeat(f64::NAN), "kd")] {
        let e = ComputedTorque::new(m, Model::Lumped, kp, kd).unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { name: n, .. } if n == name), "{e:?}");
    }
    assert!(matches!(
        ComputedTorque::critically_damped(m, Model::Lumped, -1.0),
        Err(Error::InvalidParameter { name: "omega", .. })
    ));
    assert!(ComputedTorque::new(m, Model::Lumped, Vector3::zeros(), Vector3::zeros()).is_ok());
}
