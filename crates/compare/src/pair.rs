//! Metrics of two histories of the same quantity: difference, correlation, shift.
//!
//! History `b` is linearly interpolated onto the samples of `a` that lie in the
//! common time span, so the two may come from different grids. With
//! `d(t) = b(t) − a(t)`:
//!
//! * `max_abs_diff = max |d|`, `rms_diff = √(∫d² dt / T)` (trapezoidal rule);
//! * `correlation = ∫ab dt / √(∫a² dt · ∫b² dt)` — the normalised correlation at zero
//!   lag, 1 for proportional histories, −1 for opposite ones. The means are not
//!   removed: the histories are displacements from a common equilibrium;
//! * [`time_shift`]: the lag `s` maximising the normalised cross-correlation
//!   `Σ a_i b_{i+k} / √(Σ a_i² Σ b_{i+k}²)` over the pairs that overlap, refined by a
//!   parabola through the best lag and its neighbours. Positive `s` means `b` lags
//!   `a`: `b(t) ≈ a(t − s)`.

use serde::Serialize;

use crate::{CompareError, series};

/// Differences of history `b` from history `a` over their common time span.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Difference {
    /// Largest `|b − a|` (unit of the histories).
    pub max_abs_diff: f64,
    /// Time of the largest difference (s).
    pub t_max_abs_diff: f64,
    /// RMS of `b − a` over the common span (unit of the histories).
    pub rms_diff: f64,
    /// `rms_diff / rms(a)`; `None` when `a` is zero.
    pub rel_rms_diff: Option<f64>,
    /// Normalised correlation at zero lag in [−1, 1]; `None` when either is zero.
    pub correlation: Option<f64>,
    /// Start of the common span (s).
    pub t_start: f64,
    /// End of the common span (s).
    pub t_end: f64,
    /// Samples of `a` used.
    pub samples: usize,
}

fn overlap(
    ta: &[f64],
    a: &[f64],
    tb: &[f64],
    b: &[f64],
) -> Result<(usize, usize, Vec<f64>), CompareError> {
    series::check("history a", ta, a, 2)?;
    series::check("history b", tb, b, 2)?;
    let (t0, t1) = (ta[0].max(tb[0]), ta[ta.len() - 1].min(tb[tb.len() - 1]));
    let no = CompareError::NoOverlap {
        a0: ta[0],
        a1: ta[ta.len() - 1],
        b0: tb[0],
        b1: tb[tb.len() - 1],
    };
    if t0 >= t1 {
        return Err(no);
    }
    let (i0, i1) = series::window_range(ta, t0, t1)?;
    if i1 - i0 < 2 {
        return Err(no);
    }
    let bi = ta[i0..i1]
        .iter()
        .map(|&x| series::interpolate(tb, b, x))
        .collect();
    Ok((i0, i1, bi))
}

/// Difference metrics of `b` against `a`.
pub fn difference(
    ta: &[f64],
    a: &[f64],
    tb: &[f64],
    b: &[f64],
) -> Result<Difference, CompareError> {
    let (i0, i1, bi) = overlap(ta, a, tb, b)?;
    let t = &ta[i0..i1];
    let a = &a[i0..i1];
    let (mut imax, mut dmax) = (0, -1.0);
    for i in 0..t.len() {
        let d = (bi[i] - a[i]).abs();
        if d > dmax {
            dmax = d;
            imax = i;
        }
    }
    let trap = |f: &dyn Fn(usize) -> f64| {
        (1..t.len())
            .map(|i| 0.5 * (f(i) + f(i - 1)) * (t[i] - t[i - 1]))
            .sum::<f64>()
    };
    let span = t[t.len() - 1] - t[0];
    let dd = trap(&|i| (bi[i] - a[i]).powi(2));
    let aa = trap(&|i| a[i] * a[i]);
    let bb = trap(&|i| bi[i] * bi[i]);
    let ab = trap(&|i| a[i] * bi[i]);
    let rms_diff = (dd / span).sqrt();
    Ok(Difference {
        max_abs_diff: dmax,
        t_max_abs_diff: t[imax],
        rms_diff,
        rel_rms_diff: (aa > 0.0).then(|| rms_diff / (aa / span).sqrt()),
        correlation: (aa > 0.0 && bb > 0.0).then(|| (ab / (aa * bb).sqrt()).clamp(-1.0, 1.0)),
        t_start: t[0],
        t_end: t[t.len() - 1],
        samples: t.len(),
    })
}

/// Time shift of `b` relative to `a` by cross-correlation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimeShift {
    /// Shift `s` (s) with `b(t) ≈ a(t − s)`; positive when `b` lags.
    pub shift: f64,
    /// Normalised cross-correlation at the best integer lag.
    pub correlation: f64,
}

/// Time shift of `b` against `a`, searched within `|s| ≤ max_lag` (s).
///
/// `a` must be uniformly sampled; `b` is interpolated onto its grid.
pub fn time_shift(
    ta: &[f64],
    a: &[f64],
    tb: &[f64],
    b: &[f64],
    max_lag: f64,
) -> Result<TimeShift, CompareError> {
    if !(max_lag >= 0.0 && max_lag.is_finite()) {
        return Err(CompareError::InvalidOption {
            name: "max_lag",
            reason: format!("{max_lag} s is not a non-negative duration"),
        });
    }
    let (i0, i1, bi) = overlap(ta, a, tb, b)?;
    let dt = series::uniform_step("history a", &ta[i0..i1])?;
    let a = &a[i0..i1];
    let n = a.len();
    let lmax = ((max_lag / dt).floor() as usize).min(n.saturating_sub(2));
    let ncc = |k: isize| -> f64 {
        let (mut s, mut saa, mut sbb) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let j = i as isize + k;
            if j < 0 || j >= n as isize {
                continue;
            }
            let (x, y) = (a[i], bi[j as usize]);
            s += x * y;
            saa += x * x;
            sbb += y * y;
        }
        if saa > 0.0 && sbb > 0.0 {
            s / (saa * sbb).sqrt()
        } else {
            f64::NEG_INFINITY
        }
    };
    let c: Vec<f64> = (-(lmax as isize)..=lmax as isize).map(ncc).collect();
    refine_shift(&c, lmax, dt)
}

/// The best lag of the normalised cross-correlations `c` (lags −`lmax` … `lmax`,
/// spacing `dt`), refined by a parabola through it and its neighbours.
pub(crate) fn refine_shift(c: &[f64], lmax: usize, dt: f64) -> Result<TimeShift, CompareError> {
    let (ib, &cb) = c
        .iter()
        .enumerate()
        .max_by(|x, y| x.1.total_cmp(y.1))
        .ok_or(CompareError::ZeroSignal { what: "time shift" })?;
    if !cb.is_finite() {
        return Err(CompareError::ZeroSignal { what: "time shift" });
    }
    let mut k = ib as f64 - lmax as f64;
    if ib > 0 && ib + 1 < c.len() && c[ib - 1].is_finite() && c[ib + 1].is_finite() {
        let den = c[ib - 1] - 2.0 * cb + c[ib + 1];
        if den < 0.0 {
            k += (0.5 * (c[ib - 1] - c[ib + 1]) / den).clamp(-0.5, 0.5);
        }
    }
    Ok(TimeShift {
        shift: k * dt,
        correlation: cb,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn pulse(x: f64) -> f64 {
        // a decaying 2 Hz oscillation starting smoothly at t = 1 s
        if x < 1.0 {
            0.0
        } else {
            let s = x - 1.0;
            (1.0 - (-20.0 * s * s).exp()) * (-1.5 * s).exp() * (2.0 * PI * 2.0 * s).sin()
        }
    }

    #[test]
    fn a_shifted_copy_gives_the_shift() {
        let t: Vec<f64> = (0..=5000).map(|i| i as f64 * 1e-3).collect();
        let a: Vec<f64> = t.iter().map(|&x| pulse(x)).collect();
        for s in [0.0123, -0.0371, 0.0, 0.2004] {
            let b: Vec<f64> = t.iter().map(|&x| pulse(x - s)).collect();
            let ts = time_shift(&t, &a, &t, &b, 0.5).unwrap();
            // The parabola through the correlation peak is accurate to a small fraction
            // of the 1 ms step for this smooth 2 Hz signal; 5e-5 s = 5 % of a step.
            assert!((ts.shift - s).abs() < 5e-5, "{s}: {}", ts.shift);
            assert!(ts.correlation > 0.999);
        }
    }

    #[test]
    fn identical_and_scaled_histories() {
        let t: Vec<f64> = (0..=1000).map(|i| i as f64 * 1e-3).collect();
        let a: Vec<f64> = t.iter().map(|&x| (2.0 * PI * x).sin()).collect();
        let b: Vec<f64> = a.iter().map(|x| 1.1 * x).collect();
        let d = difference(&t, &a, &t, &b).unwrap();
        // d = 0.1 a: max 0.1 at the crest, rms 0.1/√2, rel 0.1, correlation 1
        assert!((d.max_abs_diff - 0.1).abs() < 1e-12);
        assert!((d.rms_diff - 0.1 / 2f64.sqrt()).abs() < 1e-12);
        assert!((d.rel_rms_diff.unwrap() - 0.1).abs() < 1e-12);
        assert!((d.correlation.unwrap() - 1.0).abs() < 1e-12);
        let neg: Vec<f64> = a.iter().map(|x| -x).collect();
        assert!((difference(&t, &a, &t, &neg).unwrap().correlation.unwrap() + 1.0).abs() < 1e-12);
    }

    #[test]
    fn different_grids_are_interpolated() {
        // b on a coarser grid of the same straight line: interpolation is exact.
        let ta: Vec<f64> = (0..=100).map(|i| i as f64 * 0.01).collect();
        let a: Vec<f64> = ta.iter().map(|&x| 2.0 * x).collect();
        let tb: Vec<f64> = (0..=13).map(|i| -0.1 + i as f64 * 0.1).collect();
        let b: Vec<f64> = tb.iter().map(|&x| 2.0 * x).collect();
        let d = difference(&ta, &a, &tb, &b).unwrap();
        assert!(d.max_abs_diff < 1e-12);
        assert_eq!(d.samples, 101);
    }

    #[test]
    fn disjoint_histories_are_an_error() {
        let ta = [0.0, 1.0];
        let tb = [2.0, 3.0];
        assert!(matches!(
            difference(&ta, &[0.0, 1.0], &tb, &[0.0, 1.0]),
            Err(CompareError::NoOverlap { .. })
        ));
        assert!(matches!(
            difference(&ta, &[0.0, 1.0], &ta, &[0.0]),
            Err(CompareError::LengthMismatch { .. })
        ));
    }
}
