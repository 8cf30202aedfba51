//! `f64` as the lane type of one sample.

use num_traits::Float;

use super::{Lane, Lanes};

/// The sign of `v`, 0 for ±0.
#[inline(always)]
pub(super) fn sign0(v: f64) -> f64 {
    if v == 0.0 {
        0.0
    } else {
        v.signum()
    }
}

impl Lane for f64 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Float::sqrt(self)
    }
    #[inline(always)]
    fn max0(self) -> Self {
        self.max(0.0)
    }
    #[inline(always)]
    fn tanh(self) -> Self {
        Float::tanh(self)
    }
    #[inline(always)]
    fn sign(self) -> Self {
        sign0(self)
    }
    #[inline(always)]
    fn if_positive(self, a: Self, b: Self) -> Self {
        if self > 0.0 {
            a
        } else {
            b
        }
    }
    type Mask = bool;
    #[inline(always)]
    fn gt_mask(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn ge_mask(self, o: Self) -> bool {
        self >= o
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Float::abs(self)
    }
    #[inline(always)]
    fn any_lane(m: bool) -> bool {
        m
    }
}

impl Lanes<1> for f64 {
    #[inline(always)]
    fn load(a: &[f64], _stride: usize, offset: usize) -> Self {
        a[offset]
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 1] {
        [self]
    }
}
