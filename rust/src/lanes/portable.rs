//! The portable lanes [`F4`] and [`F8`]: arrays of f64 whose lane-wise operations the
//! compiler vectorises for the instruction set it compiles for.

use core::ops::{Add, AddAssign, BitAnd, BitOr, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub, SubAssign};

use num_traits::{Float, Zero};

use super::scalar::sign0;
use super::{Lane, Lanes};

/// A truth value per lane of the portable lanes ([`F4`], [`F8`]): all ones or all zeros a
/// lane, as SIMD compares give (with `bool` lanes the compiler packed and unpacked them).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mask<const L: usize>(pub [u64; L]);

impl<const L: usize> Mask<L> {
    /// The mask of `f` of each lane.
    #[inline(always)]
    fn from_fn(f: impl Fn(usize) -> bool) -> Self {
        Mask(core::array::from_fn(|j| 0u64.wrapping_sub(u64::from(f(j)))))
    }
    /// Whether any lane is set.
    #[inline(always)]
    fn any(self) -> bool {
        self.0.into_iter().fold(0, |a, b| a | b) != 0
    }
}

impl<const L: usize> BitAnd for Mask<L> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        Mask(core::array::from_fn(|j| self.0[j] & o.0[j]))
    }
}

impl<const L: usize> BitOr for Mask<L> {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        Mask(core::array::from_fn(|j| self.0[j] | o.0[j]))
    }
}

impl<const L: usize> Not for Mask<L> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        Mask(self.0.map(|a| !a))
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
            type Mask = Mask<$l>;
            #[inline(always)]
            fn gt_mask(self, o: Self) -> Mask<$l> {
                Mask::from_fn(|j| self.0[j] > o.0[j])
            }
            #[inline(always)]
            fn ge_mask(self, o: Self) -> Mask<$l> {
                Mask::from_fn(|j| self.0[j] >= o.0[j])
            }
            #[inline(always)]
            fn abs(self) -> Self {
                self.map(Float::abs)
            }
            #[inline(always)]
            fn any_lane(m: Mask<$l>) -> bool {
                m.any()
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
