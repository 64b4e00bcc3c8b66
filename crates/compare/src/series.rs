//! Validation of sampled histories, time windows and interpolation.
//!
//! A history is a pair of slices `t` (s, strictly increasing, finite) and `v`
//! (any unit, finite) of equal length. Every metric of this crate validates its
//! input with [`check`] and returns a typed error rather than a meaningless number.

use crate::CompareError;

/// Checks that `t` and `v` form a history with at least `need` samples.
pub fn check(what: &'static str, t: &[f64], v: &[f64], need: usize) -> Result<(), CompareError> {
    if t.len() != v.len() {
        return Err(CompareError::LengthMismatch {
            what,
            left: t.len(),
            right: v.len(),
        });
    }
    if t.len() < need {
        return Err(CompareError::TooFewSamples {
            what,
            got: t.len(),
            need,
        });
    }
    for (i, (&ti, &vi)) in t.iter().zip(v).enumerate() {
        if !ti.is_finite() {
            return Err(CompareError::NonFinite {
                what,
                field: "time",
                index: i,
            });
        }
        if !vi.is_finite() {
            return Err(CompareError::NonFinite {
                what,
                field: "value",
                index: i,
            });
        }
        if i > 0 && ti <= t[i - 1] {
            return Err(CompareError::NonIncreasingTime {
                what,
                index: i,
                t: ti,
                t_prev: t[i - 1],
            });
        }
    }
    Ok(())
}

/// Relative deviation of a step from the mean step tolerated as "uniform".
///
/// Times written to CSV with 9–12 significant digits, or accumulated as
/// `t0 + i·dt`, deviate by far less than 1e-6 of a step; a genuinely
/// non-uniform grid deviates by a sizeable fraction of it.
pub const UNIFORM_REL_TOL: f64 = 1e-6;

/// Checks that the grid is uniform and returns its step (s).
pub fn uniform_step(what: &'static str, t: &[f64]) -> Result<f64, CompareError> {
    if t.len() < 2 {
        return Err(CompareError::TooFewSamples {
            what,
            got: t.len(),
            need: 2,
        });
    }
    let nominal = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    for i in 1..t.len() {
        let step = t[i] - t[i - 1];
        if (step - nominal).abs() > UNIFORM_REL_TOL * nominal.abs() + 1e-12 {
            return Err(CompareError::NonUniformSampling {
                what,
                index: i,
                step,
                nominal,
            });
        }
    }
    Ok(nominal)
}

/// The index range `[i0, i1)` of the samples with `t0 ≤ t ≤ t1`.
///
/// Errors when `t0 > t1` or either bound is not finite. An empty range is allowed
/// (callers then get `TooFewSamples`).
pub fn window_range(t: &[f64], t0: f64, t1: f64) -> Result<(usize, usize), CompareError> {
    if !(t0.is_finite() && t1.is_finite()) || t0 > t1 {
        return Err(CompareError::InvalidOption {
            name: "window",
            reason: format!("[{t0}, {t1}] s is not an interval"),
        });
    }
    let i0 = t.partition_point(|&x| x < t0);
    let i1 = t.partition_point(|&x| x <= t1);
    Ok((i0, i1.max(i0)))
}

/// The sub-history of samples with `t0 ≤ t ≤ t1` (borrowed, no copy).
pub fn window<'a>(
    t: &'a [f64],
    v: &'a [f64],
    t0: f64,
    t1: f64,
) -> Result<(&'a [f64], &'a [f64]), CompareError> {
    if t.len() != v.len() {
        return Err(CompareError::LengthMismatch {
            what: "window",
            left: t.len(),
            right: v.len(),
        });
    }
    let (i0, i1) = window_range(t, t0, t1)?;
    Ok((&t[i0..i1], &v[i0..i1]))
}

/// Linear interpolation of the history at `x`, clamped to the end values outside it.
///
/// `t` must be strictly increasing and non-empty (checked by the callers).
pub fn interpolate(t: &[f64], v: &[f64], x: f64) -> f64 {
    let n = t.len();
    if x <= t[0] {
        return v[0];
    }
    if x >= t[n - 1] {
        return v[n - 1];
    }
    let j = t.partition_point(|&s| s <= x); // t[j-1] <= x < t[j]
    let (ta, tb) = (t[j - 1], t[j]);
    let w = (x - ta) / (tb - ta);
    v[j - 1] + w * (v[j] - v[j - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_inputs_are_named() {
        assert!(matches!(
            check("s", &[0.0, 1.0], &[1.0], 1),
            Err(CompareError::LengthMismatch {
                left: 2,
                right: 1,
                ..
            })
        ));
        assert!(matches!(
            check("s", &[0.0, 1.0, 1.0], &[1.0; 3], 1),
            Err(CompareError::NonIncreasingTime { index: 2, .. })
        ));
        assert!(matches!(
            check("s", &[0.0, 1.0], &[1.0, f64::NAN], 1),
            Err(CompareError::NonFinite {
                field: "value",
                index: 1,
                ..
            })
        ));
        assert!(matches!(
            uniform_step("s", &[0.0, 1.0, 3.0]),
            Err(CompareError::NonUniformSampling { index: 1, .. })
        ));
    }

    #[test]
    fn window_is_inclusive() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let v = [0.0, 10.0, 20.0, 30.0, 40.0];
        let (tw, vw) = window(&t, &v, 1.0, 3.0).unwrap();
        assert_eq!(tw.len(), 3);
        assert!((vw[0] - 10.0).abs() < 1e-15 && (vw[2] - 30.0).abs() < 1e-15);
        assert!(window(&t, &v, 3.0, 1.0).is_err());
    }

    #[test]
    fn interpolation_is_exact_on_lines() {
        let t = [0.0, 0.5, 2.0];
        let v = [1.0, 2.0, 5.0]; // v = 1 + 2t
        for x in [0.1, 0.5, 1.3, 1.99] {
            assert!((interpolate(&t, &v, x) - (1.0 + 2.0 * x)).abs() < 1e-14);
        }
        assert!((interpolate(&t, &v, -1.0) - 1.0).abs() < 1e-15);
        assert!((interpolate(&t, &v, 9.0) - 5.0).abs() < 1e-15);
    }
}
