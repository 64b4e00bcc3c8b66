//! Control variates: a cheap model's output as a control for an expensive one's mean.
//!
//! n paired samples (xᵢ, yᵢ) of the expensive output Y and the cheap output X at the
//! same inputs, and an independent estimate μ̂ₓ of E(X) from a large cheap-only
//! sample of size m (variance of that estimate v = s²ₓ/m). The estimator
//!
//! Ŷ = ȳ − β (x̄ − μ̂ₓ),  β = cov(x, y) / var(x) (least squares on the pairs),
//!
//! has variance ≈ s²ᵧ (1 − ρ²)/n + β² v, against s²ᵧ/n for the plain mean ȳ; the
//! variance reduction factor is their ratio, 1/((1 − ρ²) + ρ² n/m) for a control
//! whose variance is the same in both samples (→ 1/(1 − ρ²) as m → ∞). Estimating β
//! from the same pairs biases Ŷ by O(1/n), negligible against its standard error
//! for the sample sizes used here (Glasserman 2004, §4.1).

use crate::{Result, SensitivityError};

/// A control-variate estimate of a mean, with the plain mean for comparison.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ControlVariate {
    /// Ŷ = ȳ − β (x̄ − μ̂ₓ).
    pub mean: f64,
    /// Its standard error, √(s²ᵧ (1 − ρ²)/n + β² v).
    pub std_error: f64,
    /// The plain mean ȳ.
    pub plain_mean: f64,
    /// Its standard error sᵧ/√n.
    pub plain_std_error: f64,
    /// The regression coefficient β.
    pub beta: f64,
    /// The sample correlation ρ of x and y.
    pub correlation: f64,
    /// Variance reduction factor (plain variance / control-variate variance).
    pub reduction: f64,
    /// Paired samples n.
    pub pairs: usize,
}

/// Mean of `x` and the variance of that mean (s²/m), NaN-free input.
///
/// # Errors
/// [`SensitivityError::Size`] for fewer than two values,
/// [`SensitivityError::NotFinite`] for a NaN or infinite value.
pub fn mean_and_variance_of_mean(x: &[f64]) -> Result<(f64, f64)> {
    finite(x)?;
    if x.len() < 2 {
        return Err(SensitivityError::Size {
            what: "control sample",
            value: x.len(),
            reason: "needs at least 2 values".into(),
        });
    }
    let (m, v) = mean_var(x);
    Ok((m, v / x.len() as f64))
}

/// The control-variate estimate of E(Y) from the pairs (`x`, `y`) and an
/// independent estimate `mu_x` of E(X) whose variance is `var_mu_x` (0 for a known
/// mean).
///
/// # Errors
/// [`SensitivityError::Outputs`] for `x` and `y` of different lengths,
/// [`SensitivityError::Size`] for fewer than three pairs,
/// [`SensitivityError::NotFinite`] for a NaN or infinite value,
/// [`SensitivityError::NoVariance`] when x or y does not vary.
pub fn control_variate(y: &[f64], x: &[f64], mu_x: f64, var_mu_x: f64) -> Result<ControlVariate> {
    if x.len() != y.len() {
        return Err(SensitivityError::Outputs {
            got: x.len(),
            want: y.len(),
        });
    }
    if y.len() < 3 {
        return Err(SensitivityError::Size {
            what: "pairs",
            value: y.len(),
            reason: "a control variate needs at least 3 pairs".into(),
        });
    }
    finite(x)?;
    finite(y)?;
    finite(&[mu_x, var_mu_x])?;
    let n = y.len() as f64;
    let (mx, vx) = mean_var(x);
    let (my, vy) = mean_var(y);
    for v in [vx, vy] {
        if v <= 0.0 {
            return Err(SensitivityError::NoVariance { variance: v });
        }
    }
    let cxy = x
        .iter()
        .zip(y)
        .map(|(a, b)| (a - mx) * (b - my))
        .sum::<f64>()
        / (n - 1.0);
    let beta = cxy / vx;
    let rho = (cxy / (vx * vy).sqrt()).clamp(-1.0, 1.0);
    let plain_var = vy / n;
    let cv_var = vy * (1.0 - rho * rho) / n + beta * beta * var_mu_x;
    Ok(ControlVariate {
        mean: my - beta * (mx - mu_x),
        std_error: cv_var.sqrt(),
        plain_mean: my,
        plain_std_error: plain_var.sqrt(),
        beta,
        correlation: rho,
        reduction: if cv_var > 0.0 {
            plain_var / cv_var
        } else {
            f64::INFINITY
        },
        pairs: y.len(),
    })
}

fn finite(x: &[f64]) -> Result<()> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SensitivityError::NotFinite {
            index,
            value: x[index],
        }),
        None => Ok(()),
    }
}

/// Mean and unbiased variance.
fn mean_var(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / (n - 1.0);
    (m, v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt as _;
    use rand::SeedableRng as _;

    /// Y = X + 0.3 (U − ½) with X, U uniform on [0, 1): E(Y) = ½, var X = 1/12,
    /// var Y = 1.09/12, ρ² = 1/1.09, so 1/(1 − ρ²) = 1.09/0.09 = 12.11 and, with a
    /// control sample m = 10 n, 1/((1 − ρ²) + ρ²/10) = 5.74.
    fn pairs(rng: &mut rand_chacha::ChaCha8Rng, n: usize) -> (Vec<f64>, Vec<f64>) {
        let x: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
        let y = x
            .iter()
            .map(|a| a + 0.3 * (rng.random::<f64>() - 0.5))
            .collect();
        (x, y)
    }

    #[test]
    fn the_variance_reduction_is_the_closed_form_one_over_one_minus_rho_squared() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        let (n, reps) = (64, 2000);
        for (m, want) in [
            (None, 1.09 / 0.09),
            (Some(10 * n), 1.0 / (0.09 / 1.09 + 0.1 / 1.09)),
        ] {
            let (mut plain, mut cv, mut stated) = (Vec::new(), Vec::new(), 0.0);
            for _ in 0..reps {
                let (x, y) = pairs(&mut rng, n);
                let (mu, v) = match m {
                    None => (0.5, 0.0), // the known mean of X
                    Some(m) => {
                        let big: Vec<f64> = (0..m).map(|_| rng.random::<f64>()).collect();
                        mean_and_variance_of_mean(&big).unwrap()
                    }
                };
                let e = control_variate(&y, &x, mu, v).unwrap();
                plain.push(e.plain_mean);
                cv.push(e.mean);
                stated += e.reduction / reps as f64;
            }
            let (mp, vp) = mean_var(&plain);
            let (mc, vc) = mean_var(&cv);
            let measured = vp / vc;
            // The ratio of two variances over 2000 replicates has a relative
            // standard deviation of about √(4/2000) = 4.5 %: 15 % is > 3 of them.
            assert!(
                (measured / want - 1.0).abs() < 0.15,
                "{m:?}: measured {measured}, closed form {want}"
            );
            // The stated factor (from each replicate's ρ) agrees on average; its
            // O(1/n) bias at n = 64 is a few per cent, inside the same 15 %.
            assert!(
                (stated / want - 1.0).abs() < 0.15,
                "{m:?}: stated {stated}, closed form {want}"
            );
            // Both estimators are unbiased for E(Y) = ½: within 4 standard errors
            // of the mean over the replicates.
            assert!((mp - 0.5).abs() < 4.0 * (vp / reps as f64).sqrt(), "{mp}");
            assert!((mc - 0.5).abs() < 4.0 * (vc / reps as f64).sqrt(), "{mc}");
        }
    }

    #[test]
    fn an_exact_control_leaves_no_variance_and_bad_input_is_refused() {
        // Y = 2X + 1 exactly: ρ = 1, β = 2, and with the known mean ½ the estimate
        // is 2 exactly (to rounding: 1e-12).
        let x: Vec<f64> = (0..10).map(|i| f64::from(i) / 10.0).collect();
        let y: Vec<f64> = x.iter().map(|a| 2.0 * a + 1.0).collect();
        let e = control_variate(&y, &x, 0.5, 0.0).unwrap();
        assert!((e.mean - 2.0).abs() < 1e-12 && (e.beta - 2.0).abs() < 1e-12);
        assert!(e.std_error < 1e-6 && e.reduction > 1e6);
        assert!(control_variate(&y[..2], &x[..2], 0.5, 0.0).is_err());
        assert!(control_variate(&y, &x[..9], 0.5, 0.0).is_err());
        assert!(control_variate(&[1.0; 5], &x[..5], 0.5, 0.0).is_err());
        assert!(control_variate(&y, &x, f64::NAN, 0.0).is_err());
        assert!(mean_and_variance_of_mean(&[1.0]).is_err());
    }
}
