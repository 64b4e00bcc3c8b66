//! Welch power spectral density of a sampled record, and RMS values from a PSD.
//!
//! # Convention
//!
//! One-sided PSD G(f) in unit²/Hz on 0 ≤ f ≤ fs/2, normalised so that
//! ∫₀^{fs/2} G(f) df is the mean square of the (detrended) record: for each segment
//! of L samples x_n, windowed by w_n,
//!
//! ```text
//! G(f_k) = c_k · |Σ w_n x_n e^{−2πi kn/L}|² / (fs · Σ w_n²),   f_k = k·fs/L,
//! c_k = 1 at k = 0 and at k = L/2 (L even), 2 otherwise,
//! ```
//!
//! averaged over the segments. The window is the periodic Hann window
//! w_n = ½(1 − cos 2πn/L), whose equivalent noise bandwidth is
//! ENBW = fs·Σw²/(Σw)² = 1.5·fs/L. Segments start every L − round(overlap·L)
//! samples (50 % overlap by default) from the first sample; samples after the last
//! full segment are not used. The FFT is `rustfft`'s.

use std::f64::consts::PI;

use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;

use crate::error::{RideError, check_rate, check_samples};
use crate::weighting::Weighting;

/// What is removed from each segment before windowing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Detrend {
    /// Nothing.
    None,
    /// The segment's mean (the default).
    #[default]
    Mean,
}

/// Options of [`welch`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WelchOptions {
    /// Segment length L (samples, ≥ 2; any length, powers of two are fastest).
    pub segment_len: usize,
    /// Overlap of consecutive segments as a fraction of L, in [0, 1) (default 0.5).
    pub overlap: f64,
    /// Detrending of each segment (default [`Detrend::Mean`]).
    pub detrend: Detrend,
}

impl WelchOptions {
    /// Segments of `segment_len` samples, 50 % overlap, mean removed.
    pub fn new(segment_len: usize) -> Self {
        WelchOptions {
            segment_len,
            overlap: 0.5,
            detrend: Detrend::Mean,
        }
    }
}

/// A one-sided Welch PSD and how it was estimated.
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    /// Frequencies f_k = k·fs/L, k = 0 … ⌊L/2⌋ (Hz).
    pub frequency: Vec<f64>,
    /// One-sided PSD at each frequency (unit²/Hz).
    pub density: Vec<f64>,
    /// The window's name (`"hann (periodic)"`).
    pub window: &'static str,
    /// Segment length L (samples).
    pub segment_len: usize,
    /// Step between segment starts (samples).
    pub step: usize,
    /// Number of segments averaged.
    pub averages: usize,
    /// Frequency resolution fs/L (Hz).
    pub resolution: f64,
    /// Equivalent noise bandwidth fs·Σw²/(Σw)² (Hz).
    pub enbw: f64,
}

impl Psd {
    /// Σ G(f_k)·fs/L over the bins (unit²): by Parseval's theorem exactly the
    /// segments' mean of Σ w²x² / Σ w² (the window-weighted mean square of the
    /// detrended record); for a stationary record, its variance.
    pub fn mean_square(&self) -> f64 {
        self.density.iter().sum::<f64>() * self.resolution
    }
}

/// The Welch PSD of record `x` sampled at `fs` (Hz): the record through a
/// [`WelchStream`] (one implementation for whole records and streams).
pub fn welch(x: &[f64], fs: f64, opts: &WelchOptions) -> Result<Psd, RideError> {
    check_samples("signal", x)?;
    let mut s = WelchStream::new(fs, opts)?;
    for &v in x {
        s.push(v);
    }
    s.finish()
}

/// [`welch`] fed one sample at a time: memory is one segment (L samples) and
/// one accumulator of ⌊L/2⌋ + 1 bins, whatever the record's length. Each
/// segment is transformed as soon as its last sample arrives, with the same
/// arithmetic in the same order as [`welch`], so [`WelchStream::finish`] gives
/// [`welch`]'s result for the same samples.
///
/// ```
/// let x: Vec<f64> = (0..4096).map(|k| (0.05 * k as f64).sin()).collect();
/// let mut s = ride::WelchStream::new(100.0, &ride::WelchOptions::new(512))?;
/// for &v in &x {
///     s.push(v);
/// }
/// let p = s.finish()?;
/// assert_eq!(p.averages, ride::welch(&x, 100.0, &ride::WelchOptions::new(512))?.averages);
/// # Ok::<(), ride::RideError>(())
/// ```
pub struct WelchStream {
    fs: f64,
    opts: WelchOptions,
    step: usize,
    w: Vec<f64>,
    fft: std::sync::Arc<dyn rustfft::Fft<f64>>,
    /// The last L samples, cyclic: sample n sits at n mod L.
    ring: Vec<f64>,
    /// Samples pushed so far.
    n: usize,
    /// The first non-finite sample (index, value).
    bad: Option<(usize, f64)>,
    acc: Vec<f64>,
    averages: usize,
    seg: Vec<f64>,
    buf: Vec<Complex64>,
    scratch: Vec<Complex64>,
}

impl std::fmt::Debug for WelchStream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WelchStream")
            .field("fs", &self.fs)
            .field("opts", &self.opts)
            .field("samples", &self.n)
            .field("averages", &self.averages)
            .finish()
    }
}

impl WelchStream {
    /// A stream sampled at `fs` (Hz) with the options of [`welch`].
    ///
    /// # Errors
    /// The option and rate errors of [`welch`].
    pub fn new(fs: f64, opts: &WelchOptions) -> Result<Self, RideError> {
        check_rate(fs)?;
        let l = opts.segment_len;
        if l < 2 {
            return Err(RideError::SegmentTooShort { segment: l });
        }
        if !(opts.overlap.is_finite() && (0.0..1.0).contains(&opts.overlap)) {
            return Err(RideError::InvalidOverlap {
                overlap: opts.overlap,
            });
        }
        let step = (l - (opts.overlap * l as f64).round() as usize).max(1);
        let fft = FftPlanner::<f64>::new().plan_fft_forward(l);
        let scratch = vec![Complex64::new(0.0, 0.0); fft.get_inplace_scratch_len()];
        Ok(WelchStream {
            fs,
            opts: *opts,
            step,
            w: (0..l)
                .map(|n| 0.5 * (1.0 - (2.0 * PI * n as f64 / l as f64).cos()))
                .collect(),
            fft,
            ring: vec![0.0; l],
            n: 0,
            bad: None,
            acc: vec![0.0; l / 2 + 1],
            averages: 0,
            seg: vec![0.0; l],
            buf: vec![Complex64::new(0.0, 0.0); l],
            scratch,
        })
    }

    /// Samples pushed so far.
    pub fn len(&self) -> usize {
        self.n
    }

    /// No sample pushed yet.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The next sample of the record.
    pub fn push(&mut self, x: f64) {
        let l = self.opts.segment_len;
        if !x.is_finite() && self.bad.is_none() {
            self.bad = Some((self.n, x));
        }
        self.ring[self.n % l] = x;
        self.n += 1;
        if self.n >= l && (self.n - l).is_multiple_of(self.step) {
            let start = self.n - l;
            for (i, s) in self.seg.iter_mut().enumerate() {
                *s = self.ring[(start + i) % l];
            }
            let mean = match self.opts.detrend {
                Detrend::None => 0.0,
                Detrend::Mean => self.seg.iter().sum::<f64>() / l as f64,
            };
            for ((b, &v), &wn) in self.buf.iter_mut().zip(&self.seg).zip(&self.w) {
                *b = Complex64::new((v - mean) * wn, 0.0);
            }
            self.fft
                .process_with_scratch(&mut self.buf, &mut self.scratch);
            for (a, b) in self.acc.iter_mut().zip(&self.buf) {
                *a += b.norm_sqr();
            }
            self.averages += 1;
        }
    }

    /// The PSD of the samples pushed (samples after the last full segment
    /// unused, as in [`welch`]).
    ///
    /// # Errors
    /// As [`welch`]: no samples, a non-finite sample, a record shorter than a segment.
    pub fn finish(self) -> Result<Psd, RideError> {
        let l = self.opts.segment_len;
        if self.n == 0 {
            return Err(RideError::Empty { what: "signal" });
        }
        if let Some((index, value)) = self.bad {
            return Err(RideError::NonFinite {
                what: "signal",
                index,
                value,
            });
        }
        if self.n < l {
            return Err(RideError::RecordShorterThanSegment {
                len: self.n,
                segment: l,
            });
        }
        let s1: f64 = self.w.iter().sum();
        let s2: f64 = self.w.iter().map(|v| v * v).sum();
        let fs = self.fs;
        let norm = 1.0 / (fs * s2 * self.averages as f64);
        let density = self
            .acc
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
        Ok(Psd {
            frequency: (0..l / 2 + 1).map(|k| k as f64 * fs / l as f64).collect(),
            density,
            window: "hann (periodic)",
            segment_len: l,
            step: self.step,
            averages: self.averages,
            resolution: fs / l as f64,
            enbw: fs * s2 / (s1 * s1),
        })
    }
}

/// Checks a one-sided PSD on grid `f` (Hz, non-negative, strictly increasing, ≥ 2
/// points) and `s` (unit²/Hz, finite, ≥ 0).
fn check_psd(f: &[f64], s: &[f64]) -> Result<(), RideError> {
    check_samples("frequencies", f)?;
    check_samples("psd", s)?;
    if s.len() != f.len() {
        return Err(RideError::LengthMismatch {
            what: "psd values",
            expected: f.len(),
            found: s.len(),
        });
    }
    if f.len() < 2 {
        return Err(RideError::TooFewSamples {
            what: "psd",
            got: f.len(),
            need: 2,
        });
    }
    for i in 0..f.len() {
        if f[i] < 0.0 || (i > 0 && f[i] <= f[i - 1]) {
            return Err(RideError::BadFrequencyGrid {
                index: i,
                value: f[i],
            });
        }
    }
    if let Some((index, &value)) = s.iter().enumerate().find(|(_, v)| **v < 0.0) {
        return Err(RideError::NegativePsd { index, value });
    }
    Ok(())
}

fn trapezoid(f: &[f64], y: &[f64]) -> f64 {
    f.windows(2)
        .zip(y.windows(2))
        .map(|(f, y)| 0.5 * (f[1] - f[0]) * (y[0] + y[1]))
        .sum()
}

/// RMS of a stationary random signal from its one-sided PSD `s` (unit²/Hz) on the
/// grid `f` (Hz, strictly increasing, any spacing): (∫ S df)^½ by the trapezoid rule
/// between the first and last frequency (nothing is extrapolated beyond them).
pub fn rms_from_psd(f: &[f64], s: &[f64]) -> Result<f64, RideError> {
    check_psd(f, s)?;
    Ok(trapezoid(f, s).sqrt())
}

/// ISO-weighted RMS (∫ |W(f)|² S(f) df)^½ of a stationary random signal from its
/// one-sided PSD `s` (unit²/Hz) on the grid `f` (Hz): the trapezoid rule applied to
/// the product |W|²·S at the grid points, so the grid must resolve the weighting
/// (and any resonance) as well as S.
pub fn weighted_rms_from_psd(f: &[f64], s: &[f64], weighting: Weighting) -> Result<f64, RideError> {
    check_psd(f, s)?;
    let ws: Vec<f64> = f
        .iter()
        .zip(s)
        .map(|(&f, &s)| weighting.magnitude(f).powi(2) * s)
        .collect();
    Ok(trapezoid(f, &ws).sqrt())
}
