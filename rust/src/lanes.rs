//! Scalar types the kinematics and dynamics are generic over: `f64` for one sample, and
//! [`F4`], four samples side by side, so that a batch computes four independent samples per
//! step with the very same code (the compiler vectorises F4's lane-wise operations, and the
//! four independent chains of divisions and square roots overlap).
//!
//! Every algorithm is written once over [`Lane`]; this module is the seam where wider SIMD
//! lanes plug in, and dual numbers ([`crate::dual::Dual`], generic over the lane) ride on
//! whatever lanes exist.

use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use nalgebra::{ClosedAddAssign, ClosedDivAssign, ClosedMulAssign, ClosedSubAssign, Scalar};
use num_traits::{Float, Zero};

/// What the kinematics and dynamics need of their scalar type.
pub trait Lane:
    Scalar + Copy + Zero + ClosedAddAssign + ClosedSubAssign + ClosedMulAssign + ClosedDivAssign + Neg<Output = Self>
{
    /// Every lane set to `v`.
    fn splat(v: f64) -> Self;
    /// Square root, lane-wise.
    fn sqrt(self) -> Self;
    /// max(self, 0), lane-wise.
    fn max0(self) -> Self;
    /// (sin, cos), lane-wise.
    fn sin_cos(self) -> (Self, Self);
    /// Hyperbolic tangent, lane-wise.
    fn tanh(self) -> Self;
    /// The sign, lane-wise: −1, +1, and 0 for ±0 (the exact Coulomb law's sign(0) = 0).
    fn sign(self) -> Self;
    /// Lane-wise select: `a` in the lanes where self > 0, `b` elsewhere (NaN included); what
    /// the non-smooth operations of [`crate::dual::Dual`] need.
    fn if_positive(self, a: Self, b: Self) -> Self;
}

/// A [`Lane`] of `L` samples that the batched calls load from and store to row-major slices.
pub trait Lanes<const L: usize>: Lane {
    /// Lane j set to `a[j * stride + offset]`.
    fn load(a: &[f64], stride: usize, offset: usize) -> Self;
    /// The values of the lanes.
    fn to_array(self) -> [f64; L];
}

#[inline(always)]
fn sign0(v: f64) -> f64 {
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
    fn sin_cos(self) -> (Self, Self) {
        Float::sin_cos(self)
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

/// Four f64 lanes: four samples computed together.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct F4(pub [f64; 4]);

impl F4 {
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        F4([f(self.0[0]), f(self.0[1]), f(self.0[2]), f(self.0[3])])
    }
    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        F4([f(self.0[0], o.0[0]), f(self.0[1], o.0[1]), f(self.0[2], o.0[2]), f(self.0[3], o.0[3])])
    }
}

macro_rules! lanewise {
    ($($tr:ident $f:ident $atr:ident $af:ident $op:tt),*) => {$(
        impl $tr for F4 {
            type Output = F4;
            #[inline(always)]
            fn $f(self, o: F4) -> F4 { self.zip(o, |a, b| a $op b) }
        }
        impl $atr for F4 {
            #[inline(always)]
            fn $af(&mut self, o: F4) { *self = self.zip(o, |a, b| a $op b) }
        }
    )*};
}
lanewise!(Add add AddAssign add_assign +, Sub sub SubAssign sub_assign -, Mul mul MulAssign mul_assign *, Div div DivAssign div_assign /);

impl Neg for F4 {
    type Output = F4;
    #[inline(always)]
    fn neg(self) -> F4 {
        self.map(|a| -a)
    }
}

impl Zero for F4 {
    fn zero() -> Self {
        F4([0.0; 4])
    }
    fn is_zero(&self) -> bool {
        self.0 == [0.0; 4]
    }
}

impl Lane for F4 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        F4([v; 4])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(Float::sqrt)
    }
    #[inline(always)]
    fn max0(self) -> Self {
        self.map(|a| a.max(0.0))
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let t = self.0.map(Float::sin_cos);
        (F4(t.map(|v| v.0)), F4(t.map(|v| v.1)))
    }
    #[inline(always)]
    fn tanh(self) -> Self {
        self.map(Float::tanh)
    }
    #[inline(always)]
    fn sign(self) -> Self {
        self.map(sign0)
    }
    #[inline(always)]
    fn if_positive(self, a: Self, b: Self) -> Self {
        F4(core::array::from_fn(|j| self.0[j].if_positive(a.0[j], b.0[j])))
    }
}

impl Lanes<4> for F4 {
    #[inline(always)]
    fn load(a: &[f64], stride: usize, offset: usize) -> Self {
        F4([a[offset], a[stride + offset], a[2 * stride + offset], a[3 * stride + offset]])
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        self.0
    }
}
