//! The scalar calls allocate nothing on the heap: a counting global allocator around many calls.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use asymbot::control::{rk4_step, ComputedTorque, PlantState};
use asymbot::{Mechanism, Model, OnError, Params};
use nalgebra::Vector3;

struct Counting;

thread_local! {
    // allocations made by this thread only (the test harness allocates on others)
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn scalar_calls_do_not_allocate() {
    let m = Mechanism::new(Params::paper());
    let mut acc = 0.0;
    // the counter does count this thread's allocations
    let probe = allocations();
    drop(std::hint::black_box(Vec::<u8>::with_capacity(8)));
    assert_eq!(allocations(), probe + 1);
    let before = allocations();
    for k in 0..10_000 {
        let t = k as f64 * 1e-3;
        let q = Vector3::new(0.1 * (2.0 * t).sin(), 0.8 + 0.2 * (5.0 * t).sin(), 0.8 + 0.2 * (5.0 * t).cos());
        let qd = Vector3::new(0.2, -0.5, 0.7);
        let qdd = Vector3::new(-1.0, 3.0, 2.0);
        let x = m.forward_kinematics(&q).unwrap();
        let (_, xd, xdd) = m.forward_kinematics_motion(&q, &qd, &qdd).unwrap();
        let back = m.inverse_kinematics(&x).unwrap();
        let [left, right, _] = m.branches(&q).unwrap();
        let branch = asymbot::Branch::from_signs(left, right).unwrap();
        let on_branch = m.inverse_kinematics_on(&x, branch, asymbot::Assembly::Working).unwrap();
        let (jx, jq) = m.jacobians(&q).unwrap();
        let kd = m.kinematics_derivatives(&q, &qd, &qdd).unwrap();
        for model in [Model::Lumped, Model::Distributed] {
            let tau = m.inverse_dynamics(model, &q, &qd, &qdd).unwrap();
            let mm = m.mass_matrix(model, &q).unwrap();
            let h = m.bias_forces(model, &q, &qd).unwrap();
            let a = m.forward_dynamics(model, &q, &qd, &tau).unwrap();
            let (dq, dqd, dqdd) = m.inverse_dynamics_derivatives(model, &q, &qd, &qdd).unwrap();
            let (fq, fqd, ftau) = m.forward_dynamics_derivatives(model, &q, &qd, &tau).unwrap();
            let y = m.regressor(model, &q, &qd, &qdd).unwrap();
            acc += tau.sum() + mm.trace() + h.sum() + a.sum() + y.sum();
            acc += dq.trace() + dqd.trace() + dqdd.trace() + fq.trace() + fqd.trace() + ftau.trace();
        }
        // errors are values too: no allocation on the failure path either
        let err = m.forward_kinematics(&Vector3::new(1.0, 0.0, 0.0)).unwrap_err();
        acc += xd.sum()
            + xdd.sum()
            + back.sum()
            + on_branch.sum()
            + jx.trace()
            + jq.trace()
            + kd.dxdd_dq.trace()
            + matches!(err, asymbot::Error::OutOfWorkspace { .. }) as u8 as f64;
    }
    let after = allocations();
    assert!(acc.is_finite());
    assert_eq!(after - before, 0, "{} heap allocations in 10 000 scalar iterations", after - before);
}

#[test]
fn control_step_and_plant_step_do_not_allocate() {
    let m = Mechanism::new(Params::paper());
    let ctrl = ComputedTorque::critically_damped(m, Model::Lumped, 125.0).unwrap();
    let mut s = PlantState::new(&m, Vector3::new(0.0, 0.8, 0.8), Vector3::zeros()).unwrap();
    let before = allocations();
    for k in 0..2000 {
        let t = k as f64 * 1e-4;
        let q_des = Vector3::new(0.05 * t.sin(), 0.8 + 0.1 * t.sin(), 0.8 - 0.1 * t.sin());
        let tau = ctrl.step(&s.q, &s.qd, &q_des, &Vector3::zeros(), &Vector3::zeros()).unwrap();
        s = rk4_step(&m, Model::Distributed, &s, &tau, 1e-4).unwrap();
    }
    assert_eq!(allocations() - before, 0);
    assert!(s.residual(&m) < 1e-9);
}

#[test]
fn small_batches_allocate_nothing_either() {
    let m = Mechanism::new(Params::paper());
    let q: Vec<f64> = (0..300).map(|i| if i % 3 == 0 { 0.0 } else { 0.8 }).collect();
    let (qd, qdd) = (vec![0.1; 300], vec![0.2; 300]);
    let (mut tau, mut codes, mut y) = (vec![0.0f64; 300], vec![0u8; 100], vec![0.0f64; 4800]);
    let before = allocations();
    m.inverse_dynamics_batch(Model::Distributed, [&q, &qd, &qdd], &mut tau, OnError::Raise).unwrap();
    m.inverse_dynamics_batch(Model::Distributed, [&q, &qd, &qdd], &mut tau, OnError::Mask(&mut codes)).unwrap();
    let mut d = [[0.0f64; 900]; 3];
    let [a, b, c] = &mut d;
    m.inverse_dynamics_derivatives_batch(Model::Distributed, [&q, &qd, &qdd], [a, b, c], OnError::Raise).unwrap();
    m.forward_dynamics_derivatives_batch(Model::Lumped, [&q, &qd, &qdd], [a, b, c], OnError::Raise).unwrap();
    m.regressor_batch(Model::Distributed, [&q, &qd, &qdd], &mut y, OnError::Raise).unwrap();
    assert_eq!(allocations() - before, 0);
    assert!(tau.iter().all(|t| t.is_finite()));
}

#[test]
fn a_large_batch_kept_on_the_calling_thread_allocates_nothing() {
    let n = 2 * asymbot::batch::PARALLEL_THRESHOLD;
    let q: Vec<f64> = (0..3 * n).map(|i| if i % 3 == 0 { 0.0 } else { 0.8 }).collect();
    let mut x = vec![0.0f64; 3 * n];
    let m = Mechanism::new(Params::paper());
    let alone = m.with_parallel(false);
    assert!(m.parallel() && !alone.parallel());
    let before = allocations();
    alone.forward_kinematics_batch(&q, &mut x, OnError::Raise).unwrap();
    assert_eq!(allocations() - before, 0);
    // the same batch spread over the pool allocates its task list on this thread
    let spread = allocations();
    m.forward_kinematics_batch(&q, &mut x, OnError::Raise).unwrap();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    if threads > 1 && std::env::var_os("RAYON_NUM_THREADS").is_none() {
        assert!(allocations() > spread);
    }
}

#[test]
fn a_planner_reused_on_a_path_allocates_nothing() {
    use asymbot::plan::{Limits, MarginLimits, Planner, TaskPath};
    // a straight stroke of 0.2 m along x1 at x3 = 0.3, 500 grid points
    let n = 500;
    let s: Vec<f64> = (0..n).map(|i| 0.2 * i as f64 / (n - 1) as f64).collect();
    let x: Vec<f64> = s.iter().flat_map(|s| [s - 0.1, 0.0, 0.3]).collect();
    let xp: Vec<f64> = s.iter().flat_map(|_| [1.0, 0.0, 0.0]).collect();
    let xpp = vec![0.0; 3 * n];
    let pieces = [n];
    let path = TaskPath { s: &s, x: &x, xp: &xp, xpp: &xpp, pieces: &pieces, sd_cap: &[] };
    let limits = Limits::efforts([60.0, 15.0, 15.0]).unwrap();
    let mut p = Planner::new(Mechanism::new(Params::paper()), Model::Distributed, limits, MarginLimits::default());
    let first = p.plan(&path).unwrap();
    let before = allocations();
    let again = p.plan_translated(&path, &Vector3::new(0.0, 0.01, 0.0)).unwrap();
    assert_eq!(allocations() - before, 0);
    assert!(first > 0.0 && again > 0.0);
}

#[test]
fn an_mpc_step_and_solve_allocate_nothing() {
    use asymbot::control::{Mpc, MpcSettings, Reference};
    let m = Mechanism::new(Params::paper());
    let h = 20;
    let mut mpc = Mpc::new(MpcSettings::new(m, Model::Distributed, 1e-3, h, Vector3::new(60.0, 15.0, 15.0))).unwrap();
    // a reference moving along q1 at 0.1 m/s from the home pose
    let rq: Vec<f64> = (0..=h + 200).flat_map(|k| [1e-4 * k as f64, 0.8, 0.8]).collect();
    let rqd: Vec<f64> = (0..=h + 200).flat_map(|_| [0.1, 0.0, 0.0]).collect();
    let mut s = PlantState::new(&m, Vector3::new(1e-3, 0.8, 0.8), Vector3::zeros()).unwrap();
    let reference =
        |k: usize| Reference { q: &rq[3 * k..3 * (k + h + 1)], qd: &rqd[3 * k..3 * (k + h + 1)], tau: None };
    mpc.solve(&s.q, &s.qd, &reference(0), 100, 1e-10).unwrap();
    let before = allocations();
    for k in 0..200 {
        let tau = mpc.step(&s.q, &s.qd, &reference(k)).unwrap();
        s = rk4_step(&m, Model::Distributed, &s, &tau, 1e-3).unwrap();
    }
    mpc.reset();
    let sol = mpc.solve(&s.q, &s.qd, &reference(200), 100, 1e-10).unwrap();
    assert_eq!(allocations() - before, 0);
    assert!(sol.converged, "{sol:?}");
}
