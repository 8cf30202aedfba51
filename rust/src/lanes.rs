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
//! whatever lanes exist. On x86 the `avx2` level's lanes are a crate-private four-lane type
//! held in one AVX register and computed with AVX intrinsics (`F4Avx`), the same bits as
//! [`F4`].

use core::ops::{Add, AddAssign, BitAnd, BitOr, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub, SubAssign};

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
    /// A truth value per lane, what the lane-wise compares give (`bool` for `f64`): the
    /// checks of a group test all its lanes at once.
    type Mask: Copy + BitAnd<Output = Self::Mask> + BitOr<Output = Self::Mask> + Not<Output = Self::Mask>;
    /// self > o, lane-wise (false where either is NaN).
    fn gt_mask(self, o: Self) -> Self::Mask;
    /// self ≥ o, lane-wise (false where either is NaN).
    fn ge_mask(self, o: Self) -> Self::Mask;
    /// |self|, lane-wise.
    fn abs(self) -> Self;
    /// Whether any lane of `m` is set.
    fn any_lane(m: Self::Mask) -> bool;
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

/// The flags (`bool`s, or a lane type's [`Lane::Mask`]s) or-ed together: set where any is
/// (every flag evaluated, no branch per flag).
#[inline(always)]
pub fn any<M: BitOr<Output = M>, const N: usize>(flags: [M; N]) -> M {
    let mut flags = flags.into_iter();
    let first = flags.next().expect("at least one flag");
    flags.fold(first, |a, b| a | b)
}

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

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
pub(crate) use avx::{F4Avx, F8Avx512};

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
mod avx {
    #[cfg(target_arch = "x86")]
    use core::arch::x86::*;
    #[cfg(target_arch = "x86_64")]
    use core::arch::x86_64::*;
    use core::ops::{Add, AddAssign, BitAnd, BitOr, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub, SubAssign};

    use num_traits::Zero;

    use super::{Lane, Lanes, F4, F8};

    /// A lane type of `$l` f64 in one register of type `$v`, the same values and bits as the
    /// portable `$portable`, its arithmetic the intrinsics `$add` … `$xor`.
    macro_rules! register_lanes {
        ($(#[$doc:meta])* $name:ident, $portable:ident, $l:literal, $v:ty,
            $add:ident, $sub:ident, $mul:ident, $div:ident, $sqrt:ident, $xor:ident, $mask:ident, $cmp:ident) => {
            $(#[$doc])*
            #[derive(Clone, Copy, Debug)]
            pub struct $name($v);

            impl $name {
                #[inline(always)]
                fn from_array(a: [f64; $l]) -> Self {
                    // SAFETY: the register type is $l f64 side by side, like [f64; $l]
                    $name(unsafe { core::mem::transmute::<[f64; $l], $v>(a) })
                }
                /// `f` of the lanes as the portable type: the operations other than the
                /// arithmetic, with its very code.
                #[inline(always)]
                fn via(self, f: impl Fn($portable) -> $portable) -> Self {
                    Self::from_array(f($portable(self.to_array())).0)
                }
            }

            impl PartialEq for $name {
                fn eq(&self, o: &Self) -> bool {
                    self.to_array() == o.to_array()
                }
            }

            register_lanes!(@op $name: Add add AddAssign add_assign $add, Sub sub SubAssign sub_assign $sub,
                Mul mul MulAssign mul_assign $mul, Div div DivAssign div_assign $div);

            impl Neg for $name {
                type Output = $name;
                #[inline(always)]
                fn neg(self) -> $name {
                    // SAFETY: as for the arithmetic (register_lanes!)
                    $name(unsafe { $xor(self.0, Self::splat(-0.0).0) })
                }
            }

            impl Zero for $name {
                fn zero() -> Self {
                    Self::splat(0.0)
                }
                fn is_zero(&self) -> bool {
                    self.to_array() == [0.0; $l]
                }
            }

            impl Lane for $name {
                #[inline(always)]
                fn splat(v: f64) -> Self {
                    Self::from_array([v; $l])
                }
                #[inline(always)]
                fn sqrt(self) -> Self {
                    // SAFETY: as for the arithmetic (register_lanes!)
                    $name(unsafe { $sqrt(self.0) })
                }
                #[inline(always)]
                fn max0(self) -> Self {
                    self.via($portable::max0)
                }
                #[inline(always)]
                fn sin_cos(self) -> (Self, Self) {
                    let (s, c) = $portable(self.to_array()).sin_cos();
                    (Self::from_array(s.0), Self::from_array(c.0))
                }
                #[inline(always)]
                fn tanh(self) -> Self {
                    self.via($portable::tanh)
                }
                #[inline(always)]
                fn sign(self) -> Self {
                    self.via($portable::sign)
                }
                #[inline(always)]
                fn if_positive(self, a: Self, b: Self) -> Self {
                    self.via(|s| s.if_positive($portable(a.to_array()), $portable(b.to_array())))
                }
                type Mask = $mask;
                #[inline(always)]
                fn gt_mask(self, o: Self) -> $mask {
                    // SAFETY: as for the arithmetic (register_lanes!)
                    $mask(unsafe { $cmp::<_CMP_GT_OQ>(self.0, o.0) })
                }
                #[inline(always)]
                fn ge_mask(self, o: Self) -> $mask {
                    // SAFETY: as for the arithmetic (register_lanes!)
                    $mask(unsafe { $cmp::<_CMP_GE_OQ>(self.0, o.0) })
                }
                #[inline(always)]
                fn abs(self) -> Self {
                    self.via($portable::abs)
                }
                #[inline(always)]
                fn any_lane(m: $mask) -> bool {
                    m.any()
                }
            }

            impl Lanes<$l> for $name {
                #[inline(always)]
                fn load(a: &[f64], stride: usize, offset: usize) -> Self {
                    Self::from_array($portable::load(a, stride, offset).0)
                }
                #[inline(always)]
                fn to_array(self) -> [f64; $l] {
                    // SAFETY: as in from_array
                    unsafe { core::mem::transmute::<$v, [f64; $l]>(self.0) }
                }
            }
        };
        (@op $name:ident: $($tr:ident $f:ident $atr:ident $af:ident $intr:ident),*) => {$(
            impl $tr for $name {
                type Output = $name;
                #[inline(always)]
                fn $f(self, o: $name) -> $name {
                    // SAFETY: a value of this type exists only where the CPU has the
                    // intrinsic's instruction set (see the type's documentation)
                    $name(unsafe { $intr(self.0, o.0) })
                }
            }
            impl $atr for $name {
                #[inline(always)]
                fn $af(&mut self, o: $name) {
                    *self = self.$f(o)
                }
            }
        )*};
    }

    register_lanes!(
        /// Four f64 lanes in one AVX register, the lanes of the `avx2` level: the same values
        /// and bits as [`F4`], but its arithmetic is AVX intrinsics on one `__m256d`, so that
        /// the compiler keeps each value in a register instead of re-vectorising four scalar
        /// lanes (which it did with shuffles, spills and some lanes left scalar: 376
        /// instructions a sample for batched lumped inverse dynamics against 214 with this
        /// type).
        ///
        /// A value of it must exist only in code that runs on a CPU with AVX and is compiled
        /// for it: the batch driver's `avx2` chunk loop ([`crate::simd`]), behind run-time
        /// detection (in code compiled without AVX its operations are calls: nothing on a
        /// kernel's path may stay out of line, see `Kernel::eval`). Hence crate-private.
        F4Avx, F4, 4, __m256d, _mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd, _mm256_div_pd, _mm256_sqrt_pd,
        _mm256_xor_pd, MaskAvx, _mm256_cmp_pd
    );

    register_lanes!(
        /// Eight f64 lanes in one AVX-512 register, the lanes of the `avx512` level: [`F8`]'s
        /// values and bits with AVX-512F/DQ intrinsics on one `__m512d`, under the same rule
        /// as [`F4Avx`] (a value only in the `avx512` chunk loop, behind run-time detection).
        F8Avx512, F8, 8, __m512d, _mm512_add_pd, _mm512_sub_pd, _mm512_mul_pd, _mm512_div_pd, _mm512_sqrt_pd,
        _mm512_xor_pd, MaskAvx512, _mm512_cmp_pd_mask
    );

    /// A truth value per lane of [`F4Avx`]: each lane all ones or all zeros, as `_mm256_cmp_pd`
    /// gives (a value only where [`F4Avx`] may exist).
    #[derive(Clone, Copy, Debug)]
    pub struct MaskAvx(__m256d);

    impl MaskAvx {
        #[inline(always)]
        fn any(self) -> bool {
            // SAFETY: as for F4Avx's arithmetic
            unsafe { _mm256_movemask_pd(self.0) != 0 }
        }
    }

    impl BitAnd for MaskAvx {
        type Output = Self;
        #[inline(always)]
        fn bitand(self, o: Self) -> Self {
            // SAFETY: as for F4Avx's arithmetic
            MaskAvx(unsafe { _mm256_and_pd(self.0, o.0) })
        }
    }

    impl BitOr for MaskAvx {
        type Output = Self;
        #[inline(always)]
        fn bitor(self, o: Self) -> Self {
            // SAFETY: as for F4Avx's arithmetic
            MaskAvx(unsafe { _mm256_or_pd(self.0, o.0) })
        }
    }

    impl Not for MaskAvx {
        type Output = Self;
        #[inline(always)]
        fn not(self) -> Self {
            // SAFETY: as for F4Avx's arithmetic
            MaskAvx(unsafe { _mm256_xor_pd(self.0, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))) })
        }
    }

    /// A truth value per lane of [`F8Avx512`]: one bit a lane, as `_mm512_cmp_pd_mask` gives.
    #[derive(Clone, Copy, Debug)]
    pub struct MaskAvx512(__mmask8);

    impl MaskAvx512 {
        #[inline(always)]
        fn any(self) -> bool {
            self.0 != 0
        }
    }

    impl BitAnd for MaskAvx512 {
        type Output = Self;
        #[inline(always)]
        fn bitand(self, o: Self) -> Self {
            MaskAvx512(self.0 & o.0)
        }
    }

    impl BitOr for MaskAvx512 {
        type Output = Self;
        #[inline(always)]
        fn bitor(self, o: Self) -> Self {
            MaskAvx512(self.0 | o.0)
        }
    }

    impl Not for MaskAvx512 {
        type Output = Self;
        #[inline(always)]
        fn not(self) -> Self {
            MaskAvx512(!self.0)
        }
    }
}
