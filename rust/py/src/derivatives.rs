//! Exact derivatives of `asymbot_rs.Mechanism`: of the inverse and forward dynamics, and of
//! the end effector's motion (for task-space costs).

use pyo3::prelude::*;

use super::convert::{call, parse_errors, parse_model, rows_alike, ArrayIn};
use super::mechanism::PyMechanism;
use asymbot::Model;

#[pymethods]
impl PyMechanism {
    /// inverse_dynamics_derivatives(q, qd, qdd, model="lumped") -> (dtau_dq, dtau_dqd,
    /// dtau_dqdd), each (3, 3) or (N, 3, 3) with entry [i, j] = ∂tau_i/∂(q, qd, qdd)_j, exact
    /// to round-off; dtau_dqdd is M(q). With friction: at v_eps = 0 (the sign law) the
    /// Coulomb term's derivative is zero (undefined at qd_i = 0, where zero is returned).
    #[pyo3(signature = (q, qd, qdd, model = None, *, errors = "raise", out = None))]
    fn inverse_dynamics_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
        qdd: ArrayIn<'py>,
        model: Option<Bound<'py, PyAny>>,
        errors: &str,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (m, model, errors) = (self.inner, parse_model(model.as_ref(), Model::Lumped)?, parse_errors(errors)?);
        let [q, qd, qdd] = rows_alike([("q", &q), ("qd", &qd), ("qdd", &qdd)])?;
        call(py, &[&q, &qd, &qdd], [&[3, 3]; 3], errors, out.as_ref(), |outs, e| {
            m.inverse_dynamics_derivatives_batch(model, [&q.data, &qd.data, &qdd.data], outs, e)
        })
    }

    /// forward_dynamics_derivatives(q, qd, tau, model="lumped") -> (dqdd_dq, dqdd_dqd,
    /// dqdd_dtau), each (3, 3) or (N, 3, 3), at qdd = forward_dynamics(q, qd, tau):
    /// dqdd_dq = −M⁻¹ dtau_dq, dqdd_dqd = −M⁻¹ dtau_dqd, dqdd_dtau = M⁻¹.
    #[pyo3(signature = (q, qd, tau, model = None, *, errors = "raise", out = None))]
    fn forward_dynamics_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
        tau: ArrayIn<'py>,
        model: Option<Bound<'py, PyAny>>,
        errors: &str,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (m, model, errors) = (self.inner, parse_model(model.as_ref(), Model::Lumped)?, parse_errors(errors)?);
        let [q, qd, tau] = rows_alike([("q", &q), ("qd", &qd), ("tau", &tau)])?;
        call(py, &[&q, &qd, &tau], [&[3, 3]; 3], errors, out.as_ref(), |outs, e| {
            m.forward_dynamics_derivatives_batch(model, [&q.data, &qd.data, &tau.data], outs, e)
        })
    }

    /// kinematics_derivatives(q, qd, qdd) -> (dx_dq, dxd_dq, dxd_dqd, dxdd_dq, dxdd_dqd,
    /// dxdd_dqdd), each (3, 3) or (N, 3, 3): the derivatives of the end effector's (x, xd,
    /// xdd) with respect to (q, qd, qdd). dx_dq = dxd_dqd = dxdd_dqdd is the task Jacobian J,
    /// dxd_dq = J̇ and dxdd_dqd = 2 J̇.
    #[pyo3(signature = (q, qd, qdd, *, errors = "raise", out = None))]
    fn kinematics_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: ArrayIn<'py>,
        qd: ArrayIn<'py>,
        qdd: ArrayIn<'py>,
        errors: &str,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (m, errors) = (self.inner, parse_errors(errors)?);
        let [q, qd, qdd] = rows_alike([("q", &q), ("qd", &qd), ("qdd", &qdd)])?;
        call(py, &[&q, &qd, &qdd], [&[3, 3]; 6], errors, out.as_ref(), |outs, e| {
            m.kinematics_derivatives_batch([&q.data, &qd.data, &qdd.data], outs, e)
        })
    }
}
