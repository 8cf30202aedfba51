//! `asymbot_rs.Mpc`: model predictive control under effort limits, and `MpcSolution`.

use numpy::ndarray::IxDyn;
use numpy::{PyArray, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use super::control::gains;
use super::convert::{core_err, filled, output, parse_model, rows, to_pyerr, vec3, vector, ArrayIn, Real, Rows};
use super::mechanism::PyMechanism;
use asymbot::control::{self, Mpc, MpcSettings, Reference};
use asymbot::error::{BatchError, Error};
use asymbot::nalgebra::Vector3;
use asymbot::Model;

/// A core error of the controller: sample k names the horizon's step (the current state is
/// sample 0); a parameter's error names no sample.
fn mpc_err(py: Python<'_>) -> impl Fn(BatchError) -> PyErr + '_ {
    move |e| to_pyerr(py, &if e.input.is_some() { Error::from(e) } else { e.error })
}

/// Rows of shape (n, 3), exactly.
fn exact_rows<'a>(name: &str, a: &'a ArrayIn<'_>, n: usize, what: &str) -> PyResult<Rows<'a>> {
    let r = rows(name, a)?;
    if r.batch != Some(n) {
        return Err(PyValueError::new_err(format!("{name} must have shape ({n}, 3) ({what}), got {:?}", a.shape())));
    }
    Ok(r)
}

/// The reference's rows, checked against the horizon N: q_ref and qd_ref (N + 1, 3), tau_ref
/// (N, 3) or None.
struct RefRows<'a> {
    q: Rows<'a>,
    qd: Rows<'a>,
    tau: Option<Rows<'a>>,
}

impl<'a> RefRows<'a> {
    fn new(
        n: usize,
        q_ref: &'a ArrayIn<'_>,
        qd_ref: &'a ArrayIn<'_>,
        tau_ref: Option<&'a ArrayIn<'_>>,
    ) -> PyResult<Self> {
        Ok(RefRows {
            q: exact_rows("q_ref", q_ref, n + 1, "horizon + 1 rows")?,
            qd: exact_rows("qd_ref", qd_ref, n + 1, "horizon + 1 rows")?,
            tau: tau_ref.map(|t| exact_rows("tau_ref", t, n, "horizon rows")).transpose()?,
        })
    }

    fn reference(&self) -> Reference<'_> {
        Reference { q: &self.q.data, qd: &self.qd.data, tau: self.tau.as_ref().map(|t| &*t.data) }
    }
}

/// The state (q, qd) of a call and the reference's rows, checked against the horizon N.
fn inputs<'a>(
    n: usize,
    q: &ArrayIn<'_>,
    qd: &ArrayIn<'_>,
    q_ref: &'a ArrayIn<'_>,
    qd_ref: &'a ArrayIn<'_>,
    tau_ref: Option<&'a ArrayIn<'_>>,
) -> PyResult<(Vector3<f64>, Vector3<f64>, RefRows<'a>)> {
    Ok((vec3("q", q)?, vec3("qd", qd)?, RefRows::new(n, q_ref, qd_ref, tau_ref)?))
}

/// Model predictive control of the mechanism under effort limits: from the state (q, qd), the
/// efforts tau_0 … tau_{N−1}, each held over dt (s), the states predicted by RK4 on `model`,
/// minimise J = Σ_k [w_q·(q_k − r_k)² + w_qd·(qd_k − ṙ_k)² + w_tau·(tau_k − tau_ref,k)²] + the
/// state terms at N, subject to |tau_k| ≤ tau_max (box-constrained iLQR on the exact
/// derivatives; docs/mpc.md). Weights are scalars or (3,) arrays; the defaults are
/// `q_weight` (1e10, 1e9, 1e9), `qd_weight` (4e6, 4e5, 4e5) = `q_weight` × (20 ms)²,
/// `tau_weight` (1, 1, 1); `step` makes `step_iterations` (default 1) iterations.
/// `step` warm-starts from the previous solution, which `reset()` forgets and a pickle does
/// not carry; equality and hash compare the settings.
#[pyclass(name = "Mpc", module = "asymbot_rs")]
pub(crate) struct PyMpc {
    pub(crate) inner: Mpc,
}

/// What `Mpc.solve` returns: `tau` (N, 3), the predicted `q` and `qd` (N + 1, 3), J as `cost`,
/// the `iterations` that lowered J, whether the stopping rule held (`converged`) and its
/// measure `optimality` (the projected gradient scaled by tau_max, over J).
#[pyclass(name = "MpcSolution", module = "asymbot_rs", frozen)]
pub(crate) struct PyMpcSolution {
    #[pyo3(get)]
    tau: Py<PyArray<f64, IxDyn>>,
    #[pyo3(get)]
    q: Py<PyArray<f64, IxDyn>>,
    #[pyo3(get)]
    qd: Py<PyArray<f64, IxDyn>>,
    #[pyo3(get)]
    cost: f64,
    #[pyo3(get)]
    iterations: usize,
    #[pyo3(get)]
    converged: bool,
    #[pyo3(get)]
    optimality: f64,
}

#[pymethods]
impl PyMpcSolution {
    fn __repr__(&self) -> String {
        format!(
            "MpcSolution(cost={:?}, iterations={}, converged={}, optimality={:?})",
            self.cost,
            self.iterations,
            if self.converged { "True" } else { "False" },
            self.optimality
        )
    }
}

/// A new (rows, 3) array of the vectors.
fn array<'py>(py: Python<'py>, v: &[Vector3<f64>]) -> Bound<'py, PyArray<f64, IxDyn>> {
    let values: Vec<f64> = v.iter().flat_map(|r| r.iter().copied()).collect();
    filled(py, Some(v.len()), &[3], &values)
}

#[pymethods]
impl PyMpc {
    #[new]
    #[pyo3(signature = (mechanism, model = None, dt = Real(1e-3), horizon = 20, tau_max = None, q_weight = None,
                        qd_weight = None, tau_weight = None, step_iterations = control::DEFAULT_STEP_ITERATIONS),
           text_signature = "(mechanism, model=None, dt=0.001, horizon=20, tau_max=None, q_weight=None, \
                             qd_weight=None, tau_weight=None, step_iterations=1)")]
    fn new(
        py: Python<'_>,
        mechanism: PyRef<'_, PyMechanism>,
        model: Option<Bound<'_, PyAny>>,
        dt: Real,
        horizon: usize,
        tau_max: Option<Bound<'_, PyAny>>,
        q_weight: Option<Bound<'_, PyAny>>,
        qd_weight: Option<Bound<'_, PyAny>>,
        tau_weight: Option<Bound<'_, PyAny>>,
        step_iterations: usize,
    ) -> PyResult<Self> {
        let tau_max = tau_max.ok_or_else(|| {
            super::ParameterError::new_err("tau_max is required: the effort limits (N, N m, N m), one or three values")
        })?;
        let model = parse_model(model.as_ref(), Model::Distributed)?;
        let mut s = MpcSettings::new(mechanism.inner, model, dt.0, horizon, gains("tau_max", &tau_max)?);
        for (field, given, name) in [
            (&mut s.q_weight, &q_weight, "q_weight"),
            (&mut s.qd_weight, &qd_weight, "qd_weight"),
            (&mut s.tau_weight, &tau_weight, "tau_weight"),
        ] {
            if let Some(w) = given {
                *field = gains(name, w)?;
            }
        }
        s.step_iterations = step_iterations;
        Ok(PyMpc { inner: Mpc::new(s).map_err(core_err(py))? })
    }

    /// The mechanism the controller predicts with (a new `asymbot_rs.Mechanism`).
    #[getter]
    fn mechanism(&self) -> PyMechanism {
        PyMechanism { inner: self.inner.settings().mechanism }
    }

    /// Its mass model, "lumped" or "distributed".
    #[getter]
    fn model(&self) -> &'static str {
        self.inner.settings().model.name()
    }

    /// The control period (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.settings().dt
    }

    /// N, the steps predicted.
    #[getter]
    fn horizon(&self) -> usize {
        self.inner.settings().horizon
    }

    /// The effort limits (3,) [N, N m, N m].
    #[getter]
    fn tau_max(&self) -> [f64; 3] {
        self.inner.settings().tau_max.into()
    }

    /// w_q (3,) [1/m², 1/rad²].
    #[getter]
    fn q_weight(&self) -> [f64; 3] {
        self.inner.settings().q_weight.into()
    }

    /// w_qd (3,).
    #[getter]
    fn qd_weight(&self) -> [f64; 3] {
        self.inner.settings().qd_weight.into()
    }

    /// w_tau (3,) [1/N², 1/(N m)²].
    #[getter]
    fn tau_weight(&self) -> [f64; 3] {
        self.inner.settings().tau_weight.into()
    }

    /// The iterations of one `step`.
    #[getter]
    fn step_iterations(&self) -> usize {
        self.inner.settings().step_iterations
    }

    /// Whether a solution is held for the next `step` to warm-start from.
    #[getter]
    fn warm(&self) -> bool {
        self.inner.is_warm()
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let m = Bound::new(py, self.mechanism())?.repr()?;
        Ok(format!(
            "Mpc({m}, model='{}', dt={:?}, horizon={}, tau_max={:?}, q_weight={:?}, qd_weight={:?}, tau_weight={:?}, \
             step_iterations={})",
            self.model(),
            self.dt(),
            self.horizon(),
            self.tau_max(),
            self.q_weight(),
            self.qd_weight(),
            self.tau_weight(),
            self.step_iterations()
        ))
    }

    /// Forgets the warm start: the next `step` starts cold, as `solve` does.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// solve(q, qd, q_ref, qd_ref, tau_ref=None, max_iterations=100, tol=1e-10) -> MpcSolution:
    /// the problem from the state (q, qd) for the reference from now on, q_ref and qd_ref
    /// (N + 1, 3) and the feed-forward tau_ref (N, 3), from the cold start (tau_ref clipped,
    /// or the gravity forces at the reference), until the projected gradient scaled by
    /// tau_max, over J, is at most `tol`. Its solution is the next `step`'s warm start. A
    /// state or reference outside the workspace or at a singularity raises WorkspaceError or
    /// SingularityError naming its sample (the current state is sample 0).
    #[pyo3(signature = (q, qd, q_ref, qd_ref, tau_ref = None, max_iterations = 100, tol = Real(1e-10)),
           text_signature = "($self, q, qd, q_ref, qd_ref, tau_ref=None, max_iterations=100, tol=1e-10)")]
    fn solve<'py>(
        &mut self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
        q_ref: ArrayIn<'py>,
        qd_ref: ArrayIn<'py>,
        tau_ref: Option<ArrayIn<'py>>,
        max_iterations: usize,
        tol: Real,
    ) -> PyResult<PyMpcSolution> {
        let (q, qd, r) = inputs(self.horizon(), &q, &qd, &q_ref, &qd_ref, tau_ref.as_ref())?;
        let inner = &mut self.inner;
        let sol = py.detach(|| inner.solve(&q, &qd, &r.reference(), max_iterations, tol.0)).map_err(mpc_err(py))?;
        let [tau, q, qd] = self.inner.solution();
        Ok(PyMpcSolution {
            tau: array(py, tau).unbind(),
            q: array(py, q).unbind(),
            qd: array(py, qd).unbind(),
            cost: sol.cost,
            iterations: sol.iterations,
            converged: sol.converged,
            optimality: sol.optimality,
        })
    }

    /// step(q, qd, q_ref, qd_ref, tau_ref=None) -> tau (3,): the first effort of the problem
    /// for one control period, warm-started from the previous solution shifted by one step
    /// (cold after `reset()`), then at most `step_iterations` iterations (no allocation in
    /// Rust). Raises what `solve` raises.
    #[pyo3(signature = (q, qd, q_ref, qd_ref, tau_ref = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
        q_ref: ArrayIn<'py>,
        qd_ref: ArrayIn<'py>,
        tau_ref: Option<ArrayIn<'py>>,
    ) -> PyResult<Bound<'py, PyArray<f64, IxDyn>>> {
        let (q, qd, r) = inputs(self.horizon(), &q, &qd, &q_ref, &qd_ref, tau_ref.as_ref())?;
        let inner = &mut self.inner;
        let tau = py.detach(|| inner.step(&q, &qd, &r.reference())).map_err(mpc_err(py))?;
        Ok(vector(py, &tau))
    }

    /// cost(q, qd, tau_seq, q_ref, qd_ref, tau_ref=None) -> float: J of the sequence tau_seq
    /// (N, 3) from the state (q, qd), whether or not it keeps the limits. Raises what `solve`
    /// raises, and WorkspaceError or SingularityError where the predicted states leave the
    /// workspace (naming the step). Leaves the warm start alone.
    #[pyo3(signature = (q, qd, tau_seq, q_ref, qd_ref, tau_ref = None))]
    fn cost<'py>(
        &mut self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
        tau_seq: ArrayIn<'py>,
        q_ref: ArrayIn<'py>,
        qd_ref: ArrayIn<'py>,
        tau_ref: Option<ArrayIn<'py>>,
    ) -> PyResult<f64> {
        let n = self.horizon();
        let (q, qd, r) = inputs(n, &q, &qd, &q_ref, &qd_ref, tau_ref.as_ref())?;
        let tau = exact_rows("tau_seq", &tau_seq, n, "horizon rows")?;
        let inner = &mut self.inner;
        py.detach(|| inner.cost(&q, &qd, &tau.data, &r.reference())).map_err(mpc_err(py))
    }

    /// gradient(q, qd, tau_seq, q_ref, qd_ref, tau_ref=None) -> (N, 3): the exact gradient of
    /// `cost` with respect to tau_seq (the adjoint recursion through the RK4 steps'
    /// derivatives). Raises what `cost` raises; leaves the warm start alone.
    #[pyo3(signature = (q, qd, tau_seq, q_ref, qd_ref, tau_ref = None))]
    fn gradient<'py>(
        &mut self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
        tau_seq: ArrayIn<'py>,
        q_ref: ArrayIn<'py>,
        qd_ref: ArrayIn<'py>,
        tau_ref: Option<ArrayIn<'py>>,
    ) -> PyResult<Bound<'py, PyArray<f64, IxDyn>>> {
        let n = self.horizon();
        let (q, qd, r) = inputs(n, &q, &qd, &q_ref, &qd_ref, tau_ref.as_ref())?;
        let tau = exact_rows("tau_seq", &tau_seq, n, "horizon rows")?;
        let out = output(py, Some(n), &[3]);
        {
            let mut w = out.readwrite();
            let g = w.as_slice_mut()?;
            let inner = &mut self.inner;
            py.detach(|| inner.gradient(&q, &qd, &tau.data, &r.reference(), g)).map_err(mpc_err(py))?;
        }
        Ok(out)
    }
}
