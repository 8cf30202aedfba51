//! Pickling, copying and equality of the classes, for multiprocessing, concurrent.futures
//! and Dask: `__reduce__` rebuilds an object from the values it was built from (a subclass
//! such as `asymbot.Mechanism` from its own `params`), `==` compares those values, and
//! `hash` agrees with `==`.

use std::hash::{DefaultHasher, Hash, Hasher};

use pyo3::prelude::*;
use pyo3::types::PyTuple;

use super::control::PyComputedTorque;
use super::mechanism::PyMechanism;
use super::mpc::PyMpc;
use asymbot::Mechanism;

/// A hash of the values, equal for values that compare equal (−0.0 and 0.0 alike).
fn hash_values(values: impl IntoIterator<Item = f64>) -> u64 {
    let mut h = DefaultHasher::new();
    for v in values {
        (v + 0.0).to_bits().hash(&mut h);
    }
    h.finish()
}

fn mechanism_values(m: &Mechanism) -> impl Iterator<Item = f64> {
    m.params().raw().fields().map(|(_, v)| v).into_iter().chain([m.singular_tol()])
}

/// A mass model as a number, for the hashes.
fn model_value(model: asymbot::Model) -> f64 {
    match model {
        asymbot::Model::Lumped => 0.0,
        asymbot::Model::Distributed => 1.0,
    }
}

#[pymethods]
impl PyMechanism {
    /// (class, (params, singular_tol)): the class is called again with the object's own
    /// `params` (a dict of every field here, the `Params` of `asymbot.Mechanism`).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let args = (slf.getattr("params")?, slf.get().inner.singular_tol());
        PyTuple::new(slf.py(), [slf.get_type().into_any(), args.into_pyobject(slf.py())?.into_any()])
    }

    /// Equal parameters and singularity threshold.
    fn __eq__(&self, other: PyRef<'_, PyMechanism>) -> bool {
        self.inner == other.inner
    }

    fn __hash__(&self) -> u64 {
        hash_values(mechanism_values(&self.inner))
    }
}

#[pymethods]
impl PyComputedTorque {
    /// (ComputedTorque, (Mechanism(params, singular_tol), model, kp, kd)).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let c = &self.inner;
        let mechanism = Bound::new(py, PyMechanism { inner: c.mechanism })?;
        let kp: [f64; 3] = c.kp.into();
        let kd: [f64; 3] = c.kd.into();
        let args = (mechanism, c.model.name(), kp, kd).into_pyobject(py)?;
        PyTuple::new(py, [py.get_type::<PyComputedTorque>().into_any(), args.into_any()])
    }

    /// Equal mechanisms, mass models and gains.
    fn __eq__(&self, other: PyRef<'_, PyComputedTorque>) -> bool {
        self.inner == other.inner
    }

    fn __hash__(&self) -> u64 {
        let c = &self.inner;
        hash_values(
            mechanism_values(&c.mechanism).chain([model_value(c.model)]).chain(c.kp.iter().chain(c.kd.iter()).copied()),
        )
    }
}

#[pymethods]
impl PyMpc {
    /// (Mpc, (Mechanism(params, singular_tol), model, dt, horizon, tau_max, q_weight,
    /// qd_weight, tau_weight, step_iterations)): the settings, not the warm start.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let s = self.inner.settings();
        let mechanism = Bound::new(py, PyMechanism { inner: s.mechanism })?;
        let [t, w, wd, wt]: [[f64; 3]; 4] = [s.tau_max, s.q_weight, s.qd_weight, s.tau_weight].map(Into::into);
        let args = (mechanism, s.model.name(), s.dt, s.horizon, t, w, wd, wt, s.step_iterations).into_pyobject(py)?;
        PyTuple::new(py, [py.get_type::<PyMpc>().into_any(), args.into_any()])
    }

    /// Equal settings (the warm start is not compared).
    fn __eq__(&self, other: PyRef<'_, PyMpc>) -> bool {
        self.inner.settings() == other.inner.settings()
    }

    fn __hash__(&self) -> u64 {
        let s = self.inner.settings();
        let vectors = [s.tau_max, s.q_weight, s.qd_weight, s.tau_weight];
        hash_values(
            mechanism_values(&s.mechanism)
                .chain([model_value(s.model), s.dt, s.horizon as f64, s.step_iterations as f64])
                .chain(vectors.into_iter().flat_map(<[f64; 3]>::from)),
        )
    }
}
