//! The Rust core against the shared test vectors of `tests/data/vectors.json`, made by the
//! pure-numpy reference (`tests/data/make_vectors.py`), which computes the lumped model
//! body by body from eq. 4 rather than through the appendix's K1…K6.

use asymbot::{Mechanism, Model, Params, RawParams};
use nalgebra::{Matrix3, Vector3};
use serde_json::Value;

fn v3(v: &Value) -> Vector3<f64> {
    Vector3::from_iterator(v.as_array().unwrap().iter().map(|c| c.as_f64().unwrap()))
}

fn m3(v: &Value) -> Matrix3<f64> {
    let rows: Vec<Vector3<f64>> = v.as_array().unwrap().iter().map(v3).collect();
    Matrix3::from_rows(&[rows[0].transpose(), rows[1].transpose(), rows[2].transpose()])
}

fn rel(a: f64, scale: f64) -> f64 {
    a / scale.max(1e-300)
}

#[test]
fn rust_matches_numpy_reference_vectors() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/vectors.json")).unwrap();
    let data: Value = serde_json::from_str(&text).unwrap();
    let cases = data["cases"].as_array().unwrap();
    assert!(cases.len() >= 20);
    let mut worst = 0.0f64;
    for (k, case) in cases.iter().enumerate() {
        let mut raw = RawParams::default();
        for (name, value) in case["params"].as_object().unwrap() {
            assert!(raw.set(name, value.as_f64().unwrap()), "unknown field {name}");
        }
        let m = Mechanism::new(Params::new(raw).unwrap());
        let (q, qd, qdd) = (v3(&case["q"]), v3(&case["qd"]), v3(&case["qdd"]));
        let (x, xd, xdd) = m.forward_kinematics_motion(&q, &qd, &qdd).unwrap();
        let (jx, jq) = m.jacobians(&q).unwrap();
        let checks = [
            ("x", (x - v3(&case["x"])).norm(), v3(&case["x"]).norm()),
            ("xd", (xd - v3(&case["xd"])).norm(), v3(&case["xd"]).norm() + 1e-3),
            ("xdd", (xdd - v3(&case["xdd"])).norm(), v3(&case["xdd"]).norm() + 1e-3),
            ("Jx", (jx - m3(&case["Jx"])).norm(), m3(&case["Jx"]).norm()),
            ("Jq", (jq - m3(&case["Jq"])).norm(), m3(&case["Jq"]).norm()),
        ];
        for (name, err, scale) in checks {
            worst = worst.max(rel(err, scale));
            assert!(rel(err, scale) < 1e-12, "case {k} ({}): {name} off by {err}", case["note"]);
        }
        for (name, model) in [("tau_lumped", Model::Lumped), ("tau_distributed", Model::Distributed)] {
            let tau = m.inverse_dynamics(model, &q, &qd, &qdd).unwrap();
            let want = v3(&case[name]);
            let r = rel((tau - want).amax(), want.amax());
            worst = worst.max(r);
            assert!(r < 1e-12, "case {k} ({}): {name} = {tau} but the reference has {want}", case["note"]);
        }
    }
    eprintln!("{} cases, worst relative difference {worst:e}", cases.len());
}
