//! Task-space helpers of `asymbot_rs.Mechanism`: the task Jacobian, joint rates and
//! accelerations from end-effector ones, and (M, h) from one kinematics evaluation.

use pyo3::prelude::*;

use super::convert::{call, parse_errors, parse_model, rows, rows_alike, ArrayIn};
use super::mechanism::PyMechanism;
use asymbot::Model;

#[pymethods]
impl PyMechanism {
    /// task_jacobian(q) -> J = Jx⁻¹·Jq = ∂x/∂q, (3, 3) or (N, 3, 3): ẋ = J q̇.
    #[pyo3(signature = (q, *, errors = "raise", out = None))]
    fn task_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        errors: &str,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (m, errors) = (self.inner, parse_errors(errors)?);
        let q = rows("q", &q)?;
        call(py, &[&q], [&[3, 3]], errors, out.as_ref(), |[j], e| m.task_jacobian_batch(&q.data, j, e))
    }

    /// joint_rates(q, xd) -> qd = Jq⁻¹·Jx·xd for the end-effector velocity xd (m/s).
    /// Refuses an arm stretched or folded (SingularityError).
    #[pyo3(signature = (q, xd, *, errors = "raise", out = None))]
    fn joint_rates<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        xd: ArrayIn<'py>,
        errors: &str,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (m, errors) = (self.inner, parse_errors(errors)?);
        let [q, xd] = rows_alike([("q", &q), ("xd", &xd)])?;
        call(py, &[&q, &xd], [&[3]], errors, out.as_ref(), |[qd], e| m.joint_rates_batch([&q.data, &xd.data], qd, e))
    }

    /// joint_accelerations(q, qd, xdd) -> qdd for the end-effector acceleration xdd (m/s²)
    /// at (q, qd) (eq. 1 differentiated twice).
    #[pyo3(signature = (q, qd, xdd, *, errors = "raise", out = None))]
    fn joint_accelerations<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
        xdd: ArrayIn<'py>,
        errors: &str,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (m, errors) = (self.inner, parse_errors(errors)?);
        let [q, qd, xdd] = rows_alike([("q", &q), ("qd", &qd), ("xdd", &xdd)])?;
        call(py, &[&q, &qd, &xdd], [&[3]], errors, out.as_ref(), |[qdd], e| {
            m.joint_accelerations_batch([&q.data, &qd.data, &xdd.data], qdd, e)
        })
    }

    /// dynamics_terms(q, qd, model="lumped") -> (M, h), tau = M qdd + h, from one kinematics
    /// evaluation.
    #[pyo3(signature = (q, qd, model = None, *, errors = "raise", out = None))]
    fn dynamics_terms<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
        model: Option<Bound<'py, PyAny>>,
        errors: &str,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (m, model, errors) = (self.inner, parse_model(model.as_ref(), Model::Lumped)?, parse_errors(errors)?);
        let [q, qd] = rows_alike([("q", &q), ("qd", &qd)])?;
        call(py, &[&q, &qd], [&[3, 3], &[3]], errors, out.as_ref(), |outs, e| {
            m.dynamics_terms_batch(model, [&q.data, &qd.data], outs, e)
        })
    }
}
