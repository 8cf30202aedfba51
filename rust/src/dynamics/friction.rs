//! Actuator friction (not in the paper, which names it as a refinement; zero by default):
//! τ_f = fv∘q̇ + fc∘sign(q̇) with sign(0) = 0, or fc∘tanh(q̇/v_eps) when v_eps > 0
//! [N, N·m, N·m]. Added to both models' τ, hence to the bias forces h, not to M.

use nalgebra::Vector3;

use super::{Sink, Sum};
use crate::lanes::Lane;
use crate::params::{pi, Params};

/// fv1..fv3.
pub(super) const FV: [Sum; 3] = [
    Sum { id: 11, terms: &[(pi::FV, 1.0)] },
    Sum { id: 12, terms: &[(pi::FV + 1, 1.0)] },
    Sum { id: 13, terms: &[(pi::FV + 2, 1.0)] },
];
/// fc1..fc3.
pub(super) const FC: [Sum; 3] = [
    Sum { id: 14, terms: &[(pi::FC, 1.0)] },
    Sum { id: 15, terms: &[(pi::FC + 1, 1.0)] },
    Sum { id: 16, terms: &[(pi::FC + 2, 1.0)] },
];

/// The friction law of one parameter set, generic over the lane type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Friction {
    /// viscous coefficients fv1..fv3 [N·s/m, N·m·s/rad, N·m·s/rad]
    fv: [f64; 3],
    /// Coulomb coefficients fc1..fc3 [N, N·m, N·m]
    fc: [f64; 3],
    /// velocity scale of the smooth law (0: the exact sign law)
    v_eps: f64,
    /// whether any coefficient is nonzero (τ_f ≡ 0 otherwise, and is skipped)
    pub(super) on: bool,
}

impl Friction {
    pub(crate) fn new(p: &Params) -> Self {
        let (fv, fc) = ([p.fv1(), p.fv2(), p.fv3()], [p.fc1(), p.fc2(), p.fc3()]);
        Friction { fv, fc, v_eps: p.v_eps(), on: fv.iter().chain(&fc).any(|&f| f != 0.0) }
    }

    /// τ_f per unit of fv1..fv3 and fc1..fc3 at rates q̇; it acts on q directly (a K_q term).
    #[inline(always)]
    pub(super) fn basis<S: Lane>(&self, qd: &Vector3<S>, sink: &mut impl Sink<S>) {
        let coulomb = |v: S| if self.v_eps > 0.0 { (v / S::splat(self.v_eps)).tanh() } else { v.sign() };
        for i in 0..3 {
            sink.kq(&FV[i], i, 1.0, qd[i]);
            sink.kq(&FC[i], i, 1.0, coulomb(qd[i]));
        }
    }

    /// ∂τ_f,i/∂q̇_i (τ_f,i depends on q̇_i only): fv + fc·(1 − tanh²(q̇/v_eps))/v_eps, or fv
    /// for the exact sign law, whose derivative is zero away from q̇_i = 0 and undefined at
    /// q̇_i = 0, where it is taken as zero.
    #[inline(always)]
    pub(crate) fn derivative<S: Lane>(&self, qd: &Vector3<S>) -> Vector3<S> {
        if !self.on {
            return Vector3::zeros();
        }
        Vector3::new(self.derivative_at(0, qd[0]), self.derivative_at(1, qd[1]), self.derivative_at(2, qd[2]))
    }

    /// ∂τ_f,i/∂q̇_i at q̇_i = `qd` (a function, not `from_fn`'s closure: a closure is not always
    /// inlined, and then not compiled for the batch's instruction set).
    #[inline(always)]
    fn derivative_at<S: Lane>(&self, i: usize, qd: S) -> S {
        let fv = S::splat(self.fv[i]);
        if self.v_eps > 0.0 {
            let t = (qd / S::splat(self.v_eps)).tanh();
            fv + S::splat(self.fc[i] / self.v_eps) * (S::splat(1.0) - t * t)
        } else {
            fv
        }
    }

    /// τ_f along a path q(s) run forwards (ṡ > 0, q̇ = q′ṡ): [fv∘q′, lo, hi], the viscous
    /// term's coefficient of ṡ and the bounds of the Coulomb term. The sign law gives exactly
    /// lo = hi = fc∘sign(q′); the smooth law fc∘tanh(q′ṡ/v_eps) lies between 0 and fc∘sign(q′).
    #[cfg(feature = "std")]
    #[inline(always)]
    pub(crate) fn along_path<S: Lane>(&self, qp: &Vector3<S>) -> [Vector3<S>; 3] {
        let viscous = Vector3::from_fn(|i, _| S::splat(self.fv[i]) * qp[i]);
        let coulomb = Vector3::from_fn(|i, _| S::splat(self.fc[i]) * qp[i].sign());
        if self.v_eps > 0.0 {
            let hi = coulomb.map(|e| e.max0());
            [viscous, coulomb - hi, hi]
        } else {
            [viscous, coulomb, coulomb]
        }
    }
}
