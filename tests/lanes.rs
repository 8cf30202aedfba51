//! The batched inverse dynamics computes four samples at a time (`lanes::F4`); it must give
//! exactly the scalar call's results, and the scalar call's error for the first bad sample.

use asymbot::{Mechanism, Model, Params, RawParams};
use nalgebra::Vector3;
use proptest::prelude::*;

fn state() -> impl Strategy<Value = [f64; 9]> {
    prop_oneof![
        8 => (-0.1..0.1f64, 0.3..1.3f64, 0.3..1.3f64, proptest::array::uniform6(-50.0..50.0f64))
            .prop_map(|(a, b, c, r)| [a, b, c, r[0], r[1], r[2], r[3], r[4], r[5]]),
        1 => proptest::array::uniform9(proptest::num::f64::ANY),
        1 => Just([0.0, 1e-5, 1e-5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]), // near det Jx = 0 (Table 1)
        1 => Just([0.29, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),  // outside
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn batch_equals_scalar(states in proptest::collection::vec(state(), 0..23), friction in proptest::bool::ANY, tol in prop_oneof![Just(1e-6), Just(0.0), Just(0.3)]) {
        let mut raw = RawParams::default();
        if friction { raw.fv2 = 0.3; raw.fc1 = 1.0; }
        let m = Mechanism::new(Params::new(raw).unwrap()).with_singular_tol(tol).unwrap();
        let col = |k: usize| -> Vec<f64> { states.iter().flat_map(|s| [s[3 * k], s[3 * k + 1], s[3 * k + 2]]).collect() };
        let (q, qd, qdd) = (col(0), col(1), col(2));
        for model in [Model::Lumped, Model::Distributed] {
            let mut tau = vec![0.0; q.len()];
            let batch = m.inverse_dynamics_batch(model, &q, &qd, &qdd, &mut tau);
            let mut first_err = None;
            for (i, s) in states.iter().enumerate() {
                let v = |k: usize| Vector3::new(s[3 * k], s[3 * k + 1], s[3 * k + 2]);
                match m.inverse_dynamics(model, &v(0), &v(1), &v(2)) {
                    Ok(t) => if first_err.is_none() {
                        prop_assert_eq!(&tau[3 * i..3 * i + 3], t.as_slice(), "sample {}", i);
                    },
                    Err(e) => if first_err.is_none() { first_err = Some((i, e)); },
                }
            }
            match (batch, first_err) {
                (Ok(()), None) => {}
                (Err(b), Some((i, e))) => { prop_assert_eq!(b.index, i); prop_assert_eq!(format!("{:?}", b.error), format!("{:?}", e)); }
                (b, e) => prop_assert!(false, "batch {:?} but scalar {:?}", b, e),
            }
        }
    }
}
