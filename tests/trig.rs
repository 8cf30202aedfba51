//! The lanes' sin and cos against libm: within 2 ulp for |q| ≤ 1e5, libm's own values beyond
//! and for NaN and ±∞, the same bits at every lane width; their atan2 within 2 ulp of libm's.

use asymbot::trig::{atan2, sin_cos, REDUCTION_LIMIT};
use proptest::prelude::*;

/// Distance in units in the last place (of the larger magnitude; 0 for equal values).
fn ulps(a: f64, b: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    let scale = a.abs().max(b.abs());
    // ulp of the larger magnitude (the spacing of doubles there; subnormal spacing below)
    let ulp = (f64::from_bits(scale.to_bits() + 1) - scale).max(f64::from_bits(1));
    (a - b).abs() / ulp
}

fn check(q: f64) -> Result<(), TestCaseError> {
    let ([s], [c]) = sin_cos([q]);
    let (ls, lc) = q.sin_cos();
    prop_assert!(ulps(s, ls) <= 2.0, "sin {q:e}: {s:e} vs libm {ls:e} ({} ulp)", ulps(s, ls));
    prop_assert!(ulps(c, lc) <= 2.0, "cos {q:e}: {c:e} vs libm {lc:e} ({} ulp)", ulps(c, lc));
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    #[test]
    fn within_two_ulp_of_libm(q in prop_oneof![-4.0..4.0f64, -REDUCTION_LIMIT..REDUCTION_LIMIT, -1e-3..1e-3f64]) {
        check(q)?;
    }

    /// The eight-lane, four-lane and one-lane results are the same bits.
    #[test]
    fn lane_widths_agree(q in proptest::array::uniform8(prop_oneof![-10.0..10.0f64, proptest::num::f64::ANY])) {
        let (s8, c8) = sin_cos(q);
        for j in 0..8 {
            let ([s], [c]) = sin_cos([q[j]]);
            prop_assert_eq!(s.to_bits(), s8[j].to_bits());
            prop_assert_eq!(c.to_bits(), c8[j].to_bits());
        }
        let (s4, _) = sin_cos([q[0], q[1], q[2], q[3]]);
        prop_assert_eq!(s4.map(f64::to_bits), [s8[0], s8[1], s8[2], s8[3]].map(f64::to_bits));
    }
}

/// Signed zeros, subnormals, the double nearest to k·π/2 for the largest k and its
/// neighbours, the reduction limit, and the libm fallback beyond it.
#[test]
fn edge_cases() {
    let half_pi = std::f64::consts::FRAC_PI_2;
    let mut qs = vec![0.0, -0.0, f64::MIN_POSITIVE, -f64::MIN_POSITIVE, 5e-324, -5e-324, 1e-300, 1e-8];
    for k in [1.0, 2.0, 3.0, 4.0, 1e3, 3.3e4, 63661.0, 63662.0] {
        let q = k * half_pi;
        for v in [q, -q, f64::from_bits(q.to_bits() + 1), f64::from_bits(q.to_bits() - 1)] {
            qs.push(v);
        }
        // halfway between quadrants (the rounding of k flips there)
        qs.push((k + 0.5) * half_pi);
    }
    let limit = REDUCTION_LIMIT;
    qs.extend([limit, -limit, f64::from_bits(limit.to_bits() + 1), 1e6, 1e22, f64::MAX]);
    for q in qs {
        check(q).unwrap();
    }
    // beyond the limit, and for NaN and ±inf: libm's very values
    for q in [f64::from_bits(limit.to_bits() + 1), -1e7, 1e300, f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
        let ([s], [c]) = sin_cos([q]);
        let (ls, lc) = q.sin_cos();
        assert_eq!((s.to_bits(), c.to_bits()), (ls.to_bits(), lc.to_bits()), "{q}");
    }
    let ([s], [c]) = sin_cos([-0.0]);
    assert!(s == 0.0 && s.is_sign_negative() && c == 1.0);
}

/// The largest difference from libm over a dense sweep, for the record (docs/performance.md).
#[test]
fn sweep_largest_difference() {
    let (mut worst_small, mut worst_large) = (0.0f64, 0.0f64);
    for i in 0..200_000 {
        let small = (i as f64 / 200_000.0 - 0.5) * 8.0;
        let large = (i as f64 / 200_000.0 - 0.5) * 2.0 * REDUCTION_LIMIT + 0.123;
        for (q, worst) in [(small, &mut worst_small), (large, &mut worst_large)] {
            let ([s], [c]) = sin_cos([q]);
            let (ls, lc) = q.sin_cos();
            *worst = worst.max(ulps(s, ls)).max(ulps(c, lc));
        }
    }
    println!("largest difference from libm: {worst_small} ulp for |q| <= 4, {worst_large} ulp for |q| <= 1e5");
    assert!(worst_small <= 2.0 && worst_large <= 2.0);
}

/// (q, sin q, cos q) as bits, sin and cos correctly rounded (mpmath at 300 bits): the doubles
/// nearest k·π/2 and their successors for k up to 63 662 (|q| ≤ 1e5), and ordinary arguments.
const CORRECTLY_ROUNDED: [(u64, u64, u64); 32] = [
    (0x3FF9_21FB_5444_2D18, 0x3FF0_0000_0000_0000, 0x3C91_A626_3314_5C07),
    (0x3FF9_21FB_5444_2D19, 0x3FF0_0000_0000_0000, 0xBCA7_2CEC_E675_D1FD),
    (0x4009_21FB_5444_2D18, 0x3CA1_A626_3314_5C07, 0xBFF0_0000_0000_0000),
    (0x4009_21FB_5444_2D19, 0xBCB7_2CEC_E675_D1FD, 0xBFF0_0000_0000_0000),
    (0x4012_D97C_7F33_21D2, 0xBFF0_0000_0000_0000, 0xBCAA_7939_4C9E_8A0A),
    (0x4012_D97C_7F33_21D3, 0xBFF0_0000_0000_0000, 0x3CC9_61B1_ACD8_5D7D),
    (0x4025_FDBB_E9BB_A775, 0xBFF0_0000_0000_0000, 0xBCBE_E2C2_D963_A10C),
    (0x4025_FDBB_E9BB_A776, 0xBFF0_0000_0000_0000, 0x3CD8_474F_49A7_17BD),
    (0x4063_A28C_59D5_433B, 0x3CD1_B191_40C0_C0D5, 0x3FF0_0000_0000_0000),
    (0x4063_A28C_59D5_433C, 0x3D20_8D8C_8A06_0607, 0x3FF0_0000_0000_0000),
    (0x4098_8B2F_704A_9409, 0xBD46_9E20_A6F0_F0EF, 0x3FF0_0000_0000_0000),
    (0x4098_8B2F_704A_940A, 0x3D32_C3BE_B21E_1E21, 0x3FF0_0000_0000_0000),
    (0x40D2_EFDE_C30A_2E8A, 0x3FF0_0000_0000_0000, 0x3D77_A454_A054_C327),
    (0x40D2_EFDE_C30A_2E8B, 0x3FF0_0000_0000_0000, 0xBD84_2DD5_AFD5_9E6C),
    (0x40EE_ADFB_4C5D_390C, 0xBD71_16A3_42B4_B4AD, 0x3FF0_0000_0000_0000),
    (0x40EE_ADFB_4C5D_390D, 0x3D9B_BA57_2F52_D2D5, 0x3FF0_0000_0000_0000),
    (0x40F8_69E7_7079_FDC2, 0x3FF0_0000_0000_0000, 0xBD41_A3B6_D678_42E5),
    (0x40F8_69E7_7079_FDC3, 0x3FF0_0000_0000_0000, 0xBDB0_2347_6DAC_F086),
    (0x40F8_6A00_9275_5206, 0x3D85_71E7_DEE4_E1FA, 0xBFF0_0000_0000_0000),
    (0x40F8_6A00_9275_5207, 0xBDAA_A386_0846_C781, 0xBFF0_0000_0000_0000),
    (0x3FE0_0000_0000_0000, 0x3FDE_AEE8_744B_05F0, 0x3FEC_1528_065B_7D50),
    (0x3FF0_0000_0000_0000, 0x3FEA_ED54_8F09_0CEE, 0x3FE1_4A28_0FB5_068C),
    (0x4000_0000_0000_0000, 0x3FED_18F6_EAD1_B446, 0xBFDA_A226_5753_7205),
    (0x4008_0000_0000_0000, 0x3FC2_1038_6DB6_D55B, 0xBFEF_AE04_BE85_E5D2),
    (0x4024_0000_0000_0000, 0xBFE1_689E_F5F3_4F52, 0xBFEA_D9AC_890C_6B1F),
    (0x4059_0000_0000_0000, 0xBFE0_3425_B78C_4DB8, 0x3FEB_981D_BF66_5FDF),
    (0x40C3_8800_0000_0000, 0xBFD3_8F2F_A75D_9289, 0xBFEE_780E_88EC_4409),
    (0x40F8_69FF_D70A_3D71, 0x3FA7_6B4A_E360_7F48, 0xBFEF_F76D_083E_642F),
    (0x40F8_6A00_0000_0000, 0x3FA2_4DAA_9C52_7E96, 0xBFEF_FAC3_841B_3DA7),
    (0x3EE4_F8B5_88E3_68F1, 0x3EE4_F8B5_88E1_E8A2, 0x3FEF_FFFF_FFF9_20C8),
    (0x3FE9_21FB_5444_2D18, 0x3FE6_A09E_667F_3BCC, 0x3FE6_A09E_667F_3BCD),
    (0x4002_D97C_7F33_21D2, 0x3FE6_A09E_667F_3BCD, 0xBFE6_A09E_667F_3BCC),
];

/// Within 1 ulp of the correctly rounded values.
#[test]
fn against_high_precision() {
    for (q, s, c) in CORRECTLY_ROUNDED.map(|(q, s, c)| (f64::from_bits(q), f64::from_bits(s), f64::from_bits(c))) {
        let ([ps], [pc]) = sin_cos([q]);
        assert!(ulps(ps, s) <= 1.0 && ulps(pc, c) <= 1.0, "{q:e}: {ps:e} {pc:e} vs {s:e} {c:e}");
    }
}

fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![-2.0..2.0f64, -1e3..1e3f64, -1e-200..1e-200f64, Just(0.0), Just(-0.0), Just(1.0), Just(-1.0)]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    /// atan2 of finite arguments within 2 ulp of libm's (signed zeros and ±π included).
    #[test]
    fn atan2_within_two_ulp_of_libm(y in finite(), x in finite()) {
        let [a] = atan2([y], [x]);
        let l = y.atan2(x);
        prop_assert!(ulps(a, l) <= 2.0 && a.is_sign_negative() == l.is_sign_negative(), "atan2({y:e}, {x:e}) = {a:e} vs libm {l:e}");
    }
}
