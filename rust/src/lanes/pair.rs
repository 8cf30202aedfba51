//! [`Pair`]: two lane values side by side, what the `avx2` and `avx512` levels compute most
//! kernels on.

use core::ops::{Add, AddAssign, BitAnd, BitOr, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub, SubAssign};

use num_traits::Zero;

use super::Lane;

/// Two lane values computed side by side, `2L` samples a step: each operation is the same one
/// on both halves, issued back to back, so that the halves' independent chains of divisions
/// and square roots overlap in the core (one register type's latency-bound chain then hides
/// behind the other's, and one broadcast of a constant serves both). The `avx2` and `avx512`
/// levels compute most kernels on `Pair<F4Avx>` and `Pair<F8Avx512>` (see [`crate::simd`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair<T>(pub T, pub T);

impl<T: Copy> Pair<T> {
    #[inline(always)]
    fn map(self, f: impl Fn(T) -> T) -> Self {
        Pair(f(self.0), f(self.1))
    }
    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(T, T) -> T) -> Self {
        Pair(f(self.0, o.0), f(self.1, o.1))
    }
}

macro_rules! pairwise {
    ($($tr:ident $f:ident $atr:ident $af:ident),*) => {$(
        impl<T: Lane> $tr for Pair<T> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self { self.zip(o, T::$f) }
        }
        impl<T: Lane> $atr for Pair<T> {
            #[inline(always)]
            fn $af(&mut self, o: Self) { *self = self.zip(o, T::$f) }
        }
    )*};
}

pairwise!(Add add AddAssign add_assign, Sub sub SubAssign sub_assign, Mul mul MulAssign mul_assign,
    Div div DivAssign div_assign);

impl<T: Lane> Neg for Pair<T> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(T::neg)
    }
}

impl<T: Lane> Zero for Pair<T> {
    fn zero() -> Self {
        Pair(T::zero(), T::zero())
    }
    fn is_zero(&self) -> bool {
        self.0.is_zero() && self.1.is_zero()
    }
}

/// The masks of a [`Pair`]'s two halves.
#[derive(Clone, Copy, Debug)]
pub struct PairMask<M>(M, M);

impl<M: BitAnd<Output = M>> BitAnd for PairMask<M> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        PairMask(self.0 & o.0, self.1 & o.1)
    }
}

impl<M: BitOr<Output = M>> BitOr for PairMask<M> {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        PairMask(self.0 | o.0, self.1 | o.1)
    }
}

impl<M: Not<Output = M>> Not for PairMask<M> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        PairMask(!self.0, !self.1)
    }
}

impl<T: Lane> Lane for Pair<T> {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Pair(T::splat(v), T::splat(v))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(T::sqrt)
    }
    #[inline(always)]
    fn max0(self) -> Self {
        self.map(T::max0)
    }
    #[inline(always)]
    fn tanh(self) -> Self {
        self.map(T::tanh)
    }
    #[inline(always)]
    fn sign(self) -> Self {
        self.map(T::sign)
    }
    #[inline(always)]
    fn if_positive(self, a: Self, b: Self) -> Self {
        Pair(self.0.if_positive(a.0, b.0), self.1.if_positive(a.1, b.1))
    }
    type Mask = PairMask<T::Mask>;
    #[inline(always)]
    fn gt_mask(self, o: Self) -> Self::Mask {
        PairMask(self.0.gt_mask(o.0), self.1.gt_mask(o.1))
    }
    #[inline(always)]
    fn ge_mask(self, o: Self) -> Self::Mask {
        PairMask(self.0.ge_mask(o.0), self.1.ge_mask(o.1))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(T::abs)
    }
    #[inline(always)]
    fn any_lane(m: Self::Mask) -> bool {
        T::any_lane(m.0 | m.1)
    }
}

/// The widest row of values a kernel stores ([`Lanes::store`] of a [`Pair`] splits it).
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
pub(super) const MAX_STORE: usize = 48;

/// [`Lanes`] of a [`Pair`] of `T: Lanes<$half>`, `$l` = 2·`$half` lanes: the first half's
/// rows, then the second's.
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
macro_rules! pair_lanes {
    ($t:ty, $half:literal, $l:literal) => {
        impl Lanes<$l> for Pair<$t> {
            #[inline(always)]
            fn load(a: &[f64], stride: usize, offset: usize) -> Self {
                Pair(<$t>::load(a, stride, offset), <$t>::load(&a[$half * stride..], stride, offset))
            }
            #[inline(always)]
            fn to_array(self) -> [f64; $l] {
                let (a, b) = (self.0.to_array(), self.1.to_array());
                core::array::from_fn(|j| if j < $half { a[j] } else { b[j - $half] })
            }
            #[inline(always)]
            fn load3(a: &[f64]) -> [Self; 3] {
                let ([x0, y0, z0], [x1, y1, z1]) = (<$t>::load3(a), <$t>::load3(&a[3 * $half..]));
                [Pair(x0, x1), Pair(y0, y1), Pair(z0, z1)]
            }
            #[inline(always)]
            fn store(values: &[Self], rows: &mut [f64]) {
                let w = values.len();
                let (mut first, mut second) = ([<$t>::zero(); MAX_STORE], [<$t>::zero(); MAX_STORE]);
                for (k, v) in values.iter().enumerate() {
                    (first[k], second[k]) = (v.0, v.1);
                }
                let (low, high) = rows[..$l * w].split_at_mut($half * w);
                <$t>::store(&first[..w], low);
                <$t>::store(&second[..w], high);
            }
            // the probe of the default on both halves, then the half type's own test (a
            // flat_map of the halves into `<$t>::all_finite` cost 28 instructions a sample more)
            #[inline(always)]
            fn all_finite(values: impl IntoIterator<Item = Self>) -> bool {
                let mut probe = Self::zero();
                for v in values {
                    probe += v * Self::zero();
                }
                <$t>::all_finite([probe.0, probe.1])
            }
        }
    };
}

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
pub(super) use pair_lanes;
