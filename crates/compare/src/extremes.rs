//! Extremes of a history: largest and smallest sample, their times, and the
//! peak-to-peak range, over the whole history or a time window.
//!
//! The values are the sampled ones (no interpolation between samples), so they
//! are reproducible bit for bit from a CSV file. At sample rate `f_s` a sinusoid of
//! frequency `f` is under-read by at most `1 − cos(π f / f_s)`, about 0.05 % for a
//! 10 Hz axle hop sampled at 1 kHz.

use serde::Serialize;

use crate::{CompareError, series};

/// Extremes of a history (units of the values; times in s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Extremes {
    /// Largest sample.
    pub max: f64,
    /// Time of the largest sample (the first one if it repeats).
    pub t_max: f64,
    /// Smallest sample.
    pub min: f64,
    /// Time of the smallest sample (the first one if it repeats).
    pub t_min: f64,
    /// `max − min` (≥ 0).
    pub peak_to_peak: f64,
}

impl Extremes {
    /// The larger of `|max|` and `|min|`.
    pub fn max_abs(&self) -> f64 {
        self.max.abs().max(self.min.abs())
    }
}

/// Extremes of the whole history.
pub fn extremes(t: &[f64], v: &[f64]) -> Result<Extremes, CompareError> {
    series::check("extremes", t, v, 1)?;
    let (mut imax, mut imin) = (0, 0);
    for i in 1..v.len() {
        if v[i] > v[imax] {
            imax = i;
        }
        if v[i] < v[imin] {
            imin = i;
        }
    }
    Ok(Extremes {
        max: v[imax],
        t_max: t[imax],
        min: v[imin],
        t_min: t[imin],
        peak_to_peak: v[imax] - v[imin],
    })
}

/// Extremes of the samples with `t0 ≤ t ≤ t1`.
pub fn extremes_in(t: &[f64], v: &[f64], t0: f64, t1: f64) -> Result<Extremes, CompareError> {
    let (tw, vw) = series::window(t, v, t0, t1)?;
    extremes(tw, vw)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sine_extremes_and_times() {
        // 2 Hz sine of amplitude 3, sampled at 1 kHz: the samples include the exact
        // crest t = 0.125 s and trough t = 0.375 s, so max and min are exact to rounding.
        let t: Vec<f64> = (0..=1000).map(|i| i as f64 * 1e-3).collect();
        let v: Vec<f64> = t
            .iter()
            .map(|&x| 3.0 * (2.0 * std::f64::consts::PI * 2.0 * x).sin())
            .collect();
        let e = extremes(&t, &v).unwrap();
        assert!((e.max - 3.0).abs() < 1e-12);
        assert!((e.min + 3.0).abs() < 1e-12);
        assert!((e.t_max - 0.125).abs() < 1e-12);
        assert!((e.t_min - 0.375).abs() < 1e-12);
        assert!((e.peak_to_peak - 6.0).abs() < 1e-12);
        // In the second half second only the second crest and trough count.
        let w = extremes_in(&t, &v, 0.5, 1.0).unwrap();
        assert!((w.t_max - 0.625).abs() < 1e-12 && (w.t_min - 0.875).abs() < 1e-12);
    }

    #[test]
    fn empty_window_is_an_error() {
        let t = [0.0, 1.0];
        let v = [0.0, 1.0];
        assert!(matches!(
            extremes_in(&t, &v, 0.2, 0.8),
            Err(CompareError::TooFewSamples { got: 0, .. })
        ));
    }
}
