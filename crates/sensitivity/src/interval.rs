//! Intervals and order statistics: the Wilson score interval of a binomial
//! fraction, sample quantiles and the standard normal quantile.

use crate::{Result, SensitivityError};

fn probability(what: &'static str, p: f64) -> Result<()> {
    if p > 0.0 && p < 1.0 {
        Ok(())
    } else {
        Err(SensitivityError::Probability { what, value: p })
    }
}

/// The standard normal quantile Φ⁻¹(p), p in (0, 1).
///
/// Acklam's rational approximation (relative error below 1.15e-9): for confidence
/// levels that is exact to every printed digit.
///
/// # Errors
/// [`SensitivityError::Probability`] outside (0, 1).
pub fn normal_quantile(p: f64) -> Result<f64> {
    probability("p", p)?;
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let low = 0.024_25;
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    Ok(if p < low {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - low {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    })
}

/// The Wilson score interval `[lo, hi]` of a fraction with `successes` out of
/// `trials` at two-sided `confidence` (e.g. 0.95). Unlike the normal
/// approximation it stays inside [0, 1] and is informative at 0 or `trials`
/// successes.
///
/// # Errors
/// [`SensitivityError::Size`] for no trials or more successes than trials,
/// [`SensitivityError::Probability`] for a confidence outside (0, 1).
pub fn wilson(successes: usize, trials: usize, confidence: f64) -> Result<(f64, f64)> {
    if trials == 0 || successes > trials {
        return Err(SensitivityError::Size {
            what: "trials",
            value: trials,
            reason: format!("needs at least one trial and at least {successes} (the successes)"),
        });
    }
    probability("confidence", confidence)?;
    let z = normal_quantile(0.5 + confidence / 2.0)?;
    let n = trials as f64;
    let p = successes as f64 / n;
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    // At 0 (or n) successes the bound is exactly 0 (or 1) in exact arithmetic
    // (centre = half); rounding leaves ~1e-18, so the bound is set after the
    // computation rather than trusted to it.
    let lo = if successes == 0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if successes == trials {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    Ok((lo, hi))
}

/// The `p`-quantile of ascending `sorted` values, p in [0, 1], by linear
/// interpolation between order statistics (Hyndman–Fan type 7, as NumPy's
/// default). `None` for an empty slice.
#[must_use]
pub fn quantile(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() || !(0.0..=1.0).contains(&p) {
        return None;
    }
    let h = (sorted.len() - 1) as f64 * p;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    Some(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
}

/// Ranks 1…n of `v`, ties sharing their average rank.
fn ranks(v: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..v.len()).collect();
    idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut r = vec![0.0; v.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && v[idx[j + 1]] == v[idx[i]] {
            j += 1;
        }
        let avg = (i + j) as f64 / 2.0 + 1.0;
        for &k in &idx[i..=j] {
            r[k] = avg;
        }
        i = j + 1;
    }
    r
}

/// Spearman's rank correlation of `x` and `y` (Pearson's on average ranks, so
/// ties — a 0/1 indicator — are handled). `None` for fewer than 3 pairs, unequal
/// lengths or a constant input.
#[must_use]
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() != y.len() || x.len() < 3 {
        return None;
    }
    let (rx, ry) = (ranks(x), ranks(y));
    let m = (x.len() as f64 + 1.0) / 2.0;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in rx.iter().zip(&ry) {
        sxy += (a - m) * (b - m);
        sxx += (a - m) * (a - m);
        syy += (b - m) * (b - m);
    }
    (sxx > 0.0 && syy > 0.0).then(|| sxy / (sxx * syy).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_quantile_matches_tables() {
        // Reference values from the inverse of erf to 16 digits; Acklam's stated
        // relative error is 1.15e-9, so 1e-8 relative is the bound.
        for (p, z) in [
            (0.975, 1.959_963_984_540_054),
            (0.995, 2.575_829_303_548_901),
            (0.5, 0.0),
            (0.841_344_746_068_543, 1.0),
            (0.001, -3.090_232_306_167_814),
        ] {
            let got = normal_quantile(p).unwrap();
            assert!(
                (got - z).abs() <= 1e-8 * z.abs().max(1.0),
                "{p}: {got} vs {z}"
            );
        }
        assert!(normal_quantile(1.0).is_err());
    }

    #[test]
    fn wilson_matches_the_closed_form_and_stays_in_range() {
        // 8 of 10 at 95 %: (p + z²/2n ± z√(p(1−p)/n + z²/4n²)) / (1 + z²/n) with
        // z = 1.959964 gives [0.4902, 0.9433] by hand (Wilson 1927). 1e-4: the
        // digits worked out.
        let (lo, hi) = wilson(8, 10, 0.95).unwrap();
        assert!(
            (lo - 0.4902).abs() < 1e-4 && (hi - 0.9433).abs() < 1e-4,
            "{lo} {hi}"
        );
        // At 0 (or n) successes the bound is exactly 0 (or 1): the closed form
        // gives centre = half there, and the bound must print as 0, not 1.7e-18.
        // The other end is z²/(n + z²) (0.1611 at n = 20, by hand; 1e-4); 1e-8:
        // the normal quantile's relative error 1.15e-9 (Acklam), doubled by z².
        let z2 = 1.959_963_984_540_054_f64.powi(2);
        for n in [1, 7, 20, 128, 1000] {
            let (lo, hi) = wilson(0, n, 0.95).unwrap();
            assert_eq!(lo.to_bits(), 0.0_f64.to_bits(), "lower bound at 0 of {n}");
            assert!((hi - z2 / (n as f64 + z2)).abs() < 1e-8, "{n}: {hi}");
            let (lo, hi) = wilson(n, n, 0.95).unwrap();
            assert_eq!(hi.to_bits(), 1.0_f64.to_bits(), "upper bound at {n} of {n}");
            assert!((lo - n as f64 / (n as f64 + z2)).abs() < 1e-8, "{n}: {lo}");
        }
        let (_, hi) = wilson(0, 20, 0.95).unwrap();
        assert!((hi - 0.1611).abs() < 1e-4, "{hi}");
        assert!(wilson(3, 2, 0.95).is_err() && wilson(0, 0, 0.95).is_err());
    }

    #[test]
    fn quantiles_interpolate_order_statistics() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        // Exact for type 7: h = 4p.
        assert!((quantile(&v, 0.5).unwrap() - 3.0).abs() < 1e-15);
        assert!((quantile(&v, 0.1).unwrap() - 1.4).abs() < 1e-15);
        assert!((quantile(&v, 1.0).unwrap() - 5.0).abs() < 1e-15);
        assert!(quantile(&[], 0.5).is_none());
    }

    #[test]
    fn spearman_is_one_for_monotone_and_handles_ties() {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        let y = [1.0, 8.0, 27.0, 64.0, 125.0];
        assert!((spearman(&x, &y).unwrap() - 1.0).abs() < 1e-15);
        let rev: Vec<f64> = y.iter().rev().copied().collect();
        assert!((spearman(&x, &rev).unwrap() + 1.0).abs() < 1e-15);
        // Indicator 0,0,1,1,1 against 1..5: ranks (1.5,1.5,4,4,4); by hand
        // Σ(rx−3)(ry−3) = 7.5, Σ(rx−3)² = 10, Σ(ry−3)² = 7.5 → 7.5/√75 = 0.86603.
        let ind = [0.0, 0.0, 1.0, 1.0, 1.0];
        assert!((spearman(&x, &ind).unwrap() - 7.5 / 75f64.sqrt()).abs() < 1e-12);
        assert!(spearman(&x, &[1.0; 5]).is_none());
    }
}
