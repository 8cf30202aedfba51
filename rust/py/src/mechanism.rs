//! `asymbot_rs.Mechanism`: kinematics, dynamics and simulation, scalar and batched.

use numpy::PyArrayMethods;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use super::convert::{
    at_q_or_assembly, call, check_dt, core_err, output, parse_branch, parse_errors, parse_model, rows, rows_alike, run,
    vec3, ArrayIn, Real,
};
use super::params::{params_from, to_dict};
use asymbot::control::{self, PlantState};
use asymbot::{Assembly, Mechanism, Model};

const _: () = assert!(asymbot::kinematics::DEFAULT_SINGULAR_TOL == 1e-06);

/// The mechanism with its parameters. Every method takes one sample of shape (3,) or a
/// batch of shape (N, 3) (any memory order; lists, ints and float32 are converted) and
/// returns arrays shaped alike. Units: q = (q1 m, q2 rad, q3 rad), x in m,
/// τ = (τ1 N, τ2 N·m, τ3 N·m). Batched calls take `errors="raise"` (the default: the first
/// bad sample's error, with its index) or `errors="mask"` (NaN rows, and the call returns
/// `(result, ok, code)` with the boolean mask and the error code of each sample, see
/// ERROR_CODES). They also take `out=`: arrays to fill in place and return, as numpy's
/// ufuncs take it (one array, or a tuple of one array or None per output), each float64,
/// C-contiguous, aligned, writeable, of the result's shape and sharing no memory with an
/// input of a batch; after an error its contents are unspecified, and while a long call
/// writes it (the GIL released) other threads must leave it alone. Reusing outputs spares
/// a long batch the allocation and the zeroing of fresh memory.
#[pyclass(name = "Mechanism", module = "asymbot_rs", subclass, frozen)]
pub(crate) struct PyMechanism {
    pub(crate) inner: Mechanism,
}

#[pymethods]
impl PyMechanism {
    /// Mechanism(params=None, singular_tol=1e-6): params is a mapping of parameter fields
    /// (missing ones from Table 1) or an object with every field (an `asymbot.Params`);
    /// None means Table 1. The values are copied. `singular_tol` bounds |det Jx|/a2² and
    /// sin θ_H of the parallelogram from below (and |J_q22|, |J_q33|/(a1 a2) for the maps
    /// from task space to joint space): closer configurations raise SingularityError.
    #[new]
    // the literal keeps the default readable in the signature; it is DEFAULT_SINGULAR_TOL
    #[pyo3(signature = (params = None, singular_tol = Real(1e-06)), text_signature = "(params=None, singular_tol=1e-06)")]
    fn new(py: Python<'_>, params: Option<Bound<'_, PyAny>>, singular_tol: Real) -> PyResult<Self> {
        let inner =
            Mechanism::new(params_from(params.as_ref())?).with_singular_tol(singular_tol.0).map_err(core_err(py))?;
        Ok(PyMechanism { inner })
    }

    /// The parameters, as a dict of every field (SI units).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        to_dict(py, self.inner.params())
    }

    /// The singularity threshold in force.
    #[getter]
    fn singular_tol(&self) -> f64 {
        self.inner.singular_tol()
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "Mechanism({}, singular_tol={:e})",
            to_dict(py, self.inner.params())?.repr()?,
            self.inner.singular_tol()
        ))
    }

    /// forward_kinematics(q) -> x; forward_kinematics(q, qd, qdd) -> (x, xd, xdd), in the
    /// working mode (det Jx > 0).
    #[pyo3(signature = (q, qd = None, qdd = None, *, errors = "raise", out = None))]
    fn forward_kinematics<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: Option<ArrayIn<'py>>,
        qdd: Option<ArrayIn<'py>>,
        errors: &str,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (m, errors) = (self.inner, parse_errors(errors)?);
        match (qd, qdd) {
            (None, None) => {
                let q = rows("q", &q)?;
                call(py, &[&q], [&[3]], errors, out.as_ref(), |[x], e| m.forward_kinematics_batch(&q.data, x, e))
            }
            (Some(qd), Some(qdd)) => {
                let [q, qd, qdd] = rows_alike([("q", &q), ("qd", &qd), ("qdd", &qdd)])?;
                call(py, &[&q, &qd, &qdd], [&[3]; 3], errors, out.as_ref(), |outs, e| {
                    m.forward_kinematics_motion_batch([&q.data, &qd.data, &qdd.data], outs, e)
                })
            }
            _ => Err(PyValueError::new_err("give both qd and qdd, or neither")),
        }
    }

    /// inverse_kinematics(x, *, branch="out", assembly="working") -> q, angles in (−π, π].
    ///
    /// branch is the elbow branch of the RSS limbs: "out" (as at the home pose: the elbow on
    /// the side of the line from base joint to platform joint away from the symmetry plane,
    /// J_q22 or J_q33 > 0), "in", a pair (left, right) of them, or numbers +1 (out) / −1
    /// (in) of shape (2,) or (N, 2), one pair per sample, such as `branches(q)[..., :2]`.
    /// assembly="working" refuses an x that these angles assemble only in the other mode
    /// (det Jx < 0: WorkspaceError); "any" returns the angles in either mode.
    #[pyo3(
        signature = (x, *, branch = None, assembly = "working", errors = "raise", out = None),
        text_signature = "($self, x, *, branch=\"out\", assembly=\"working\", errors=\"raise\", out=None)"
    )]
    fn inverse_kinematics<'py>(
        &self,
        py: Python<'py>,
        x: ArrayIn<'py>,
        branch: Option<Bound<'py, PyAny>>,
        assembly: &str,
        errors: &str,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (m, errors) = (self.inner, parse_errors(errors)?);
        let assembly = match assembly {
            "working" => Assembly::Working,
            "any" => Assembly::Any,
            _ => return Err(PyValueError::new_err(format!("assembly must be 'working' or 'any', got {assembly:?}"))),
        };
        let x = rows("x", &x)?;
        let branch = parse_branch(branch.as_ref(), x.batch)?;
        call(py, &[&x], [&[3]], errors, out.as_ref(), |[q], e| {
            m.inverse_kinematics_on_batch(&x.data, &branch, q, assembly, e)
        })
    }

    /// margins(q) -> (4,) or (N, 4): the normalized singularity margins det Jx/a2²
    /// (signed, > 0 in the working mode), J_q22/(a1 a2), J_q33/(a1 a2) (0 with an arm
    /// stretched or folded) and sin θ_H = √(a5² − x2²)/a5 (0 with the parallelogram flat or
    /// out of reach). Defined up to the singularities.
    ///
    /// margins(q, x) gives them at the assembly (q, x) instead of the working-mode x of q,
    /// in either mode (det Jx/a2² < 0 in the other one); (q, x) must satisfy eq. 1.
    #[pyo3(signature = (q, x = None, *, errors = "raise", out = None))]
    fn margins<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        x: Option<ArrayIn<'py>>,
        errors: &str,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let m = self.inner;
        at_q_or_assembly(
            py,
            &q,
            x.as_ref(),
            4,
            errors,
            out.as_ref(),
            |q, o, e| m.margins_batch(q, o, e),
            |a, o, e| m.margins_at_batch(a, o, e),
        )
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
        dt: Real,
        model: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let (m, model, dt) = (self.inner, parse_model(model.as_ref(), Model::Lumped)?, dt.0);
        check_dt(py, dt)?;
        let start = PlantState::new(&m, vec3("q0", &q0)?, vec3("qd0", &qd0)?).map_err(core_err(py))?;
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
}
