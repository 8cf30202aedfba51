//! The batched calls compute four or eight samples at a time (`lanes::F4`, `lanes::F8`) at
//! every SIMD level this CPU has; at each level they must give exactly the scalar calls'
//! results, the scalar call's error for the first bad sample, and in the masked mode NaN
//! rows with the error code of each bad sample and the others untouched.

use asymbot::simd::SimdLevel;
use asymbot::{Assembly, BatchError, Branch, Elbow, Error, Mechanism, Model, OnError, Params, RawParams};
use nalgebra::Vector3;
use proptest::prelude::*;

fn state() -> impl Strategy<Value = [f64; 9]> {
    prop_oneof![
        8 => (-0.1..0.1f64, 0.3..1.3f64, 0.3..1.3f64, proptest::array::uniform6(-50.0..50.0f64))
            .prop_map(|(a, b, c, r)| [a, b, c, r[0], r[1], r[2], r[3], r[4], r[5]]),
        1 => proptest::array::uniform9(proptest::num::f64::ANY),
        1 => Just([0.0, 1e-5, 1e-5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]), // near det Jx = 0 (Table 1)
        1 => Just([0.29, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),  // outside
        1 => Just([0.0, 0.8, 0.8, 1e300, 1e300, 1e300, 0.0, 0.0, 0.0]), // overflows
    ]
}

type Scalar<'a> = Box<dyn Fn(&[Vector3<f64>; 3]) -> Result<Vec<f64>, Error> + 'a>;
type Batched<'a> = Box<dyn Fn([&[f64]; 3], &mut [f64], OnError<'_>) -> Result<usize, BatchError> + 'a>;

/// The row-major entries of `K` 3×3 matrices, one after the other.
fn rows<const K: usize>(ms: [nalgebra::Matrix3<f64>; K]) -> Vec<f64> {
    ms.iter().flat_map(|m| m.transpose().as_slice().to_vec()).collect()
}

/// A batched call of `K` outputs of 9 values a row into one flat output of 9K values a row.
fn split<const K: usize>(
    o: &mut [f64],
    f: impl FnOnce([&mut [f64]; K], OnError<'_>) -> Result<usize, BatchError>,
    e: OnError<'_>,
) -> Result<usize, BatchError> {
    let n = o.len() / (9 * K);
    let mut parts: [Vec<f64>; K] = core::array::from_fn(|_| vec![0.0; 9 * n]);
    let r = f(parts.each_mut().map(|p| p.as_mut_slice()), e);
    for k in 0..n {
        for (j, p) in parts.iter().enumerate() {
            o[9 * K * k + 9 * j..9 * K * k + 9 * (j + 1)].copy_from_slice(&p[9 * k..9 * k + 9]);
        }
    }
    r
}

/// Every batched call as (name, width of its output row, scalar call, batched call); the
/// batched call writes one flat output (the multi-output calls' outputs concatenated per
/// row, through a scratch buffer).
fn calls(m: &Mechanism) -> Vec<(&'static str, usize, Scalar<'_>, Batched<'_>)> {
    let flat = |v: &[&[f64]]| v.concat();
    let mut out: Vec<(&'static str, usize, Scalar<'_>, Batched<'_>)> = vec![
        (
            "fk",
            3,
            Box::new(|a| m.forward_kinematics(&a[0]).map(|x| x.as_slice().to_vec())),
            Box::new(|[q, _, _], o, e| m.forward_kinematics_batch(q, o, e)),
        ),
        (
            "fk_motion",
            9,
            Box::new(move |a| {
                m.forward_kinematics_motion(&a[0], &a[1], &a[2])
                    .map(|(x, xd, xdd)| flat(&[x.as_slice(), xd.as_slice(), xdd.as_slice()]))
            }),
            Box::new(move |i, o, e| {
                let n = o.len() / 9;
                let (mut a, mut b, mut c) = (vec![0.0; 3 * n], vec![0.0; 3 * n], vec![0.0; 3 * n]);
                let r = m.forward_kinematics_motion_batch(i, [&mut a, &mut b, &mut c], e);
                for k in 0..n {
                    o[9 * k..9 * k + 9].copy_from_slice(&flat(&[
                        &a[3 * k..3 * k + 3],
                        &b[3 * k..3 * k + 3],
                        &c[3 * k..3 * k + 3],
                    ]));
                }
                r
            }),
        ),
        (
            "jacobians",
            18,
            Box::new(move |a| {
                m.jacobians(&a[0]).map(|(jx, jq)| flat(&[jx.transpose().as_slice(), jq.transpose().as_slice()]))
            }),
            Box::new(move |[q, _, _], o, e| {
                let n = o.len() / 18;
                let (mut a, mut b) = (vec![0.0; 9 * n], vec![0.0; 9 * n]);
                let r = m.jacobians_batch(q, &mut a, &mut b, e);
                for k in 0..n {
                    o[18 * k..18 * k + 18].copy_from_slice(&flat(&[&a[9 * k..9 * k + 9], &b[9 * k..9 * k + 9]]));
                }
                r
            }),
        ),
        (
            "margins",
            4,
            Box::new(|a| m.margins(&a[0]).map(|v| v.to_vec())),
            Box::new(|[q, _, _], o, e| m.margins_batch(q, o, e)),
        ),
        (
            "branches",
            3,
            Box::new(|a| m.branches(&a[0]).map(|v| v.to_vec())),
            Box::new(|[q, _, _], o, e| m.branches_batch(q, o, e)),
        ),
        (
            "constraint_residuals",
            3,
            Box::new(|a| m.constraint_residuals(&a[0], &a[1]).map(|v| v.as_slice().to_vec())),
            Box::new(|[q, x, _], o, e| m.constraint_residuals_batch([q, x], o, e)),
        ),
        (
            "task_jacobian",
            9,
            Box::new(|a| m.task_jacobian(&a[0]).map(|j| j.transpose().as_slice().to_vec())),
            Box::new(|[q, _, _], o, e| m.task_jacobian_batch(q, o, e)),
        ),
        (
            "joint_rates",
            3,
            Box::new(|a| m.joint_rates(&a[0], &a[1]).map(|v| v.as_slice().to_vec())),
            Box::new(|[q, xd, _], o, e| m.joint_rates_batch([q, xd], o, e)),
        ),
        (
            "joint_accelerations",
            3,
            Box::new(|a| m.joint_accelerations(&a[0], &a[1], &a[2]).map(|v| v.as_slice().to_vec())),
            Box::new(|i, o, e| m.joint_accelerations_batch(i, o, e)),
        ),
    ];
    out.push((
        "kinematics_derivatives",
        54,
        Box::new(move |a| {
            m.kinematics_derivatives(&a[0], &a[1], &a[2])
                .map(|d| rows([d.dx_dq, d.dxd_dq, d.dxd_dqd, d.dxdd_dq, d.dxdd_dqd, d.dxdd_dqdd]))
        }),
        Box::new(move |i, o, e| split(o, |outs, e| m.kinematics_derivatives_batch(i, outs, e), e)),
    ));
    for model in Model::ALL {
        out.push((
            "dynamics_terms",
            12,
            Box::new(move |a| {
                m.dynamics_terms(model, &a[0], &a[1]).map(|(mm, h)| flat(&[mm.transpose().as_slice(), h.as_slice()]))
            }),
            Box::new(move |[q, qd, _], o, e| {
                let n = o.len() / 12;
                let (mut a, mut b) = (vec![0.0; 9 * n], vec![0.0; 3 * n]);
                let r = m.dynamics_terms_batch(model, [q, qd], [&mut a, &mut b], e);
                for k in 0..n {
                    o[12 * k..12 * k + 12].copy_from_slice(&flat(&[&a[9 * k..9 * k + 9], &b[3 * k..3 * k + 3]]));
                }
                r
            }),
        ));
        out.push((
            "inverse_dynamics",
            3,
            Box::new(move |a| m.inverse_dynamics(model, &a[0], &a[1], &a[2]).map(|t| t.as_slice().to_vec())),
            Box::new(move |i, o, e| m.inverse_dynamics_batch(model, i, o, e)),
        ));
        out.push((
            "mass_matrix",
            9,
            Box::new(move |a| m.mass_matrix(model, &a[0]).map(|t| t.transpose().as_slice().to_vec())),
            Box::new(move |[q, _, _], o, e| m.mass_matrix_batch(model, q, o, e)),
        ));
        out.push((
            "gravity_forces",
            3,
            Box::new(move |a| m.gravity_forces(model, &a[0]).map(|t| t.as_slice().to_vec())),
            Box::new(move |[q, _, _], o, e| m.gravity_forces_batch(model, q, o, e)),
        ));
        out.push((
            "bias_forces",
            3,
            Box::new(move |a| m.bias_forces(model, &a[0], &a[1]).map(|t| t.as_slice().to_vec())),
            Box::new(move |[q, qd, _], o, e| m.bias_forces_batch(model, [q, qd], o, e)),
        ));
        out.push((
            "regressor",
            48,
            Box::new(move |a| m.regressor(model, &a[0], &a[1], &a[2]).map(|y| y.transpose().as_slice().to_vec())),
            Box::new(move |i, o, e| m.regressor_batch(model, i, o, e)),
        ));
        out.push((
            "forward_dynamics",
            3,
            Box::new(move |a| m.forward_dynamics(model, &a[0], &a[1], &a[2]).map(|t| t.as_slice().to_vec())),
            Box::new(move |i, o, e| m.forward_dynamics_batch(model, i, o, e)),
        ));
        out.push((
            "inverse_dynamics_derivatives",
            27,
            Box::new(move |a| {
                m.inverse_dynamics_derivatives(model, &a[0], &a[1], &a[2]).map(|d| rows([d.0, d.1, d.2]))
            }),
            Box::new(move |i, o, e| split(o, |outs, e| m.inverse_dynamics_derivatives_batch(model, i, outs, e), e)),
        ));
        out.push((
            "forward_dynamics_derivatives",
            27,
            Box::new(move |a| {
                m.forward_dynamics_derivatives(model, &a[0], &a[1], &a[2]).map(|d| rows([d.0, d.1, d.2]))
            }),
            Box::new(move |i, o, e| split(o, |outs, e| m.forward_dynamics_derivatives_batch(model, i, outs, e), e)),
        ));
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]

    #[test]
    fn batch_equals_scalar(states in proptest::collection::vec(state(), 0..40), friction in proptest::bool::ANY, massless in proptest::bool::ANY, tol in prop_oneof![Just(1e-6), Just(0.0), Just(0.3)]) {
        let mut raw = RawParams::default();
        if friction { raw.fv2 = 0.3; raw.fc1 = 1.0; raw.fc3 = 0.2; raw.v_eps = 0.01; }
        if massless { raw.m1 = 0.0; raw.m2 = 0.0; raw.m4 = 0.0; raw.m5 = 0.0; raw.m6 = 0.0; raw.m3 = 0.0; raw.I_AC = 0.0; }
        let base = Mechanism::new(Params::new(raw).unwrap()).with_singular_tol(tol).unwrap();
        let col = |k: usize| -> Vec<f64> { states.iter().flat_map(|s| [s[3 * k], s[3 * k + 1], s[3 * k + 2]]).collect() };
        let (q, qd, qdd) = (col(0), col(1), col(2));
        let n = states.len();
        for level in SimdLevel::ALL.into_iter().filter(|l| l.available()) {
            let m = base.with_simd_level(level).unwrap();
            for (name, w, scalar, batched) in calls(&m) {
                let mut out = vec![0.0; w * n];
                let raised = batched([&q, &qd, &qdd], &mut out, OnError::Raise);
                let mut masked = vec![0.0; w * n];
                let mut codes = vec![99u8; n];
                let failed = batched([&q, &qd, &qdd], &mut masked, OnError::Mask(&mut codes)).unwrap();
                let mut first_err = None;
                let mut count = 0;
                for (i, s) in states.iter().enumerate() {
                    let v = |k: usize| Vector3::new(s[3 * k], s[3 * k + 1], s[3 * k + 2]);
                    match scalar(&[v(0), v(1), v(2)]) {
                        Ok(t) => {
                            if first_err.is_none() {
                                prop_assert_eq!(&out[w * i..w * (i + 1)], t.as_slice(), "{} at {} sample {}", name, level, i);
                            }
                            prop_assert_eq!(&masked[w * i..w * (i + 1)], t.as_slice(), "{} at {} masked sample {}", name, level, i);
                            prop_assert_eq!(codes[i], 0);
                        }
                        Err(e) => {
                            if first_err.is_none() { first_err = Some((i, e)); }
                            prop_assert!(masked[w * i..w * (i + 1)].iter().all(|v| v.is_nan()), "{} masked sample {} not NaN", name, i);
                            prop_assert_eq!(codes[i], e.code() as u8, "{} code of sample {}", name, i);
                            count += 1;
                        }
                    }
                }
                prop_assert_eq!(failed, count);
                match (raised, first_err) {
                    (Ok(0), None) => {}
                    (Err(b), Some((i, e))) => { prop_assert_eq!(b.index, i); prop_assert_eq!(format!("{:?}", b.error), format!("{:?}", e)); }
                    (b, e) => prop_assert!(false, "{} at {}: batch {:?} but scalar {:?}", name, level, b, e),
                }
            }
        }
    }
}

/// A large masked batch, split over threads, counts its failures and codes every row.
#[test]
fn parallel_masked_batch() {
    let m = Mechanism::new(Params::paper());
    let n = 10_003;
    let q: Vec<f64> = (0..n).flat_map(|i| [if i % 7 == 3 { 0.29 } else { 0.0 }, 0.8, 0.8 + 1e-5 * i as f64]).collect();
    let mut x = vec![0.0; 3 * n];
    let mut codes = vec![99u8; n];
    let failed = m.forward_kinematics_batch(&q, &mut x, OnError::Mask(&mut codes)).unwrap();
    assert_eq!(failed, (0..n).filter(|i| i % 7 == 3).count());
    assert!((0..n).all(|i| (codes[i] == 0) == (i % 7 != 3)));
    assert!(codes.iter().all(|&c| c == 0 || c == asymbot::ErrorCode::OutOfReach as u8));
    let err = m.forward_kinematics_batch(&q, &mut x, OnError::Raise).unwrap_err();
    assert_eq!(err.index, 3);
    // the message names the sample and its q
    assert_eq!(err.input, Some(asymbot::Input { name: "q", value: [0.29, 0.8, 0.8 + 3e-5] }));
    assert!(err.to_string().starts_with("sample 3: q = (0.29, 0.8, 0.80003): outside the workspace"), "{err}");
}

/// A large batch, split over threads in chunks of whole groups, gives the same bits at
/// every level, for every model.
#[test]
fn parallel_batch_at_every_level() {
    let n = 10_003;
    let [q, qd, qdd] = asymbot::paper::SIMULATION_2.rows((0..n).map(|i| i as f64 / n as f64));
    let scalar = Mechanism::new(Params::paper()).with_simd_level(SimdLevel::Scalar).unwrap();
    for model in Model::ALL {
        let mut expected = vec![0.0; 3 * n];
        scalar.inverse_dynamics_batch(model, [&q, &qd, &qdd], &mut expected, OnError::Raise).unwrap();
        for level in SimdLevel::ALL.into_iter().filter(|l| l.available()) {
            let m = scalar.with_simd_level(level).unwrap();
            assert_eq!(m.simd_level(), level);
            let mut tau = vec![0.0; 3 * n];
            m.inverse_dynamics_batch(model, [&q, &qd, &qdd], &mut tau, OnError::Raise).unwrap();
            assert!(tau.iter().zip(&expected).all(|(a, b)| a.to_bits() == b.to_bits()), "{model:?} at {level}");
        }
    }
}

/// The level names parse back, and a level the CPU lacks is refused by name.
#[test]
fn levels() {
    for level in SimdLevel::ALL {
        assert_eq!(level.name().parse::<SimdLevel>(), Ok(level));
        let m = Mechanism::new(Params::paper()).with_simd_level(level);
        match m {
            Ok(m) => assert!(level.available() && m.simd_level() == level),
            Err(e) => assert!(!level.available() && e.to_string() == format!("this CPU lacks the SIMD level {level}")),
        }
    }
    assert!("avx3".parse::<SimdLevel>().is_err());
    assert!(asymbot::simd::best().available() && asymbot::simd::level().available());
}

/// A position to invert: the forward kinematics of a joint state (in the workspace, on
/// either elbow branch), a point its other assembly mode reaches, or anything.
fn position() -> impl Strategy<Value = ([f64; 3], bool)> {
    prop_oneof![
        6 => (-0.1..0.1f64, -1.5..1.5f64, -1.5..1.5f64, proptest::bool::ANY).prop_map(|(a, b, c, other)| ([a, b, c], other)),
        1 => proptest::array::uniform3(-0.6..0.6f64).prop_map(|x| (x, false)),
        1 => proptest::array::uniform3(proptest::num::f64::ANY).prop_map(|x| (x, false)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]

    /// Batched inverse kinematics equals the scalar call at every level: values, first error,
    /// masks and codes, for one branch or one per sample, in either assembly setting.
    #[test]
    fn inverse_kinematics_batch_equals_scalar(
        samples in proptest::collection::vec((position(), proptest::bool::ANY, proptest::bool::ANY), 0..40),
        any_mode in proptest::bool::ANY,
        per_sample in proptest::bool::ANY,
    ) {
        let base = Mechanism::new(Params::paper());
        let elbow = |out: bool| if out { Elbow::Out } else { Elbow::In };
        let mut x = Vec::new();
        let mut branches = Vec::new();
        for ((v, other), left, right) in &samples {
            let b = Branch { left: elbow(*left), right: elbow(*right) };
            // joint states become their positions; with `other`, the other assembly mode's
            let row = match base.forward_kinematics(&Vector3::new(v[0], v[1], v[2])) {
                Ok(p) if *other => { let q = Vector3::new(v[0], v[1], v[2]); let c = base.configuration(&q); let d = c.map(|c| c.det_jx).unwrap_or(0.0); [p[0], p[1], p[2] - 1e-3 * d.signum()] }
                Ok(p) => [p[0], p[1], p[2]],
                Err(_) => *v,
            };
            x.extend(row);
            branches.push(b);
        }
        let branch: Vec<Branch> = if per_sample { branches.clone() } else { vec![Branch::default()] };
        let assembly = if any_mode { Assembly::Any } else { Assembly::Working };
        let n = samples.len();
        for level in SimdLevel::ALL.into_iter().filter(|l| l.available()) {
            let m = base.with_simd_level(level).unwrap();
            let mut q = vec![0.0; 3 * n];
            let raised = m.inverse_kinematics_on_batch(&x, &branch, &mut q, assembly, OnError::Raise);
            let mut masked = vec![0.0; 3 * n];
            let mut codes = vec![99u8; n];
            let failed = m.inverse_kinematics_on_batch(&x, &branch, &mut masked, assembly, OnError::Mask(&mut codes)).unwrap();
            let (mut first, mut count) = (None, 0);
            for i in 0..n {
                let b = branch[if per_sample { i } else { 0 }];
                match m.inverse_kinematics_on(&Vector3::new(x[3 * i], x[3 * i + 1], x[3 * i + 2]), b, assembly) {
                    Ok(v) => {
                        if first.is_none() { prop_assert_eq!(&q[3 * i..3 * i + 3], v.as_slice(), "{} sample {}", level, i); }
                        prop_assert_eq!(&masked[3 * i..3 * i + 3], v.as_slice(), "{} masked sample {}", level, i);
                        prop_assert_eq!(codes[i], 0);
                    }
                    Err(e) => {
                        if first.is_none() { first = Some((i, e)); }
                        prop_assert!(masked[3 * i..3 * i + 3].iter().all(|v| v.is_nan()));
                        prop_assert_eq!(codes[i], e.code() as u8);
                        count += 1;
                    }
                }
            }
            prop_assert_eq!(failed, count);
            match (raised, first) {
                (Ok(0), None) => {}
                (Err(b), Some((i, e))) => { prop_assert_eq!(b.index, i); prop_assert_eq!(format!("{:?}", b.error), format!("{:?}", e)); }
                (b, e) => prop_assert!(false, "{}: batch {:?} but scalar {:?}", level, b, e),
            }
        }
    }

    /// The one-atan2 inverse kinematics equals the paper's ±acos(k/r) − atan2(β, α) (wrapped
    /// to (−π, π], libm's acos and atan2) to 1e-13 (absolute below 1 rad: both are ~1e-14 rad
    /// from the q that x came from, the conditioning of x ↦ q), away from the stretched or
    /// folded arm.
    #[test]
    fn inverse_kinematics_equals_the_acos_form(q1 in -0.1..0.1f64, q2 in -1.5..1.5f64, q3 in -1.5..1.5f64, left in proptest::bool::ANY, right in proptest::bool::ANY) {
        let m = Mechanism::new(Params::paper());
        let p = m.params();
        let q = Vector3::new(q1, q2, q3);
        let Ok(x) = m.forward_kinematics(&q) else { return Ok(()) };
        let elbow = |out: bool| if out { Elbow::Out } else { Elbow::In };
        let branch = Branch { left: elbow(left), right: elbow(right) };
        let (a1, a2, dl) = (p.a1(), p.a2(), p.L() - p.l());
        let paper = |alpha: f64, e: Elbow| -> Option<f64> {
            let (beta, r) = (x[2], alpha.hypot(x[2]));
            let k = (a2 * a2 - x[0] * x[0] - alpha * alpha - beta * beta - a1 * a1) / (2.0 * a1);
            // away from |k/r| = 1, where both forms lose digits to the conditioning (1/√(1 − (k/r)²))
            if (k / r).abs() > 0.999 { return None; }
            let acos = (k / r).acos();
            let v = if e == Elbow::Out { acos } else { -acos } - beta.atan2(alpha);
            let tau = 2.0 * std::f64::consts::PI;
            Some(if v > std::f64::consts::PI { v - tau } else if v <= -std::f64::consts::PI { v + tau } else { v })
        };
        let (Some(e2), Some(e3)) = (paper(x[1] + dl, branch.left), paper(-x[1] + dl, branch.right)) else { return Ok(()) };
        if let Ok(got) = m.inverse_kinematics_on(&x, branch, Assembly::Any) {
            for (g, e) in [(got[1], e2), (got[2], e3)] {
                prop_assert!((g - e).abs() <= 1e-13 * e.abs().max(1.0), "{} vs {}", g, e);
            }
        }
    }
}
