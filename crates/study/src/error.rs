//! The crate's error type: every failure names what it concerns.

use std::path::PathBuf;

/// Why a study step failed. Displayed as one line.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// A scenario setting is out of its range.
    #[error("invalid {name}: {reason}")]
    Setting {
        /// The setting: `speed_kmh`, `sample_rate`, `t_end`, `rtol` or `atol`.
        name: &'static str,
        /// The value with its unit and the range it must lie in.
        reason: String,
    },
    /// The default end time (last obstacle plus [`crate::DECAY_TIME`]) is beyond
    /// the longest run [`crate::MAX_T_END`].
    #[error(
        "the default end time for this track at {speed_kmh} km/h is {t_end} s, beyond {limit} s: give an end time"
    )]
    DefaultEndTooLate {
        /// The speed (km/h).
        speed_kmh: f64,
        /// The default end time (s).
        t_end: f64,
        /// The longest run (s).
        limit: f64,
    },
    /// The output grid has more than [`crate::MAX_SAMPLES`] samples.
    #[error("{sample_rate} Hz over {t_end} s is more than 5 million samples")]
    TooManySamples {
        /// The output rate (Hz).
        sample_rate: f64,
        /// The end time (s).
        t_end: f64,
    },
    /// The output grid has fewer than three samples.
    #[error(
        "{t_end} s at {sample_rate} Hz gives {samples} output sample{}; a history needs at least 3",
        if *samples == 1 { "" } else { "s" }
    )]
    TooFewSamples {
        /// The end time (s).
        t_end: f64,
        /// The output rate (Hz).
        sample_rate: f64,
        /// The samples the grid has.
        samples: usize,
    },
    /// The vehicle's motion at this speed is invalid.
    #[error("speed {speed} m/s: {source}")]
    Motion {
        /// The speed (m/s).
        speed: f64,
        /// The road crate's error.
        source: road::RoadError,
    },
    /// The passage over the track is invalid.
    #[error("{track}: {source}")]
    Passage {
        /// Where the track came from ([`crate::Scenario::track_source`]).
        track: String,
        /// The road crate's error.
        source: road::RoadError,
    },
    /// A history lacks a column a metric needs.
    #[error("{model} model: no column `{column}` in its history")]
    MissingColumn {
        /// The model (`linear`, `nonlinear`, …).
        model: String,
        /// The column.
        column: String,
    },
    /// The two histories of a study have different lengths.
    #[error(
        "the study's histories: {linear} linear and {nonlinear} nonlinear samples; both models share one output grid"
    )]
    GridMismatch {
        /// Samples of the linear history.
        linear: usize,
        /// Samples of the nonlinear history.
        nonlinear: usize,
    },
    /// A metric could not be computed.
    #[error("{context}: {source}")]
    Compare {
        /// Which history or column (`linear model, z`, `difference of z`, …).
        context: String,
        /// The compare crate's error.
        source: compare::CompareError,
    },
    /// A comfort or wheel-load figure could not be computed.
    #[error("{model} model, {what}: {source}")]
    Ride {
        /// The model.
        model: String,
        /// The channel or tyre (`seat_az`, `tyre 1`, `tyre_1`).
        what: String,
        /// The ride crate's error.
        source: ride::RideError,
    },
    /// A CSV history is malformed.
    #[error("{path}:{line}: {reason}", path = path.display())]
    Csv {
        /// The file (as the caller names it).
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        reason: String,
    },
}

/// Shorthand for results of this crate.
pub type Result<T, E = StudyError> = std::result::Result<T, E>;

impl StudyError {
    /// Wraps a compare error with the history it concerns.
    pub(crate) fn compare(
        context: impl Into<String>,
    ) -> impl FnOnce(compare::CompareError) -> Self {
        let context = context.into();
        move |source| StudyError::Compare { context, source }
    }
}
