//! sin, cos and atan2 of `L` lanes at once, branch-free, so that the compiler vectorises them
//! for whatever instruction set the caller is compiled for (SSE2, AVX2, AVX-512: see
//! [`crate::simd`]); the same code with `L = 1` is the scalar path, so that every lane width
//! gives the same bits. The register lanes of the `avx2` and `avx512` levels run the same
//! reduction (`reduced`, generic over `Quadrant`) on their registers: the same IEEE
//! operations in the same order, the quadrant as their integer and bitwise intrinsics.
//! The trig sits above the lanes: it implements [`SinCos`], the lanes' supertrait of
//! [`Lane`], for every lane type.
//!
//! Written here rather than taken from a crate: `sleef` needs nightly (portable SIMD),
//! `wide` picks its instruction set at compile time and documents no error bound nor a
//! large-argument fallback, and `pulp` or `multiversion` dispatch but have no sin/cos.
//!
//! The method is fdlibm's (musl's `__rem_pio2` and `__sin`/`__cos` kernels): q = k·π/2 + r
//! with k the nearest integer to 2q/π, r reduced in double-double by the Cody–Waite split
//! of π/2 into three 33-bit parts and a 53-bit tail (152 bits: exact enough for |q| ≤
//! [`REDUCTION_LIMIT`], where k < 2¹⁶ keeps the products k·P1, k·P2, k·P3 exact), the minimax
//! polynomials of sin and cos on [−π/4, π/4] with the tail's first-order correction, and
//! the quadrant (k mod 4, read from the bits of the rounded multiple) swapping sin and cos
//! and flipping their signs. Error below 1 ulp; libm's within 2 ulp of it. Beyond
//! [`REDUCTION_LIMIT`], and for NaN and ±∞, the lanes concerned take libm's values (one
//! branch, taken only when some lane needs it). No fused multiply-add is written or needed:
//! Rust does not contract `a * b + c`, so the result is the same at every SIMD level.

use num_traits::Float;

use crate::lanes::{Lane, Pair, SinCos, F4, F8};

#[cfg(all(test, any(target_arch = "x86", target_arch = "x86_64")))]
mod tests;
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
mod x86;

/// Beyond this |q| (rad), and for non-finite q, sin and cos come from libm.
pub const REDUCTION_LIMIT: f64 = 1e5;

/// 1.5·2⁵²: x + TOINT − TOINT rounds x to the nearest integer (|x| < 2⁵¹), and the low bits
/// of x + TOINT are that integer in two's complement.
const TOINT: f64 = 1.5 / f64::EPSILON;
// π/2 = P1 + P2 + P3 + P3T (fdlibm's pio2_1, pio2_2, pio2_3, pio2_3t)
const P1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
const P2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
const P3: f64 = f64::from_bits(0x3BA3_198A_2E00_0000);
const P3T: f64 = f64::from_bits(0x397B_839A_2520_49C1);
// minimax sin(r) ≈ r + S1 r³ + … + S6 r¹³ on [−π/4, π/4] (fdlibm's __kernel_sin)
const S1: f64 = f64::from_bits(0xBFC5_5555_5555_5549);
const S2: f64 = f64::from_bits(0x3F81_1111_1110_F8A6);
const S3: f64 = f64::from_bits(0xBF2A_01A0_19C1_61D5);
const S4: f64 = f64::from_bits(0x3EC7_1DE3_57B1_FE7D);
const S5: f64 = f64::from_bits(0xBE5A_E5E6_8A2B_9CEB);
const S6: f64 = f64::from_bits(0x3DE5_D93A_5ACF_D57C);
// minimax cos(r) ≈ 1 − r²/2 + C1 r⁴ + … + C6 r¹⁴ on [−π/4, π/4] (fdlibm's __kernel_cos)
const C1: f64 = f64::from_bits(0x3FA5_5555_5555_554C);
const C2: f64 = f64::from_bits(0xBF56_C16C_16C1_5177);
const C3: f64 = f64::from_bits(0x3EFA_01A0_19CB_1590);
const C4: f64 = f64::from_bits(0xBE92_7E4F_809C_52AD);
const C5: f64 = f64::from_bits(0x3E21_EE9E_BDB4_B1C4);
const C6: f64 = f64::from_bits(0xBDA8_FAE9_BE88_38D4);

/// s + e = a + b exactly where a is an integer multiple of b's ulp (in particular where
/// |a| ≥ |b|): Dekker's fast two-sum, three operations in a chain of three where Knuth's
/// two-sum takes six in a chain of five. Where |a| < |b|, a + b is a multiple of ulp(b)
/// below 2|b|, so that s is exact or off by ulp(b), and s − a = b ± that is exact.
#[inline(always)]
fn fast_two_sum<T: Quadrant>(a: T, b: T) -> (T, T) {
    let s = a + b;
    (s, b - (s - a))
}

/// What [`reduced`] needs of a lane type beyond its arithmetic: the quadrant's swap and
/// signs from the bits of the rounded multiple, as integer and bitwise operations (for
/// `f64` here, for the register lanes with their intrinsics in the x86 part).
pub(crate) trait Quadrant: Lane {
    /// (sin q, cos q) from (sin r, cos r) for the quadrant k mod 4 in the low bits of
    /// `shifted`'s: (s, c), (c, −s), (−s, −c), (−c, s), i.e. swapped where bit 0 is set, the
    /// first negated where bit 1 is and the second where bit 0 xor bit 1 is.
    fn quadrant(shifted: Self, sin: Self, cos: Self) -> (Self, Self);
}

impl Quadrant for f64 {
    #[inline(always)]
    fn quadrant(shifted: f64, sin: f64, cos: f64) -> (f64, f64) {
        let n = shifted.to_bits();
        let swap = 0u64.wrapping_sub(n & 1);
        let (sb, cb) = (sin.to_bits(), cos.to_bits());
        let (s, c) = ((sb & !swap) | (cb & swap), (cb & !swap) | (sb & swap));
        // bit 1 of n + 1 is bit 0 xor bit 1 of n
        (f64::from_bits(s ^ ((n & 2) << 62)), f64::from_bits(c ^ ((n.wrapping_add(1) & 2) << 62)))
    }
}

/// (sin q, cos q) for |q| ≤ [`REDUCTION_LIMIT`], lane-wise; garbage beyond (the caller
/// replaces it). Generic so that the register lanes run this very code on their registers.
#[inline(always)]
pub(crate) fn reduced<T: Quadrant>(q: T) -> (T, T) {
    let c = T::splat; // c(x): x in every lane
    let shifted = q * c(core::f64::consts::FRAC_2_PI) + c(TOINT);
    let k = shifted - c(TOINT);
    // r = hi − tail = q − k·π/2: t = q − k·P1 exact (Sterbenz; k·P1 exact), m + em =
    // −k·P2 − k·P3 (exact products; fast two-sum, |k·P2| ≥ |k·P3|), hi + e = t + m (fast
    // two-sum: for k ≠ 0, |q| ≥ π/4 and k·P1 make t a multiple of 2⁻⁵³, and |m| < 2⁻¹⁷ has
    // an ulp below that). Departs from fdlibm's two Knuth two-sums in sequence (t − k·P2, then
    // − k·P3): the same exact sum, its two tails computed side by side (a chain of 9
    // operations from k to the tail instead of 15, and 7 fewer operations)
    let t = q - k * c(P1);
    let (m, em) = fast_two_sum(k * c(-P2), k * c(-P3));
    let (hi, e) = fast_two_sum(t, m);
    let tail = (k * c(P3T) - em) - e;
    let z = hi * hi;
    let w = z * z;
    let (hz, zw) = (c(0.5) * z, z * w);
    let one_hz = c(1.0) - hz;
    // sin(hi − tail) ≈ sin hi − tail·cos hi, and cos(hi − tail) ≈ cos hi + tail·sin hi
    // (fdlibm); the sums split so that the polynomials' chains are short (Estrin-like), and
    // the small terms summed in another order than fdlibm's (see below), all before hi
    let rs = ((c(S2) + z * c(S3)) + w * c(S4)) + zw * (c(S5) + z * c(S6));
    let v = z * hi;
    // fdlibm: hi − ((z·(½·lo − v·rs) − lo) − v·S1) with lo = −tail: the same terms with
    // z·v·rs subtracted last, so that tail's and v·S1's part waits for neither rs nor v·rs
    let sin = hi - ((tail * one_hz - v * c(S1)) - (z * v) * rs);
    // z·rc of fdlibm's rc = z·(C1 + z·(C2 + z·C3)) + w²·(C4 + z·(C5 + z·C6)), as
    // z²·(C1 + z·C2 + z²·C3) + z⁵·(C4 + z·C5 + z²·C6)
    let zrc = w * ((c(C1) + z * c(C2)) + w * c(C3)) + (w * zw) * ((c(C4) + z * c(C5)) + w * c(C6));
    // fdlibm: one_hz + (((1 − one_hz) − hz) + (z·rc − hi·lo)): the round-off of one_hz and
    // the tail's term summed first, z·rc last
    let cos = one_hz + ((((c(1.0) - one_hz) - hz) + hi * tail) + zrc);
    T::quadrant(shifted, sin, cos)
}

/// (sin q, cos q), lane-wise: the polynomial for |q| ≤ [`REDUCTION_LIMIT`], libm's values
/// beyond it and for NaN and ±∞.
#[inline(always)]
pub fn sin_cos<const L: usize>(q: [f64; L]) -> ([f64; L], [f64; L]) {
    let (mut s, mut c) = ([0.0; L], [0.0; L]);
    for j in 0..L {
        (s[j], c[j]) = reduced(q[j]);
    }
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN too
    let outside = |v: f64| !(v.abs() <= REDUCTION_LIMIT);
    if q.iter().any(|&v| outside(v)) {
        for j in 0..L {
            if outside(q[j]) {
                (s[j], c[j]) = Float::sin_cos(q[j]);
            }
        }
    }
    (s, c)
}

impl SinCos for f64 {
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let ([s], [c]) = sin_cos([self]);
        (s, c)
    }
}

/// [`SinCos`] of a portable lane type: [`sin_cos`] of its array.
macro_rules! portable_sin_cos {
    ($($name:ident),*) => {$(
        impl SinCos for $name {
            #[inline(always)]
            fn sin_cos(self) -> (Self, Self) {
                let (s, c) = sin_cos(self.0);
                ($name(s), $name(c))
            }
        }
    )*};
}

portable_sin_cos!(F4, F8);

impl<T: Lane> SinCos for Pair<T> {
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let ((s0, c0), (s1, c1)) = (self.0.sin_cos(), self.1.sin_cos());
        (Pair(s0, s1), Pair(c0, c1))
    }
}

// atan(t) ≈ t − t·(AT0 t² + AT1 t⁴ + … + AT10 t²²) for |t| ≤ 7/16 (fdlibm's s_atan.c)
const AT: [f64; 11] = [
    f64::from_bits(0x3FD5_5555_5555_550D),
    f64::from_bits(0xBFC9_9999_9998_EBC4),
    f64::from_bits(0x3FC2_4924_9200_83FF),
    f64::from_bits(0xBFBC_71C6_FE23_1671),
    f64::from_bits(0x3FB7_45CD_C54C_206E),
    f64::from_bits(0xBFB3_B0F2_AF74_9A6D),
    f64::from_bits(0x3FB1_0D66_A0D0_3D51),
    f64::from_bits(0xBFAD_DE2D_52DE_FD9A),
    f64::from_bits(0x3FA9_7B4B_2476_0DEB),
    f64::from_bits(0xBFA2_B444_2C6A_6C2F),
    f64::from_bits(0x3F90_AD3A_E322_DA11),
];
/// π/4 = PIO4_HI + PIO4_LO, PIO4_HI with 50 significant bits so that m·PIO4_HI is exact for
/// m ≤ 4.
const PIO4_HI: f64 = f64::from_bits(0x3FE9_21FB_5444_2D18 & !7);
const PIO4_LO: f64 = core::f64::consts::FRAC_PI_4 - PIO4_HI;

/// atan2(y, x) of finite arguments (0 for (±0, ±0)), within 2 ulp: t = min/max of |y| and |x|
/// (or (t − 1)/(t + 1) above tan π/8, one division either way), fdlibm's atan polynomial
/// on |t| ≤ 0.42, and the result m·π/4 ± atan t for the octant m, its sign that of y.
#[inline(always)]
fn atan2_one(y: f64, x: f64) -> f64 {
    let (ay, ax) = (y.abs(), x.abs());
    let swap = ay > ax;
    let (num, den) = if swap { (ax, ay) } else { (ay, ax) };
    // tan π/8 = √2 − 1
    let big = num > (core::f64::consts::SQRT_2 - 1.0) * den;
    let t = if big { (num - den) / (num + den) } else { num / den };
    let t = if den == 0.0 { 0.0 } else { t };
    let z = t * t;
    let w = z * z;
    let s1 = z * (AT[0] + w * (AT[2] + w * (AT[4] + w * (AT[6] + w * (AT[8] + w * AT[10])))));
    let s2 = w * (AT[1] + w * (AT[3] + w * (AT[5] + w * (AT[7] + w * AT[9]))));
    let p = t - t * (s1 + s2);
    // the octant: atan2(|y|, |x|) = m·π/4 ± p
    let b = if big { 1.0 } else { 0.0 };
    let (m, negate) = match (swap, x.is_sign_negative()) {
        (false, false) => (b, false),
        (true, false) => (2.0 - b, true),
        (false, true) => (4.0 - b, true),
        (true, true) => (2.0 + b, false),
    };
    let p = if negate { -p } else { p };
    (m * PIO4_HI + (p + m * PIO4_LO)).copysign(y)
}

/// atan2(y, x), lane-wise, of finite arguments.
#[inline(always)]
pub fn atan2<const L: usize>(y: [f64; L], x: [f64; L]) -> [f64; L] {
    let mut out = [0.0; L];
    for j in 0..L {
        out[j] = atan2_one(y[j], x[j]);
    }
    out
}
