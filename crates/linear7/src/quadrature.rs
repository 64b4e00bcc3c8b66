//! Gauss–Kronrod 7/15 nodes and weights (QUADPACK `qk15`) and 5/11 on [−1, 1].
//! The 7/15 constants are quoted with QUADPACK's digits; the 5/11 ones were computed
//! here (Kronrod nodes as the roots of the Stieltjes polynomial E₆, orthogonal to x, x³,
//! x⁵ under the weight P₅; weights from exactness to degree 10; 50-digit arithmetic,
//! exact to degree 16 as checked). f64 rounds them.
#![allow(clippy::excessive_precision)]

/// Kronrod nodes x_k ≥ 0, descending; the 15-point rule uses ±x_k.
pub const XGK: [f64; 8] = [
    0.991_455_371_120_812_639_206_854_697_526_329,
    0.949_107_912_342_758_524_526_189_684_047_851,
    0.864_864_423_359_769_072_789_712_788_640_926,
    0.741_531_185_599_394_439_863_864_773_280_788,
    0.586_087_235_467_691_130_294_144_845_693_013,
    0.405_845_151_377_397_166_906_606_412_076_961,
    0.207_784_955_007_898_467_600_689_403_773_245,
    0.0,
];
/// Kronrod weights for [`XGK`].
pub const WGK: [f64; 8] = [
    0.022_935_322_010_529_224_963_732_008_058_970,
    0.063_092_092_629_978_553_290_700_663_189_204,
    0.104_790_010_322_250_183_839_876_322_541_518,
    0.140_653_259_715_525_918_745_189_590_510_238,
    0.169_004_726_639_267_902_826_583_426_598_550,
    0.190_350_578_064_785_409_913_256_402_421_014,
    0.204_432_940_075_298_892_414_161_999_234_649,
    0.209_482_141_084_727_828_012_999_174_891_714,
];
/// Gauss weights for the nodes `XGK[1]`, `XGK[3]`, `XGK[5]`, `XGK[7]` (7-point rule).
pub const WG: [f64; 4] = [
    0.129_484_966_168_869_693_270_611_432_679_082,
    0.279_705_391_489_276_667_901_467_771_423_780,
    0.381_830_050_505_118_944_950_369_775_488_975,
    0.417_959_183_673_469_387_755_102_040_816_327,
];

/// Kronrod nodes x_k ≥ 0 of the 11-point rule, descending; ±x_k.
pub const XGK11: [f64; 6] = [
    0.984_085_360_094_842_464_496_172_934_636_139_5,
    0.906_179_845_938_663_992_797_626_878_299_392_965,
    0.754_166_726_570_849_220_440_817_166_946_115_866,
    0.538_469_310_105_683_091_036_314_420_700_208_805,
    0.279_630_413_161_783_193_413_466_522_748_977_436,
    0.0,
];
/// Kronrod weights for [`XGK11`].
pub const WGK11: [f64; 6] = [
    0.042_582_036_751_081_832_864_509_450_847_670_092,
    0.115_233_316_622_473_394_024_626_845_880_573_539,
    0.186_800_796_556_492_657_467_800_026_878_485_971,
    0.241_040_339_228_647_586_699_942_611_223_262_111,
    0.272_849_801_912_558_922_340_993_264_484_455_518,
    0.282_987_417_857_491_213_204_255_601_371_105_536,
];
/// Gauss weights for the nodes `XGK11[1]`, `XGK11[3]`, `XGK11[5]` (5-point rule).
pub const WG5: [f64; 3] = [
    0.236_926_885_056_189_087_514_264_040_719_917_363,
    0.478_628_670_499_366_468_041_291_514_835_638_193,
    0.568_888_888_888_888_888_888_888_888_888_888_889,
];

/// The 11 nodes of Gauss–Kronrod 5/11 on [−1, 1] in ascending order, with Kronrod and
/// Gauss weights (Gauss weight 0 where the node is Kronrod-only).
#[must_use]
pub fn nodes11() -> [(f64, f64, f64); 11] {
    let mut out = [(0.0, 0.0, 0.0); 11];
    for k in 0..6 {
        let wg = if k % 2 == 1 { WG5[k / 2] } else { 0.0 };
        out[k] = (-XGK11[k], WGK11[k], wg);
        out[10 - k] = (XGK11[k], WGK11[k], wg);
    }
    out
}

/// The 15 nodes on [−1, 1] in ascending order, with Kronrod and Gauss weights
/// (Gauss weight 0 where the node is Kronrod-only).
#[must_use]
pub fn nodes() -> [(f64, f64, f64); 15] {
    let mut out = [(0.0, 0.0, 0.0); 15];
    for k in 0..8 {
        let wg = if k % 2 == 1 { WG[k / 2] } else { 0.0 };
        out[k] = (-XGK[k], WGK[k], wg);
        out[14 - k] = (XGK[k], WGK[k], wg);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_are_exact_for_their_polynomial_degrees() {
        // K15 is exact to degree 22, G7 to degree 13; K11 to degree 16, G5 to 9.
        // ∫x^d = 2/(d+1) for even d, 0 odd. Tolerance 1e-14: sums of ≤ 15 terms of
        // size ≤ 1, a few ε each.
        fn exact_to(n: &[(f64, f64, f64)], kronrod: i32, gauss: i32, name: &str) {
            for d in 0..=kronrod {
                let exact = if d % 2 == 0 {
                    2.0 / f64::from(d + 1)
                } else {
                    0.0
                };
                let k: f64 = n.iter().map(|(x, wk, _)| wk * x.powi(d)).sum();
                assert!(
                    (k - exact).abs() < 1e-14,
                    "{name} Kronrod degree {d}: {k} vs {exact}"
                );
                if d <= gauss {
                    let g: f64 = n.iter().map(|(x, _, wg)| wg * x.powi(d)).sum();
                    assert!(
                        (g - exact).abs() < 1e-14,
                        "{name} Gauss degree {d}: {g} vs {exact}"
                    );
                }
            }
        }
        exact_to(&nodes(), 22, 13, "G7/K15");
        let n = nodes11();
        exact_to(&n, 16, 9, "G5/K11");
        // … and no further: x¹⁸ is not integrated exactly.
        let k18: f64 = n.iter().map(|(x, wk, _)| wk * x.powi(18)).sum();
        assert!((k18 - 2.0 / 19.0).abs() > 1e-7);
    }
}
