//! The register lanes of the `avx2` and `avx512` levels: `F4Avx` (one AVX register) and
//! `F8Avx512` (one AVX-512 register), the same values and bits as the portable [`F4`] and
//! [`F8`], their arithmetic intrinsics, and their transposing loads and stores.

#[cfg(target_arch = "x86")]
use core::arch::x86::*;
#[cfg(target_arch = "x86_64")]
use core::arch::x86_64::*;
use core::ops::{Add, AddAssign, BitAnd, BitOr, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub, SubAssign};

use num_traits::Zero;

use super::pair::{pair_lanes, MAX_STORE};
use super::{columns, Lane, Lanes, Pair, F4, F8};

/// A lane type of `$l` f64 in one register of type `$v`, the same values and bits as the
/// portable `$portable`, its arithmetic the intrinsics `$add` … `$xor`, its transposing
/// load and store `$load3` and `$store`.
macro_rules! register_lanes {
    ($(#[$doc:meta])* $name:ident, $portable:ident, $l:literal, $v:ty,
        $add:ident, $sub:ident, $mul:ident, $div:ident, $sqrt:ident, $xor:ident, $load3:ident, $store:ident,
        $mask:ident, $cmp:ident) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug)]
        pub struct $name(pub(crate) $v);

        impl $name {
            /// The lanes `a` in the register.
            #[inline(always)]
            pub(crate) fn from_array(a: [f64; $l]) -> Self {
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
