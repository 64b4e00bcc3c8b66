//! Ride comfort, wheel loads and the frequency domain for any uniformly sampled
//! signal: ISO 2631-1 frequency weightings, comfort metrics, tyre-load metrics and
//! Welch power spectral densities.
//!
//! Every function takes a slice of samples and its sampling rate `fs` (Hz); a
//! uniformly sampled time axis gives `fs` through [`rate_from_times`]. Inputs are
//! validated and every failure is a one-line [`RideError`]. The crate knows nothing
//! of vehicles or models.
//!
//! | module | what |
//! |---|---|
//! | [`weighting`] | ISO 2631-1 Annex A weightings Wk, Wd, Wc, We, Wf, Wj: analogue H(f), exact FFT weighting of a record |
//! | [`comfort`] | a_w, VDV, running RMS and MTVV, crest factor, the §6.3.3 ratios, Annex C comfort bands, multi-axis totals |
//! | [`wheel`] | dynamic load coefficient, min/max force, time off the road, lift-offs |
//! | [`psd`] | Welch PSD (Hann, overlap, detrend; batch or streaming), RMS and weighted RMS from a PSD |
//! | [`stream`] | the weighting, comfort and wheel-load metrics accumulated sample by sample (bounded memory) |
//!
//! ```
//! use ride::{Weighting, RunningRms, comfort_metrics};
//! use std::f64::consts::PI;
//!
//! // 1 m/s² amplitude at 5 Hz, 10 s at 1 kHz.
//! let fs = 1000.0;
//! let x: Vec<f64> = (0..10_000).map(|i| (2.0 * PI * 5.0 * i as f64 / fs).sin()).collect();
//! let a_w = Weighting::Wk.apply(&x, fs)?;
//! let m = comfort_metrics(&a_w, fs, &RunningRms::default())?;
//! // Steady state: a_w = |Wk(5 Hz)|·A/√2; the start transient lowers it slightly.
//! let expected = Weighting::Wk.magnitude(5.0) / 2f64.sqrt();
//! assert!((m.a_w - expected).abs() < 0.01 * expected);
//! # Ok::<(), ride::RideError>(())
//! ```

mod error;

pub mod comfort;
pub mod psd;
pub mod stream;
pub mod weighting;
pub mod wheel;

pub use comfort::{
    ComfortCategory, ComfortMetrics, Integration, RunningRms, comfort_categories, comfort_metrics,
    mtvv, running_rms, vdv, vdv_total, vibration_total_value, weighted_comfort_metrics,
    weighted_rms,
};
pub use error::RideError;
pub use psd::{
    Detrend, Psd, WelchOptions, WelchStream, rms_from_psd, weighted_rms_from_psd, welch,
};
pub use stream::{ComfortAcc, WeightingStream, WheelLoadAcc};
pub use weighting::{Weighting, WeightingParams, WeightingPlan};
pub use wheel::{WheelLoadMetrics, wheel_load_metrics};

/// The sampling rate 1/Δ (Hz) of a uniformly sampled time axis `t` (s).
///
/// Δ is the mean step (t_last − t_0)/(N − 1); every step must equal it within a
/// relative 1e-6 (times printed with enough digits pass). At least two times are
/// needed.
pub fn rate_from_times(t: &[f64]) -> Result<f64, RideError> {
    error::check_samples("times", t)?;
    if t.len() < 2 {
        return Err(RideError::TooFewSamples {
            what: "times",
            got: t.len(),
            need: 2,
        });
    }
    let dt = t[1] - t[0];
    if dt <= 0.0 {
        return Err(RideError::NonUniformTimes {
            index: 0,
            dt,
            expected: dt,
        });
    }
    // Compare each time with t0 + i·Δ, Δ from the whole span, so rounding in
    // the printed times does not accumulate.
    let span = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    for (i, w) in t.windows(2).enumerate() {
        let d = w[1] - w[0];
        if (d - span).abs() > 1e-6 * span {
            return Err(RideError::NonUniformTimes {
                index: i,
                dt: d,
                expected: span,
            });
        }
    }
    Ok(1.0 / span)
}
