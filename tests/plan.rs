//! The time-optimal planner on the Adept cycle of README.md (`asymbot::plan::path`): the
//! cycle times of README.md; the efforts at the grid points, recomputed through the checked
//! scalar calls, stay within the limits; friction is accounted for conservatively; the batch
//! over translated copies agrees with single plans; inf means no limit; bad input names the
//! grid point.

use asymbot::error::{Cause, GridPoint, Located, Place};
use asymbot::plan::path::Axis;
use asymbot::plan::{self, Limits, MarginLimits, Planner, NONE};
use asymbot::{BatchError, Error, ErrorCode, Mechanism, Model, OnError, Params, RawParams};
use nalgebra::Vector3;

#[path = "support/adept.rs"]
mod adept;
use adept::{cycle, fixture, Fixture};

fn row(a: &[f64], i: usize) -> Vector3<f64> {
    Vector3::new(a[3 * i], a[3 * i + 1], a[3 * i + 2])
}

fn planner(mech: Mechanism, f: &Fixture) -> Planner {
    Planner::new(mech, Model::Distributed, Limits::efforts(f.tau_max).unwrap(), MarginLimits::default())
}

/// The largest |τ_j|/tau_max_j at the grid points, for the s̈ of the interval before and the
/// one after each point, τ from the checked calls at q = IK(x), q̇ = J⁻¹x′ṡ, q̈ from x′s̈ + x″ṡ².
fn worst_effort(mech: &Mechanism, f: &Fixture, p: &Planner, model: Model) -> f64 {
    let prof = p.profile();
    let mut worst = 0.0f64;
    let mut start = 0;
    for &len in &f.pieces {
        for i in start..start + len {
            let q = mech.inverse_kinematics(&row(&f.x, i)).unwrap();
            let qd = mech.joint_rates(&q, &(row(&f.xp, i) * prof.sd[i])).unwrap();
            let before = if i > start { Some(prof.sdd[i - 1]) } else { None };
            let after = if i + 1 < start + len { Some(prof.sdd[i]) } else { None };
            for u in [before, after].into_iter().flatten() {
                let xdd = row(&f.xp, i) * u + row(&f.xpp, i) * (prof.sd[i] * prof.sd[i]);
                let qdd = mech.joint_accelerations(&q, &qd, &xdd).unwrap();
                let tau = mech.inverse_dynamics(model, &q, &qd, &qdd).unwrap();
                for j in 0..3 {
                    worst = worst.max(tau[j].abs() / f.tau_max[j]);
                }
            }
        }
        start += len;
    }
    worst
}

/// README.md: 0.4231 s along x1 from (−0.1525, 0, 0.32), 0.3471 s along x2 from
/// (0, −0.1525, 0.32).
#[test]
fn the_cycle_times_are_those_of_the_readme() {
    let mech = Mechanism::new(Params::paper());
    for (at, axis, readme) in [([-0.1525, 0.0, 0.32], Axis::X1, 0.4231), ([0.0, -0.1525, 0.32], Axis::X2, 0.3471)] {
        let f = cycle(at, axis);
        let time = planner(mech, &f).plan(&f.path()).unwrap();
        assert!((time - readme).abs() < 5e-5, "{axis:?}: {time}");
    }
}

#[test]
fn the_grid_points_are_within_the_limits_and_some_limit_is_met() {
    let f = fixture();
    let mech = Mechanism::new(Params::paper());
    let mut p = planner(mech, &f);
    let time = p.plan(&f.path()).unwrap();
    assert!(time > 0.3 && time < 0.6, "{time}");
    let worst = worst_effort(&mech, &f, &p, Model::Distributed);
    assert!(worst <= 1.0 + 1e-9 && worst > 1.0 - 1e-9, "{worst}");
    let prof = p.profile();
    assert_eq!(prof.passes, 1);
    assert_eq!(prof.t[0], 0.0);
    assert!((prof.t[f.s.len() - 1] - time).abs() < 1e-15);
    // the two strokes meet at rest
    assert_eq!((prof.sd[f.pieces[0] - 1], prof.sd[f.pieces[0]]), (0.0, 0.0));
    assert_eq!(prof.active[f.pieces[0] - 1], NONE);
    // bang-bang: on all but the few switching intervals an effort is at its limit
    let intervals = prof.active.iter().filter(|a| **a != NONE).count();
    let at_limit = prof.usage.iter().filter(|u| (**u - 1.0).abs() < 1e-6).count();
    assert!(at_limit + 8 >= intervals, "{at_limit} of {intervals}");
    assert!(prof.sd.iter().zip(prof.sd_max).all(|(sd, max)| *sd <= max * (1.0 + 1e-12)));
}

#[test]
fn friction_is_accounted_for_conservatively() {
    let f = fixture();
    let frictionless = planner(Mechanism::new(Params::paper()), &f).plan(&f.path()).unwrap();
    // Coulomb friction alone: exact, one pass
    let coulomb = Params::new(RawParams { fc1: 3.0, fc2: 0.3, fc3: 0.3, ..RawParams::default() }).unwrap();
    let mech = Mechanism::new(coulomb);
    let mut p = planner(mech, &f);
    let with_coulomb = p.plan(&f.path()).unwrap();
    assert_eq!(p.profile().passes, 1);
    let worst = worst_effort(&mech, &f, &p, Model::Distributed);
    assert!(worst <= 1.0 + 1e-9 && worst > 1.0 - 1e-6, "{worst}");
    assert!(with_coulomb > frictionless);
    // viscous friction: bounded by its tangent at the previous pass's speed, within the
    // limits at every pass, and close to them at the last
    let viscous = Params::new(RawParams { fv1: 8.0, fv2: 0.4, fv3: 0.4, ..RawParams::default() }).unwrap();
    let mech = Mechanism::new(viscous);
    let mut p = planner(mech, &f);
    let with_viscous = p.plan(&f.path()).unwrap();
    let passes = p.profile().passes;
    let worst = worst_effort(&mech, &f, &p, Model::Distributed);
    assert!(passes > 1, "{passes}");
    assert!(worst <= 1.0 + 1e-9 && worst > 1.0 - 1e-3, "{worst} after {passes} passes");
    assert!(with_viscous > frictionless);
}

#[test]
fn a_batch_of_translated_paths_agrees_with_single_plans() {
    let f = fixture();
    let mech = Mechanism::new(Params::paper());
    let p = planner(mech, &f);
    // the second copy is 5 cm along x2, the third leaves the workspace (x1 beyond a2)
    let offsets = [0.0, 0.0, 0.0, 0.0, 0.05, 0.0, 0.2, 0.0, 0.0];
    let mut times = [0.0; 3];
    let mut codes = [0u8; 3];
    let failed = plan::durations(&p, &f.path(), &offsets, &mut times, OnError::Mask(&mut codes)).unwrap();
    assert_eq!(failed, 1);
    for (k, time) in times.iter().take(2).enumerate() {
        let single = planner(mech, &f).plan_translated(&f.path(), &row(&offsets, k)).unwrap();
        assert_eq!(*time, single);
    }
    assert!(times[2].is_nan());
    assert_eq!(codes, [0, 0, ErrorCode::OutOfReach as u8]);
    let err = plan::durations(&p, &f.path(), &offsets, &mut times, OnError::Raise).unwrap_err();
    assert!(
        matches!(
            err,
            BatchError { index: 2, error: Error::Located(Located { cause: Cause::OutOfWorkspace { .. }, .. }), .. }
        ),
        "{err}"
    );
    // the message names the path, its offset and the grid point; converted into an Error, the same
    let text = err.to_string();
    assert!(
        text.starts_with("sample 2: offset = (0.2, 0, 0): the path leaves the usable workspace at grid point "),
        "{text}"
    );
    let e = Error::from(err);
    assert_eq!(e.to_string(), text);
    assert_eq!((e.code(), e.place().and_then(|p| p.sample)), (ErrorCode::OutOfReach, Some(2)));
    assert!(e.grid_point().is_some_and(|p| p.index > 0));
}

/// inf is no limit for that actuator; with no finite effort or acceleration limit the plan
/// is refused, since it would take no time.
#[test]
fn inf_is_no_limit() {
    let f = fixture();
    let mech = Mechanism::new(Params::paper());
    let limited = planner(mech, &f).plan(&f.path()).unwrap();
    let free_slider = Limits::efforts([f64::INFINITY, 15.0, 15.0]).unwrap();
    let mut p = Planner::new(mech, Model::Distributed, free_slider, MarginLimits::default());
    let time = p.plan(&f.path()).unwrap();
    // along x1 the slider's 60 N binds: without it the arms' 15 N m do
    assert!(time.is_finite() && time > 0.0 && time < 0.9 * limited, "{time} {limited}");
    assert!(p.profile().active.iter().all(|a| *a != 0));
    let worst = worst_effort(&mech, &f, &p, Model::Distributed);
    assert!(worst.is_finite());
    let none = Limits::efforts([f64::INFINITY; 3]).unwrap_err();
    assert!(matches!(none, Error::InvalidParameter { name: "tau_max", .. }), "{none}");
    assert!(none.to_string().contains("takes no time"), "{none}");
    // acceleration limits alone bound the motion
    let accelerations = Limits::new([f64::INFINITY; 3], [f64::INFINITY; 3], [40.0, 300.0, 300.0]).unwrap();
    let time = Planner::new(mech, Model::Distributed, accelerations, MarginLimits::default()).plan(&f.path()).unwrap();
    assert!(time.is_finite() && time > 0.0, "{time}");
}

#[test]
fn bad_input_names_the_grid_point() {
    let f = fixture();
    let mech = Mechanism::new(Params::paper());
    // limits that cannot hold the robot still (gravity needs about 1.5 N m on q2 and q3)
    let mut weak =
        Planner::new(mech, Model::Distributed, Limits::efforts([60.0, 1.0, 1.0]).unwrap(), MarginLimits::default());
    match weak.plan(&f.path()) {
        Err(e @ Error::CannotHold { at: GridPoint { index: 0, .. }, joint: 1, effort, limit: 1.0 }) => {
            assert!(effort > 1.0);
            assert_eq!((e.code(), e.grid_point().map(|p| p.index)), (ErrorCode::InvalidParameter, Some(0)));
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(Limits::efforts([60.0, 0.0, 15.0]), Err(Error::InvalidParameter { name: "tau_max[1]", .. })));
    // the path moved out of the workspace: the first grid point beyond reach, with its s and x
    let err = planner(mech, &f).plan_translated(&f.path(), &Vector3::new(0.16, 0.0, 0.0)).unwrap_err();
    match err {
        Error::Located(Located {
            at: Place { point: Some(GridPoint { index, s, x }), sample: None, input: None },
            cause: Cause::OutOfWorkspace { .. },
        }) => {
            assert!(index > 0 && s == f.s[index] && x[0] == f.x[3 * index] + 0.16 && x[0] > 0.25, "{err}");
            assert!(err.to_string().contains(&format!("grid point {index}")), "{err}");
        }
        other => panic!("{other:?}"),
    }
    // too close to a singularity for the margins asked for
    let strict = MarginLimits::new(0.9, 0.05, 0.3).unwrap();
    let mut p = Planner::new(mech, Model::Distributed, Limits::efforts(f.tau_max).unwrap(), strict);
    let err = p.plan(&f.path()).unwrap_err();
    assert!(matches!(err.cause(), Cause::Singular { .. }) && err.grid_point().unwrap().index == 0, "{err}");
    // a NaN in the path, and a grid that goes backwards
    let mut g = fixture();
    g.xpp[3 * 17 + 2] = f64::NAN;
    let err = planner(mech, &g).plan(&g.path()).unwrap_err();
    assert!(matches!(err.cause(), Cause::NonFinite { argument: "xpp", .. }) && err.grid_point().unwrap().index == 17);
    let mut g = fixture();
    g.s[5] = g.s[4];
    assert!(matches!(planner(mech, &g).plan(&g.path()), Err(Error::InvalidParameter { name: "s", .. })));
    let mut g = fixture();
    g.pieces = vec![500, 499, 1];
    assert!(matches!(planner(mech, &g).plan(&g.path()), Err(Error::InvalidParameter { name: "pieces", .. })));
}

/// The Adept cycle of the fixture as a path (for the smooth plans, which evaluate it between
/// grid points), its grid and the fixture.
fn x1_cycle() -> (Mechanism, plan::path::Path, plan::path::Grid, Fixture) {
    let path = plan::path::adept_cycle(Vector3::new(-0.1525, 0.0, 0.32), Axis::X1, 0.025, 0.305, 0.01).unwrap();
    let grid = path.grid(1000, plan::path::BLEND_SHARE).unwrap();
    (Mechanism::new(Params::paper()), path, grid, fixture())
}

/// The smooth plans (`Planner::plan_smooth`): sampled every 10 µs along the path, the efforts
/// stay within tau_max and their rate within tau_rate_max (or the joint jerk within
/// jerk_max), at rest at both ends; the window and the caps cost time over the bang-bang
/// optimum, and the cycle times are those of `asymbot plan --tau-rate-max 20000,5000,5000` (or
/// `--jerk-max 5000,50000,50000`; docs/planning.md: 0.4429 s, 0.5862 s) to 1e-12.
#[test]
fn a_smooth_plan_keeps_its_rate_limits_on_its_samples() {
    let (mech, path, grid, f) = x1_cycle();
    let optimum = planner(mech, &f).plan(&grid.task_path()).unwrap();
    let rate = [20000.0, 5000.0, 5000.0];
    let jerk = [5000.0, 50000.0, 50000.0];
    for (smooth, python) in [((Some(rate), None), 0.4429383964007572), ((None, Some(jerk)), 0.5861677511165698)] {
        let limits = Limits::efforts(f.tau_max).unwrap().with_smoothness(smooth.0, smooth.1).unwrap();
        let mut p = Planner::new(mech, Model::Distributed, limits, MarginLimits::default());
        let plan = p.plan_smooth(&path, &grid.task_path()).unwrap();
        let law = &plan.law;
        assert_eq!(plan.optimum, optimum);
        // the optimum, then the bang-bang plans under caps (the first without any)
        assert!(plan.attempts >= 2, "{}", plan.attempts);
        assert!(law.window() > 0.0 && law.duration() > optimum && law.duration() < 1.5 * optimum);
        assert_eq!(law.duration(), p.profile().duration + 2.0 * law.window());
        assert!((law.duration() - python).abs() <= 1e-12 * python, "{}", law.duration());
        let dt = 1e-5;
        let t = law.sample_times(dt).unwrap();
        let st = law.states(&mech, Model::Distributed, &path, &t).unwrap();
        let last = t.len() - 1;
        for (tau, ti) in st.tau.chunks_exact(3).zip(&t) {
            assert!((0..3).all(|j| tau[j].abs() <= f.tau_max[j]), "tau at {ti}");
        }
        let (values, limit) = match smooth {
            (Some(r), _) => (&st.tau, r),
            (_, Some(j)) => (&st.qdd, j),
            _ => unreachable!("a rate or jerk limit"),
        };
        let mut worst = 0.0f64;
        for i in 0..last - 1 {
            for j in 0..3 {
                worst = worst.max((values[3 * (i + 1) + j] - values[3 * i + j]).abs() / dt / limit[j]);
            }
        }
        assert!(worst <= 1.0 && worst > 0.5, "{worst}");
        assert!(st.qd[..3].iter().chain(&st.qd[3 * last..]).all(|v| v.abs() < 1e-12));
        assert!((row(&st.x, last) - path.start()).amax() < 1e-12);
    }
}

/// Without an effort-rate or jerk limit `plan_smooth` is the bang-bang plan: window 0, the
/// law at the grid times gives the profile's s and ṡ.
#[test]
fn plan_smooth_without_rate_limits_is_the_bang_bang_plan() {
    let (mech, path, grid, f) = x1_cycle();
    let mut p = planner(mech, &f);
    let plan = p.plan_smooth(&path, &grid.task_path()).unwrap();
    let prof = p.profile();
    assert_eq!((plan.law.window(), plan.law.duration(), plan.optimum), (0.0, prof.duration, prof.duration));
    assert_eq!(plan.attempts, 1);
    let durations: Vec<f64> = plan.law.stroke_durations().collect();
    assert_eq!(durations.len(), 2);
    for i in [1, 250, 700] {
        let (k, [s, sd, _]) = plan.law.at(prof.t[i]);
        assert_eq!(k, grid.stroke()[i]);
        assert!((s - grid.s()[i]).abs() < 1e-12 && (sd - prof.sd[i]).abs() < 1e-9 * prof.sd[i], "{i}");
    }
    assert!(matches!(plan.law.sample_times(0.0), Err(Error::InvalidParameter { name: "dt", .. })));
}
