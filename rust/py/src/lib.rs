//! Python bindings of asymbot (`asymbot_rs._core`), a crate of their own that maturin builds. This layer converts,
//! checks shapes, releases the GIL and calls the core; it holds no mathematics. The module
//! stands on its own: it owns its exceptions and never imports the `asymbot` package.
//!
//! Layout: `convert` (arguments, outputs, errors), `params` (parameters from Python),
//! `table` (a method for each line of the core's call table, `asymbot::for_each_call`), and
//! one file per class or per method that is more than a call of the table, each with its own
//! `#[pymethods]` block (pyo3's `multiple-pymethods`).

// A method's parameters are its Python signature, one per argument and keyword.
#![allow(clippy::too_many_arguments)]

mod branches;
mod control;
mod convert;
mod mechanism;
mod mpc;
mod params;
mod path;
mod pickle;
mod plan;
mod simd;
mod table;

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use asymbot::error::ErrorCode;
use asymbot::params::{FIELD_NAMES, PI_NAMES};
use asymbot::Model;

create_exception!(
    asymbot_rs,
    AsymbotError,
    PyValueError,
    "Base class of every error asymbot raises on bad input. In a batched call, `index` is the index of the first offending sample (else None)."
);
create_exception!(
    asymbot_rs,
    ParameterError,
    AsymbotError,
    "A parameter is non-finite, out of range, unknown, or the geometry cannot be assembled."
);
create_exception!(
    asymbot_rs,
    WorkspaceError,
    AsymbotError,
    "A configuration has no real solution (outside the workspace), or is reachable only in the other assembly mode."
);
create_exception!(
    asymbot_rs,
    SingularityError,
    AsymbotError,
    "A configuration is at or too near a singularity: det Jx, a flat parallelogram, coincident circles of eq. 1, or a mass matrix that is not positive definite."
);

/// The compiled core of asymbot.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<mechanism::PyMechanism>()?;
    m.add_class::<control::PyComputedTorque>()?;
    m.add_class::<path::PyPath>()?;
    m.add_class::<plan::PyTimeLaw>()?;
    m.add_class::<mpc::PyMpc>()?;
    m.add_class::<mpc::PyMpcSolution>()?;
    m.add_function(wrap_pyfunction!(params::complete_params, m)?)?;
    m.add_function(wrap_pyfunction!(control::rk4_step, m)?)?;
    m.add_function(wrap_pyfunction!(plan::check_limit, m)?)?;
    m.add_function(wrap_pyfunction!(plan::check_limits, m)?)?;
    m.add_function(wrap_pyfunction!(plan::margins_below, m)?)?;
    m.add_function(wrap_pyfunction!(simd::simd_level, m)?)?;
    m.add_function(wrap_pyfunction!(simd::simd_levels, m)?)?;
    for (name, class) in [
        ("AsymbotError", py.get_type::<AsymbotError>()),
        ("ParameterError", py.get_type::<ParameterError>()),
        ("WorkspaceError", py.get_type::<WorkspaceError>()),
        ("SingularityError", py.get_type::<SingularityError>()),
    ] {
        m.add(name, class)?;
    }
    // instances outside a batch carry index None
    py.get_type::<AsymbotError>().setattr("index", py.None())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("FIELD_NAMES", FIELD_NAMES.to_vec())?;
    m.add("PI_NAMES", PI_NAMES.to_vec())?;
    m.add("MODELS", pyo3::types::PyTuple::new(py, Model::ALL.map(Model::name))?)?;
    m.add("DEFAULT_SINGULAR_TOL", asymbot::kinematics::DEFAULT_SINGULAR_TOL)?;
    let margins = asymbot::plan::DEFAULT_MARGINS;
    m.add("DEFAULT_MARGINS", (margins.det_jx, margins.jq, margins.parallelogram))?;
    let codes = PyDict::new(py);
    for c in ErrorCode::ALL {
        codes.set_item(c as u8, c.name())?;
    }
    m.add("ERROR_CODES", codes)?;
    Ok(())
}
