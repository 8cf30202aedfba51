//! The Adept cycle of README.md on the planner's 1000-point grid, built by
//! `asymbot::plan::path`, shared by `tests/plan.rs` and `benches/plan.rs`.

use asymbot::plan::path::{adept_cycle, Axis, BLEND_SHARE};
use asymbot::plan::TaskPath;
use nalgebra::Vector3;

/// The path on its grid (owned, so that a test can spoil it), and the effort limits of
/// README.md.
pub struct Fixture {
    pub tau_max: [f64; 3],
    pub pieces: Vec<usize>,
    pub s: Vec<f64>,
    pub x: Vec<f64>,
    pub xp: Vec<f64>,
    pub xpp: Vec<f64>,
}

/// The cycle from `at` along `axis` (25 mm up, 305 mm across, corners of 10 mm radius).
pub fn cycle(at: [f64; 3], axis: Axis) -> Fixture {
    let g = adept_cycle(Vector3::from(at), axis, 0.025, 0.305, 0.01).unwrap().grid(1000, BLEND_SHARE).unwrap();
    Fixture {
        tau_max: [60.0, 15.0, 15.0],
        pieces: g.pieces().to_vec(),
        s: g.s().to_vec(),
        x: g.x().to_vec(),
        xp: g.xp().to_vec(),
        xpp: g.xpp().to_vec(),
    }
}

/// The cycle from (−0.1525, 0, 0.32) m along x1.
pub fn fixture() -> Fixture {
    cycle([-0.1525, 0.0, 0.32], Axis::X1)
}

impl Fixture {
    pub fn path(&self) -> TaskPath<'_> {
        TaskPath { s: &self.s, x: &self.x, xp: &self.xp, xpp: &self.xpp, pieces: &self.pieces, sd_cap: &[] }
    }
}

/// The plan of `p` (planned on this fixture's path) sampled every `dt` s from 0 and held at
/// its end after it (`samples` in all): q, q̇ and τ of `model`, row-major 3 × samples each.
/// Between grid points s(t) follows the plan's constant s̈ and x(s) the cubic Hermite
/// interpolant of x and x′ (x″ linearly): a reference for the control tests and benchmarks.
#[allow(dead_code)] // not every user of the fixture samples it
pub fn sampled(
    f: &Fixture,
    mech: &asymbot::Mechanism,
    model: asymbot::Model,
    p: &asymbot::plan::Planner,
    dt: f64,
    samples: usize,
) -> [Vec<f64>; 3] {
    use nalgebra::Vector3;
    let prof = p.profile();
    let row = |a: &[f64], i: usize| Vector3::new(a[3 * i], a[3 * i + 1], a[3 * i + 2]);
    let last = f.s.len() - 1;
    let [mut q, mut qd, mut tau] = [0, 1, 2].map(|_| Vec::with_capacity(3 * samples));
    for k in 0..samples {
        let t = (k as f64 * dt).min(prof.duration);
        let i = prof.t.partition_point(|ti| *ti <= t).clamp(1, last) - 1;
        let h = t - prof.t[i];
        let (sd, sdd) = (prof.sd[i] + prof.sdd[i] * h, prof.sdd[i]);
        let ds = f.s[i + 1] - f.s[i];
        let u = if ds > 0.0 { ((prof.sd[i] * h + 0.5 * sdd * h * h) / ds).clamp(0.0, 1.0) } else { 0.0 };
        let (h00, h10, h01, h11) = (
            2.0 * u.powi(3) - 3.0 * u * u + 1.0,
            u.powi(3) - 2.0 * u * u + u,
            3.0 * u * u - 2.0 * u.powi(3),
            u.powi(3) - u * u,
        );
        let (x0, x1, p0, p1) = (row(&f.x, i), row(&f.x, i + 1), row(&f.xp, i), row(&f.xp, i + 1));
        let x = x0 * h00 + p0 * (h10 * ds) + x1 * h01 + p1 * (h11 * ds);
        let xp = p0 * (1.0 - u) + p1 * u;
        let xpp = row(&f.xpp, i) * (1.0 - u) + row(&f.xpp, i + 1) * u;
        let qk = mech.inverse_kinematics(&x).unwrap();
        let qdk = mech.joint_rates(&qk, &(xp * sd)).unwrap();
        let qddk = mech.joint_accelerations(&qk, &qdk, &(xp * sdd + xpp * (sd * sd))).unwrap();
        let tk = mech.inverse_dynamics(model, &qk, &qdk, &qddk).unwrap();
        q.extend_from_slice(qk.as_slice());
        qd.extend_from_slice(qdk.as_slice());
        tau.extend_from_slice(tk.as_slice());
    }
    [q, qd, tau]
}
