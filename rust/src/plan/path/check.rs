//! The check of a path against a mechanism: every point in the working mode (det Jx > 0,
//! docs/conventions.md) and within the singularity margins; the one home of the per-point
//! check, which the planner runs at its grid points too.

// every check is written so that NaN fails it: !(v > 0.0), not v <= 0.0
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use nalgebra::Vector3;

use super::numeric::linspace;
use super::Path;
use crate::error::{finite, Error, GridPoint, Place};
use crate::kinematics::{self, Assembly, Configuration};
use crate::mechanism::Mechanism;
use crate::plan::MarginLimits;

/// The spacing of s at which [`Path::check`] samples by default (m): 0.25 mm.
pub const CHECK_SPACING: f64 = 2.5e-4;

/// q at `x` (finite) and its configuration in the working mode, or the error: `x` outside the
/// workspace or reachable only in the other assembly mode, or a singular configuration (the
/// mechanism's threshold, below which the Jacobians are not solved).
pub(crate) fn working_point(mech: &Mechanism, x: &Vector3<f64>) -> Result<(Vector3<f64>, Configuration), Error> {
    let p = mech.params();
    // the angles of x, assembled at x itself: one forward kinematics fewer than
    // Mechanism::inverse_kinematics followed by a configuration at q
    let q = kinematics::inverse_kinematics(p, x, Assembly::Any)?;
    let c = Configuration::assemble(p, &q, x);
    if !(c.det_jx > 0.0) {
        let distance = (kinematics::forward_kinematics(p, &q)? - x).norm();
        return Err(Error::OtherAssemblyMode { distance });
    }
    kinematics::check_configuration(p, mech.singular_tol(), x[1], c.det_jx, c.s)?;
    Ok((q, c))
}

/// `Err(Singular)` where a margin of the configuration `c` of `mech` is below `margins`
/// (each raised to the mechanism's threshold).
pub(crate) fn within_margins(mech: &Mechanism, margins: &MarginLimits, c: &Configuration) -> Result<(), Error> {
    margins.at_least(mech.singular_tol()).check(&c.margins(mech.params()))
}

impl Path {
    /// Checks the path on an even grid of s, `spacing` apart (m, finite and > 0, e.g.
    /// [`CHECK_SPACING`]; the ends included): every sample in the working mode of `mech`
    /// and within `margins`. The error names the sample at fault (its index, s and x,
    /// [`Error::grid_point`]): the first one out of the working mode if any, else the first
    /// one too near a singularity (a path out of reach is moved, not given looser margins).
    pub fn check(&self, mech: &Mechanism, margins: &MarginLimits, spacing: f64) -> Result<(), Error> {
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(Error::InvalidParameter { name: "spacing", value: spacing, requirement: "finite and > 0" });
        }
        let n = ((self.length / spacing).ceil() as usize).saturating_add(1).max(2);
        let mut near = None;
        for (index, s) in linspace(0.0, self.length, n).enumerate() {
            let x = self.evaluate(s, self.stroke_at(s))?.x;
            let at = Place { point: Some(GridPoint { index, s, x: x.into() }), ..Place::default() };
            let (_, c) = finite("x", &x).and_then(|()| working_point(mech, &x)).map_err(|e| e.at(at))?;
            if near.is_none() {
                near = within_margins(mech, margins, &c).err().map(|e| e.at(at));
            }
        }
        near.map_or(Ok(()), Err)
    }
}
