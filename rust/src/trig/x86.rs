//! sin and cos of the register lanes of the `avx2` and `avx512` levels: [`reduced`] on the
//! register, its quadrant with the registers' integer and bitwise intrinsics.

#[cfg(target_arch = "x86")]
use core::arch::x86::*;
#[cfg(target_arch = "x86_64")]
use core::arch::x86_64::*;

use super::{reduced, Quadrant, REDUCTION_LIMIT};
use crate::lanes::{F4Avx, F8Avx512, Lane, Lanes, SinCos, F4, F8};

/// What the register lanes' sin_cos reads beyond [`Quadrant`].
trait Register: Quadrant {
    /// Whether some lane is NaN, ±∞ or beyond [`REDUCTION_LIMIT`] in magnitude.
    fn beyond_reduction(self) -> bool;
}

/// [`SinCos`] of the register type `$name`: [`reduced`] on the register, or the portable
/// `$portable`'s sin_cos (the same bits, libm's in the lanes that need them) when some lane
/// is beyond [`REDUCTION_LIMIT`] or not finite.
macro_rules! register_sin_cos {
    ($($name:ident $portable:ident),*) => {$(
        impl SinCos for $name {
            #[inline(always)]
            fn sin_cos(self) -> (Self, Self) {
                if self.beyond_reduction() {
                    let (s, c) = $portable(self.to_array()).sin_cos();
                    (Self::from_array(s.0), Self::from_array(c.0))
                } else {
                    reduced(self)
                }
            }
        }
    )*};
}

register_sin_cos!(F4Avx F4, F8Avx512 F8);

impl Register for F4Avx {
    /// Whether some lane is NaN, ±∞ or beyond [`REDUCTION_LIMIT`] in magnitude: one
    /// compare (not ≤, so NaN too) and its sign bits.
    #[inline(always)]
    fn beyond_reduction(self) -> bool {
        // SAFETY: a value of the register type exists only where the CPU has its instruction
        // set (see the type)
        unsafe {
            let abs = _mm256_andnot_pd(Self::splat(-0.0).0, self.0);
            _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_NLE_UQ>(abs, Self::splat(REDUCTION_LIMIT).0)) != 0
        }
    }
}

impl Register for F8Avx512 {
    /// [`Register::beyond_reduction`] of [`F4Avx`], with a compare into a mask register.
    #[inline(always)]
    fn beyond_reduction(self) -> bool {
        // SAFETY: a value of the register type exists only where the CPU has its instruction
        // set (see the type)
        unsafe { _mm512_cmp_pd_mask::<_CMP_NLE_UQ>(_mm512_abs_pd(self.0), Self::splat(REDUCTION_LIMIT).0) != 0 }
    }
}

impl Quadrant for F4Avx {
    /// Bit 0 shifted to the sign bit selects the swap (blendv reads the sign bit) and
    /// flips the cosine's sign; bit 1 shifted there flips both signs.
    #[inline(always)]
    fn quadrant(shifted: Self, sin: Self, cos: Self) -> (Self, Self) {
        // SAFETY: a value of the register type exists only where the CPU has its instruction
        // set (see the type); the casts only retype the bits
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

impl Quadrant for F8Avx512 {
    /// [`F4Avx`]'s quadrant with the swap as a mask register (the sign bits once bit 0
    /// is shifted to them).
    #[inline(always)]
    fn quadrant(shifted: Self, sin: Self, cos: Self) -> (Self, Self) {
        // SAFETY: a value of the register type exists only where the CPU has its instruction
        // set (see the type); the casts only retype the bits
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
