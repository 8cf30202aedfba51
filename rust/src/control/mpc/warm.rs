//! The cold start of [`super::Mpc::solve`], and the warm start of [`super::Mpc::step`]: its
//! first iteration along the previous solution shifted by one step.

use nalgebra::Vector3;

use super::problem::Reference;
#[cfg(doc)]
use super::problem::Rollout;
use super::Mpc;
use crate::error::BatchError;

impl Mpc {
    /// The cold start: τ_ref clipped to the limits, or without a feed-forward the gravity
    /// forces at the reference, clipped.
    pub(super) fn start_cold(
        &mut self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        reference: &Reference<'_>,
    ) -> Result<(), BatchError> {
        let s = &self.settings;
        self.cur.predict(s, reference, q, qd, |k, _, _| match reference.tau {
            Some(_) => s.clip(&reference.tau(k)),
            // the reference is checked: its gravity forces exist
            None => s.clip(&s.mechanism.gravity_forces(s.model, &reference.q(k)).unwrap_or_default()),
        })
    }

    /// The first iteration of a warm [`Mpc::step`], a real-time iteration (Diehl, Bock &
    /// Schlöder 2005): the previous solution shifted by one step (the last control repeated,
    /// [`Rollout::shift`]) is the nominal sequence; the dynamics are linearised along it and
    /// the backward pass gives the steps and gains; then its replay from the new state through
    /// the gains, τ_k = clip(τ̄_{k+1} + K_k (x_k − x̄_{k+1})), and the line search's first
    /// trials are predicted side by side ([`Mpc::line_search`] with the replay). Whether a
    /// trial lowered the replay's J (`cur` is then that trial, else the replay), or `None`
    /// where the shifted sequence or its replay leaves the workspace (`cur` is then spoilt:
    /// the caller starts cold).
    pub(super) fn iterate_warm(
        &mut self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        reference: &Reference<'_>,
    ) -> Option<bool> {
        self.cur.shift(&self.settings).ok()?;
        self.lin.along(&self.settings, &self.cur).ok()?;
        let predicted = self.backward(reference);
        self.line_search(q, qd, reference, predicted, true, &mut 0)
    }
}
