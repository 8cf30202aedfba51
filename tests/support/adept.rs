//! The Adept cycle of `tests/data/adept_cycle.json` (written by
//! `tests/data/make_adept_cycle.py`), shared by `tests/plan.rs` and `benches/plan.rs`.

use asymbot::plan::TaskPath;
use serde_json::Value;

/// The path on its grid, and the effort limits of README.md.
pub struct Fixture {
    pub tau_max: [f64; 3],
    pub pieces: Vec<usize>,
    pub s: Vec<f64>,
    pub x: Vec<f64>,
    pub xp: Vec<f64>,
    pub xpp: Vec<f64>,
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|c| c.as_f64().unwrap()).collect()
}

pub fn fixture() -> Fixture {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/adept_cycle.json")).unwrap();
    let d: Value = serde_json::from_str(&text).unwrap();
    let tau = floats(&d["tau_max"]);
    Fixture {
        tau_max: [tau[0], tau[1], tau[2]],
        pieces: d["pieces"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as usize).collect(),
        s: floats(&d["s"]),
        x: floats(&d["x"]),
        xp: floats(&d["xp"]),
        xpp: floats(&d["xpp"]),
    }
}

impl Fixture {
    pub fn path(&self) -> TaskPath<'_> {
        TaskPath { s: &self.s, x: &self.x, xp: &self.xp, xpp: &self.xpp, pieces: &self.pieces, sd_cap: &[] }
    }
}
