//! Scalar types the kinematics and dynamics are generic over: `f64` for one sample, and
//! [`F4`] and [`F8`], four or eight samples side by side, so that a batch computes several
//! independent samples per step with the very same code (the compiler vectorises their
//! lane-wise array operations for the instruction set the batch runs at, see
//! [`crate::simd`], and the independent chains of divisions and square roots overlap).
//! sin and cos ([`SinCos`], a supertrait of [`Lane`]) are the polynomial of the trig
//! module on every lane type, one sample or eight, so that all of them give the same bits:
//! that module sits above the lanes and implements [`SinCos`] for each of them.
//!
//! Every algorithm is written once over [`Lane`]; this module is the seam where wider SIMD
//! lanes plug in, and dual numbers ([`crate::dual::Dual`], generic over the lane) ride on
//! whatever lanes exist. On x86 the `avx2` level's lanes are a crate-private four-lane type
//! held in one AVX register and computed with AVX intrinsics (`F4Avx`), the same bits as
//! [`F4`]; the `avx512` level's are eight lanes in one AVX-512 register (`F8Avx512`); both
//! levels compute most kernels on two registers side by side ([`Pair`]).

use core::ops::{BitAnd, BitOr, Neg, Not};

use nalgebra::{ClosedAddAssign, ClosedDivAssign, ClosedMulAssign, ClosedSubAssign, Scalar};
use num_traits::Zero;

mod pair;
mod portable;
mod scalar;
#[cfg(test)]
mod tests;
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
mod x86;

pub use pair::{Pair, PairMask};
pub use portable::{Mask, F4, F8};
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
pub(crate) use x86::{F4Avx, F8Avx512};

/// (sin, cos), lane-wise: the supertrait of [`Lane`] that the trig module implements for
/// every lane type (its polynomial, the same bits on all of them), and dual numbers for
/// themselves; declared here so that the lanes need nothing of the trig kernels above them.
pub trait SinCos: Sized {
    /// (sin, cos), lane-wise.
    fn sin_cos(self) -> (Self, Self);
}

/// What the kinematics and dynamics need of their scalar type.
pub trait Lane:
    Scalar
    + Copy
    + Zero
    + ClosedAddAssign
    + ClosedSubAssign
    + ClosedMulAssign
    + ClosedDivAssign
    + Neg<Output = Self>
    + SinCos
{
    /// Every lane set to `v`.
    fn splat(v: f64) -> Self;
    /// Square root, lane-wise.
    fn sqrt(self) -> Self;
    /// max(self, 0), lane-wise.
    fn max0(self) -> Self;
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
pub(crate) fn columns<S: Lanes<L>, const L: usize>(values: &[S], rows: &mut [f64], w: usize) {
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
