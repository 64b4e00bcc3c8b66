//! Metrics of sampled time histories: extremes, decay, RMS, frequency and the
//! differences between two histories.
//!
//! The crate knows only time series — pairs of slices `t` (s, strictly increasing)
//! and `v` (any unit) — and nothing about vehicles, models or files. Every function
//! validates its input and returns a [`CompareError`] instead of a meaningless
//! number; windows are plain time intervals (use [`window`] to cut one).
//!
//! | module | what | math |
//! |---|---|---|
//! | [`mod@extremes`] | max, min, peak-to-peak and their times | sampled values |
//! | [`decay`] | peaks, logarithmic decrement, envelope rate, settling time | `δ = 2πζ/√(1−ζ²)`, `σ = ζω` |
//! | [`spectrum`] | RMS, mean, dominant frequency | trapezoidal rule; Hann-windowed FFT |
//! | [`pair`] | max and RMS difference, correlation, time shift | cross-correlation |
//! | [`stream`] | the same metrics accumulated sample by sample, bounded memory | same sums, same order |
//!
//! ```
//! use compare::{DecayOptions, log_decrement, envelope};
//! use std::f64::consts::PI;
//!
//! // x(t) = e^{−ζωt} sin(ω_d t), ζ = 0.1, f = 2 Hz, sampled at 1 kHz for 3 s.
//! let (zeta, w) = (0.1, 2.0 * PI * 2.0);
//! let wd = w * (1.0_f64 - zeta * zeta).sqrt();
//! let t: Vec<f64> = (0..=3000).map(|i| i as f64 * 1e-3).collect();
//! let x: Vec<f64> = t.iter().map(|&s| (-zeta * w * s).exp() * (wd * s).sin()).collect();
//!
//! let d = log_decrement(&t, &x, &DecayOptions::default())?;
//! let exact = 2.0 * PI * zeta / (1.0_f64 - zeta * zeta).sqrt();
//! assert!((d.delta - exact).abs() < 1e-3 * exact);
//!
//! let e = envelope(&t, &x, &DecayOptions::default())?;
//! assert!((e.rate - zeta * w).abs() < 2e-3 * zeta * w);
//! # Ok::<(), compare::CompareError>(())
//! ```

mod error;

pub mod decay;
pub mod extremes;
pub mod pair;
pub mod series;
pub mod spectrum;
pub mod stream;
mod summary;

pub use decay::{
    DecayOptions, Envelope, LogDecrement, Peak, PeakKind, envelope, log_decrement, peaks,
    settling_time, significant_peaks,
};
pub use error::CompareError;
pub use extremes::{Extremes, extremes, extremes_in};
pub use pair::{Difference, TimeShift, difference, time_shift};
pub use series::window;
pub use spectrum::{DominantFrequency, dominant_frequency, mean, rms};
pub use stream::{DifferenceAcc, ExtremesAcc, RmsAcc, TimeShiftAcc};
pub use summary::{Summary, summarize};
