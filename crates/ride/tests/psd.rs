//! Welch PSD and the spectral RMS helpers against Parseval's theorem, sinusoids,
//! white noise and closed-form integrals.

use std::f64::consts::PI;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ride::{
    Detrend, RideError, Weighting, WelchOptions, rms_from_psd, weighted_rms_from_psd, welch,
};

/// Uniform white noise on [−a, a] (variance a²/3), reproducible from `seed`.
fn noise(a: f64, n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| a * (2.0 * rng.random::<f64>() - 1.0))
        .collect()
}

#[test]
fn one_segment_satisfies_parsevals_theorem_exactly() {
    // One segment, no detrending: Σ G_k·fs/L = Σ (w x)² / Σ w² by Parseval's
    // theorem for the DFT, with the one-sided doubling. Rounding-only tolerance;
    // odd and even segment lengths (the Nyquist bin exists only for even L).
    for l in [1000, 1001, 1024] {
        let x = noise(1.0, l, 7);
        let opts = WelchOptions {
            segment_len: l,
            overlap: 0.5,
            detrend: Detrend::None,
        };
        let p = welch(&x, 500.0, &opts).unwrap();
        assert_eq!(p.averages, 1);
        let w: Vec<f64> = (0..l)
            .map(|n| 0.5 * (1.0 - (2.0 * PI * n as f64 / l as f64).cos()))
            .collect();
        let direct = x.iter().zip(&w).map(|(x, w)| (x * w).powi(2)).sum::<f64>()
            / w.iter().map(|w| w * w).sum::<f64>();
        assert!((p.mean_square() - direct).abs() < 1e-12 * direct, "L = {l}");
    }
}

#[test]
fn white_noise_has_its_level_and_its_variance() {
    // σ² = 1/3 (uniform on [−1, 1]), fs = 1 kHz, N = 2^17, L = 1024, 50 %
    // overlap → 255 averages. Expected one-sided level 2σ²/fs.
    // Statistical tolerances: a bin's estimate has a relative standard deviation of
    // about 1/√(K/1.06) ≈ 6.5 % for K = 255 Hann segments at 50 % overlap; the mean
    // over 511 bins is ~20× tighter (≈ 0.4 %, neighbouring bins being correlated
    // by the window), so 2 % is five standard deviations; every single bin within
    // 40 % is six. The integrated power (the variance) within 1 %: it averages all
    // samples, its relative deviation is ≈ √(2/N)·(window factor) ≈ 0.5 %.
    let (fs, n, l) = (1000.0, 1 << 17, 1024);
    let var = 1.0 / 3.0;
    let x = noise(1.0, n, 11);
    let p = welch(&x, fs, &WelchOptions::new(l)).unwrap();
    assert_eq!(p.averages, 255);
    assert_eq!(p.step, 512);
    assert!((p.resolution - fs / l as f64).abs() < 1e-12);
    // The periodic Hann window's ENBW is exactly 1.5 bins.
    assert!((p.enbw - 1.5 * fs / l as f64).abs() < 1e-12);
    let level = 2.0 * var / fs;
    let inner = &p.density[1..l / 2];
    let mean = inner.iter().sum::<f64>() / inner.len() as f64;
    assert!(
        (mean / level - 1.0).abs() < 0.02,
        "mean level {mean} vs {level}"
    );
    for (k, g) in inner.iter().enumerate() {
        assert!(
            (g / level - 1.0).abs() < 0.4,
            "bin {}: {g} vs {level}",
            k + 1
        );
    }
    let rec_mean = x.iter().sum::<f64>() / n as f64;
    let rec_var = x.iter().map(|v| (v - rec_mean).powi(2)).sum::<f64>() / n as f64;
    assert!(
        (p.mean_square() / rec_var - 1.0).abs() < 0.01,
        "∫G df = {} vs variance {rec_var}",
        p.mean_square()
    );
}

#[test]
fn a_sinusoid_peaks_at_its_frequency_with_its_power() {
    // On a bin (50 Hz, fs = 1 kHz, L = 1000): the Hann-windowed line occupies bins
    // 49–51 only and Σ G·Δf over them is A²/2 exactly (the window's spectrum has
    // three lines, the sinusoid's square has none at the window's frequencies).
    // Off a bin (52.3 Hz): the peak is the nearest bin and the power within ±6
    // bins is A²/2 within 0.1 % (Hann sidelobes fall as k⁻³; the rest leaks out).
    let (fs, l, a) = (1000.0, 1000, 1.7);
    for (f, tol) in [(50.0, 1e-12), (52.3, 1e-3)] {
        let x: Vec<f64> = (0..20_000)
            .map(|i| a * (2.0 * PI * f * i as f64 / fs).sin())
            .collect();
        let p = welch(&x, fs, &WelchOptions::new(l)).unwrap();
        let (k, _) = p
            .density
            .iter()
            .enumerate()
            .fold((0, 0.0), |b, (k, &g)| if g > b.1 { (k, g) } else { b });
        assert!(
            (p.frequency[k] - f).abs() <= 0.5 * p.resolution,
            "peak at {}",
            p.frequency[k]
        );
        let power: f64 = p.density[k - 6..=k + 6].iter().sum::<f64>() * p.resolution;
        assert!((power / (a * a / 2.0) - 1.0).abs() < tol, "{f} Hz: {power}");
    }
}

#[test]
fn mean_detrending_removes_an_offset() {
    // 3 + sin(2π·10t), fs = 100 Hz, L = 400 (Δf = 0.25 Hz, the sine on bin 40).
    // Without detrending the Hann-windowed constant c lands in bins 0 and 1 only:
    // G_0·Δf = 2c²/3 and G_1·Δf = c²/3 (DFT values cL/2 and −cL/4, Σw² = 3L/8),
    // together c² = 9; the on-bin sine adds nothing there. With the mean removed
    // both bins are at rounding level. Tolerances: rounding.
    let fs = 100.0;
    let x: Vec<f64> = (0..4000)
        .map(|i| 3.0 + (2.0 * PI * 10.0 * i as f64 / fs).sin())
        .collect();
    let mut opts = WelchOptions::new(400);
    let with = welch(&x, fs, &opts).unwrap();
    opts.detrend = Detrend::None;
    let without = welch(&x, fs, &opts).unwrap();
    let r = without.resolution;
    assert!(
        (without.density[0] * r - 6.0).abs() < 1e-9,
        "{}",
        without.density[0] * r
    );
    assert!(
        (without.density[1] * r - 3.0).abs() < 1e-9,
        "{}",
        without.density[1] * r
    );
    assert!((with.density[0] + with.density[1]) * r < 1e-20);
}

#[test]
fn bad_inputs_are_one_line_errors() {
    let x = vec![0.0; 100];
    let e = welch(&x, 100.0, &WelchOptions::new(128)).unwrap_err();
    assert!(matches!(
        e,
        RideError::RecordShorterThanSegment {
            len: 100,
            segment: 128
        }
    ));
    assert!(e.to_string().contains("100") && e.to_string().contains("128"));
    assert!(matches!(
        welch(&x, 100.0, &WelchOptions::new(1)),
        Err(RideError::SegmentTooShort { .. })
    ));
    let mut o = WelchOptions::new(10);
    o.overlap = 1.0;
    assert!(matches!(
        welch(&x, 100.0, &o),
        Err(RideError::InvalidOverlap { .. })
    ));
    assert!(matches!(
        welch(&[], 100.0, &WelchOptions::new(10)),
        Err(RideError::Empty { .. })
    ));
    assert!(matches!(
        rms_from_psd(&[0.0, 1.0, 1.0], &[1.0; 3]),
        Err(RideError::BadFrequencyGrid { index: 2, .. })
    ));
    assert!(matches!(
        rms_from_psd(&[0.0, 1.0], &[1.0, -1.0]),
        Err(RideError::NegativePsd { index: 1, .. })
    ));
    assert!(matches!(
        rms_from_psd(&[0.0], &[1.0]),
        Err(RideError::TooFewSamples { .. })
    ));
}

#[test]
fn rms_from_psd_integrates_a_linear_spectrum_exactly() {
    // S(f) = 1 + 0.5 f on a non-uniform grid: the trapezoid rule is exact for a
    // linear integrand, ∫ = (b − a) + 0.25(b² − a²).
    let f = [0.1, 0.3, 1.0, 2.5, 7.0];
    let s: Vec<f64> = f.iter().map(|f| 1.0 + 0.5 * f).collect();
    let want = ((7.0 - 0.1) + 0.25 * (49.0 - 0.01_f64)).sqrt();
    assert!((rms_from_psd(&f, &s).unwrap() - want).abs() < 1e-14 * want);
}

#[test]
fn weighted_rms_from_psd_uses_the_squared_magnitude() {
    // S = c/|W|² at the grid points makes |W|²S = c: the weighted RMS is
    // √(c·(f_last − f_first)) exactly, on any grid.
    let c = 0.02;
    let f: Vec<f64> = (0..200).map(|i| 0.5 * 1.03_f64.powi(i)).collect();
    for w in Weighting::ALL {
        let s: Vec<f64> = f.iter().map(|&f| c / w.magnitude(f).powi(2)).collect();
        let got = weighted_rms_from_psd(&f, &s, w).unwrap();
        let want = (c * (f[199] - f[0])).sqrt();
        assert!((got - want).abs() < 1e-12 * want, "{w}: {got} vs {want}");
    }
}

#[test]
fn weighted_rms_from_psd_agrees_with_weighting_white_noise_in_time() {
    // Second method: white noise (σ² = 1/3, one-sided level 2σ²/fs up to fs/2)
    // weighted in time by Wk; its RMS against (∫|Wk|² G df)^½ on a fine grid.
    // Statistical tolerance: Wk passes ≈ 1–20 Hz, so 250 s hold about
    // 2·20·250 = 10⁴ independent samples; the variance's relative deviation is
    // ≈ √(2/10⁴) ≈ 1.4 %, the RMS's 0.7 %; 3 % is four standard deviations.
    // The first 10 s (the filter's start transient) are left out.
    let fs = 1000.0;
    let x = noise(1.0, 260_000, 3);
    let y = Weighting::Wk.apply(&x, fs).unwrap();
    let tail = &y[10_000..];
    let rms_time = (tail.iter().map(|v| v * v).sum::<f64>() / tail.len() as f64).sqrt();
    let f: Vec<f64> = (0..=50_000).map(|i| i as f64 * 0.01).collect();
    let g = vec![2.0 / 3.0 / fs; f.len()];
    let rms_psd = weighted_rms_from_psd(&f, &g, Weighting::Wk).unwrap();
    assert!(
        (rms_time / rms_psd - 1.0).abs() < 0.03,
        "time {rms_time} vs psd {rms_psd}"
    );
}

/// Welch's estimate written out directly as the reference: the record sliced
/// into segments, each Hann-windowed (mean removed if asked) and transformed by
/// a direct DFT (no FFT), |X_k|² averaged and scaled to a one-sided density.
fn welch_reference(x: &[f64], fs: f64, opts: &WelchOptions) -> (Vec<f64>, usize) {
    use std::f64::consts::PI;
    let l = opts.segment_len;
    let step = (l - (opts.overlap * l as f64).round() as usize).max(1);
    let averages = (x.len() - l) / step + 1;
    let w: Vec<f64> = (0..l)
        .map(|n| 0.5 * (1.0 - (2.0 * PI * n as f64 / l as f64).cos()))
        .collect();
    let s2: f64 = w.iter().map(|v| v * v).sum();
    let nf = l / 2 + 1;
    let mut acc = vec![0.0; nf];
    for seg in 0..averages {
        let xs = &x[seg * step..seg * step + l];
        let mean = match opts.detrend {
            Detrend::None => 0.0,
            Detrend::Mean => xs.iter().sum::<f64>() / l as f64,
        };
        for (k, a) in acc.iter_mut().enumerate() {
            let (mut re, mut im) = (0.0, 0.0);
            for (n, (&v, &wn)) in xs.iter().zip(&w).enumerate() {
                // The angle reduced modulo the period before the trigonometry.
                let phase = 2.0 * PI * ((k * n) % l) as f64 / l as f64;
                re += (v - mean) * wn * phase.cos();
                im -= (v - mean) * wn * phase.sin();
            }
            *a += re * re + im * im;
        }
    }
    let norm = 1.0 / (fs * s2 * averages as f64);
    let density = acc
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let one_sided = if k == 0 || (l.is_multiple_of(2) && k == l / 2) {
                1.0
            } else {
                2.0
            };
            one_sided * a * norm
        })
        .collect();
    (density, averages)
}

#[test]
fn the_streaming_welch_equals_welchs_estimate_written_out() {
    // `welch` is the stream over a whole record. The reference slices the record
    // and uses a direct DFT: its rounding grows as L·ε (at most 4096·1.1e-16 ≈
    // 5e-13 of the largest bin), so 1e-10 of the largest bin leaves margin, while
    // a wrong or shifted segment changes bins by O(1).
    for (n, l, overlap, detrend) in [
        (10_000, 1024, 0.5, Detrend::Mean),
        (9_001, 1000, 0.25, Detrend::None),
        (4_097, 4096, 0.5, Detrend::Mean),
        (5_000, 333, 0.0, Detrend::Mean),
    ] {
        let x = noise(2.0, n, n as u64);
        let opts = WelchOptions {
            segment_len: l,
            overlap,
            detrend,
        };
        let (want, averages) = welch_reference(&x, 250.0, &opts);
        let mut s = ride::WelchStream::new(250.0, &opts).unwrap();
        for &v in &x {
            s.push(v);
        }
        assert_eq!(s.len(), n);
        let got = s.finish().unwrap();
        assert_eq!(got.averages, averages, "n {n}, L {l}");
        assert_eq!(got.density.len(), want.len());
        let top = want.iter().cloned().fold(0.0, f64::max);
        for (k, (a, b)) in got.density.iter().zip(&want).enumerate() {
            assert!((a - b).abs() <= 1e-10 * top, "bin {k}: {a} vs {b}");
        }
        // The whole-record function is the same computation.
        let whole = welch(&x, 250.0, &opts).unwrap();
        for (a, b) in whole.density.iter().zip(&want) {
            assert!((a - b).abs() <= 1e-10 * top);
        }
        for (k, f) in got.frequency.iter().enumerate() {
            let exact = k as f64 * 250.0 / l as f64;
            assert!((f - exact).abs() <= 1e-12 * exact.max(1.0));
        }
    }
}

#[test]
fn the_streaming_welch_refuses_what_welch_refuses() {
    let opts = WelchOptions::new(64);
    let mut s = ride::WelchStream::new(100.0, &opts).unwrap();
    for k in 0..10 {
        s.push(k as f64);
    }
    assert!(matches!(
        s.finish(),
        Err(RideError::RecordShorterThanSegment {
            len: 10,
            segment: 64
        })
    ));
    let mut s = ride::WelchStream::new(100.0, &opts).unwrap();
    for k in 0..100 {
        s.push(if k == 70 { f64::NAN } else { 1.0 });
    }
    assert!(matches!(
        s.finish(),
        Err(RideError::NonFinite { index: 70, .. })
    ));
    assert!(ride::WelchStream::new(0.0, &opts).is_err());
    assert!(ride::WelchStream::new(100.0, &WelchOptions::new(1)).is_err());
}
