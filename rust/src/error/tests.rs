//! The errors' codes, places, messages and conversions, each against its rule.

use super::*;

fn show(v: f64) -> std::string::String {
    std::format!("{}", Num(v))
}

#[test]
fn numbers_are_readable() {
    assert_eq!(show(2.7755575615628914e-17), "2.77556e-17");
    assert_eq!(show(0.3), "0.3");
    assert_eq!(show(-0.30000000000000004), "-0.3");
    assert_eq!(show(1e-6), "1e-6");
    assert_eq!(show(123.456789), "123.457");
    assert_eq!(show(0.0), "0");
    assert_eq!(show(2.5e7), "2.5e7");
    assert_eq!(show(0.026), "0.026");
    assert_eq!(show(-1234.5), "-1234.5");
}

#[test]
fn batch_errors_name_the_sample_and_its_input() {
    let error = Error::OutOfWorkspace { limb: Limb::Both, excess: 2.7755575615628914e-17 };
    let input = Some(Input { name: "q", value: [0.29, 0.0, -1.0 / 3.0] });
    let e = BatchError { index: 4, input, error };
    assert_eq!(
        std::format!("{e}"),
        "sample 4: q = (0.29, 0, -0.333333): outside the workspace: eq. 1 has no real solution for the two RSS limbs (short by 2.77556e-17 m²)"
    );
    let error = Error::NonFinite { argument: "qd", component: 1, value: f64::NAN };
    assert_eq!(std::format!("{}", BatchError { index: 2, input, error }), "sample 2: qd[1] = NaN is not finite");
}

#[test]
fn a_batch_error_converts_into_an_error_with_its_message() {
    let error = Error::OutOfWorkspace { limb: Limb::Left, excess: 2.5e-3 };
    let input = Some(Input { name: "q", value: [0.29, 0.0, -1.0 / 3.0] });
    let e = BatchError { index: 4, input, error };
    let converted = Error::from(e);
    assert_eq!(converted.to_string(), e.to_string());
    assert_eq!(converted.code(), ErrorCode::OutOfReach);
    assert_eq!(converted.cause(), Cause::OutOfWorkspace { limb: Limb::Left, excess: 2.5e-3 });
    assert_eq!(converted.place(), Some(Place { sample: Some(4), input, point: None }));
    // the cause lifts back into the error it was
    assert_eq!(Error::from(converted.cause()), error);
    assert_eq!((error.place(), error.cause().code()), (None, ErrorCode::OutOfReach));
    // `?` converts
    let f = || -> Result<(), Error> { Err(e)? };
    assert_eq!(f(), Err(converted));
}

#[test]
fn a_located_error_names_its_place() {
    let error = Error::Singular { kind: Singularity::DetJx, value: 0.6, tol: 0.7 };
    let point = GridPoint { index: 17, s: 0.25, x: [0.1, 0.0, 0.3] };
    let at_point = error.at(Place { point: Some(point), ..Place::default() });
    assert_eq!(
        std::format!("{at_point}"),
        "the path leaves the usable workspace at grid point 17 (s = 0.25 m, x = (0.1, 0, 0.3) m): singular configuration: |det Jx / a2^2| = 0.6 < tol = 0.7"
    );
    // a path of a batch of paths: the batch adds the path and its offset, the point stays
    let offset = Some(Input { name: "offset", value: [0.2, 0.0, 0.0] });
    let in_batch = Error::from(BatchError { index: 2, input: offset, error: at_point });
    assert!(std::format!("{in_batch}")
        .starts_with("sample 2: offset = (0.2, 0, 0): the path leaves the usable workspace at grid point 17 "));
    assert_eq!((in_batch.grid_point(), in_batch.code()), (Some(point), ErrorCode::SingularJx));
    // a single sample (no index) names its input, and a non-finite input names itself
    let q = Place { input: Some(Input { name: "q", value: [0.2345, 0.7, 0.7] }), ..Place::default() };
    let out = Error::OutOfWorkspace { limb: Limb::Both, excess: 0.0289833 }.at(q);
    assert_eq!(
        std::format!("{out}"),
        "q = (0.2345, 0.7, 0.7): outside the workspace: eq. 1 has no real solution for the two RSS limbs (short by 0.0289833 m²)"
    );
    let nan = Error::NonFinite { argument: "q", component: 1, value: f64::NAN }.at(q);
    assert_eq!(std::format!("{nan}"), "q[1] = NaN is not finite");
    // the planner's own errors carry their grid point
    let hold = Error::CannotHold { at: point, joint: 1, effort: 1.51, limit: 1.0 };
    assert_eq!((hold.grid_point(), hold.code()), (Some(point), ErrorCode::InvalidParameter));
    assert!(std::format!("{hold}").starts_with("tau_max[1] = 1 N m cannot hold the robot still at grid point 17 "));
}

#[test]
fn codes_are_stable() {
    for (i, c) in ErrorCode::ALL.iter().enumerate() {
        assert_eq!(*c as usize, i);
    }
}

/// `ErrorCode::ALL` ends at the enum's last variant, and each name is its variant's in
/// snake case.
#[test]
fn every_code_is_in_all_with_its_name() {
    let source = include_str!("mod.rs");
    let body = &source[source.find("pub enum ErrorCode {").unwrap()..];
    let body = &body[..body.find("\n}").unwrap()];
    let variants: std::vec::Vec<&str> = body
        .lines()
        .map(str::trim)
        .filter(|l| !l.starts_with("//") && l.contains(" = "))
        .map(|l| l.split(" = ").next().unwrap())
        .collect();
    assert_eq!(variants.len(), ErrorCode::ALL.len(), "{variants:?}");
    for (v, c) in variants.iter().zip(ErrorCode::ALL) {
        assert_eq!(std::format!("{c:?}"), *v);
        let snake: std::string::String = v
            .char_indices()
            .flat_map(|(i, ch)| {
                let sep = (i > 0 && ch.is_ascii_uppercase()).then_some('_');
                sep.into_iter().chain(core::iter::once(ch.to_ascii_lowercase()))
            })
            .collect();
        assert_eq!(c.name(), snake);
    }
}
