//! Python bindings (`asymbot_rs._core`), behind the `python` feature. This layer converts,
//! checks shapes, releases the GIL and calls the core; it holds no mathematics.

use std::borrow::Cow;

use numpy::ndarray::IxDyn;
use numpy::{AllowTypeChange, PyArray, PyArrayLikeDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple, PyType};

use crate::control::{self, ComputedTorque, PlantState};
use crate::error::{BatchError, Error};
use crate::params::{RawParams, FIELD_NAMES};
use crate::{Mechanism, Model, Params};

/// Batches at least this long are computed with the GIL released.
const RELEASE_GIL_FROM: usize = 64;

type ArrayIn<'py> = PyArrayLikeDyn<'py, f64, AllowTypeChange>;

/// An exception of the `asymbot.errors` class `class` (a ValueError if that cannot be
/// imported), with the batch index as its `index` attribute.
fn asymbot_error(py: Python<'_>, class: &str, msg: String, index: Option<usize>) -> PyErr {
    let lookup = || -> PyResult<PyErr> {
        let cls = py.import("asymbot.errors")?.getattr(class)?;
        let err = PyErr::from_type(cls.cast_into::<PyType>()?, msg.clone());
        if let Some(i) = index {
            err.value(py).setattr("index", i)?;
        }
        Ok(err)
    };
    lookup().unwrap_or_else(|_| PyValueError::new_err(msg.clone()))
}

/// The `asymbot.errors` exception that matches `e`, prefixed "sample i: " in a batch.
fn to_pyerr(py: Python<'_>, e: &Error, index: Option<usize>) -> PyErr {
    let class = match e {
        Error::InvalidParameter { .. } | Error::CannotAssemble { .. } => "ParameterError",
        Error::OutOfWorkspace { .. } | Error::OtherAssemblyMode { .. } => "WorkspaceError",
        Error::Singular { .. } | Error::MassMatrixNotPositiveDefinite { .. } => "SingularityError",
        _ => "AsymbotError",
    };
    let msg = match index {
        Some(i) => BatchError { index: i, error: *e }.to_string(),
        None => e.to_string(),
    };
    asymbot_error(py, class, msg, index)
}

fn batch_err(py: Python<'_>, e: BatchError) -> PyErr {
    to_pyerr(py, &e.error, Some(e.index))
}

/// `model=` argument: "lumped" or "distributed" (None: the default); anything else is a
/// ValueError.
fn parse_model(model: Option<&Bound<'_, PyAny>>, default: Model) -> PyResult<Model> {
    let Some(model) = model.filter(|m| !m.is_none()) else { return Ok(default) };
    model
        .extract::<String>()
        .ok()
        .and_then(|m| m.parse().ok())
        .ok_or_else(|| PyValueError::new_err(format!("model must be 'lumped' or 'distributed', got {}", model.repr().map_or_else(|_| "?".into(), |r| r.to_string()))))
}

fn check_dt(py: Python<'_>, dt: f64) -> PyResult<()> {
    control::check_dt(dt).map_err(|e| to_pyerr(py, &e, None))
}

/// Input rows: one sample of shape (3,) or a batch of shape (N, 3).
struct Rows<'a> {
    data: Cow<'a, [f64]>,
    batch: Option<usize>,
}

fn rows<'a>(name: &str, a: &'a ArrayIn<'_>) -> PyResult<Rows<'a>> {
    let shape = a.shape();
    let batch = match shape {
        [3] => None,
        [n, 3] => Some(*n),
        _ => {
            return Err(PyValueError::new_err(format!(
                "{name} must have shape (3,) or (N, 3), got {shape:?}"
            )))
        }
    };
    // `as_slice` also accepts Fortran order, whose flat order is not row-major
    let data = match a.as_slice() {
        Ok(s) if a.is_c_contiguous() => Cow::Borrowed(s),
        // Fortran-ordered or strided input: one row-major copy
        _ => Cow::Owned(a.as_array().iter().copied().collect()),
    };
    Ok(Rows { data, batch })
}

fn same_shape(names: &[&str], rs: &[&Rows<'_>]) -> PyResult<()> {
    if rs.iter().any(|r| r.batch != rs[0].batch) {
        let shapes: Vec<String> = names
            .iter()
            .zip(rs)
            .map(|(n, r)| match r.batch {
                Some(b) => format!("{n}: ({b}, 3)"),
                None => format!("{n}: (3,)"),
            })
            .collect();
        return Err(PyValueError::new_err(format!("shapes do not match: {}", shapes.join(", "))));
    }
    Ok(())
}

/// A new float64 array of shape `batch`×`tail` (or `tail` for a single sample).
fn output<'py>(py: Python<'py>, batch: Option<usize>, tail: &[usize]) -> Bound<'py, PyArray<f64, IxDyn>> {
    let mut dims: Vec<usize> = batch.into_iter().collect();
    dims.extend_from_slice(tail);
    PyArray::zeros(py, IxDyn(&dims), false)
}

/// Runs `f` over the samples of `batch` (None: one (3,) sample, which reports no index) with
/// the GIL released for long batches.
fn run<F>(py: Python<'_>, batch: Option<usize>, f: F) -> PyResult<()>
where
    F: FnOnce() -> Result<(), BatchError> + Send,
{
    let res = if batch.unwrap_or(1) >= RELEASE_GIL_FROM { py.detach(f) } else { f() };
    res.map_err(|e| match batch {
        None => to_pyerr(py, &e.error, None),
        Some(_) => batch_err(py, e),
    })
}

/// A new output array of shape `batch`×`tail`, filled by `f` (with the GIL released for long
/// batches, see [`run`]).
fn compute<'py, F>(py: Python<'py>, batch: Option<usize>, tail: &[usize], f: F) -> PyResult<Bound<'py, PyAny>>
where
    F: FnOnce(&mut [f64]) -> Result<(), BatchError> + Send,
{
    let out = output(py, batch, tail);
    {
        let mut w = out.readwrite();
        let slice = w.as_slice_mut()?;
        run(py, batch, || f(slice))?;
    }
    Ok(out.into_any())
}

fn parameter_error(py: Python<'_>, msg: String) -> PyErr {
    asymbot_error(py, "ParameterError", msg, None)
}

/// Validated parameters from an `asymbot.Params` (or any object with its fields).
fn params_from(obj: &Bound<'_, PyAny>) -> PyResult<Params> {
    let py = obj.py();
    let mut raw = RawParams::default();
    for &name in FIELD_NAMES {
        let v = obj.getattr(name).map_err(|_| {
            parameter_error(py, format!("params must be an asymbot.Params or a mapping of its fields; {} has no field {name}", obj.get_type().name().map_or_else(|_| "?".into(), |n| n.to_string())))
        })?;
        let v = v.extract::<f64>().map_err(|_| parameter_error(py, format!("parameter {name} must be a real number, got {v}")))?;
        raw.set(name, v);
    }
    Params::new(raw).map_err(|e| to_pyerr(py, &e, None))
}

/// The mechanism with its parameters. Every method takes one sample of shape (3,) or a
/// batch of shape (N, 3) (any memory order; lists, ints and float32 are converted) and
/// returns arrays shaped alike. Units: q = (q1 m, q2 rad, q3 rad), x in m,
/// τ = (τ1 N, τ2 N·m, τ3 N·m).
#[pyclass(name = "Mechanism", module = "asymbot_rs", subclass, frozen)]
struct PyMechanism {
    inner: Mechanism,
    params: Py<PyAny>,
}

#[pymethods]
impl PyMechanism {
    /// Mechanism(params=None, singular_tol=1e-6): params is an `asymbot.Params` (or a mapping
    /// of its fields; None means Table 1). `singular_tol` bounds |det Jx|/a2² and sin θ_H of
    /// the parallelogram from below: closer configurations raise `SingularityError`.
    #[new]
    #[pyo3(signature = (params = None, singular_tol = crate::kinematics::DEFAULT_SINGULAR_TOL))]
    fn new(py: Python<'_>, params: Option<Bound<'_, PyAny>>, singular_tol: f64) -> PyResult<Self> {
        let cls = py.import("asymbot.params")?.getattr("Params")?;
        let params = match params {
            None => cls.call_method0("paper")?,
            // a mapping goes through Params, which fills the defaults (slender-rod inertias of
            // the given masses and lengths) and names unknown keys
            Some(p) if p.cast::<PyDict>().is_ok() => cls.call_method1("from_mapping", (p,))?,
            Some(p) => p,
        };
        let inner = Mechanism::new(params_from(&params)?)
            .with_singular_tol(singular_tol)
            .map_err(|e| to_pyerr(py, &e, None))?;
        Ok(PyMechanism { inner, params: params.unbind() })
    }

    /// The parameters this mechanism was built from.
    #[getter]
    fn params(&self, py: Python<'_>) -> Py<PyAny> {
        self.params.clone_ref(py)
    }

    /// The singularity threshold in force.
    #[getter]
    fn singular_tol(&self) -> f64 {
        self.inner.singular_tol()
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!("Mechanism({}, singular_tol={:e})", self.params.bind(py).repr()?, self.inner.singular_tol()))
    }

    /// simulate(q0, qd0, tau, dt, model="lumped") -> (q, qd, residual): the plant under the
    /// torque sequence tau (N, 3), each row held over one step of dt (s) (RK4). Returns the
    /// N + 1 states from (q0, qd0) on, (N + 1, 3) each, and the eq. 1 residual of the
    /// end-effector position integrated alongside, (N + 1,) (m²).
    #[pyo3(signature = (q0, qd0, tau, dt, model = None))]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        q0: ArrayIn<'py>,
        qd0: ArrayIn<'py>,
        tau: ArrayIn<'py>,
        dt: f64,
        model: Option<Bound<'_, PyAny>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let (m, model) = (self.inner, parse_model(model.as_ref(), Model::Lumped)?);
        check_dt(py, dt)?;
        let start = start_state(py, &m, vec3("q0", &q0)?, vec3("qd0", &qd0)?)?;
        let tau = rows("tau", &tau)?;
        let n = tau.batch.ok_or_else(|| PyValueError::new_err("tau must have shape (N, 3)"))?;
        let (q, qd, res) = (output(py, Some(n + 1), &[3]), output(py, Some(n + 1), &[3]), output(py, Some(n + 1), &[]));
        {
            let (mut a, mut b, mut c) = (q.readwrite(), qd.readwrite(), res.readwrite());
            let (a, b, c) = (a.as_slice_mut()?, b.as_slice_mut()?, c.as_slice_mut()?);
            run(py, Some(n + 1), || control::simulate(&m, model, start, dt, &tau.data, [a, b], c))?;
        }
        PyTuple::new(py, [q, qd, res])
    }

    /// forward_kinematics(q) -> x; forward_kinematics(q, qd, qdd) -> (x, xd, xdd).
    #[pyo3(signature = (q, qd = None, qdd = None))]
    fn forward_kinematics<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: Option<ArrayIn<'py>>,
        qdd: Option<ArrayIn<'py>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let m = self.inner;
        let q = rows("q", &q)?;
        match (qd, qdd) {
            (None, None) => compute(py, q.batch, &[3], |out| m.forward_kinematics_batch(&q.data, out)),
            (Some(qd), Some(qdd)) => {
                let (qd, qdd) = (rows("qd", &qd)?, rows("qdd", &qdd)?);
                same_shape(&["q", "qd", "qdd"], &[&q, &qd, &qdd])?;
                let outs = [0, 1, 2].map(|_| output(py, q.batch, &[3]));
                {
                    let mut w = outs.each_ref().map(|o| o.readwrite());
                    let [a, b, c] = &mut w;
                    let (a, b, c) = (a.as_slice_mut()?, b.as_slice_mut()?, c.as_slice_mut()?);
                    run(py, q.batch, || m.forward_kinematics_motion_batch(&q.data, &qd.data, &qdd.data, [a, b, c]))?;
                }
                Ok(PyTuple::new(py, outs)?.into_any())
            }
            _ => Err(PyValueError::new_err("give both qd and qdd, or neither")),
        }
    }

    /// inverse_kinematics(x) -> q on the branch of the home pose.
    fn inverse_kinematics<'py>(&self, py: Python<'py>, x: ArrayIn<'py>) -> PyResult<Bound<'py, PyAny>> {
        let m = self.inner;
        let x = rows("x", &x)?;
        compute(py, x.batch, &[3], |out| m.inverse_kinematics_batch(&x.data, out))
    }

    /// jacobians(q) -> (Jx, Jq) of eq. 2, each (3, 3) or (N, 3, 3).
    fn jacobians<'py>(&self, py: Python<'py>, q: ArrayIn<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let m = self.inner;
        let q = rows("q", &q)?;
        let (jx, jq) = (output(py, q.batch, &[3, 3]), output(py, q.batch, &[3, 3]));
        {
            let (mut a, mut b) = (jx.readwrite(), jq.readwrite());
            let (a, b) = (a.as_slice_mut()?, b.as_slice_mut()?);
            run(py, q.batch, || m.jacobians_batch(&q.data, a, b))?;
        }
        PyTuple::new(py, [jx, jq])
    }

    /// inverse_dynamics(q, qd, qdd, model="lumped") -> tau [N, N·m, N·m].
    #[pyo3(signature = (q, qd, qdd, model = None))]
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
        qdd: ArrayIn<'py>,
        model: Option<Bound<'_, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (m, model) = (self.inner, parse_model(model.as_ref(), Model::Lumped)?);
        let (q, qd, qdd) = (rows("q", &q)?, rows("qd", &qd)?, rows("qdd", &qdd)?);
        same_shape(&["q", "qd", "qdd"], &[&q, &qd, &qdd])?;
        compute(py, q.batch, &[3], |out| m.inverse_dynamics_batch(model, &q.data, &qd.data, &qdd.data, out))
    }

    /// mass_matrix(q, model="lumped") -> M, (3, 3) or (N, 3, 3), symmetric positive definite.
    #[pyo3(signature = (q, model = None))]
    fn mass_matrix<'py>(&self, py: Python<'py>, q: ArrayIn<'py>, model: Option<Bound<'_, PyAny>>) -> PyResult<Bound<'py, PyAny>> {
        let (m, model) = (self.inner, parse_model(model.as_ref(), Model::Lumped)?);
        let q = rows("q", &q)?;
        compute(py, q.batch, &[3, 3], |out| m.mass_matrix_batch(model, &q.data, out))
    }

    /// bias_forces(q, qd, model="lumped") -> h = tau(q, qd, 0): gravity, Coriolis, centrifugal.
    #[pyo3(signature = (q, qd, model = None))]
    fn bias_forces<'py>(&self, py: Python<'py>, q: ArrayIn<'py>, qd: ArrayIn<'py>, model: Option<Bound<'_, PyAny>>) -> PyResult<Bound<'py, PyAny>> {
        let (m, model) = (self.inner, parse_model(model.as_ref(), Model::Lumped)?);
        let (q, qd) = (rows("q", &q)?, rows("qd", &qd)?);
        same_shape(&["q", "qd"], &[&q, &qd])?;
        compute(py, q.batch, &[3], |out| m.bias_forces_batch(model, &q.data, &qd.data, out))
    }

    /// forward_dynamics(q, qd, tau, model="lumped") -> qdd = M⁻¹(tau − h).
    #[pyo3(signature = (q, qd, tau, model = None))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
        tau: ArrayIn<'py>,
        model: Option<Bound<'_, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (m, model) = (self.inner, parse_model(model.as_ref(), Model::Lumped)?);
        let (q, qd, tau) = (rows("q", &q)?, rows("qd", &qd)?, rows("tau", &tau)?);
        same_shape(&["q", "qd", "tau"], &[&q, &qd, &tau])?;
        compute(py, q.batch, &[3], |out| m.forward_dynamics_batch(model, &q.data, &qd.data, &tau.data, out))
    }
}

fn vec3(name: &str, a: &ArrayIn<'_>) -> PyResult<nalgebra::Vector3<f64>> {
    let r = rows(name, a)?;
    if r.batch.is_some() {
        return Err(PyValueError::new_err(format!("{name} must have shape (3,)")));
    }
    Ok(nalgebra::Vector3::new(r.data[0], r.data[1], r.data[2]))
}

/// A gain given as a scalar (same on every joint) or a (3,) array.
fn gains(name: &str, g: &Bound<'_, PyAny>) -> PyResult<nalgebra::Vector3<f64>> {
    if let Ok(v) = g.extract::<f64>() {
        return Ok(nalgebra::Vector3::repeat(v));
    }
    vec3(name, &g.extract::<ArrayIn<'_>>()?)
}

fn start_state(py: Python<'_>, m: &Mechanism, q0: nalgebra::Vector3<f64>, qd0: nalgebra::Vector3<f64>) -> PyResult<PlantState> {
    PlantState::new(m, q0, qd0).map_err(|e| to_pyerr(py, &e, None))
}

/// Computed-torque controller tau = M(q)(qdd_d + Kd·ė + Kp·e) + h(q, qd), e = q_d − q,
/// built on `mechanism` and its mass `model`. Gains are scalars or (3,) arrays; the default
/// is critically damped at 20 Hz (Kp = ω², Kd = 2ω, ω = 2π·20 rad/s).
#[pyclass(name = "ComputedTorque", module = "asymbot_rs", frozen)]
struct PyComputedTorque {
    inner: ComputedTorque,
}

#[pymethods]
impl PyComputedTorque {
    #[new]
    #[pyo3(signature = (mechanism, model = None, kp = None, kd = None))]
    fn new(
        py: Python<'_>,
        mechanism: PyRef<'_, PyMechanism>,
        model: Option<Bound<'_, PyAny>>,
        kp: Option<Bound<'_, PyAny>>,
        kd: Option<Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let default = ComputedTorque::critically_damped(mechanism.inner, parse_model(model.as_ref(), Model::Lumped)?, 2.0 * std::f64::consts::PI * 20.0)
            .map_err(|e| to_pyerr(py, &e, None))?;
        let kp = match kp { Some(k) => gains("kp", &k)?, None => default.kp };
        let kd = match kd { Some(k) => gains("kd", &k)?, None => default.kd };
        let inner = ComputedTorque::new(default.mechanism, default.model, kp, kd).map_err(|e| to_pyerr(py, &e, None))?;
        Ok(PyComputedTorque { inner })
    }

    /// Proportional gains (3,) [1/s²].
    #[getter]
    fn kp(&self) -> [f64; 3] {
        self.inner.kp.into()
    }

    /// Derivative gains (3,) [1/s].
    #[getter]
    fn kd(&self) -> [f64; 3] {
        self.inner.kd.into()
    }

    /// step(q, qd, q_des, qd_des, qdd_des) -> tau (3,): one control step (no allocation in Rust).
    fn step<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
        q_des: ArrayIn<'py>,
        qd_des: ArrayIn<'py>,
        qdd_des: ArrayIn<'py>,
    ) -> PyResult<Bound<'py, PyArray<f64, IxDyn>>> {
        let tau = self
            .inner
            .step(&vec3("q", &q)?, &vec3("qd", &qd)?, &vec3("q_des", &q_des)?, &vec3("qd_des", &qd_des)?, &vec3("qdd_des", &qdd_des)?)
            .map_err(|e| to_pyerr(py, &e, None))?;
        let out = output(py, None, &[3]);
        out.readwrite().as_slice_mut()?.copy_from_slice(tau.as_slice());
        Ok(out)
    }

    /// track(plant, q_des, qd_des, qdd_des, dt, plant_model="distributed", q0=None, qd0=None)
    /// -> (q, qd, tau, residual): closed loop over the reference (N, 3) sampled every dt (s);
    /// the plant (a Mechanism, integrated by RK4 under zero-order hold) starts at (q0, qd0),
    /// by default the reference's first sample. Returns the plant's q, qd and the commands
    /// tau, (N, 3) each, and the eq. 1 drift (N,) (m²).
    #[pyo3(signature = (plant, q_des, qd_des, qdd_des, dt, plant_model = None, q0 = None, qd0 = None))]
    #[allow(clippy::too_many_arguments)]
    fn track<'py>(
        &self,
        py: Python<'py>,
        plant: PyRef<'py, PyMechanism>,
        q_des: ArrayIn<'py>,
        qd_des: ArrayIn<'py>,
        qdd_des: ArrayIn<'py>,
        dt: f64,
        plant_model: Option<Bound<'_, PyAny>>,
        q0: Option<ArrayIn<'py>>,
        qd0: Option<ArrayIn<'py>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let (ctrl, pm, plant_model) = (self.inner, plant.inner, parse_model(plant_model.as_ref(), Model::Distributed)?);
        let (qr, qdr, qddr) = (rows("q_des", &q_des)?, rows("qd_des", &qd_des)?, rows("qdd_des", &qdd_des)?);
        same_shape(&["q_des", "qd_des", "qdd_des"], &[&qr, &qdr, &qddr])?;
        let n = qr.batch.ok_or_else(|| PyValueError::new_err("q_des must have shape (N, 3)"))?;
        check_dt(py, dt)?;
        let first = |r: &Rows<'_>, name: &str| -> PyResult<nalgebra::Vector3<f64>> {
            if r.data.len() < 3 {
                return Err(PyValueError::new_err(format!("the reference is empty: give {name}")));
            }
            Ok(nalgebra::Vector3::new(r.data[0], r.data[1], r.data[2]))
        };
        let q0 = match q0 { Some(a) => vec3("q0", &a)?, None => first(&qr, "q0")? };
        let qd0 = match qd0 { Some(a) => vec3("qd0", &a)?, None => first(&qdr, "qd0")? };
        let start = start_state(py, &pm, q0, qd0)?;
        let outs = [0, 1, 2].map(|_| output(py, Some(n), &[3]));
        let res = output(py, Some(n), &[]);
        {
            let mut w = outs.each_ref().map(|o| o.readwrite());
            let mut rw = res.readwrite();
            let [a, b, c] = &mut w;
            let (a, b, c, r) = (a.as_slice_mut()?, b.as_slice_mut()?, c.as_slice_mut()?, rw.as_slice_mut()?);
            run(py, Some(n), || control::track(&ctrl, &pm, plant_model, start, dt, [&qr.data, &qdr.data, &qddr.data], [a, b, c], r))?;
        }
        let [a, b, c] = outs;
        PyTuple::new(py, [a, b, c, res])
    }
}

/// The compiled core of asymbot.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyMechanism>()?;
    m.add_class::<PyComputedTorque>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("FIELD_NAMES", FIELD_NAMES.to_vec())?;
    m.add("DEFAULT_SINGULAR_TOL", crate::kinematics::DEFAULT_SINGULAR_TOL)?;
    Ok(())
}
