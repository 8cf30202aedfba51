//! The regressor of identification on `asymbot_rs.Mechanism`: τ = Y(q, q̇, q̈)·π.

use pyo3::prelude::*;

use super::convert::{call, parse_errors, parse_model, rows_alike, ArrayIn};
use super::mechanism::PyMechanism;
use asymbot::params::P;
use asymbot::Model;

#[pymethods]
impl PyMechanism {
    /// regressor(q, qd, qdd, model="lumped") -> Y, (3, 16) or (N, 3, 16): tau = Y @ pi for
    /// this geometry, g and v_eps and any standard parameters pi (PI_NAMES order: m1..m6, M,
    /// I_AC, I_CE, I_par, fv1..fv3, fc1..fc3). The lumped model's inertia columns are zero.
    #[pyo3(signature = (q, qd, qdd, model = None, *, errors = "raise", out = None))]
    fn regressor<'py>(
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
        call(py, &[&q, &qd, &qdd], [&[3, P]], errors, out.as_ref(), |[y], e| {
            m.regressor_batch(model, [&q.data, &qd.data, &qdd.data], y, e)
        })
    }
}
