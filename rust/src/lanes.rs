//! Scalar types the kinematics and dynamics are generic over: `f64` for one sample, and
//! [`F4`] and [`F8`], four or eight samples side by side, so that a batch computes several
//! independent samples per step with the very same code (the compiler vectorises their
//! lane-wise array operations for the instruction set the batch runs at, see
//! [`crate::simd`], and the independent chains of divisions and square roots overlap).
//! sin and cos are the polynomial of [`crate::trig`] on every lane type, one sample or
//! eight, so that all of them give the same bits.
//!
//! Every algorithm is written once over [`Lane`]; this module is the seam where wider SIMD
//! lanes plug in, and dual numbers ([`crate::dual::Dual`], generic over the lane) ride on
//! whatever lanes exist.

use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use nalgebra::{ClosedAddAssign, ClosedDivAssign, ClosedMulAssign, ClosedSubAssign, Scalar};
use num_traits::{Float, Zero};

use crate::trig;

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
    /// Whether every lane of every one of `values` is finite, tested at once: v·0 is ±0 for
    /// a finite v and NaN for ±∞ and NaN, so that their sum is zero only if all are finite.
    #[inline(always)]
    fn all_finite(values: impl IntoIterator<Item = Self>) -> bool {
        let mut probe = Self::zero();
        for v in values {
            probe += v * Self::zero();
        }
        let mut ok = true;
        for p in probe.to_array() {
            ok &= p == 0.0;
        }
        ok
    }
}

/// Whether every lane of a mask is set (every lane tested: no branch per lane).
#[inline(always)]
pub fn all<const L: usize>(mask: [bool; L]) -> bool {
    mask.into_iter().fold(true, |a, b| a & b)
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
        let ([s], [c]) = trig::sin_cos([self]);
        (s, c)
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

macro_rules! lane_type {
    ($(#[$doc:meta])* $name:ident, $l:literal, $align:literal) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        #[repr(C, align($align))]
        pub struct $name(pub [f64; $l]);

        impl $name {
            #[inline(always)]
            fn map(self, f: impl Fn(f64) -> f64) -> Self {
                $name(core::array::from_fn(|j| f(self.0[j])))
            }
            #[inline(always)]
            fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
                $name(core::array::from_fn(|j| f(self.0[j], o.0[j])))
            }
        }

        lanewise!($name: Add add AddAssign add_assign +, Sub sub SubAssign sub_assign -,
            Mul mul MulAssign mul_assign *, Div div DivAssign div_assign /);

        impl Neg for $name {
            type Output = $name;
            #[inline(always)]
            fn neg(self) -> $name {
                self.map(|a| -a)
            }
        }

        impl Zero for $name {
            fn zero() -> Self {
                $name([0.0; $l])
            }
            fn is_zero(&self) -> bool {
                self.0 == [0.0; $l]
            }
        }

        impl Lane for $name {
            #[inline(always)]
            fn splat(v: f64) -> Self {
                $name([v; $l])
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
                let (s, c) = trig::sin_cos(self.0);
                ($name(s), $name(c))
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
                let mut out = a.0;
                for (j, v) in out.iter_mut().enumerate() {
                    *v = self.0[j].if_positive(a.0[j], b.0[j]);
                }
                $name(out)
            }
        }

        impl Lanes<$l> for $name {
            #[inline(always)]
            fn load(a: &[f64], stride: usize, offset: usize) -> Self {
                let mut out = [0.0; $l];
                for (j, v) in out.iter_mut().enumerate() {
                    *v = a[j * stride + offset];
                }
                $name(out)
            }
            #[inline(always)]
            fn to_array(self) -> [f64; $l] {
                self.0
            }
        }
    };
}

macro_rules! lanewise {
    ($name:ident: $($tr:ident $f:ident $atr:ident $af:ident $op:tt),*) => {$(
        impl $tr for $name {
            type Output = $name;
            #[inline(always)]
            fn $f(self, o: $name) -> $name { self.zip(o, |a, b| a $op b) }
        }
        impl $atr for $name {
            #[inline(always)]
            fn $af(&mut self, o: $name) { *self = self.zip(o, |a, b| a $op b) }
        }
    )*};
}

lane_type!(
    /// Four f64 lanes: four samples computed together (two SSE2 registers, one AVX2 register).
    F4, 4, 32
);
lane_type!(
    /// Eight f64 lanes: eight samples computed together (one AVX-512 register).
    F8, 8, 64
);
