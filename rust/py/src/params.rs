//! Parameters from Python: a mapping of fields (missing ones from Table 1, slender-rod
//! inertias following their bars unless given), or any object with every field as an
//! attribute (an `asymbot.Params`). Values are copied: a later change to the caller's object
//! changes nothing.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyMapping};

use super::convert::{core_err, is_complex, repr};
use super::ParameterError;
use asymbot::params::{Fields, RawParams, FIELD_NAMES};
use asymbot::Params;

fn real(name: &str, v: &Bound<'_, PyAny>) -> PyResult<f64> {
    if v.is_instance_of::<PyBool>() || is_complex(v) {
        return Err(ParameterError::new_err(format!("parameter {name} must be a real number, got {}", repr(v))));
    }
    v.extract::<f64>()
        .map_err(|_| ParameterError::new_err(format!("parameter {name} must be a real number, got {}", repr(v))))
}

/// Table 1 with the fields of `mapping` changed (the completion rules of
/// [`asymbot::params::Fields`]). Unknown keys raise ParameterError; an inertia given as None
/// (or not given) is the slender rod of its bar.
fn from_mapping(mapping: &Bound<'_, PyMapping>) -> PyResult<Params> {
    let (mut fields, mut unknown) = (Fields::default(), Vec::new());
    for item in mapping.items()?.iter() {
        let (key, value): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item.extract()?;
        let name: String = key
            .extract()
            .map_err(|_| ParameterError::new_err(format!("parameter names are strings, got {}", repr(&key))))?;
        let Some(&field) = FIELD_NAMES.iter().find(|f| **f == name) else {
            unknown.push(name);
            continue;
        };
        // None for an inertia: it follows its bar (for another field, real() refuses it)
        if !(value.is_none() && fields.follow(field)) {
            fields.set(field, real(field, &value)?);
        }
    }
    if !unknown.is_empty() {
        unknown.sort();
        return Err(ParameterError::new_err(format!("unknown parameter(s): {}", unknown.join(", "))));
    }
    fields.params().map_err(core_err(mapping.py()))
}

/// Validated parameters from None (Table 1), a mapping, or an object with every field.
pub(crate) fn params_from(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Params> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(Params::paper()) };
    if let Ok(mapping) = obj.cast::<PyMapping>() {
        return from_mapping(mapping);
    }
    let mut raw = RawParams::default();
    for &name in FIELD_NAMES {
        let v = obj.getattr(name).map_err(|_| {
            let ty = obj.get_type().name().map_or_else(|_| "?".into(), |n| n.to_string());
            ParameterError::new_err(format!(
                "params must be a mapping of parameter fields or an object with them; {ty} has no field {name}"
            ))
        })?;
        raw.set(name, real(name, &v)?);
    }
    Params::new(raw).map_err(core_err(obj.py()))
}

/// Every field of `params` as a dict, in declaration order.
pub(crate) fn to_dict<'py>(py: Python<'py>, params: &Params) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, v) in params.raw().fields() {
        d.set_item(name, v)?;
    }
    Ok(d)
}

/// complete_params(mapping=None) -> dict: every parameter field, validated. Missing fields
/// come from Table 1; the slender-rod inertias I_AC, I_CE, I_par (m·a²/12) follow their
/// bar's mass and length unless given (None counts as not given). Raises ParameterError
/// for an unknown key, a value that is not a real number, a value out of range or a
/// geometry that cannot be assembled.
#[pyfunction]
#[pyo3(signature = (mapping = None))]
pub(crate) fn complete_params<'py>(
    py: Python<'py>,
    mapping: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = match mapping.as_ref().filter(|m| !m.is_none()) {
        None => Params::paper(),
        Some(m) => from_mapping(m.cast::<PyMapping>().map_err(|_| {
            ParameterError::new_err(format!("expected a mapping of parameter fields, got {}", repr(m)))
        })?)?,
    };
    to_dict(py, &p)
}
