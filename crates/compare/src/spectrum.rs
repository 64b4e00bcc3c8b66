//! Mean square measures and the dominant frequency of a history.
//!
//! * [`rms`] is the time average `√(∫v² dt / T)` by the trapezoidal rule, valid on
//!   any strictly increasing grid; on a uniform grid over whole periods of a
//!   sinusoid it is exactly `A/√2`.
//! * [`dominant_frequency`] needs a uniform grid. It removes the mean, applies a
//!   Hann window, zero-pads to a power of two at least four times the length, takes
//!   a radix-2 FFT and refines the largest magnitude bin by a parabola through the
//!   logarithms of it and its two neighbours (exact for a Gaussian peak and within
//!   a few hundredths of a bin for the Hann main lobe).

use serde::Serialize;

use crate::{CompareError, series};

/// Root mean square over time (trapezoidal rule), unit of the history.
pub fn rms(t: &[f64], v: &[f64]) -> Result<f64, CompareError> {
    series::check("rms", t, v, 2)?;
    let mut acc = 0.0;
    for i in 1..t.len() {
        acc += 0.5 * (v[i] * v[i] + v[i - 1] * v[i - 1]) * (t[i] - t[i - 1]);
    }
    Ok((acc / (t[t.len() - 1] - t[0])).sqrt())
}

/// Time average (trapezoidal rule), unit of the history.
pub fn mean(t: &[f64], v: &[f64]) -> Result<f64, CompareError> {
    series::check("mean", t, v, 2)?;
    let mut acc = 0.0;
    for i in 1..t.len() {
        acc += 0.5 * (v[i] + v[i - 1]) * (t[i] - t[i - 1]);
    }
    Ok(acc / (t[t.len() - 1] - t[0]))
}

/// The dominant frequency of a history.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DominantFrequency {
    /// Refined frequency of the spectral peak (Hz).
    pub frequency_hz: f64,
    /// Spacing of the zero-padded FFT bins (Hz).
    pub bin_hz: f64,
    /// Fourier resolution of the record, `1/T` (Hz).
    pub resolution_hz: f64,
}

/// In-place iterative radix-2 FFT of `re + i·im` (length a power of two).
pub(crate) fn fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    debug_assert!(n.is_power_of_two() && im.len() == n);
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let ang = -2.0 * std::f64::consts::PI / len as f64;
        let (wr, wi) = (ang.cos(), ang.sin());
        for start in (0..n).step_by(len) {
            let (mut cr, mut ci) = (1.0, 0.0);
            for k in 0..len / 2 {
                let a = start + k;
                let b = a + len / 2;
                let tr = re[b] * cr - im[b] * ci;
                let ti = re[b] * ci + im[b] * cr;
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
                let nr = cr * wr - ci * wi;
                ci = cr * wi + ci * wr;
                cr = nr;
            }
        }
        len <<= 1;
    }
}

/// Frequency of the largest spectral peak with `f_min ≤ f ≤ f_max` (Hz, `f_min > 0`
/// excludes the mean), on a uniform grid of at least 8 samples.
pub fn dominant_frequency(
    t: &[f64],
    v: &[f64],
    f_min: f64,
    f_max: f64,
) -> Result<DominantFrequency, CompareError> {
    series::check("dominant frequency", t, v, 8)?;
    let dt = series::uniform_step("dominant frequency", t)?;
    if !(f_min >= 0.0 && f_max > f_min) {
        return Err(CompareError::InvalidOption {
            name: "frequency band",
            reason: format!("[{f_min}, {f_max}] Hz is not a band"),
        });
    }
    let n = v.len();
    let m = v.iter().sum::<f64>() / n as f64;
    let size = (4 * n).next_power_of_two();
    let mut re = vec![0.0; size];
    let mut im = vec![0.0; size];
    for i in 0..n {
        let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos();
        re[i] = (v[i] - m) * w;
    }
    fft(&mut re, &mut im);
    let bin = 1.0 / (size as f64 * dt);
    let mag: Vec<f64> = (0..=size / 2)
        .map(|k| (re[k] * re[k] + im[k] * im[k]).sqrt())
        .collect();
    let k0 = ((f_min / bin).ceil() as usize).max(1);
    let k1 = ((f_max / bin).floor() as usize).min(size / 2);
    if k0 > k1 {
        return Err(CompareError::InvalidOption {
            name: "frequency band",
            reason: format!("[{f_min}, {f_max}] Hz holds no FFT bin (spacing {bin} Hz)"),
        });
    }
    let kmax = (k0..=k1)
        .max_by(|&a, &b| mag[a].total_cmp(&mag[b]))
        .unwrap_or(k0);
    if mag[kmax] == 0.0 {
        return Err(CompareError::ZeroSignal {
            what: "dominant frequency",
        });
    }
    let mut k = kmax as f64;
    if kmax >= 1 && kmax < size / 2 && mag[kmax - 1] > 0.0 && mag[kmax + 1] > 0.0 {
        let (a, b, c) = (mag[kmax - 1].ln(), mag[kmax].ln(), mag[kmax + 1].ln());
        let den = a - 2.0 * b + c;
        if den < 0.0 {
            k += (0.5 * (a - c) / den).clamp(-0.5, 0.5);
        }
    }
    Ok(DominantFrequency {
        frequency_hz: k * bin,
        bin_hz: bin,
        resolution_hz: 1.0 / (n as f64 * dt),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn fft_matches_a_direct_dft() {
        let n = 64;
        let x: Vec<f64> = (0..n).map(|i| ((i * i) % 7) as f64 - 3.0).collect();
        let (mut re, mut im) = (x.clone(), vec![0.0; n]);
        fft(&mut re, &mut im);
        for k in 0..n {
            let (mut sr, mut si) = (0.0, 0.0);
            for (j, xj) in x.iter().enumerate() {
                let a = -2.0 * PI * (j * k) as f64 / n as f64;
                sr += xj * a.cos();
                si += xj * a.sin();
            }
            // 64 terms of size ≤ 3: rounding below 1e-12
            assert!((re[k] - sr).abs() < 1e-11 && (im[k] - si).abs() < 1e-11);
        }
    }

    #[test]
    fn rms_of_a_sine_over_whole_periods() {
        let t: Vec<f64> = (0..=1000).map(|i| i as f64 * 1e-3).collect();
        let v: Vec<f64> = t
            .iter()
            .map(|&x| 2.0 * (2.0 * PI * 3.0 * x).sin() + 0.5)
            .collect();
        // mean² + A²/2; the trapezoidal rule is exact for trigonometric polynomials
        // of degree < samples per record, so only rounding remains.
        let r = rms(&t, &v).unwrap();
        assert!((r - (0.25 + 2.0_f64).sqrt()).abs() < 1e-12, "{r}");
        assert!((mean(&t, &v).unwrap() - 0.5).abs() < 1e-12);
    }

    #[test]
    fn frequency_of_a_sine_and_of_the_stronger_of_two() {
        let fs = 200.0;
        let t: Vec<f64> = (0..2000).map(|i| i as f64 / fs).collect();
        for f in [1.37, 9.81, 0.83] {
            let v: Vec<f64> = t.iter().map(|&x| (2.0 * PI * f * x + 0.4).sin()).collect();
            let d = dominant_frequency(&t, &v, 0.1, 50.0).unwrap();
            // Log-parabolic interpolation of the Hann lobe is good to ~2 % of a padded
            // bin (bin = 200/8192 = 0.024 Hz): 2e-3 Hz leaves a factor of ~4.
            assert!((d.frequency_hz - f).abs() < 2e-3, "{f}: {}", d.frequency_hz);
        }
        let v: Vec<f64> = t
            .iter()
            .map(|&x| 0.3 * (2.0 * PI * 1.1 * x).sin() + (2.0 * PI * 8.7 * x).sin())
            .collect();
        let d = dominant_frequency(&t, &v, 0.1, 50.0).unwrap();
        assert!((d.frequency_hz - 8.7).abs() < 2e-3);
        // restricted to the low band, the weaker mode is found
        let d = dominant_frequency(&t, &v, 0.1, 4.0).unwrap();
        assert!((d.frequency_hz - 1.1).abs() < 2e-3);
    }

    #[test]
    fn zero_signal_and_bad_band_are_errors() {
        let t: Vec<f64> = (0..64).map(|i| i as f64 * 0.01).collect();
        let v = vec![0.0; 64];
        assert!(matches!(
            dominant_frequency(&t, &v, 0.1, 10.0),
            Err(CompareError::ZeroSignal { .. })
        ));
        assert!(dominant_frequency(&t, &v, 5.0, 1.0).is_err());
    }
}
