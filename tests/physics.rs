//! Physics checks of the Rust core, written independently of the virtual-work formulas:
//! energies from body positions (finite differences in time), round trips, finite-difference
//! Jacobians, on random parameters and states (proptest).

use asymbot::{kinematics, Assembly, Branch, Elbow, Error, Mechanism, Model, Params, RawParams, Singularity};
use nalgebra::Vector3;
use proptest::prelude::*;
use std::f64::consts::FRAC_PI_4;

/// Random but assemblable parameters, random inertias.
fn params() -> impl Strategy<Value = Params> {
    (
        (0.12..0.3f64, 0.04..0.12f64, 0.12..0.3f64, 0.25..0.45f64, 0.2..0.4f64),
        (0.05..1.0f64, 0.05..1.0f64, 0.05..1.0f64, 0.05..1.0f64, 0.05..1.0f64, 0.05..1.0f64, 0.0..1.0f64),
        (0.0..2e-3f64, 0.0..5e-3f64, 0.0..5e-3f64, 1.0..20.0f64),
    )
        .prop_filter_map(
            "assemblable",
            |((ll, l, a1, a2, a5), (m1, m2, m3, m4, m5, m6, load), (i1, i2, i3, g))| {
                let raw = RawParams {
                    L: ll,
                    l,
                    a1,
                    a2,
                    a4: 0.1,
                    a5,
                    a6: 0.1,
                    m1,
                    m2,
                    m3,
                    m4,
                    m5,
                    m6,
                    M: load,
                    g,
                    I_AC: i1,
                    I_CE: i2,
                    I_par: i3,
                    ..RawParams::default()
                };
                Params::new(raw).ok()
            },
        )
}

/// A smooth actuator trajectory around the home pose: value, rate, acceleration at t.
#[derive(Clone, Copy, Debug)]
struct Traj {
    amp: [f64; 3],
    freq: [f64; 3],
    phase: [f64; 3],
}

impl Traj {
    fn at(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let base = [0.0, FRAC_PI_4, FRAC_PI_4];
        let f = |k: usize, d: u32| {
            let (a, w, p) = (self.amp[k], self.freq[k], self.phase[k]);
            let arg = w * t + p;
            match d {
                0 => base[k] + a * arg.sin(),
                1 => a * w * arg.cos(),
                _ => -a * w * w * arg.sin(),
            }
        };
        (
            Vector3::new(f(0, 0), f(1, 0), f(2, 0)),
            Vector3::new(f(0, 1), f(1, 1), f(2, 1)),
            Vector3::new(f(0, 2), f(1, 2), f(2, 2)),
        )
    }
}

fn traj() -> impl Strategy<Value = Traj> {
    (
        (0.0..0.05f64, 0.0..0.25f64, 0.0..0.25f64),
        (0.5..10.0f64, 0.5..30.0f64, 0.5..30.0f64),
        (0.0..6.3f64, 0.0..6.3f64, 0.0..6.3f64),
    )
        .prop_map(|((a1, a2, a3), (w1, w2, w3), (p1, p2, p3))| Traj {
            amp: [a1, a2, a3],
            freq: [w1, w2, w3],
            phase: [p1, p2, p3],
        })
}

/// Positions of the lumped masses at q, with their masses, and the two distal-bar vectors
/// and the parallelogram angle (for the rotational energies).
struct Bodies {
    points: [(f64, Vector3<f64>); 8],
    r_ce: Vector3<f64>,
    r_df: Vector3<f64>,
    theta_h: f64,
}

fn bodies(p: &Params, q: &Vector3<f64>) -> Option<Bodies> {
    let x = kinematics::forward_kinematics(p, q).ok()?;
    let (a1, ll, l) = (p.a1(), p.L(), p.l());
    let a = Vector3::new(0.0, -ll, 0.0);
    let b = Vector3::new(0.0, ll, 0.0);
    let c = Vector3::new(0.0, -ll - a1 * q[1].cos(), a1 * q[1].sin());
    let d = Vector3::new(0.0, ll + a1 * q[2].cos(), a1 * q[2].sin());
    let e = x - Vector3::new(0.0, l, 0.0);
    let f = x + Vector3::new(0.0, l, 0.0);
    let s = (p.a5().powi(2) - x[1].powi(2)).sqrt();
    let h = Vector3::new(q[0], 0.0, 0.0);
    let i = Vector3::new(q[0], x[1], s);
    Some(Bodies {
        points: [
            (p.m1(), (a + c) / 2.0),
            (p.m1(), (b + d) / 2.0),
            (p.m2(), (c + e) / 2.0),
            (p.m2(), (d + f) / 2.0),
            (p.m3() + p.M(), x),
            (p.m4(), h),
            (p.m5(), (h + i) / 2.0),
            (p.m6(), i),
        ],
        r_ce: e - c,
        r_df: f - d,
        theta_h: s.atan2(-x[1]),
    })
}

/// Five-point central difference of a vector-valued function of time.
fn ddt<T: std::ops::Sub<Output = T> + std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T> + Copy>(
    f: impl Fn(f64) -> T,
    t: f64,
    h: f64,
) -> T {
    (f(t - 2.0 * h) - f(t + 2.0 * h) + (f(t + h) - f(t - h)) * 8.0) * (1.0 / (12.0 * h))
}

fn potential(p: &Params, q: &Vector3<f64>) -> f64 {
    // gravity is +g along x3: V = −Σ m g x3
    bodies(p, q).unwrap().points.iter().map(|(m, r)| -m * p.g() * r[2]).sum()
}

fn kinetic(p: &Params, model: Model, tr: &Traj, t: f64) -> f64 {
    const H: f64 = 1e-5;
    let at = |s: f64| bodies(p, &tr.at(s).0).unwrap();
    let b0 = at(t);
    let mut total = 0.0;
    for k in 0..b0.points.len() {
        let v = ddt(|s| at(s).points[k].1, t, H);
        total += 0.5 * b0.points[k].0 * v.norm_squared();
    }
    if model == Model::Distributed {
        let qd = tr.at(t).1;
        let w_ce = b0.r_ce.cross(&ddt(|s| at(s).r_ce, t, H)) / b0.r_ce.norm_squared();
        let w_df = b0.r_df.cross(&ddt(|s| at(s).r_df, t, H)) / b0.r_df.norm_squared();
        let th_d = ddt(|s| at(s).theta_h, t, H);
        total += 0.5 * p.I_AC() * (qd[1].powi(2) + qd[2].powi(2))
            + 0.5 * p.I_CE() * (w_ce.norm_squared() + w_df.norm_squared())
            + 0.5 * p.I_par() * th_d * th_d;
    }
    total
}

#[test]
fn home_pose_matches_the_conventions() {
    let m = Mechanism::new(Params::paper());
    let q = Vector3::new(0.0, FRAC_PI_4, FRAC_PI_4);
    let x = m.forward_kinematics(&q).unwrap();
    assert!(x[0].abs() < 1e-15 && x[1].abs() < 1e-15);
    assert!((x[2] - 0.319510).abs() < 5e-7, "x3 = {}", x[2]);
    let r = kinematics::constraint_residuals(m.params(), &q, &x);
    assert!(r.norm() < 1e-15);
    // the other root of eq. 1 for the same q (platform above the line of the elbows) solves
    // eq. 1 too, but is not reachable in the working mode
    let centre_x3 = 0.2 * FRAC_PI_4.sin();
    let other = Vector3::new(0.0, 0.0, 2.0 * centre_x3 - x[2]);
    assert!(kinematics::constraint_residuals(m.params(), &q, &other).norm() < 1e-15);
    assert!(matches!(m.inverse_kinematics(&other), Err(asymbot::Error::OtherAssemblyMode { .. })));
}

/// The working mode is the det Jx > 0 assembly mode, followed continuously: on the straight
/// joint-space line from (0, π/4, π/4) to (0, 3.0, 1.8) with Table 1 the larger-x3 root of
/// eq. 1 jumps to the other mode (about 87 % of the way, where the line between the circle
/// centres turns past vertical), while the det Jx > 0 root moves continuously and det Jx
/// stays well away from zero.
#[test]
fn working_mode_follows_det_jx_not_the_larger_x3_root() {
    let m = Mechanism::new(Params::paper());
    let (a, b) = (Vector3::new(0.0, FRAC_PI_4, FRAC_PI_4), Vector3::new(0.0, 3.0, 1.8));
    let n = 20_000;
    let (mut prev, mut min_det, mut largest_step) = (None::<Vector3<f64>>, f64::INFINITY, 0.0f64);
    let mut jump = None;
    for i in 0..=n {
        let s = i as f64 / n as f64;
        let q = a + (b - a) * s;
        let x = m.forward_kinematics(&q).unwrap();
        let (jx, _) = m.jacobians(&q).unwrap();
        min_det = min_det.min(jx.determinant());
        // the other root of the same q: the mirror image of x in the line of the centres
        let c2 = Vector3::new(
            0.0,
            -(m.params().L() - m.params().l()) - m.params().a1() * q[1].cos(),
            m.params().a1() * q[1].sin(),
        );
        let c3 = Vector3::new(
            0.0,
            (m.params().L() - m.params().l()) + m.params().a1() * q[2].cos(),
            m.params().a1() * q[2].sin(),
        );
        let d = (c3 - c2).normalize();
        let v = x - c2;
        let mirror = c2 + d * (2.0 * v.dot(&d)) - v;
        if mirror[2] > x[2] && jump.is_none() {
            jump = Some(s);
        }
        if let Some(p) = prev {
            largest_step = largest_step.max((x - p).norm());
        }
        prev = Some(x);
    }
    let jump = jump.expect("the larger-x3 root leaves the working mode on this line");
    assert!((0.85..0.89).contains(&jump), "larger-x3 root jumps at {jump}");
    assert!(min_det > 0.026, "min det Jx = {min_det}");
    eprintln!("larger-x3 root leaves at {jump:.4}, min det Jx = {min_det:.4} m², largest step {largest_step:.2e} m");
    // continuous: joint steps of 1.2e-4 rad move x by about 1e-4 m at most, while a switch
    // of root would move it by the distance between the roots (centimetres here)
    assert!(largest_step < 1e-3, "largest step of x: {largest_step} m");
}

/// |a − b| modulo 2π, componentwise, largest.
fn angle_distance(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let tau = 2.0 * std::f64::consts::PI;
    (a - b).iter().map(|d| (d - tau * (d / tau).round()).abs()).fold(0.0, f64::max)
}

/// q = (0, −1.2, −1.2) puts both elbows in (J_q22, J_q33 < 0): IK on the home branch finds
/// other angles for the same x, IK on the branch that `branches` reports finds q again.
#[test]
fn inverse_kinematics_takes_the_branch_of_each_limb() {
    let m = Mechanism::new(Params::paper());
    let q = Vector3::new(0.0, -1.2, -1.2);
    let x = m.forward_kinematics(&q).unwrap();
    assert_eq!(m.branches(&q).unwrap(), [-1.0, -1.0, 1.0]);
    let home = m.inverse_kinematics(&x).unwrap();
    assert!((home - Vector3::new(0.0, 0.133, 0.133)).amax() < 1e-3, "{home}");
    assert_eq!(m.branches(&home).unwrap(), [1.0, 1.0, 1.0]);
    let both_in = Branch { left: Elbow::In, right: Elbow::In };
    assert_eq!(Branch::from_signs(-1.0, -1.0), Some(both_in));
    let back = m.inverse_kinematics_on(&x, both_in, Assembly::Working).unwrap();
    assert!((back - q).norm() < 1e-12, "{back}");
    // one limb on each branch
    let mixed = Vector3::new(0.0, -1.5, 0.6);
    let branch = Branch { left: Elbow::In, right: Elbow::Out };
    assert_eq!(Branch::from_signs(m.branches(&mixed).unwrap()[0], m.branches(&mixed).unwrap()[1]), Some(branch));
    let x = m.forward_kinematics(&mixed).unwrap();
    assert!((m.inverse_kinematics_on(&x, branch, Assembly::Working).unwrap() - mixed).norm() < 1e-12);
    // the margins at (q, x) in the other assembly mode: det Jx < 0
    let home_x = m.forward_kinematics(&Vector3::new(0.0, FRAC_PI_4, FRAC_PI_4)).unwrap();
    let other = Vector3::new(0.0, 0.0, 2.0 * 0.2 * FRAC_PI_4.sin() - home_x[2]);
    assert_eq!(m.branches_at(&Vector3::new(0.0, FRAC_PI_4, FRAC_PI_4), &other).unwrap()[2], -1.0);
}

/// The tangent pose, the two circles of eq. 1 touching (Table 1: q2 = q3 = 0 and nearby):
/// round-off makes h² slightly negative; it is the det Jx = 0 singularity, not a point
/// outside the workspace.
#[test]
fn the_tangent_pose_is_a_singularity() {
    let m = Mechanism::new(Params::paper());
    for q in [Vector3::new(0.0, 1e-9, 1e-9), Vector3::zeros(), Vector3::new(0.0, -1e-9, -1e-9)] {
        let x = m.forward_kinematics(&q).unwrap();
        assert!(x.norm() < 1e-8, "{x}");
        assert!(m.margins(&q).unwrap()[0].abs() < 1e-12);
        let z = Vector3::zeros();
        match m.inverse_dynamics(Model::Lumped, &q, &z, &z) {
            Err(Error::Singular { kind: Singularity::DetJx, .. }) => {}
            other => panic!("{q}: {other:?}"),
        }
    }
    // with q1 > 0 the circles shrink and no longer meet
    assert!(matches!(m.forward_kinematics(&Vector3::new(0.01, 0.0, 0.0)), Err(Error::OutOfWorkspace { .. })));
}

#[test]
fn model_names_parse_in_any_case_with_a_real_error_type() {
    assert_eq!("Lumped".parse::<Model>(), Ok(Model::Lumped));
    assert_eq!("DISTRIBUTED".parse::<Model>(), Ok(Model::Distributed));
    let err = "fancy".parse::<Model>().unwrap_err();
    let err: &dyn std::error::Error = &err;
    assert_eq!(err.to_string(), "model must be 'lumped' or 'distributed'");
    // the crate's nalgebra is re-exported, so callers need not match its version
    let q: asymbot::nalgebra::Vector3<f64> = asymbot::nalgebra::Vector3::new(0.0, FRAC_PI_4, FRAC_PI_4);
    assert!(Mechanism::new(Params::paper()).forward_kinematics(&q).is_ok());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// IK∘FK on every elbow branch (the branch `branches` reports at q), and FK∘IK on every
    /// branch that reaches x in the working mode.
    #[test]
    fn round_trips_on_every_branch(p in params(), q1 in -0.1..0.1f64, q2 in -3.1..3.1f64, q3 in -3.1..3.1f64) {
        let m = Mechanism::new(p);
        let q = Vector3::new(q1, q2, q3);
        let Ok(x) = m.forward_kinematics(&q) else { return Ok(()) };
        let [det, j2, j3, _] = m.margins(&q).unwrap();
        // acos is ill-conditioned next to the serial singularities, FK next to det Jx = 0
        if j2.abs().min(j3.abs()) < 1e-3 || det < 1e-3 { return Ok(()) }
        let signs = m.branches(&q).unwrap();
        let branch = Branch::from_signs(signs[0], signs[1]).unwrap();
        let back = m.inverse_kinematics_on(&x, branch, Assembly::Working).unwrap();
        prop_assert!(angle_distance(&back, &q) < 1e-9, "IK(FK(q)) = {back} != {q} on {branch:?}");
        prop_assert!(back.iter().skip(1).all(|a| a.abs() <= std::f64::consts::PI));
        for left in [Elbow::Out, Elbow::In] {
            for right in [Elbow::Out, Elbow::In] {
                let b = Branch { left, right };
                let Ok(qb) = m.inverse_kinematics_on(&x, b, Assembly::Working) else { continue };
                prop_assert!((m.forward_kinematics(&qb).unwrap() - x).norm() < 1e-9, "FK(IK(x)) on {b:?}");
                let s = m.branches(&qb).unwrap();
                prop_assert!(Branch::from_signs(s[0], s[1]).is_none_or(|got| got == b), "{b:?}: {s:?}");
            }
        }
    }

    #[test]
    fn fk_ik_round_trips(p in params(), tr in traj(), t in 0.0..10.0f64) {
        let m = Mechanism::new(p);
        let q = tr.at(t).0;
        let Ok(x) = m.forward_kinematics(&q) else { return Ok(()) };
        prop_assert!(kinematics::constraint_residuals(&p, &q, &x).norm() < 1e-14);
        let q2 = m.inverse_kinematics(&x).unwrap();
        prop_assert!((q2 - q).norm() < 1e-12, "IK(FK(q)) = {q2} != {q}");
        let x2 = m.forward_kinematics(&q2).unwrap();
        prop_assert!((x2 - x).norm() < 1e-12);
    }

    #[test]
    fn jacobians_and_motion_match_finite_differences(p in params(), tr in traj(), t in 0.0..10.0f64) {
        let m = Mechanism::new(p);
        let (q, qd, qdd) = tr.at(t);
        let Ok((_, xd, xdd)) = m.forward_kinematics_motion(&q, &qd, &qdd) else { return Ok(()) };
        // the finite differences at two steps: their difference bounds the truncation error,
        // which grows without bound near a singularity (a wrong term is off by O(1) anyway)
        let two_steps = |f: &dyn Fn(f64) -> Vector3<f64>| (ddt(f, t, 1e-5), ddt(f, t, 2e-5));
        let (xd_fd, xd_fd2) = two_steps(&|s| m.forward_kinematics(&tr.at(s).0).unwrap());
        let (xdd_fd, xdd_fd2) = two_steps(&|s| m.forward_kinematics_motion(&tr.at(s).0, &tr.at(s).1, &tr.at(s).2).unwrap().1);
        let scale = 1.0 + xd.norm();
        prop_assert!((xd - xd_fd).norm() < 1e-8 * scale + (xd_fd - xd_fd2).norm(), "xd {xd} vs fd {xd_fd}");
        prop_assert!((xdd - xdd_fd).norm() < 1e-6 * (1.0 + xdd.norm()) + (xdd_fd - xdd_fd2).norm(), "xdd {xdd} vs fd {xdd_fd}");
        // J_xq = ∂x/∂q against central differences of the forward kinematics
        let jxq = asymbot::kinematics::Configuration::assemble(&p, &q, &m.forward_kinematics(&q).unwrap()).jxq();
        for k in 0..3 {
            let dq = Vector3::ith(k, 1e-6);
            let col = (m.forward_kinematics(&(q + dq)).unwrap() - m.forward_kinematics(&(q - dq)).unwrap()) / 2e-6;
            prop_assert!((jxq.column(k) - col).norm() < 1e-6 * (1.0 + col.norm()), "J_xq column {k}: {} vs {col}", jxq.column(k));
        }
        // eq. 2 itself: Jx·ẋ = Jq·q̇
        let (jx, jq) = m.jacobians(&q).unwrap();
        prop_assert!((jx * xd - jq * qd).norm() < 1e-12 * (1.0 + (jq * qd).norm()));
    }

    #[test]
    fn task_space_maps_invert_the_forward_ones(p in params(), tr in traj(), t in 0.0..10.0f64) {
        let m = Mechanism::new(p).with_singular_tol(1e-3).unwrap();
        let (q, qd, qdd) = tr.at(t);
        let Ok((_, xd, xdd)) = m.forward_kinematics_motion(&q, &qd, &qdd) else { return Ok(()) };
        let Ok(qd_back) = m.joint_rates(&q, &xd) else { return Ok(()) };
        let j = m.task_jacobian(&q).unwrap();
        prop_assert!((j * qd - xd).norm() < 1e-11 * (1.0 + xd.norm()), "J q̇ {} vs ẋ {xd}", j * qd);
        prop_assert!((qd_back - qd).norm() < 1e-9 * (1.0 + qd.norm()), "q̇ back {qd_back} vs {qd}");
        let qdd_back = m.joint_accelerations(&q, &qd, &xdd).unwrap();
        prop_assert!((qdd_back - qdd).norm() < 1e-8 * (1.0 + qdd.norm()), "q̈ back {qdd_back} vs {qdd}");
        let (mm, h) = m.dynamics_terms(Model::Distributed, &q, &qd).unwrap();
        let tau = m.inverse_dynamics(Model::Distributed, &q, &qd, &qdd).unwrap();
        prop_assert!((mm * qdd + h - tau).norm() < 1e-10 * (1.0 + tau.norm()));
    }

    #[test]
    fn energy_balance_both_models(p in params(), tr in traj(), t in 0.0..10.0f64) {
        let m = Mechanism::new(p).with_singular_tol(1e-3).unwrap();
        let (q, qd, qdd) = tr.at(t);
        // stay clear of the workspace boundary so that the finite differences are valid
        if (-0.02..=0.02).any_fail(|dt| m.configuration(&tr.at(t + dt).0).is_err()) { return Ok(()); }
        for model in [Model::Lumped, Model::Distributed] {
            let tau = m.inverse_dynamics(model, &q, &qd, &qdd).unwrap();
            let power = tau.dot(&qd);
            let energy = |s: f64| kinetic(&p, model, &tr, s) + potential(&p, &tr.at(s).0);
            let de = ddt(energy, t, 2.5e-4);
            // scale: the size of the individual power terms
            let scale = tau.abs().dot(&qd.abs()) + 1e-3;
            prop_assert!((power - de).abs() < 1e-5 * scale, "{model:?}: tau.qd = {power}, dE/dt = {de}");
        }
    }

    #[test]
    fn static_equilibrium_is_the_gradient_of_v(p in params(), tr in traj(), t in 0.0..10.0f64) {
        let m = Mechanism::new(p).with_singular_tol(1e-3).unwrap();
        let q = tr.at(t).0;
        let h = 1e-5;
        for k in 0..3 {
            let dq = Vector3::ith(k, h);
            if m.configuration(&(q + 2.0 * dq)).is_err() || m.configuration(&(q - 2.0 * dq)).is_err() { return Ok(()); }
        }
        let z = Vector3::zeros();
        for model in [Model::Lumped, Model::Distributed] {
            let tau = m.inverse_dynamics(model, &q, &z, &z).unwrap();
            prop_assert_eq!(m.gravity_forces(model, &q).unwrap(), tau);
            let grad = Vector3::from_fn(|k, _| {
                let dq = Vector3::ith(k, h);
                ddt(|s| potential(&p, &(q + dq * (s / h))), 0.0, h)
            });
            prop_assert!((tau - grad).norm() < 1e-7 * (1.0 + grad.norm()), "{model:?}: {tau} vs {grad}");
        }
    }

    #[test]
    fn mass_matrix_spd_and_identity(p in params(), tr in traj(), t in 0.0..10.0f64) {
        let m = Mechanism::new(p);
        let (q, qd, qdd) = tr.at(t);
        for model in [Model::Lumped, Model::Distributed] {
            let Ok(mm) = m.mass_matrix(model, &q) else { return Ok(()) };
            prop_assert!((mm - mm.transpose()).norm() < 1e-12 * mm.norm());
            prop_assert!(mm.symmetric_eigenvalues().min() > 0.0);
            let tau = m.inverse_dynamics(model, &q, &qd, &qdd).unwrap();
            let h = m.bias_forces(model, &q, &qd).unwrap();
            prop_assert!((mm * qdd + h - tau).norm() < 1e-12 * (1.0 + tau.norm()));
            let back = m.forward_dynamics(model, &q, &qd, &tau).unwrap();
            prop_assert!((back - qdd).norm() < 1e-9 * (1.0 + qdd.norm()));
        }
    }

    #[test]
    fn zero_inertias_make_distributed_equal_lumped(p in params(), tr in traj(), t in 0.0..10.0f64) {
        let mut raw = p.raw();
        raw.I_AC = 0.0;
        raw.I_CE = 0.0;
        raw.I_par = 0.0;
        let m = Mechanism::new(Params::new(raw).unwrap());
        let (q, qd, qdd) = tr.at(t);
        let Ok(a) = m.inverse_dynamics(Model::Lumped, &q, &qd, &qdd) else { return Ok(()) };
        let b = m.inverse_dynamics(Model::Distributed, &q, &qd, &qdd).unwrap();
        prop_assert_eq!(a, b);
    }
}

trait AnyFail {
    fn any_fail(self, f: impl Fn(f64) -> bool) -> bool;
}

impl AnyFail for std::ops::RangeInclusive<f64> {
    /// true if `f` holds at any of 9 points spread over the range
    fn any_fail(self, f: impl Fn(f64) -> bool) -> bool {
        let (a, b) = (*self.start(), *self.end());
        (0..=8).any(|k| f(a + (b - a) * k as f64 / 8.0))
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// With actuator friction the power balance gains the dissipated power:
    /// τ·q̇ = d/dt(T + V) + Σ (fv q̇² + fc q̇ σ(q̇)).
    #[test]
    fn power_balance_with_friction(p in params(), tr in traj(), t in 0.0..10.0f64,
                                   fv in (0.0..2.0f64, 0.0..2.0f64, 0.0..2.0f64),
                                   fc in (0.0..3.0f64, 0.0..3.0f64, 0.0..3.0f64),
                                   smooth in proptest::bool::ANY) {
        let mut raw = p.raw();
        (raw.fv1, raw.fv2, raw.fv3) = fv;
        (raw.fc1, raw.fc2, raw.fc3) = fc;
        raw.v_eps = if smooth { 0.05 } else { 0.0 };
        let p = Params::new(raw).unwrap();
        let m = Mechanism::new(p).with_singular_tol(1e-3).unwrap();
        let (q, qd, qdd) = tr.at(t);
        if (-0.02..=0.02).any_fail(|dt| m.configuration(&tr.at(t + dt).0).is_err()) { return Ok(()); }
        let sigma = |v: f64| if smooth { (v / 0.05).tanh() } else { v.signum() };
        let dissipated = fv.0 * qd[0] * qd[0] + fv.1 * qd[1] * qd[1] + fv.2 * qd[2] * qd[2]
            + fc.0 * qd[0] * sigma(qd[0]) + fc.1 * qd[1] * sigma(qd[1]) + fc.2 * qd[2] * sigma(qd[2]);
        prop_assert!(dissipated >= 0.0);
        for model in [Model::Lumped, Model::Distributed] {
            let tau = m.inverse_dynamics(model, &q, &qd, &qdd).unwrap();
            let de = ddt(|s| kinetic(&p, model, &tr, s) + potential(&p, &tr.at(s).0), t, 2.5e-4);
            let scale = tau.abs().dot(&qd.abs()) + 1e-3;
            prop_assert!((tau.dot(&qd) - de - dissipated).abs() < 1e-5 * scale,
                "{model:?}: tau.qd = {}, dE/dt + P_f = {}", tau.dot(&qd), de + dissipated);
            // friction does not enter the mass matrix: M q̈ + h = τ still holds
            let mm = m.mass_matrix(model, &q).unwrap();
            let h = m.bias_forces(model, &q, &qd).unwrap();
            prop_assert!((mm * qdd + h - tau).norm() < 1e-12 * (1.0 + tau.norm()));
        }
    }
}
