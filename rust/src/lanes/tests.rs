//! The transposing loads and stores of every lane type against the lane-by-lane ones.

use core::marker::PhantomData;

use super::*;
use crate::simd::{Baseline, Isa, Job, SimdLevel};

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
        if SimdLevel::Avx2.available() {
            Avx2::run(Check::<F4Avx, 4>(PhantomData));
            Avx2::run(Check::<Pair<F4Avx>, 8>(PhantomData));
        }
        if SimdLevel::Avx512.available() {
            Avx512::run(Check::<F8Avx512, 8>(PhantomData));
            Avx512::run(Check::<Pair<F8Avx512>, 16>(PhantomData));
        }
    }
}
