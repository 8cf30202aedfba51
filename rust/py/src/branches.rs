//! `Mechanism.branches`: the elbow branch of each RSS limb and the assembly mode.

use pyo3::prelude::*;

use super::convert::{at_q_or_assembly, ArrayIn};
use super::mechanism::PyMechanism;

#[pymethods]
impl PyMechanism {
    /// branches(q) -> (3,) or (N, 3): the signs of J_q22 and J_q33, the elbow branch of each
    /// RSS limb (+1 out, as at the home pose; −1 in; the `branch=` of inverse_kinematics),
    /// and of det Jx, the assembly mode (+1 the working mode, which the forward kinematics of
    /// q always takes); 0 exactly at the singularity. Defined up to the singularities.
    ///
    /// branches(q, x) gives them at the assembly (q, x), in either mode (−1 in the other
    /// one); (q, x) must satisfy eq. 1.
    #[pyo3(signature = (q, x = None, *, errors = "raise", out = None))]
    fn branches<'py>(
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
            3,
            errors,
            out.as_ref(),
            |q, o, e| m.branches_batch(q, o, e),
            |a, o, e| m.branches_at_batch(a, o, e),
        )
    }
}
