//! `asymbot_rs.ComputedTorque`: the computed-torque controller and its closed loop; and
//! `asymbot_rs.rk4_step`, the core's RK4 step of any q̈ given from Python.

use numpy::ndarray::IxDyn;
use numpy::{PyArray, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use super::convert::{check_dt, core_err, output, parse_model, rows_alike, run, vec3, vector, ArrayIn, Real, Rows};
use super::mechanism::PyMechanism;
use asymbot::control::{self, ComputedTorque, PlantState, RK4_NODES};
use asymbot::nalgebra::Vector3;
use asymbot::Model;

/// Gains: one value for every joint, or a (3,) array.
pub(crate) fn gains(name: &str, g: &Bound<'_, PyAny>) -> PyResult<asymbot::nalgebra::Vector3<f64>> {
    let a = g.extract::<ArrayIn<'_>>()?;
    if a.shape().is_empty() {
        let v = a.values()[0];
        return Ok(asymbot::nalgebra::Vector3::repeat(v));
    }
    vec3(name, &a)
}

/// Computed-torque controller tau = M(q)(qdd_d + Kd·ė + Kp·e) + h(q, qd), e = q_d − q,
/// built on `mechanism` and its mass `model`. Gains are scalars or (3,) arrays; the default
/// is critically damped at 20 Hz (Kp = ω², Kd = 2ω, ω = 2π·20 rad/s).
#[pyclass(name = "ComputedTorque", module = "asymbot_rs", frozen)]
pub(crate) struct PyComputedTorque {
    pub(crate) inner: ComputedTorque,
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
        let default = ComputedTorque::critically_damped(
            mechanism.inner,
            parse_model(model.as_ref(), Model::Lumped)?,
            2.0 * std::f64::consts::PI * 20.0,
        )
        .map_err(core_err(py))?;
        let kp = match kp {
            Some(k) => gains("kp", &k)?,
            None => default.kp,
        };
        let kd = match kd {
            Some(k) => gains("kd", &k)?,
            None => default.kd,
        };
        let inner = ComputedTorque::new(default.mechanism, default.model, kp, kd).map_err(core_err(py))?;
        Ok(PyComputedTorque { inner })
    }

    /// The mechanism the controller computes with (a new `asymbot_rs.Mechanism`).
    #[getter]
    fn mechanism(&self) -> PyMechanism {
        PyMechanism { inner: self.inner.mechanism }
    }

    /// Its mass model, "lumped" or "distributed".
    #[getter]
    fn model(&self) -> &'static str {
        self.inner.model.name()
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let m = Bound::new(py, self.mechanism())?.repr()?;
        let (kp, kd) = (self.kp(), self.kd());
        Ok(format!("ComputedTorque({m}, model='{}', kp={kp:?}, kd={kd:?})", self.model()))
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

    /// step(q, qd, q_des, qd_des, qdd_des) -> tau (3,): one control step (no allocation in
    /// Rust). A desired q outside the workspace or at a singularity raises WorkspaceError or
    /// SingularityError.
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
            .step(
                &vec3("q", &q)?,
                &vec3("qd", &qd)?,
                &vec3("q_des", &q_des)?,
                &vec3("qd_des", &qd_des)?,
                &vec3("qdd_des", &qdd_des)?,
            )
            .map_err(core_err(py))?;
        Ok(vector(py, &tau))
    }

    /// track(plant, q_des, qd_des, qdd_des, dt, plant_model="distributed", q0=None, qd0=None)
    /// -> (q, qd, tau, residual): closed loop over the reference (N, 3) sampled every dt (s);
    /// the plant (a Mechanism, integrated by RK4 under zero-order hold) starts at (q0, qd0),
    /// by default the reference's first sample. Returns the plant's q, qd and the commands
    /// tau, (N, 3) each, and the eq. 1 drift (N,) (m²). Every desired q is checked before the
    /// loop starts: one outside the workspace or at a singularity raises, naming its sample.
    #[pyo3(signature = (plant, q_des, qd_des, qdd_des, dt, plant_model = None, q0 = None, qd0 = None))]
    fn track<'py>(
        &self,
        py: Python<'py>,
        plant: PyRef<'py, PyMechanism>,
        q_des: ArrayIn<'py>,
        qd_des: ArrayIn<'py>,
        qdd_des: ArrayIn<'py>,
        dt: Real,
        plant_model: Option<Bound<'_, PyAny>>,
        q0: Option<ArrayIn<'py>>,
        qd0: Option<ArrayIn<'py>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let (ctrl, pm, plant_model) = (self.inner, plant.inner, parse_model(plant_model.as_ref(), Model::Distributed)?);
        let [qr, qdr, qddr] = rows_alike([("q_des", &q_des), ("qd_des", &qd_des), ("qdd_des", &qdd_des)])?;
        let n = qr.batch.ok_or_else(|| PyValueError::new_err("q_des must have shape (N, 3)"))?;
        let dt = dt.0;
        check_dt(py, dt)?;
        let first = |r: &Rows<'_>, name: &str| -> PyResult<asymbot::nalgebra::Vector3<f64>> {
            if r.data.len() < 3 {
                return Err(PyValueError::new_err(format!("the reference is empty: give {name}")));
            }
            Ok(asymbot::nalgebra::Vector3::new(r.data[0], r.data[1], r.data[2]))
        };
        let q0 = match q0 {
            Some(a) => vec3("q0", &a)?,
            None => first(&qr, "q0")?,
        };
        let qd0 = match qd0 {
            Some(a) => vec3("qd0", &a)?,
            None => first(&qdr, "qd0")?,
        };
        let start = PlantState::new(&pm, q0, qd0).map_err(core_err(py))?;
        let outs = [0, 1, 2].map(|_| output(py, Some(n), &[3]));
        let res = output(py, Some(n), &[]);
        {
            let mut w = outs.each_ref().map(|o| o.readwrite());
            let mut rw = res.readwrite();
            let [a, b, c] = &mut w;
            let (a, b, c, r) = (a.as_slice_mut()?, b.as_slice_mut()?, c.as_slice_mut()?, rw.as_slice_mut()?);
            run(py, Some(n), || {
                control::track(&ctrl, &pm, plant_model, start, dt, [&qr.data, &qdr.data, &qddr.data], [a, b, c], r)
            })?;
        }
        let [a, b, c] = outs;
        PyTuple::new(py, [a, b, c, res])
    }
}

/// rk4_step(accel, t, q, qd, dt) -> (q, qd): one classical Runge–Kutta step of
/// qdd = accel(t, q, qd) from t to t + dt (s), the core's integrator (the one of
/// `Mechanism.simulate`, `ComputedTorque.track` and `Mpc`) on a qdd given from Python: accel
/// is called at the four stages with the stage's time and (3,) arrays, and returns a (3,)
/// array. Raises what accel raises; dt must be finite and > 0.
#[pyfunction]
pub(crate) fn rk4_step<'py>(
    py: Python<'py>,
    accel: &Bound<'py, PyAny>,
    t: Real,
    q: ArrayIn<'py>,
    qd: ArrayIn<'py>,
    dt: Real,
) -> PyResult<Bound<'py, PyTuple>> {
    let (t, dt) = (t.0, dt.0);
    check_dt(py, dt)?;
    let stage = |i: usize, q: &Vector3<f64>, qd: &Vector3<f64>| -> PyResult<(Vector3<f64>, Vector3<f64>)> {
        let a = accel.call1((t + RK4_NODES[i] * dt, vector(py, q), vector(py, qd)))?;
        Ok((vec3("accel(t, q, qd)", &a.extract()?)?, Vector3::zeros()))
    };
    let [q, qd, _] = control::rk4_integrate(&vec3("q", &q)?, &vec3("qd", &qd)?, dt, stage)?;
    PyTuple::new(py, [vector(py, &q), vector(py, &qd)])
}
