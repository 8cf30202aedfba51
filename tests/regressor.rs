//! The regressor: τ = Y·π on random parameters and states, both models, with viscous and
//! Coulomb friction (tanh law and exact sign); each column against inverse dynamics of the
//! parameter set with that one parameter at 1 and the others at 0 (the test oracle: masses
//! may be zero); the lumped model's zero inertia columns and the shared platform column.

use asymbot::params::{pi, P, PI_NAMES};
use asymbot::{Mechanism, Model, Params, RawParams};
use nalgebra::{SVector, Vector3};
use proptest::prelude::*;

/// Random assemblable geometry, g, v_eps (0: the sign law, in a third of the draws) and π.
fn params() -> impl Strategy<Value = Params> {
    (
        (0.12..0.3f64, 0.04..0.12f64, 0.12..0.3f64, 0.25..0.45f64, 0.2..0.4f64, 1.0..20.0f64),
        proptest::array::uniform16(0.0..1.0f64),
        prop_oneof![Just(0.0), 1e-3..0.5f64],
    )
        .prop_filter_map("assemblable", |((ll, l, a1, a2, a5, g), unit, v_eps)| {
            let mut raw = RawParams { L: ll, l, a1, a2, a5, g, v_eps, ..RawParams::default() };
            // masses to 1 kg, inertias to 5e-3 kg m², friction to 2 (SI)
            let scale = |j: usize| match j {
                pi::I_AC..=pi::I_PAR => 5e-3,
                j if j >= pi::FV => 2.0,
                _ => 1.0,
            };
            for (j, name) in PI_NAMES.iter().enumerate() {
                raw.set(name, unit[j] * scale(j));
            }
            Params::new(raw).ok()
        })
}

fn state() -> impl Strategy<Value = [Vector3<f64>; 3]> {
    (
        (-0.08..0.08f64, 0.2..1.4f64, 0.2..1.4f64),
        proptest::array::uniform3(-3.0..3.0f64),
        proptest::array::uniform3(-60.0..60.0f64),
    )
        .prop_map(|((a, b, c), qd, qdd)| [Vector3::new(a, b, c), Vector3::from(qd), Vector3::from(qdd)])
}

fn rel(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    (a - b).norm() / b.norm().max(1e-300)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn y_times_pi_is_inverse_dynamics(p in params(), [q, qd, qdd] in state()) {
        let m = Mechanism::new(p);
        for model in Model::ALL {
            let Ok(tau) = m.inverse_dynamics(model, &q, &qd, &qdd) else {
                prop_assert!(m.regressor(model, &q, &qd, &qdd).is_err());
                continue;
            };
            let y = m.regressor(model, &q, &qd, &qdd).unwrap();
            let pi = SVector::<f64, P>::from(p.pi());
            // relative to the largest term of the sum, the scale of its round-off
            let scale = (0..3).map(|i| (0..P).map(|j| (y[(i, j)] * pi[j]).abs()).fold(0.0, f64::max)).fold(0.0, f64::max);
            let err = (y * pi - tau).amax() / scale.max(1e-300);
            prop_assert!(err <= 1e-12, "{model}: |Y pi - tau| / scale = {err:e}");
        }
    }

    #[test]
    fn each_column_is_the_unit_parameter_inverse_dynamics(p in params(), [q, qd, qdd] in state()) {
        let m = Mechanism::new(p);
        for model in Model::ALL {
            let Ok(y) = m.regressor(model, &q, &qd, &qdd) else { continue };
            for j in 0..P {
                let mut unit = [0.0; P];
                unit[j] = 1.0;
                let oracle = Mechanism::new(p.with_pi(&unit).unwrap()).inverse_dynamics(model, &q, &qd, &qdd).unwrap();
                let col = Vector3::new(y[(0, j)], y[(1, j)], y[(2, j)]);
                if oracle.norm() == 0.0 {
                    prop_assert!(col.norm() == 0.0, "{model} column {}: {col} for a zero oracle", PI_NAMES[j]);
                } else {
                    prop_assert!(rel(&col, &oracle) <= 1e-12, "{model} column {}: {:e}", PI_NAMES[j], rel(&col, &oracle));
                }
            }
            prop_assert_eq!(y.column(pi::M3), y.column(pi::LOAD));
            if model == Model::Lumped {
                for j in [pi::I_AC, pi::I_CE, pi::I_PAR] {
                    prop_assert!(y.column(j).iter().all(|v| *v == 0.0));
                }
            }
        }
    }
}

#[test]
fn coulomb_columns_follow_the_mechanism_law() {
    let (q, qd, qdd) = (Vector3::new(0.01, 0.8, 0.7), Vector3::new(0.02, -0.5, 0.0), Vector3::zeros());
    let sign = Mechanism::new(Params::paper()).regressor(Model::Lumped, &q, &qd, &qdd).unwrap();
    assert_eq!([sign[(0, pi::FC)], sign[(1, pi::FC + 1)], sign[(2, pi::FC + 2)]], [1.0, -1.0, 0.0]);
    let raw = RawParams { v_eps: 0.1, ..RawParams::default() };
    let smooth = Mechanism::new(Params::new(raw).unwrap()).regressor(Model::Lumped, &q, &qd, &qdd).unwrap();
    assert!(
        (smooth[(0, pi::FC)] - 0.2f64.tanh()).abs() < 1e-15 && (smooth[(1, pi::FC + 1)] + 5.0f64.tanh()).abs() < 1e-15
    );
    assert_eq!([smooth[(0, pi::FV)], smooth[(1, pi::FV + 1)], smooth[(0, pi::FV + 1)]], [0.02, -0.5, 0.0]);
}

#[test]
fn bad_states_are_refused_like_inverse_dynamics() {
    let m = Mechanism::new(Params::paper());
    let z = Vector3::zeros();
    let outside = Vector3::new(0.29, 0.0, 0.0);
    assert_eq!(
        m.regressor(Model::Distributed, &outside, &z, &z).unwrap_err(),
        m.inverse_dynamics(Model::Distributed, &outside, &z, &z).unwrap_err()
    );
    let nan = Vector3::new(0.0, f64::NAN, 0.0);
    assert!(m.regressor(Model::Lumped, &Vector3::new(0.0, 0.8, 0.8), &nan, &z).is_err());
}
