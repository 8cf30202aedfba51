//! The parameters' precomputed sums: the value of every [`Sum`] of the models' bases for one
//! parameter set, and the basis contracted with them.

use super::distributed::{I_AC, I_CE, I_PAR};
use super::friction::{Friction, FC, FV};
use super::lumped::{ARMS, DISTAL, K1, K4, K5, K6};
use super::{Forces, Sink, Sum};
use crate::lanes::Lane;
use crate::params::Params;

/// Every sum the models' bases are written with, each at the place of its `id`.
const SUMS: [&Sum; 17] = [
    &K1, &ARMS, &DISTAL, &K4, &K5.0, &K5.1, &K6.0, &K6.1, &I_AC, &I_CE, &I_PAR, &FV[0], &FV[1], &FV[2], &FC[0], &FC[1],
    &FC[2],
];

const _: () = {
    let mut i = 0;
    while i < SUMS.len() {
        assert!(SUMS[i].id == i, "a sum's id is its place in SUMS");
        i += 1;
    }
};

/// The parameters with what the algorithms precompute from them once (the value of every
/// `Sum` for this π, and the friction law), built when a [`crate::Mechanism`] is made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    pub(super) params: Params,
    /// Σ c·π_j of each of [`SUMS`]
    pub(super) sums: [f64; SUMS.len()],
    /// the friction law (skipped when every coefficient is zero)
    pub(crate) friction: Friction,
}

impl Coefficients {
    /// Precomputes the coefficients of `params`.
    pub fn new(params: Params) -> Self {
        let pi = params.pi();
        let sums = SUMS.map(|s| s.terms.iter().map(|&(j, c)| c * pi[j]).sum());
        Coefficients { params, sums, friction: Friction::new(&params) }
    }

    /// The physical parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }
}

/// The basis contracted with the precomputed sums of one parameter set: its forces.
pub(super) struct Contract<'a, S: Lane> {
    pub sums: &'a [f64; SUMS.len()],
    pub f: Forces<S>,
}

impl<S: Lane> Sink<S> for Contract<'_, S> {
    #[inline(always)]
    fn kq(&mut self, sum: &Sum, i: usize, factor: f64, value: S) {
        self.f.kq[i] += S::splat(self.sums[sum.id] * factor) * value;
    }
    #[inline(always)]
    fn fx(&mut self, sum: &Sum, i: usize, factor: f64, value: S) {
        self.f.fx[i] += S::splat(self.sums[sum.id] * factor) * value;
    }
}
