//! Gauss–Kronrod 7/15 nodes and weights (QUADPACK `qk15`) on [−1, 1].
//! The constants are quoted with QUADPACK's digits; f64 rounds them.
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
        // K15 is exact to degree 22, G7 to degree 13: ∫x^d = 2/(d+1) for even d, 0 odd.
        // Tolerance 1e-14: sums of 15 terms of size ≤ 1, a few ε each.
        let n = nodes();
        for d in 0..=22 {
            let exact = if d % 2 == 0 {
                2.0 / (d as f64 + 1.0)
            } else {
                0.0
            };
            let k: f64 = n.iter().map(|(x, wk, _)| wk * x.powi(d)).sum();
            assert!(
                (k - exact).abs() < 1e-14,
                "Kronrod degree {d}: {k} vs {exact}"
            );
            if d <= 13 {
                let g: f64 = n.iter().map(|(x, _, wg)| wg * x.powi(d)).sum();
                assert!(
                    (g - exact).abs() < 1e-14,
                    "Gauss degree {d}: {g} vs {exact}"
                );
            }
        }
    }
}
