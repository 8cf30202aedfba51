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
//! [`F4`]; the `avx512` level's are eight lanes in one AVX-512 register (`F8Avx512`); both
//! levels compute most kernels on two registers side by side ([`Pair`]).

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
    /// The `L` rows of 3 of `a` (its first 3L values) as three lanes: lane j of value k is
    /// `a[3 * j + k]`.
    #[inline(always)]
    fn load3(a: &[f64]) -> [Self; 3] {
        [Self::load(a, 3, 0), Self::load(a, 3, 1), Self::load(a, 3, 2)]
    }
    /// `values` (w of them) into the `L` rows of w of `rows` (w·L values): `rows[w * j + k]` is
    /// lane j of value k.
    #[inline(always)]
    fn store(values: &[Self], rows: &mut [f64]) {
        columns(values, rows, values.len());
    }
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

/// `values` as consecutive columns of rows of width `w`, lane by lane: `rows[w * j + k]` is lane
/// j of value k (the rows of [`Lanes::store`] from a column on).
#[inline(always)]
fn columns<S: Lanes<L>, const L: usize>(values: &[S], rows: &mut [f64], w: usize) {
    for (k, v) in values.iter().enumerate() {
        for (j, x) in v.to_array().into_iter().enumerate() {
            rows[w * j + k] = x;
        }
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
    fn sin_cos(self) -> (Self, Self) {
        let ((s0, c0), (s1, c1)) = (self.0.sin_cos(), self.1.sin_cos());
        (Pair(s0, s1), Pair(c0, c1))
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
const MAX_STORE: usize = 48;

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
pub(crate) use avx::{F4Avx, F8Avx512};

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
mod avx {
    #[cfg(target_arch = "x86")]
    use core::arch::x86::*;
    #[cfg(target_arch = "x86_64")]
    use core::arch::x86_64::*;
    use core::ops::{Add, AddAssign, BitAnd, BitOr, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub, SubAssign};

    use num_traits::Zero;

    use super::{columns, Lane, Lanes, Pair, F4, F8, MAX_STORE};
    use crate::trig::{self, Quadrant};

    /// A lane type of `$l` f64 in one register of type `$v`, the same values and bits as the
    /// portable `$portable`, its arithmetic the intrinsics `$add` … `$xor`, its transposing
    /// load and store `$load3` and `$store`.
    macro_rules! register_lanes {
        ($(#[$doc:meta])* $name:ident, $portable:ident, $l:literal, $v:ty,
            $add:ident, $sub:ident, $mul:ident, $div:ident, $sqrt:ident, $xor:ident, $load3:ident, $store:ident,
            $mask:ident, $cmp:ident) => {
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
                /// [`trig::reduced`] on the register, or the portable lanes' sin_cos (the same
                /// bits, libm's in the lanes that need them) when some lane is beyond
                /// [`trig::REDUCTION_LIMIT`] or not finite.
                #[inline(always)]
                fn sin_cos(self) -> (Self, Self) {
                    if self.beyond_reduction() {
                        let (s, c) = $portable(self.to_array()).sin_cos();
                        (Self::from_array(s.0), Self::from_array(c.0))
                    } else {
                        trig::reduced(self)
                    }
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
                #[inline(always)]
                fn load3(a: &[f64]) -> [Self; 3] {
                    $load3(a)
                }
                #[inline(always)]
                fn store(values: &[Self], rows: &mut [f64]) {
                    $store(values, rows)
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
        _mm256_xor_pd, load3_avx, store_avx, MaskAvx, _mm256_cmp_pd
    );

    register_lanes!(
        /// Eight f64 lanes in one AVX-512 register, the lanes of the `avx512` level: [`F8`]'s
        /// values and bits with AVX-512F/DQ intrinsics on one `__m512d`, under the same rule
        /// as [`F4Avx`] (a value only in the `avx512` chunk loop, behind run-time detection).
        F8Avx512, F8, 8, __m512d, _mm512_add_pd, _mm512_sub_pd, _mm512_mul_pd, _mm512_div_pd, _mm512_sqrt_pd,
        _mm512_xor_pd, load3_avx512, store_avx512, MaskAvx512, _mm512_cmp_pd_mask
    );

    pair_lanes!(F8Avx512, 8, 16);
    pair_lanes!(F4Avx, 4, 8);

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

    impl F4Avx {
        /// Whether some lane is NaN, ±∞ or beyond [`trig::REDUCTION_LIMIT`] in magnitude: one
        /// compare (not ≤, so NaN too) and its sign bits.
        #[inline(always)]
        fn beyond_reduction(self) -> bool {
            // SAFETY: as for the arithmetic (register_lanes!)
            unsafe {
                let abs = _mm256_andnot_pd(Self::splat(-0.0).0, self.0);
                _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_NLE_UQ>(abs, Self::splat(trig::REDUCTION_LIMIT).0)) != 0
            }
        }
    }

    impl Quadrant for F4Avx {
        /// Bit 0 shifted to the sign bit selects the swap (blendv reads the sign bit) and
        /// flips the cosine's sign; bit 1 shifted there flips both signs.
        #[inline(always)]
        fn quadrant(shifted: Self, sin: Self, cos: Self) -> (Self, Self) {
            // SAFETY: as for the arithmetic (register_lanes!); the casts only retype the bits
            unsafe {
                let n = _mm256_castpd_si256(shifted.0);
                let swap = _mm256_castsi256_pd(_mm256_slli_epi64::<63>(n));
                let sign_s = _mm256_and_pd(_mm256_castsi256_pd(_mm256_slli_epi64::<62>(n)), Self::splat(-0.0).0);
                let sign_c = _mm256_xor_pd(sign_s, swap);
                let s = _mm256_blendv_pd(sin.0, cos.0, swap);
                let c = _mm256_blendv_pd(cos.0, sin.0, swap);
                (F4Avx(_mm256_xor_pd(s, sign_s)), F4Avx(_mm256_xor_pd(c, sign_c)))
            }
        }
    }

    impl F8Avx512 {
        /// [`F4Avx::beyond_reduction`] with a compare into a mask register.
        #[inline(always)]
        fn beyond_reduction(self) -> bool {
            // SAFETY: as for the arithmetic (register_lanes!)
            unsafe {
                _mm512_cmp_pd_mask::<_CMP_NLE_UQ>(_mm512_abs_pd(self.0), Self::splat(trig::REDUCTION_LIMIT).0) != 0
            }
        }
    }

    /// [`Lanes::load3`] of [`F4Avx`]: three loads of two rows' halves, [x0 y0 x2 y2],
    /// [z0 x1 z2 x3], [y1 z1 y3 z3], then a blend or shuffle per value.
    #[inline(always)]
    fn load3_avx(a: &[f64]) -> [F4Avx; 3] {
        let a = a.first_chunk::<12>().expect("4 rows of 3");
        let p = a.as_ptr();
        // SAFETY: the pointers are within `a`'s 12 values; the intrinsics are AVX, and this
        // returns values of F4Avx, which exist only where the CPU has AVX (see the type)
        unsafe {
            let xy = _mm256_loadu2_m128d(p.add(6), p);
            let zx = _mm256_loadu2_m128d(p.add(8), p.add(2));
            let yz = _mm256_loadu2_m128d(p.add(10), p.add(4));
            [
                F4Avx(_mm256_blend_pd::<0b1010>(xy, zx)),
                F4Avx(_mm256_shuffle_pd::<0b0101>(xy, yz)),
                F4Avx(_mm256_blend_pd::<0b1010>(zx, yz)),
            ]
        }
    }

    /// [`Lanes::store`] of [`F4Avx`]: three values (rows of 3) by the inverse of
    /// [`load3_avx`]'s shuffles and three stores; wider rows by 4×4 transposes of four values at
    /// a time, the columns left over lane by lane.
    #[inline(always)]
    fn store_avx(values: &[F4Avx], rows: &mut [f64]) {
        let w = values.len();
        let rows = &mut rows[..4 * w];
        if let [x, y, z] = values {
            let out = rows.first_chunk_mut::<12>().expect("4 rows of 3");
            let p = out.as_mut_ptr();
            // SAFETY: the pointers are within `out`'s 12 values; a value of F4Avx exists
            // only where the CPU has AVX (see the type)
            unsafe {
                let xy = _mm256_shuffle_pd::<0b0000>(x.0, y.0); // [x0 y0 x2 y2]
                let zx = _mm256_blend_pd::<0b1010>(z.0, x.0); // [z0 x1 z2 x3]
                let yz = _mm256_shuffle_pd::<0b1111>(y.0, z.0); // [y1 z1 y3 z3]
                _mm256_storeu_pd(p, _mm256_permute2f128_pd::<0x20>(xy, zx));
                _mm256_storeu_pd(p.add(4), _mm256_permute2f128_pd::<0x30>(yz, xy));
                _mm256_storeu_pd(p.add(8), _mm256_permute2f128_pd::<0x31>(zx, yz));
            }
            return;
        }
        let blocks = w / 4;
        for b in 0..blocks {
            let v = &values[4 * b..4 * b + 4];
            transpose4(w, 4 * b, [v[0].0, v[1].0, v[2].0, v[3].0], rows);
        }
        columns(&values[4 * blocks..], &mut rows[4 * blocks..], w);
    }

    /// Four values of four lanes (`v`) as columns k..k + 4 of the 4 rows of width `w` of
    /// `rows`: a 4×4 transpose (unpacks, then 128-bit permutes) and four stores.
    #[inline(always)]
    fn transpose4(w: usize, k: usize, v: [__m256d; 4], rows: &mut [f64]) {
        // SAFETY: the caller holds AVX values (this runs where the CPU has AVX); each store is
        // to four values of `rows` checked by the slicing
        unsafe {
            let (ab0, ab1) = (_mm256_unpacklo_pd(v[0], v[1]), _mm256_unpackhi_pd(v[0], v[1]));
            let (cd0, cd1) = (_mm256_unpacklo_pd(v[2], v[3]), _mm256_unpackhi_pd(v[2], v[3]));
            let t = [
                _mm256_permute2f128_pd::<0x20>(ab0, cd0),
                _mm256_permute2f128_pd::<0x20>(ab1, cd1),
                _mm256_permute2f128_pd::<0x31>(ab0, cd0),
                _mm256_permute2f128_pd::<0x31>(ab1, cd1),
            ];
            for (j, t) in t.into_iter().enumerate() {
                _mm256_storeu_pd(rows[w * j + k..w * j + k + 4].as_mut_ptr(), t);
            }
        }
    }

    impl Quadrant for F8Avx512 {
        /// [`F4Avx`]'s quadrant with the swap as a mask register (the sign bits once bit 0
        /// is shifted to them).
        #[inline(always)]
        fn quadrant(shifted: Self, sin: Self, cos: Self) -> (Self, Self) {
            // SAFETY: as for the arithmetic (register_lanes!); the casts only retype the bits
            unsafe {
                let n = _mm512_castpd_si512(shifted.0);
                let swap = _mm512_slli_epi64::<63>(n);
                let sign_s = _mm512_and_si512(_mm512_slli_epi64::<62>(n), _mm512_set1_epi64(i64::MIN));
                let sign_c = _mm512_xor_si512(sign_s, swap);
                let odd = _mm512_movepi64_mask(swap);
                let s = _mm512_mask_blend_pd(odd, sin.0, cos.0);
                let c = _mm512_mask_blend_pd(odd, cos.0, sin.0);
                (
                    F8Avx512(_mm512_xor_pd(s, _mm512_castsi512_pd(sign_s))),
                    F8Avx512(_mm512_xor_pd(c, _mm512_castsi512_pd(sign_c))),
                )
            }
        }
    }

    /// The indices of the two permutes (`_mm512_permutex2var_pd`) that move eight lanes of
    /// three registers: lane i of the result is element `at(i)` of the 24 (register
    /// `at(i) / 8`, lane `at(i) % 8`); the first permute takes registers 0 and 1, the
    /// second its result and register 2.
    const fn permutes(at: [usize; 8]) -> ([i64; 8], [i64; 8]) {
        let (mut first, mut second) = ([0; 8], [0; 8]);
        let mut i = 0;
        while i < 8 {
            first[i] = (at[i] % 16) as i64;
            second[i] = if at[i] < 16 { i as i64 } else { (at[i] - 8) as i64 };
            i += 1;
        }
        (first, second)
    }

    /// Where lane i of value k (x, y, z) of 8 rows of 3 is among the 24 values, `3i + k`.
    const fn rows3(k: usize) -> [usize; 8] {
        let mut at = [0; 8];
        let mut i = 0;
        while i < 8 {
            at[i] = 3 * i + k;
            i += 1;
        }
        at
    }

    /// Where value i of register r of 8 rows of 3 is among the lanes of x, y, z, `8k + j`
    /// for lane j of value k.
    const fn lanes3(r: usize) -> [usize; 8] {
        let mut at = [0; 8];
        let mut i = 0;
        while i < 8 {
            let e = 8 * r + i;
            at[i] = 8 * (e % 3) + e / 3;
            i += 1;
        }
        at
    }

    /// Lanes of `v` moved by two permutes (see [`permutes`]).
    #[inline(always)]
    fn permute3(v: [__m512d; 3], (first, second): ([i64; 8], [i64; 8])) -> __m512d {
        // SAFETY: the caller holds AVX-512 values (this runs where the CPU has AVX-512F); the
        // indices are [i64; 8] reinterpreted as the register of eight i64 they are
        unsafe {
            let (first, second) =
                (core::mem::transmute::<[i64; 8], __m512i>(first), core::mem::transmute::<[i64; 8], __m512i>(second));
            _mm512_permutex2var_pd(_mm512_permutex2var_pd(v[0], first, v[1]), second, v[2])
        }
    }

    /// [`Lanes::load3`] of [`F8Avx512`]: three loads of eight values, two permutes per value.
    #[inline(always)]
    fn load3_avx512(a: &[f64]) -> [F8Avx512; 3] {
        let a = a.first_chunk::<24>().expect("8 rows of 3");
        let p = a.as_ptr();
        // SAFETY: the pointers are within `a`'s 24 values; the intrinsics are AVX-512F, and
        // this returns values of F8Avx512, which exist only where the CPU has it (see the type)
        let m = unsafe { [_mm512_loadu_pd(p), _mm512_loadu_pd(p.add(8)), _mm512_loadu_pd(p.add(16))] };
        [
            F8Avx512(permute3(m, const { permutes(rows3(0)) })),
            F8Avx512(permute3(m, const { permutes(rows3(1)) })),
            F8Avx512(permute3(m, const { permutes(rows3(2)) })),
        ]
    }

    /// [`Lanes::store`] of [`F8Avx512`]: three values (rows of 3) by two permutes per register
    /// of rows and three stores; wider rows as the two halves' 4×4 transposes (as
    /// [`store_avx`]), the columns left over lane by lane.
    #[inline(always)]
    fn store_avx512(values: &[F8Avx512], rows: &mut [f64]) {
        let w = values.len();
        let rows = &mut rows[..8 * w];
        if let [x, y, z] = values {
            let out = rows.first_chunk_mut::<24>().expect("8 rows of 3");
            let p = out.as_mut_ptr();
            let v = [x.0, y.0, z.0];
            let idx = const { [permutes(lanes3(0)), permutes(lanes3(1)), permutes(lanes3(2))] };
            for (r, idx) in idx.into_iter().enumerate() {
                // SAFETY: the pointer is within `out`'s 24 values; a value of F8Avx512 exists
                // only where the CPU has AVX-512F (see the type)
                unsafe { _mm512_storeu_pd(p.add(8 * r), permute3(v, idx)) };
            }
            return;
        }
        let blocks = w / 4;
        let (low, high) = rows.split_at_mut(4 * w);
        for b in 0..blocks {
            let v = [values[4 * b].0, values[4 * b + 1].0, values[4 * b + 2].0, values[4 * b + 3].0];
            // SAFETY: a value of F8Avx512 exists only where the CPU has AVX-512F (see the type),
            // and AVX with it
            let (lo, hi) = unsafe {
                (
                    [
                        _mm512_castpd512_pd256(v[0]),
                        _mm512_castpd512_pd256(v[1]),
                        _mm512_castpd512_pd256(v[2]),
                        _mm512_castpd512_pd256(v[3]),
                    ],
                    [
                        _mm512_extractf64x4_pd::<1>(v[0]),
                        _mm512_extractf64x4_pd::<1>(v[1]),
                        _mm512_extractf64x4_pd::<1>(v[2]),
                        _mm512_extractf64x4_pd::<1>(v[3]),
                    ],
                )
            };
            transpose4(w, 4 * b, lo, low);
            transpose4(w, 4 * b, hi, high);
        }
        columns(&values[4 * blocks..], &mut rows[4 * blocks..], w);
    }
}

/// The register lanes' sin_cos against [`trig::sin_cos`], bit for bit, at every level the CPU
/// has (the register lanes are crate-private, hence here rather than in tests/trig.rs).
#[cfg(all(test, any(target_arch = "x86", target_arch = "x86_64")))]
mod register_sin_cos {
    use super::{F4Avx, F8Avx512, Lane, Lanes};
    use crate::simd::Level;
    use crate::trig;

    /// Edge arguments (multiples of π/2 and their neighbours, ±0, subnormals, the reduction
    /// limit and beyond, NaN, ±∞) and pseudo-random ones (uniform in ±10 and ±1e5, and any
    /// bit pattern), in an order that puts in-range and fallback lanes in the same register.
    fn arguments() -> Vec<f64> {
        let half_pi = core::f64::consts::FRAC_PI_2;
        let limit = trig::REDUCTION_LIMIT;
        let mut qs = vec![0.0, -0.0, 5e-324, -5e-324, f64::MIN_POSITIVE, -f64::MIN_POSITIVE, 1e-300, 1e-8];
        for k in [1.0, 2.0, 3.0, 4.0, 5.0, 1e3, 3.3e4, 63661.0, 63662.0] {
            let q = k * half_pi;
            qs.extend([q, -q, f64::from_bits(q.to_bits() + 1), f64::from_bits(q.to_bits() - 1), (k + 0.5) * half_pi]);
        }
        qs.extend([limit, -limit, f64::from_bits(limit.to_bits() - 1), f64::from_bits(limit.to_bits() + 1), -1e7]);
        qs.extend([f64::MAX, f64::NAN, -f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        for i in 0..30_000 {
            // xorshift64
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let unit = (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            // in range for the first 20 000 (most registers on the register path), then
            // one in three of any bits (most of them beyond the limit)
            qs.push(match i % 3 {
                0 => 20.0 * unit,
                2 if i >= 20_000 => f64::from_bits(x),
                _ => 2.0 * limit * unit,
            });
        }
        qs
    }

    /// Lane j's (sin, cos) bits of `sin_cos` over the arguments taken `L` at a time.
    fn bits<const L: usize>(qs: &[f64], sin_cos: impl Fn([f64; L]) -> ([f64; L], [f64; L])) -> Vec<(u64, u64)> {
        qs.chunks_exact(L)
            .flat_map(|q| {
                let (s, c) = sin_cos(q.try_into().unwrap());
                (0..L).map(move |j| (s[j].to_bits(), c[j].to_bits()))
            })
            .collect()
    }

    #[target_feature(enable = "avx2,fma")]
    fn avx2(qs: &[f64]) -> Vec<(u64, u64)> {
        bits::<4>(qs, |q| {
            let (s, c) = F4Avx::load(&q, 1, 0).sin_cos();
            (s.to_array(), c.to_array())
        })
    }

    #[target_feature(enable = "avx2,fma,avx512f,avx512dq,avx512vl")]
    fn avx512(qs: &[f64]) -> Vec<(u64, u64)> {
        bits::<8>(qs, |q| {
            let (s, c) = F8Avx512::load(&q, 1, 0).sin_cos();
            (s.to_array(), c.to_array())
        })
    }

    #[test]
    fn register_sin_cos_is_the_portable_one() {
        let mut qs = arguments();
        qs.truncate(qs.len() / 8 * 8);
        let expected = bits::<1>(&qs, trig::sin_cos);
        if Level::Avx2.available() {
            // SAFETY: the CPU has AVX2 and FMA (just detected)
            assert_eq!(unsafe { avx2(&qs) }, expected);
        }
        if Level::Avx512.available() {
            // SAFETY: the CPU has AVX-512F, DQ and VL (just detected)
            assert_eq!(unsafe { avx512(&qs) }, expected);
        }
    }
}

#[cfg(test)]
mod transposes {
    use core::marker::PhantomData;

    use super::*;
    use crate::simd::{Baseline, Isa, Job, Level};

    /// [`check`] of the lanes `S`, as a job that an instruction set's chunk loop runs.
    struct Check<S, const L: usize>(PhantomData<S>);
    impl<S: Lanes<L>, const L: usize> Job for Check<S, L> {
        type Output = ();
        #[inline(always)]
        fn run(self) {
            check::<S, L>()
        }
    }

    /// `load3` and `store` of `S` equal the lane-by-lane `load` and the element formula, bit
    /// for bit (NaN, −0 and ∞ among the values), for every row width up to 12 and 48, every
    /// row of the group written and nothing around it.
    #[inline(always)]
    fn check<S: Lanes<L>, const L: usize>() {
        let value = |i: usize| match i % 7 {
            3 => f64::NAN,
            5 => -0.0,
            6 => f64::NEG_INFINITY,
            _ => i as f64 + 0.25,
        };
        let a: Vec<f64> = (0..3 * L).map(value).collect();
        let loaded = S::load3(&a);
        for (k, v) in loaded.into_iter().enumerate() {
            let lanewise = S::load(&a, 3, k).to_array();
            for (j, x) in v.to_array().into_iter().enumerate() {
                assert_eq!(x.to_bits(), a[3 * j + k].to_bits(), "load3, lane {j} of {k}");
                assert_eq!(x.to_bits(), lanewise[j].to_bits(), "load3 against load, lane {j} of {k}");
            }
        }
        for w in (1..=12).chain([48]) {
            let rows: Vec<f64> = (0..w * L).map(|i| value(i + 1)).collect();
            let values: Vec<S> = (0..w).map(|k| S::load(&rows, w, k)).collect();
            let mut out = vec![7.0; w * L + 4];
            S::store(&values, &mut out[2..2 + w * L]);
            assert!(out[..2].iter().chain(&out[2 + w * L..]).all(|&v| v == 7.0), "store outside, width {w}");
            for (i, (x, y)) in out[2..2 + w * L].iter().zip(&rows).enumerate() {
                assert_eq!(x.to_bits(), y.to_bits(), "store, width {w}, row {}, column {}", i / w, i % w);
            }
        }
    }

    #[test]
    fn transposing_loads_and_stores_equal_the_lane_by_lane_ones() {
        Baseline::run(Check::<f64, 1>(PhantomData));
        Baseline::run(Check::<F4, 4>(PhantomData));
        Baseline::run(Check::<F8, 8>(PhantomData));
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        {
            use crate::simd::{Avx2, Avx512};
            if Level::Avx2.available() {
                Avx2::run(Check::<F4Avx, 4>(PhantomData));
                Avx2::run(Check::<Pair<F4Avx>, 8>(PhantomData));
            }
            if Level::Avx512.available() {
                Avx512::run(Check::<F8Avx512, 8>(PhantomData));
                Avx512::run(Check::<Pair<F8Avx512>, 16>(PhantomData));
            }
        }
    }
}
