//! The crate's error type.

/// Why a metric could not be computed from the given histories.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CompareError {
    /// The time and value slices (or two histories that must share a grid) differ in length.
    #[error("{what}: length mismatch, {left} time samples but {right} values")]
    LengthMismatch {
        /// Which input (`"signal"`, `"history b"`, …).
        what: &'static str,
        /// Length of the time slice.
        left: usize,
        /// Length of the value slice.
        right: usize,
    },
    /// Fewer samples than the metric needs.
    #[error("{what}: {got} samples, at least {need} needed")]
    TooFewSamples {
        /// Which input or metric.
        what: &'static str,
        /// Samples given.
        got: usize,
        /// Samples required.
        need: usize,
    },
    /// The time axis is not strictly increasing.
    #[error(
        "{what}: time is not strictly increasing at sample {index} (t = {t} s after {t_prev} s)"
    )]
    NonIncreasingTime {
        /// Which input.
        what: &'static str,
        /// Index of the offending sample.
        index: usize,
        /// Its time (s).
        t: f64,
        /// The previous time (s).
        t_prev: f64,
    },
    /// A time or value is NaN or infinite.
    #[error("{what}: non-finite {field} at sample {index}")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// `"time"` or `"value"`.
        field: &'static str,
        /// Index of the offending sample.
        index: usize,
    },
    /// A metric that needs a uniform grid (spectrum, cross-correlation) got a non-uniform one.
    #[error(
        "{what}: sampling is not uniform (step {step} s at sample {index}, nominal {nominal} s)"
    )]
    NonUniformSampling {
        /// Which input.
        what: &'static str,
        /// Index of the first offending step.
        index: usize,
        /// That step (s).
        step: f64,
        /// The mean step (s).
        nominal: f64,
    },
    /// Too few peaks for a decay estimate.
    #[error("{what}: {got} peaks above the noise floor, at least {need} needed")]
    TooFewPeaks {
        /// Which metric.
        what: &'static str,
        /// Peaks found.
        got: usize,
        /// Peaks required.
        need: usize,
    },
    /// A window or option is out of range.
    #[error("invalid {name}: {reason}")]
    InvalidOption {
        /// Option name (`"window"`, `"band"`, …).
        name: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// Two histories do not overlap in time.
    #[error("the histories do not overlap in time ([{a0}, {a1}] s and [{b0}, {b1}] s)")]
    NoOverlap {
        /// Start of history a (s).
        a0: f64,
        /// End of history a (s).
        a1: f64,
        /// Start of history b (s).
        b0: f64,
        /// End of history b (s).
        b1: f64,
    },
    /// The signal is identically zero where a non-zero one is needed (correlation, spectrum).
    #[error("{what}: the signal is zero")]
    ZeroSignal {
        /// Which metric.
        what: &'static str,
    },
}
