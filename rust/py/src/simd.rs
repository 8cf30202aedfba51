//! The SIMD level of the batched calls (`asymbot::simd`), for tests and benchmarks.

use pyo3::prelude::*;

use asymbot::simd::{self, SimdLevel};

/// The SIMD level the batched calls use: "scalar", "sse2", "avx2" or "avx512" (by default
/// the widest the CPU has, "avx2" on AVX-512 CPUs without VBMI2; ASYMBOT_SIMD forces one).
#[pyfunction]
pub fn simd_level() -> &'static str {
    simd::level().name()
}

/// The SIMD levels this CPU has, the narrowest first (the values ASYMBOT_SIMD accepts here).
#[pyfunction]
pub fn simd_levels() -> Vec<&'static str> {
    SimdLevel::ALL.into_iter().filter(|l| l.available()).map(SimdLevel::name).collect()
}
