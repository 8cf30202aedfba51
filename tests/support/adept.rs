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
