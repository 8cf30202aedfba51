//! Model predictive control (docs/mpc.md): the RK4 step's exact derivatives against central
//! differences, the exact gradient of J against central differences, the KKT conditions and
//! local optimality of `solve` from random starts near the time-optimal Adept cycle, the
//! warm start, the refusals, rejected trials, and the same bits at every SIMD level.

use asymbot::control::{rk4_step, rk4_step_derivatives, Mpc, MpcSettings, PlantState, Reference};
use asymbot::plan::{Limits, MarginLimits, Planner};
use asymbot::simd::SimdLevel;
use asymbot::{Error, Mechanism, Model, Params, RawParams};
use nalgebra::{Matrix6, SMatrix, Vector3};
use std::f64::consts::FRAC_PI_4;

#[path = "support/adept.rs"]
mod adept;

const DT: f64 = 1e-3;
const TAU_MAX: [f64; 3] = [60.0, 15.0, 15.0];

/// SplitMix64: reproducible uniform numbers without a dependency.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        lo + (hi - lo) * ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn vector(&mut self, half: [f64; 3]) -> Vector3<f64> {
        Vector3::from_fn(|i, _| self.uniform(-half[i], half[i]))
    }
}

fn row(a: &[f64], k: usize) -> Vector3<f64> {
    Vector3::new(a[3 * k], a[3 * k + 1], a[3 * k + 2])
}

/// The time-optimal Adept cycle planned at 90 % of the limits for the nominal robot, sampled
/// every DT (q, q̇, τ) and held `extra` samples after its end, and its samples within the cycle.
fn cycle(extra: usize) -> ([Vec<f64>; 3], usize) {
    let f = adept::fixture();
    let mech = Mechanism::new(Params::paper());
    assert_eq!(f.tau_max, TAU_MAX);
    let limits = Limits::efforts(TAU_MAX.map(|t| 0.9 * t)).unwrap();
    let mut p = Planner::new(mech, Model::Distributed, limits, MarginLimits::default());
    let duration = p.plan(&f.path()).unwrap();
    let n = (duration / DT).ceil() as usize + 1;
    (adept::sampled(&f, &mech, Model::Distributed, &p, DT, n + extra), n)
}

/// The reference from sample k on, for horizon h.
fn window(r: &[Vec<f64>; 3], k: usize, h: usize) -> Reference<'_> {
    Reference {
        q: &r[0][3 * k..3 * (k + h + 1)],
        qd: &r[1][3 * k..3 * (k + h + 1)],
        tau: Some(&r[2][3 * k..3 * (k + h)]),
    }
}

fn mpc(mech: Mechanism, horizon: usize) -> Mpc {
    Mpc::new(MpcSettings::new(mech, Model::Distributed, DT, horizon, TAU_MAX.into())).unwrap()
}

/// Relative Frobenius distance.
fn rel<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn rk4_step_derivatives_match_central_differences() {
    // the paper's robot, and one with a load, viscous and smooth Coulomb friction
    let loaded = RawParams {
        M: 0.3,
        fv1: 2.0,
        fv2: 0.05,
        fv3: 0.08,
        fc1: 1.0,
        fc2: 0.1,
        fc3: 0.2,
        v_eps: 0.05,
        ..Params::paper().raw()
    };
    let mut rng = Rng(7);
    let mut worst = 0.0f64;
    for params in [Params::paper(), Params::new(loaded).unwrap()] {
        let m = Mechanism::new(params);
        for model in [Model::Lumped, Model::Distributed] {
            for _ in 0..40 {
                let q = Vector3::new(0.0, FRAC_PI_4, FRAC_PI_4) + rng.vector([0.05, 0.3, 0.3]);
                let qd = rng.vector([0.5, 3.0, 3.0]);
                let tau = rng.vector([40.0, 10.0, 10.0]);
                let d = rk4_step_derivatives(&m, model, &q, &qd, &tau, DT).unwrap();
                // the same step as the plant's
                let s = rk4_step(&m, model, &PlantState::new(&m, q, qd).unwrap(), &tau, DT).unwrap();
                assert_eq!((d.q, d.qd), (s.q, s.qd));
                let step = |x: [f64; 9]| {
                    let v = |i| Vector3::new(x[i], x[i + 1], x[i + 2]);
                    let s = rk4_step(&m, model, &PlantState::new(&m, v(0), v(3)).unwrap(), &v(6), DT).unwrap();
                    [s.q[0], s.q[1], s.q[2], s.qd[0], s.qd[1], s.qd[2]]
                };
                let x0 = [q[0], q[1], q[2], qd[0], qd[1], qd[2], tau[0], tau[1], tau[2]];
                let mut a = Matrix6::zeros();
                let mut b = SMatrix::<f64, 6, 3>::zeros();
                for j in 0..9 {
                    // steps in which the step is smooth to fourth order: 1e-5 in q, 1e-4 in q̇, 1e-2 in τ
                    let h = [1e-5, 1e-5, 1e-5, 1e-4, 1e-4, 1e-4, 1e-2, 1e-2, 1e-2][j];
                    let at = |t: f64| {
                        let mut x = x0;
                        x[j] += t * h;
                        step(x)
                    };
                    let (p1, m1, p2, m2) = (at(1.0), at(-1.0), at(2.0), at(-2.0));
                    for i in 0..6 {
                        let g = (8.0 * (p1[i] - m1[i]) - (p2[i] - m2[i])) / (12.0 * h);
                        if j < 6 {
                            a[(i, j)] = g;
                        } else {
                            b[(i, j - 6)] = g;
                        }
                    }
                }
                worst = worst.max(rel(&d.a, &a)).max(rel(&d.b, &b));
            }
        }
    }
    eprintln!("RK4 step derivatives against central differences: worst relative difference {worst:e}");
    assert!(worst < 1e-7, "worst relative difference {worst:e}");
}

/// J by central differences in each τ_k,i.
fn central_gradient(m: &mut Mpc, q: &Vector3<f64>, qd: &Vector3<f64>, tau: &[f64], r: &Reference<'_>) -> Vec<f64> {
    (0..tau.len())
        .map(|j| {
            let h = 1e-3;
            let mut t = tau.to_vec();
            t[j] = tau[j] + h;
            let plus = m.cost(q, qd, &t, r).unwrap();
            t[j] = tau[j] - h;
            let minus = m.cost(q, qd, &t, r).unwrap();
            (plus - minus) / (2.0 * h)
        })
        .collect()
}

#[test]
fn the_exact_gradient_matches_central_differences() {
    let h = 20;
    let (r, _) = cycle(h + 1);
    let mut m = mpc(Mechanism::new(Params::paper()), h);
    let mut rng = Rng(3);
    let mut worst = 0.0f64;
    for k in [0, 60, 130, 220, 300, 400] {
        let reference = window(&r, k, h);
        let q = row(&r[0], k) + rng.vector([1e-3, 5e-3, 5e-3]);
        let qd = row(&r[1], k) + rng.vector([0.02, 0.1, 0.1]);
        let tau: Vec<f64> = r[2][3 * k..3 * (k + h)]
            .iter()
            .zip(0..)
            .map(|(t, i)| t + rng.uniform(-2.0, 2.0) / (1 + i % 3) as f64)
            .collect();
        let mut grad = vec![0.0; 3 * h];
        let cost = m.gradient(&q, &qd, &tau, &reference, &mut grad).unwrap();
        assert_eq!(cost, m.cost(&q, &qd, &tau, &reference).unwrap());
        let fd = central_gradient(&mut m, &q, &qd, &tau, &reference);
        let diff = grad.iter().zip(&fd).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
        worst = worst.max(diff / fd.iter().map(|v| v * v).sum::<f64>().sqrt());
    }
    eprintln!("gradient of J against central differences: worst relative difference {worst:e}");
    assert!(worst < 1e-6, "worst relative difference {worst:e}");
}

/// From 100 random starts near the cycle (1 mm, 5 mrad, 20 mm/s and 0.1 rad/s off the plan at
/// a random sample, the plan's efforts as the feed-forward): `solve` converges to tol; every
/// bound holds; the projected gradient of the free components is within tol, and at a bound
/// the gradient points out of the box; no random feasible perturbation lowers J.
#[test]
fn solve_satisfies_the_kkt_conditions_from_random_starts() {
    let (h, tol) = (20, 1e-10);
    let (r, n) = cycle(h + 1);
    let mut m = mpc(Mechanism::new(Params::paper()), h);
    let mut rng = Rng(11);
    let (mut at_bound, mut worst_free, mut iterations) = (0, 0.0f64, 0);
    for _ in 0..100 {
        let k = (rng.uniform(0.0, n as f64) as usize).min(n - 1);
        let reference = window(&r, k, h);
        let q = row(&r[0], k) + rng.vector([1e-3, 5e-3, 5e-3]);
        let qd = row(&r[1], k) + rng.vector([0.02, 0.1, 0.1]);
        let sol = m.solve(&q, &qd, &reference, 100, tol).unwrap();
        assert!(sol.converged, "sample {k}: {sol:?}");
        iterations += sol.iterations;
        let tau: Vec<f64> = m.solution()[0].iter().flat_map(|t| t.iter().copied()).collect();
        let mut grad = vec![0.0; 3 * h];
        let cost = m.gradient(&q, &qd, &tau, &reference, &mut grad).unwrap();
        assert_eq!(cost, sol.cost);
        for (j, (t, g)) in tau.iter().zip(&grad).enumerate() {
            let max = TAU_MAX[j % 3];
            assert!(t.abs() <= max, "tau {t} beyond {max}");
            let scaled = g * max / cost;
            if *t == max || *t == -max {
                at_bound += 1;
                // outward: J would fall only beyond the bound
                assert!(
                    scaled * t.signum() <= tol,
                    "sample {k}, component {j}: at the bound {t} the gradient {g} points inward"
                );
            } else {
                worst_free = worst_free.max(scaled.abs());
            }
        }
        assert!(worst_free <= tol, "{worst_free:e}");
        for scale in [1e-2, 1e-3, 1e-4] {
            let trial: Vec<f64> = tau
                .iter()
                .enumerate()
                .map(|(j, t)| {
                    (t + scale * TAU_MAX[j % 3] * rng.uniform(-1.0, 1.0)).clamp(-TAU_MAX[j % 3], TAU_MAX[j % 3])
                })
                .collect();
            let perturbed = m.cost(&q, &qd, &trial, &reference).unwrap();
            assert!(
                perturbed >= cost * (1.0 - 1e-12),
                "sample {k}: a perturbation by {scale} lowered J {cost} to {perturbed}"
            );
        }
    }
    // the starts make the limits bind
    assert!(at_bound > 100, "{at_bound} components at a bound");
    eprintln!("100 solves: {iterations} iterations, {at_bound} components at a bound, worst free |gradient| * tau_max / J {worst_free:e}");
}

/// The warm start is the previous solution shifted by one step: after `reset` a step is that
/// of a new controller, bit for bit; along the cycle the warm-started single iteration stays
/// close to the converged solution.
#[test]
fn step_warm_starts_and_reset_forgets() {
    let h = 20;
    let (r, n) = cycle(h + 1);
    let mech = Mechanism::new(Params::paper());
    let plant = Mechanism::new(Params::new(RawParams { M: 0.1, ..Params::paper().raw() }).unwrap());
    let mut m = mpc(mech, h);
    let mut exact = mpc(mech, h);
    assert!(!m.is_warm());
    let mut s = PlantState::new(&plant, row(&r[0], 0), Vector3::zeros()).unwrap();
    let mut worst = [0.0f64; 3];
    for k in 0..n {
        let reference = window(&r, k, h);
        let tau = m.step(&s.q, &s.qd, &reference).unwrap();
        assert!(m.is_warm());
        exact.solve(&s.q, &s.qd, &reference, 100, 1e-10).unwrap();
        for i in 0..3 {
            worst[i] = worst[i].max((tau[i] - exact.solution()[0][0][i]).abs() / TAU_MAX[i]);
        }
        s = rk4_step(&plant, Model::Distributed, &s, &tau, DT).unwrap();
    }
    assert!(
        worst.iter().all(|w| *w < 0.05),
        "warm-started step off the converged first control by {worst:?} of tau_max"
    );
    let reference = window(&r, 100, h);
    m.reset();
    assert!(!m.is_warm());
    let after_reset = m.step(&row(&r[0], 100), &row(&r[1], 100), &reference).unwrap();
    let fresh = mpc(mech, h).step(&row(&r[0], 100), &row(&r[1], 100), &reference).unwrap();
    assert_eq!(after_reset, fresh);
}

#[test]
fn refuses_a_state_or_reference_outside_the_workspace_and_bad_settings() {
    let h = 5;
    let (r, _) = cycle(h + 1);
    let mut m = mpc(Mechanism::new(Params::paper()), h);
    let (q, qd) = (row(&r[0], 0), row(&r[1], 0));
    let reference = window(&r, 0, h);
    // the current state outside the workspace: sample 0, named q
    let e = m.step(&Vector3::new(0.29, q[1], q[2]), &qd, &reference).unwrap_err();
    assert!(matches!(e.error, Error::OutOfWorkspace { .. }) && e.index == 0 && e.input.unwrap().name == "q", "{e}");
    let e = m.solve(&q, &Vector3::new(f64::NAN, 0.0, 0.0), &reference, 10, 1e-10).unwrap_err();
    assert!(matches!(e.error, Error::NonFinite { argument: "qd", component: 0, .. }), "{e}");
    // a reference row outside the workspace or singular names its sample
    let mut bad = r[0][..3 * (h + 1)].to_vec();
    bad[3 * 3] = 0.29;
    let e = m.step(&q, &qd, &Reference { q: &bad, ..reference }).unwrap_err();
    assert!(matches!(e.error, Error::OutOfWorkspace { .. }) && e.index == 3 && e.input.unwrap().name == "q_ref", "{e}");
    assert!(e.to_string().starts_with("sample 3: q_ref = (0.29, "), "{e}");
    let mut singular = r[0][..3 * (h + 1)].to_vec();
    singular[3 * 2..3 * 2 + 3].copy_from_slice(&[0.0, 0.0, 0.0]);
    let e = m.cost(&q, &qd, &r[2][..3 * h], &Reference { q: &singular, ..reference }).unwrap_err();
    assert!(e.index == 2 && matches!(e.error, Error::Singular { .. } | Error::OutOfWorkspace { .. }), "{e}");
    let mut nan = r[1][..3 * (h + 1)].to_vec();
    nan[3 * 4 + 2] = f64::INFINITY;
    let e = m.solve(&q, &qd, &Reference { qd: &nan, ..reference }, 10, 1e-10).unwrap_err();
    assert!(matches!(e.error, Error::NonFinite { argument: "qd_ref", component: 2, .. }) && e.index == 4, "{e}");
    let e = m.solve(&q, &qd, &reference, 10, -1.0).unwrap_err();
    assert!(matches!(e.error, Error::InvalidParameter { name: "tol", .. }) && e.input.is_none(), "{e}");
    // a given sequence whose predicted states leave the workspace is an error of `cost`
    let push = vec![60.0; 3 * h];
    let e = Mpc::new(MpcSettings { dt: 0.02, ..*m.settings() }).unwrap().cost(&q, &qd, &push, &reference).unwrap_err();
    assert!(matches!(e.error, Error::OutOfWorkspace { .. } | Error::Singular { .. }), "{e}");
    assert!(e.index > 0 && e.input.unwrap().name == "q", "{e}");
    // settings
    let s = *m.settings();
    for (bad, name) in [
        (MpcSettings { dt: 0.0, ..s }, "dt"),
        (MpcSettings { horizon: 0, ..s }, "horizon"),
        (MpcSettings { tau_max: Vector3::new(60.0, 0.0, 15.0), ..s }, "tau_max"),
        (MpcSettings { tau_weight: Vector3::new(1.0, 1.0, 0.0), ..s }, "tau_weight"),
        (MpcSettings { q_weight: Vector3::new(1.0, -1.0, 0.0), ..s }, "q_weight"),
        (MpcSettings { qd_weight: Vector3::new(f64::NAN, 1.0, 0.0), ..s }, "qd_weight"),
        (MpcSettings { step_iterations: 0, ..s }, "step_iterations"),
    ] {
        let e = Mpc::new(bad).unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { name: n, .. } if n == name), "{name}: {e}");
    }
}

/// A trial whose predicted states leave the workspace is rejected, not an error: near the edge
/// of the workspace along q1, with weights that ask for a large step at once, the full steps
/// of the first iterations overshoot past the edge and are refused.
#[test]
fn trials_leaving_the_workspace_are_rejected() {
    let mech = Mechanism::new(Params::paper());
    let h = 10;
    // the edge of the workspace along q1 at the home angles, by bisection
    let (mut inside, mut outside) = (0.0, 0.3);
    for _ in 0..60 {
        let mid = 0.5 * (inside + outside);
        if mech.configuration(&Vector3::new(mid, FRAC_PI_4, FRAC_PI_4)).is_ok() {
            inside = mid;
        } else {
            outside = mid;
        }
    }
    let target = Vector3::new(inside - 2e-3, FRAC_PI_4, FRAC_PI_4);
    let rq: Vec<f64> = (0..=h).flat_map(|_| target.iter().copied().collect::<Vec<_>>()).collect();
    let rqd = vec![0.0; 3 * (h + 1)];
    let reference = Reference { q: &rq, qd: &rqd, tau: None };
    let settings = MpcSettings {
        q_weight: Vector3::new(1e12, 1e12, 1e12),
        qd_weight: Vector3::zeros(),
        tau_max: Vector3::new(1e4, 1e3, 1e3),
        ..MpcSettings::new(mech, Model::Distributed, DT, h, Vector3::zeros())
    };
    let mut m = Mpc::new(settings).unwrap();
    let q0 = Vector3::new(inside - 0.03, FRAC_PI_4, FRAC_PI_4);
    let sol = m.solve(&q0, &Vector3::zeros(), &reference, 100, 1e-10).unwrap();
    assert!(sol.rejected > 0, "{sol:?}");
    assert!(sol.cost.is_finite() && sol.iterations > 0, "{sol:?}");
    assert!(m.solution()[1].iter().all(|q| mech.configuration(q).is_ok()));
}

/// Every SIMD level of the batched derivatives gives the same bits (the batched calls equal the
/// scalar ones exactly).
#[test]
fn the_same_bits_at_every_simd_level() {
    let h = 20;
    let (r, _) = cycle(h + 1);
    let mech = Mechanism::new(Params::paper());
    let reference = window(&r, 150, h);
    let (q, qd) = (row(&r[0], 150) + Vector3::new(1e-3, -2e-3, 3e-3), row(&r[1], 150));
    let solve = |m: Mechanism| {
        let mut c = mpc(m, h);
        let sol = c.solve(&q, &qd, &reference, 100, 1e-10).unwrap();
        (sol, c.solution()[0].to_vec())
    };
    let scalar = solve(mech.with_simd_level(SimdLevel::Scalar).unwrap());
    for level in SimdLevel::ALL.into_iter().filter(|l| l.available()) {
        assert_eq!(solve(mech.with_simd_level(level).unwrap()), scalar, "{level:?}");
    }
}
