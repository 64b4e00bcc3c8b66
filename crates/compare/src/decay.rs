//! Decay of a free response: peaks, logarithmic decrement, exponential envelope
//! and settling time.
//!
//! For a damped sinusoid `x(t) = A·e^{−ζωt}·sin(ω_d t + φ)`, `ω_d = ω√(1−ζ²)`,
//! the extrema are spaced exactly `T_d/2 = π/ω_d` apart and all sit on the curve
//! `±A√(1−ζ²)·e^{−ζωt}`. Hence
//!
//! * the logarithmic decrement of successive maxima `δ = ln(x_i / x_{i+1})` is
//!   exactly `ζω·T_d = 2πζ/√(1−ζ²)`, and `ζ = δ/√(4π² + δ²)`;
//! * a least-squares line through `ln|x_peak|` against the peak times has slope
//!   exactly `−ζω` — the envelope rate `σ` reported by [`envelope`].
//!
//! Peaks of a sampled history are located by a parabola through the three samples
//! around each discrete extremum (vertex time and value), which makes their
//! times and values accurate to `O(h³)` rather than `O(h)`.
//!
//! Values are taken relative to a `baseline` (0 for displacements from static
//! equilibrium). Peaks smaller than `floor_rel` times the largest peak in the
//! window are ignored: they are numerical noise or a different, negligible mode.

use serde::Serialize;

use crate::{CompareError, series};

/// Polarity of a peak.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PeakKind {
    /// A local maximum.
    Max,
    /// A local minimum.
    Min,
}

/// A local extremum, refined by a parabola through the neighbouring samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    /// Time of the vertex (s).
    pub t: f64,
    /// Value at the vertex, relative to the baseline (unit of the history).
    pub value: f64,
    /// Maximum or minimum.
    pub kind: PeakKind,
}

/// Where and how peaks are looked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecayOptions {
    /// Start of the window (s); use `f64::NEG_INFINITY` for the whole history.
    pub t_start: f64,
    /// End of the window (s); use `f64::INFINITY` for the whole history.
    pub t_end: f64,
    /// Level the response decays to (unit of the history; 0 for displacements
    /// from equilibrium).
    pub baseline: f64,
    /// Peaks with `|value| < floor_rel · max |value|` are ignored; in [0, 1).
    pub floor_rel: f64,
}

impl Default for DecayOptions {
    /// Whole history, baseline 0, 1 % noise floor.
    fn default() -> Self {
        Self {
            t_start: f64::NEG_INFINITY,
            t_end: f64::INFINITY,
            baseline: 0.0,
            floor_rel: 0.01,
        }
    }
}

impl DecayOptions {
    /// These options restricted to the window `[t_start, t_end]` (s).
    #[must_use]
    pub fn window(mut self, t_start: f64, t_end: f64) -> Self {
        self.t_start = t_start;
        self.t_end = t_end;
        self
    }

    /// These options with another noise floor (fraction of the largest peak).
    #[must_use]
    pub fn floor_rel(mut self, floor_rel: f64) -> Self {
        self.floor_rel = floor_rel;
        self
    }

    /// These options with another baseline.
    #[must_use]
    pub fn baseline(mut self, baseline: f64) -> Self {
        self.baseline = baseline;
        self
    }

    fn validate(&self) -> Result<(), CompareError> {
        if !(0.0..1.0).contains(&self.floor_rel) {
            return Err(CompareError::InvalidOption {
                name: "floor_rel",
                reason: format!("{} is not in [0, 1)", self.floor_rel),
            });
        }
        if !self.baseline.is_finite() {
            return Err(CompareError::InvalidOption {
                name: "baseline",
                reason: "not finite".into(),
            });
        }
        if self.t_start.is_nan() || self.t_end.is_nan() || self.t_start > self.t_end {
            return Err(CompareError::InvalidOption {
                name: "window",
                reason: format!("[{}, {}] s is not an interval", self.t_start, self.t_end),
            });
        }
        Ok(())
    }
}

/// Vertex of the parabola through three points, as (x, y); `None` if they are collinear.
fn vertex(x: [f64; 3], y: [f64; 3]) -> Option<(f64, f64)> {
    let (a, b) = (x[0] - x[1], x[2] - x[1]);
    let (ya, yb) = (y[0] - y[1], y[2] - y[1]);
    let det = a * b * (b - a);
    let c1 = (ya * b * b - yb * a * a) / det;
    let c2 = (yb * a - ya * b) / det;
    if c2 == 0.0 || !c2.is_finite() {
        return None;
    }
    let xv = (-c1 / (2.0 * c2)).clamp(a, b);
    Some((x[1] + xv, y[1] + c1 * xv + c2 * xv * xv))
}

/// All local extrema of `v − baseline` inside the window, parabola-refined, in time
/// order, without the noise-floor filter. Plateaus count once, at their first sample.
pub fn peaks(t: &[f64], v: &[f64], opts: &DecayOptions) -> Result<Vec<Peak>, CompareError> {
    opts.validate()?;
    series::check("peaks", t, v, 3)?;
    let t0 = opts.t_start.max(t[0]);
    let t1 = opts.t_end.min(t[t.len() - 1]);
    let (i0, i1) = series::window_range(t, t0, t1)?;
    let mut out = Vec::new();
    let b = opts.baseline;
    let mut i = i0.max(1);
    while i + 1 < i1.min(t.len()) {
        let prev = v[i - 1];
        // skip over a plateau to the first different sample after it
        let mut j = i;
        while j + 1 < t.len() && v[j + 1] == v[i] {
            j += 1;
        }
        if j + 1 >= t.len() {
            break;
        }
        let next = v[j + 1];
        let kind = if v[i] > prev && v[i] > next {
            Some(PeakKind::Max)
        } else if v[i] < prev && v[i] < next {
            Some(PeakKind::Min)
        } else {
            None
        };
        if let Some(kind) = kind {
            let (tp, vp) = if j == i {
                vertex([t[i - 1], t[i], t[i + 1]], [v[i - 1], v[i], v[i + 1]])
                    .unwrap_or((t[i], v[i]))
            } else {
                (0.5 * (t[i] + t[j]), v[i])
            };
            out.push(Peak {
                t: tp,
                value: vp - b,
                kind,
            });
        }
        i = j + 1;
    }
    Ok(out)
}

/// The extrema above the noise floor whose value is on the side of their kind
/// (maxima above the baseline, minima below): the oscillation peaks.
pub fn significant_peaks(
    t: &[f64],
    v: &[f64],
    opts: &DecayOptions,
) -> Result<Vec<Peak>, CompareError> {
    let all = peaks(t, v, opts)?;
    let largest = all.iter().fold(0.0_f64, |m, p| m.max(p.value.abs()));
    let floor = opts.floor_rel * largest;
    Ok(all
        .into_iter()
        .filter(|p| match p.kind {
            PeakKind::Max => p.value > 0.0 && p.value >= floor,
            PeakKind::Min => p.value < 0.0 && -p.value >= floor,
        })
        .collect())
}

/// Logarithmic decrement of a decaying oscillation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LogDecrement {
    /// `δ = ln(p_0/p_n)/n` over the `n + 1` successive peaks of one polarity (–).
    pub delta: f64,
    /// Equivalent damping ratio `ζ = δ/√(4π² + δ²)` (–).
    pub zeta: f64,
    /// Mean time between the peaks used (s): the damped period.
    pub period: f64,
    /// Number of peaks used (n + 1 ≥ 2).
    pub peaks: usize,
    /// Polarity used: the one with more significant peaks (maxima on a tie).
    pub kind: PeakKind,
}

/// Logarithmic decrement over successive significant peaks of one polarity.
///
/// Uses the maxima above the baseline or the minima below it, whichever are more
/// numerous (maxima on a tie); needs at least two of them.
pub fn log_decrement(
    t: &[f64],
    v: &[f64],
    opts: &DecayOptions,
) -> Result<LogDecrement, CompareError> {
    let p = significant_peaks(t, v, opts)?;
    let maxima: Vec<&Peak> = p.iter().filter(|p| p.kind == PeakKind::Max).collect();
    let minima: Vec<&Peak> = p.iter().filter(|p| p.kind == PeakKind::Min).collect();
    let (used, kind) = if maxima.len() >= minima.len() {
        (maxima, PeakKind::Max)
    } else {
        (minima, PeakKind::Min)
    };
    if used.len() < 2 {
        return Err(CompareError::TooFewPeaks {
            what: "logarithmic decrement",
            got: used.len(),
            need: 2,
        });
    }
    let n = used.len() - 1;
    let (first, last) = (used[0], used[n]);
    let delta = (first.value.abs() / last.value.abs()).ln() / n as f64;
    let zeta = delta / (4.0 * std::f64::consts::PI.powi(2) + delta * delta).sqrt();
    Ok(LogDecrement {
        delta,
        zeta,
        period: (last.t - first.t) / n as f64,
        peaks: n + 1,
        kind,
    })
}

/// Exponential envelope `|x_peak| ≈ A·e^{−σ (t − t_0)}` fitted to the peaks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Envelope {
    /// Decay rate σ (1/s); positive when the response decays.
    pub rate: f64,
    /// Fitted amplitude at the first peak time `t0` (unit of the history).
    pub amplitude: f64,
    /// Time of the first peak used (s).
    pub t0: f64,
    /// Coefficient of determination of the fit of `ln|x_peak|` (1 for a pure exponential).
    pub r_squared: f64,
    /// Number of peaks used (≥ 3).
    pub peaks: usize,
}

/// Least-squares fit of `ln|peak|` against time over all significant peaks
/// (both polarities); needs at least three of them.
pub fn envelope(t: &[f64], v: &[f64], opts: &DecayOptions) -> Result<Envelope, CompareError> {
    let p = significant_peaks(t, v, opts)?;
    if p.len() < 3 {
        return Err(CompareError::TooFewPeaks {
            what: "envelope fit",
            got: p.len(),
            need: 3,
        });
    }
    let t0 = p[0].t;
    let n = p.len() as f64;
    let xs: Vec<f64> = p.iter().map(|q| q.t - t0).collect();
    let ys: Vec<f64> = p.iter().map(|q| q.value.abs().ln()).collect();
    let mx = xs.iter().sum::<f64>() / n;
    let my = ys.iter().sum::<f64>() / n;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for (x, y) in xs.iter().zip(&ys) {
        sxx += (x - mx) * (x - mx);
        sxy += (x - mx) * (y - my);
        syy += (y - my) * (y - my);
    }
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let r_squared = if syy > 0.0 {
        (sxy * sxy / (sxx * syy)).min(1.0)
    } else {
        1.0
    };
    Ok(Envelope {
        rate: -slope,
        amplitude: intercept.exp(),
        t0,
        r_squared,
        peaks: p.len(),
    })
}

/// Time (s, absolute) from which on the history stays within `target ± band`,
/// looking only at samples with `t ≥ t_from`.
///
/// The crossing into the band is located by linear interpolation between the last
/// sample outside and the first inside. `Ok(None)` if the last sample is outside the
/// band; the first sample time at or after `t_from` if the history never leaves it.
pub fn settling_time(
    t: &[f64],
    v: &[f64],
    target: f64,
    band: f64,
    t_from: f64,
) -> Result<Option<f64>, CompareError> {
    series::check("settling time", t, v, 1)?;
    if !(band > 0.0 && band.is_finite()) {
        return Err(CompareError::InvalidOption {
            name: "band",
            reason: format!("{band} is not a positive finite width"),
        });
    }
    if !target.is_finite() || t_from.is_nan() {
        return Err(CompareError::InvalidOption {
            name: "target",
            reason: "target and t_from must be finite".into(),
        });
    }
    let i0 = t.partition_point(|&x| x < t_from);
    if i0 >= t.len() {
        return Err(CompareError::TooFewSamples {
            what: "settling time",
            got: 0,
            need: 1,
        });
    }
    let dev = |i: usize| (v[i] - target).abs();
    let Some(last_out) = (i0..t.len()).rev().find(|&i| dev(i) > band) else {
        return Ok(Some(t[i0]));
    };
    if last_out + 1 == t.len() {
        return Ok(None);
    }
    let (da, db) = (dev(last_out), dev(last_out + 1));
    let w = if da > db {
        (da - band) / (da - db)
    } else {
        1.0
    };
    Ok(Some(t[last_out] + w * (t[last_out + 1] - t[last_out])))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn damped(zeta: f64, f: f64, fs: f64, t_end: f64) -> (Vec<f64>, Vec<f64>) {
        let w = 2.0 * PI * f;
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let n = (t_end * fs) as usize;
        let t: Vec<f64> = (0..=n).map(|i| i as f64 / fs).collect();
        let v = t
            .iter()
            .map(|&x| 0.05 * (-zeta * w * x).exp() * (wd * x + 0.3).sin())
            .collect();
        (t, v)
    }

    #[test]
    fn damped_sinusoid_decrement_is_exact() {
        for &(zeta, f) in &[(0.02, 1.3), (0.1, 1.0), (0.3, 9.0), (0.05, 10.0)] {
            let (t, v) = damped(zeta, f, 1000.0, 4.0);
            let d = log_decrement(&t, &v, &DecayOptions::default()).unwrap();
            let exact = 2.0 * PI * zeta / (1.0 - zeta * zeta).sqrt();
            // Parabolic peak refinement leaves a relative error of order (2πf/fs)²·ζ
            // in each peak value, below 1e-3 of δ for f ≤ 10 Hz at 1 kHz.
            assert!(
                (d.delta - exact).abs() < 1e-3 * exact,
                "ζ {zeta} f {f}: δ {} vs {exact}",
                d.delta
            );
            assert!((d.zeta - zeta).abs() < 1e-3 * zeta);
            let td = 1.0 / (f * (1.0 - zeta * zeta).sqrt());
            // Peak times are O(h³)-accurate: 1e-4 of a period is generous.
            assert!(
                (d.period - td).abs() < 1e-4 * td,
                "period {} vs {td}",
                d.period
            );
        }
    }

    #[test]
    fn envelope_rate_is_zeta_omega() {
        for &(zeta, f) in &[(0.02, 1.3), (0.1, 1.0), (0.25, 8.0)] {
            let (t, v) = damped(zeta, f, 1000.0, 4.0);
            let e = envelope(&t, &v, &DecayOptions::default()).unwrap();
            let exact = zeta * 2.0 * PI * f;
            // Same peak-value accuracy as the decrement test.
            assert!(
                (e.rate - exact).abs() < 2e-3 * exact,
                "ζ {zeta}: σ {} vs {exact}",
                e.rate
            );
            assert!(e.r_squared > 0.9999);
            // The fitted amplitude is A√(1−ζ²)·e^{−σ t0}.
            let a = 0.05 * (1.0 - zeta * zeta).sqrt() * (-exact * e.t0).exp();
            assert!((e.amplitude - a).abs() < 2e-3 * a);
        }
    }

    #[test]
    fn parabolic_vertex_is_exact_on_a_parabola() {
        let x = [0.1, 0.25, 0.45]; // non-uniform
        let y = x.map(|s: f64| 2.0 - 3.0 * (s - 0.3) * (s - 0.3));
        let (xv, yv) = vertex(x, y).unwrap();
        assert!((xv - 0.3).abs() < 1e-12 && (yv - 2.0).abs() < 1e-12);
    }

    #[test]
    fn too_few_peaks_is_typed() {
        let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
        let v: Vec<f64> = t.iter().map(|&x| (-x).exp()).collect(); // monotone
        assert!(matches!(
            log_decrement(&t, &v, &DecayOptions::default()),
            Err(CompareError::TooFewPeaks { got: 0, .. })
        ));
        assert!(matches!(
            envelope(&t, &v, &DecayOptions::default()),
            Err(CompareError::TooFewPeaks { .. })
        ));
    }

    #[test]
    fn floor_drops_the_small_late_peaks() {
        // ζ = 0.1 at 1 Hz decays by e^{-0.628 t}: over 6 s the last peaks fall to ~2 %
        // of the first, so a 5 % floor must drop some and keep only peaks above it.
        let (t, v) = damped(0.1, 1.0, 1000.0, 6.0);
        let all = significant_peaks(&t, &v, &DecayOptions::default().floor_rel(0.0)).unwrap();
        let opts = DecayOptions::default().floor_rel(0.05);
        let kept = significant_peaks(&t, &v, &opts).unwrap();
        let largest = all.iter().fold(0.0_f64, |m, p| m.max(p.value.abs()));
        assert!(kept.len() < all.len());
        assert!(kept.iter().all(|p| p.value.abs() >= 0.05 * largest));
        // the decrement is unaffected by which peaks are used (the decay is exponential)
        let d = log_decrement(&t, &v, &opts).unwrap();
        let exact = 2.0 * PI * 0.1 / (1.0 - 0.01_f64).sqrt();
        // as in damped_sinusoid_decrement_is_exact
        assert!((d.delta - exact).abs() < 1e-3 * exact, "{}", d.delta);
    }

    #[test]
    fn settling_of_an_exponential() {
        // v = e^{−2t} enters the band 0 ± 0.01 at t = ln(100)/2.
        let t: Vec<f64> = (0..=4000).map(|i| i as f64 * 1e-3).collect();
        let v: Vec<f64> = t.iter().map(|&x| (-2.0 * x).exp()).collect();
        let ts = settling_time(&t, &v, 0.0, 0.01, 0.0).unwrap().unwrap();
        let exact = (100.0_f64).ln() / 2.0;
        // Linear interpolation of a convex curve over one 1 ms step: error < h²·|v''|/8/|v'| ≈ 1e-7 s.
        assert!((ts - exact).abs() < 1e-6, "{ts} vs {exact}");
        // Never settles into a band tighter than the last value.
        assert_eq!(settling_time(&t, &v, 0.0, 1e-5, 0.0).unwrap(), None);
        // Starting inside the band: settled at once.
        let s = settling_time(&t, &v, 0.0, 0.01, 3.0).unwrap().unwrap();
        assert!((s - 3.0).abs() < 1e-12);
        assert!(settling_time(&t, &v, 0.0, -1.0, 0.0).is_err());
    }
}
