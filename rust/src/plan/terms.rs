//! The actuator efforts along a geometric path q(s), in the form time-optimal path
//! parameterisation needs. With q̇ = q′ṡ and q̈ = q′s̈ + q″ṡ² (q′ = dq/ds, q″ = d²q/ds²), eq. 6
//! is linear in q̈ and quadratic in q̇, so that
//!
//! τ = a s̈ + b ṡ² + c + fv∘q′ ṡ + τ_c,
//!
//! a = M q′ = τ(q, 0, q′) without gravity, b = M q″ + (the velocity-product terms at q̇ = q′)
//! = τ(q, q′, q″) without gravity, c = τ(q, 0, 0) (gravity), all three without friction;
//! the viscous friction fv∘q′ ṡ and the Coulomb term τ_c (bounded by [`PathTerms::coulomb`])
//! are not of the a/b/c form and stay apart.

use nalgebra::Vector3;

use crate::dynamics::{without_friction, Coefficients, Model};
use crate::kinematics::Configuration;
use crate::lanes::Lane;

/// The coefficients of τ along a path at one configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PathTerms<S: Lane = f64> {
    /// a = M q′, the coefficient of s̈ [N, N·m, N·m per unit s̈]
    pub a: Vector3<S>,
    /// b = M q″ + velocity-product terms at q̇ = q′, the coefficient of ṡ²
    pub b: Vector3<S>,
    /// c = G(q), the gravity forces
    pub c: Vector3<S>,
    /// fv∘q′, the viscous friction's coefficient of ṡ
    pub viscous: Vector3<S>,
    /// [lo, hi]: bounds of the Coulomb friction for ṡ > 0 (lo = hi = fc∘sign(q′) for the sign law)
    pub coulomb: [Vector3<S>; 2],
}

/// [`PathTerms`] of model `model` at the checked configuration `c`, for q′ and q″: three
/// inverse-dynamics evaluations without friction (a, b without gravity, c with it) and the
/// friction law along the path.
#[inline(always)]
pub(crate) fn path_terms<S: Lane>(
    k: &Coefficients,
    model: Model,
    c: &Configuration<S>,
    qp: &Vector3<S>,
    qpp: &Vector3<S>,
) -> PathTerms<S> {
    let z = Vector3::zeros();
    let a = without_friction(k, model, c, &z, qp, 0.0);
    let b = without_friction(k, model, c, qp, qpp, 0.0);
    let g = without_friction(k, model, c, &z, &z, k.params().g());
    let [viscous, lo, hi] = k.friction.along_path(qp);
    PathTerms { a, b, c: g, viscous, coulomb: [lo, hi] }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{Params, RawParams};

    /// τ(q, q′ṡ, q′s̈ + q″ṡ²) = a s̈ + b ṡ² + c + fv∘q′ṡ + fc∘sign(q′) for any ṡ > 0 and s̈.
    #[test]
    fn the_terms_rebuild_the_inverse_dynamics() {
        let raw = RawParams { fv1: 3.0, fv2: 0.2, fv3: 0.1, fc1: 1.5, fc2: 0.3, fc3: 0.4, ..RawParams::default() };
        let k = Coefficients::new(Params::new(raw).unwrap());
        let q = Vector3::new(0.05, 0.9, 0.7);
        let (c, fk) = Configuration::compute(k.params(), &q);
        c.check(k.params(), &fk, crate::kinematics::Check::Full, 1e-6).unwrap();
        let (qp, qpp) = (Vector3::new(0.4, -1.3, 2.1), Vector3::new(-3.0, 5.0, 0.7));
        for model in Model::ALL {
            let t = path_terms(&k, model, &c, &qp, &qpp);
            assert_eq!(t.coulomb[0], t.coulomb[1]);
            for (sd, sdd) in [(0.3, 2.0), (1.7, -4.0), (2.5, 0.0)] {
                let tau = crate::dynamics::inverse_dynamics(&k, model, &c, &(qp * sd), &(qp * sdd + qpp * (sd * sd)));
                let rebuilt = t.a * sdd + t.b * (sd * sd) + t.c + t.viscous * sd + t.coulomb[1];
                assert!((tau - rebuilt).amax() < 1e-12 * (1.0 + tau.amax()), "{model}: {tau} vs {rebuilt}");
            }
        }
    }

    /// The smooth law's Coulomb term lies between 0 and fc∘sign(q′).
    #[test]
    fn the_smooth_law_is_bounded() {
        let raw = RawParams { fc1: 1.5, fc2: 0.3, fc3: 0.4, v_eps: 0.05, ..RawParams::default() };
        let k = Coefficients::new(Params::new(raw).unwrap());
        let q = Vector3::new(0.0, 0.8, 0.8);
        let (c, _) = Configuration::compute(k.params(), &q);
        let qp = Vector3::new(0.4, -1.3, 0.0);
        let t = path_terms(&k, Model::Lumped, &c, &qp, &Vector3::zeros());
        assert_eq!(t.coulomb[0], Vector3::new(0.0, -0.3, 0.0));
        assert_eq!(t.coulomb[1], Vector3::new(1.5, 0.0, 0.0));
    }
}
