//! Property-based fuzzing of every public call: any f64 input (NaN, ±inf, subnormal, huge)
//! and any parameter set gives a finite result or a typed error, never a panic.

use asymbot::{Assembly, Branch, Elbow, Mechanism, Model, Params, RawParams};
use nalgebra::Vector3;
use proptest::num::f64::ANY;
use proptest::prelude::*;

fn any_or_near(base: f64) -> impl Strategy<Value = f64> {
    prop_oneof![ANY, (-1.0..1.0f64).prop_map(move |d| base + d), Just(base)]
}

fn v3(base: [f64; 3]) -> impl Strategy<Value = Vector3<f64>> {
    (any_or_near(base[0]), any_or_near(base[1]), any_or_near(base[2])).prop_map(|(a, b, c)| Vector3::new(a, b, c))
}

fn finite3(v: &Vector3<f64>) -> bool {
    v.iter().all(|c| c.is_finite())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn any_input_gives_finite_or_error(q in v3([0.0, 0.8, 0.8]), qd in v3([0.0; 3]), qdd in v3([0.0; 3]), x in v3([0.0, 0.0, 0.3])) {
        let m = Mechanism::new(Params::paper());
        if let Ok(v) = m.forward_kinematics(&q) { prop_assert!(finite3(&v)); }
        if let Ok(v) = m.inverse_kinematics(&x) { prop_assert!(finite3(&v)); }
        let branch = Branch { left: Elbow::In, right: Elbow::Out };
        if let Ok(v) = m.inverse_kinematics_on(&x, branch, Assembly::Any) { prop_assert!(finite3(&v)); }
        if let Ok(s) = m.branches(&q) { prop_assert!(s.iter().all(|v| [-1.0, 0.0, 1.0].contains(v))); }
        if let Ok(v) = m.task_jacobian(&q) { prop_assert!(v.iter().all(|c| c.is_finite())); }
        if let Ok(v) = m.joint_rates(&q, &qd) { prop_assert!(finite3(&v)); }
        if let Ok(v) = m.joint_accelerations(&q, &qd, &qdd) { prop_assert!(finite3(&v)); }
        if let Ok((a, b)) = m.jacobians(&q) { prop_assert!(a.iter().chain(b.iter()).all(|c| c.is_finite())); }
        if let Ok((a, b, c)) = m.forward_kinematics_motion(&q, &qd, &qdd) { prop_assert!(finite3(&a) && finite3(&b) && finite3(&c)); }
        for model in [Model::Lumped, Model::Distributed] {
            if let Ok(t) = m.inverse_dynamics(model, &q, &qd, &qdd) { prop_assert!(finite3(&t)); }
            if let Ok(mm) = m.mass_matrix(model, &q) { prop_assert!(mm.iter().all(|c| c.is_finite())); }
            if let Ok(h) = m.bias_forces(model, &q, &qd) { prop_assert!(finite3(&h)); }
            if let Ok(a) = m.forward_dynamics(model, &q, &qd, &qdd) { prop_assert!(finite3(&a)); }
            if let Ok(g) = m.gravity_forces(model, &q) { prop_assert!(finite3(&g)); }
            if let Ok((mm, h)) = m.dynamics_terms(model, &q, &qd) { prop_assert!(mm.iter().all(|c| c.is_finite()) && finite3(&h)); }
            if let Ok(y) = m.regressor(model, &q, &qd, &qdd) { prop_assert!(y.iter().all(|c| c.is_finite())); }
        }
    }

    #[test]
    fn any_parameters_validate_or_fail_cleanly(vals in proptest::collection::vec(prop_oneof![ANY, 0.0..1.0f64], 25)) {
        let mut raw = RawParams::default();
        let names: Vec<&str> = asymbot::params::FIELD_NAMES.to_vec();
        for (name, v) in names.iter().zip(vals) {
            raw.set(name, v);
        }
        if let Ok(p) = Params::new(raw) {
            let m = Mechanism::new(p);
            let q = Vector3::new(0.0, 0.8, 0.8);
            if let Ok(t) = m.inverse_dynamics(Model::Distributed, &q, &Vector3::repeat(0.5), &Vector3::repeat(-3.0)) {
                prop_assert!(finite3(&t));
            }
        }
    }
}
