//! The register lanes' sin_cos against [`super::sin_cos`], bit for bit, at every level the
//! CPU has (the register lanes are crate-private, hence here rather than in tests/trig.rs).

use super::sin_cos;
use crate::lanes::{F4Avx, F8Avx512, Lanes, SinCos};
use crate::simd::SimdLevel;

/// Edge arguments (multiples of π/2 and their neighbours, ±0, subnormals, the reduction
/// limit and beyond, NaN, ±∞) and pseudo-random ones (uniform in ±10 and ±1e5, and any
/// bit pattern), in an order that puts in-range and fallback lanes in the same register.
fn arguments() -> Vec<f64> {
    let half_pi = core::f64::consts::FRAC_PI_2;
    let limit = super::REDUCTION_LIMIT;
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
    let expected = bits::<1>(&qs, sin_cos);
    if SimdLevel::Avx2.available() {
        // SAFETY: the CPU has AVX2 and FMA (just detected)
        assert_eq!(unsafe { avx2(&qs) }, expected);
    }
    if SimdLevel::Avx512.available() {
        // SAFETY: the CPU has AVX-512F, DQ and VL (just detected)
        assert_eq!(unsafe { avx512(&qs) }, expected);
    }
}
