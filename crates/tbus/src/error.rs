//! The program's error type: every failure is one line naming its cause.

use std::path::PathBuf;

/// Why a `tbus` command failed. Displayed as one line on stderr; the exit status is 1.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CliError {
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A file or directory could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// An output path is refused (an input file, a device, a missing directory
    /// chain, another run writing it).
    #[error("--out {path}: {reason}")]
    Out {
        /// The output path.
        path: PathBuf,
        /// Why it is refused.
        reason: String,
    },
    /// A CSV file is malformed.
    #[error("{path}:{line}: {reason}")]
    Csv {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// An option value is out of range or inconsistent.
    #[error("invalid --{name}: {reason}")]
    Option {
        /// The option, without the dashes.
        name: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A road or track file is invalid.
    #[error("{context}: {source}")]
    Road {
        /// Which input (the file, or "the default track").
        context: String,
        /// The road crate's error.
        source: road::RoadError,
    },
    /// A metric could not be computed.
    #[error("{context}: {source}")]
    Compare {
        /// Which history or column.
        context: String,
        /// The compare crate's error.
        source: compare::CompareError,
    },
    /// A model (file or simulation) failed.
    #[error("{context}: {reason}")]
    Model {
        /// Which model or file.
        context: String,
        /// The model crate's message.
        reason: String,
    },
}

/// Shorthand for results of this program.
pub type Result<T, E = CliError> = std::result::Result<T, E>;

impl CliError {
    /// Wraps a compare error with the history it concerns.
    pub fn compare(context: impl Into<String>) -> impl FnOnce(compare::CompareError) -> CliError {
        let context = context.into();
        move |source| CliError::Compare { context, source }
    }

    /// Wraps a model crate's error with the model or file it concerns.
    pub fn model<E: std::fmt::Display>(context: impl Into<String>) -> impl FnOnce(E) -> CliError {
        let context = context.into();
        move |e| CliError::Model {
            context,
            reason: e.to_string(),
        }
    }
}

impl From<study::StudyError> for CliError {
    /// The study crate's errors in the program's words: a setting becomes its
    /// option (`speed_kmh` → `--speed`), the rest keep their text.
    fn from(e: study::StudyError) -> Self {
        use study::StudyError as S;
        let option = |name: &'static str, reason: String| CliError::Option { name, reason };
        match e {
            S::Setting { name, reason } => option(
                match name {
                    "speed_kmh" => "speed",
                    "sample_rate" => "sample-rate",
                    "t_end" => "t-end",
                    n => n,
                },
                reason,
            ),
            S::DefaultEndTooLate {
                speed_kmh,
                t_end,
                limit,
            } => option(
                "t-end",
                format!(
                    "the default end time for this track at {speed_kmh} km/h is {t_end} s, beyond {limit} s: give --t-end"
                ),
            ),
            e @ S::TooManySamples { .. } => option("sample-rate", e.to_string()),
            e @ S::TooFewSamples { .. } => option("t-end", e.to_string()),
            S::Motion { source, .. } => CliError::Road {
                context: "--speed".into(),
                source,
            },
            S::Passage { track, source } => CliError::Road {
                context: track,
                source,
            },
            S::MissingColumn { model, column } => CliError::Model {
                context: format!("{model} model"),
                reason: format!("no column `{column}` in its history"),
            },
            S::GridMismatch { linear, nonlinear } => CliError::Model {
                context: "the study's histories".into(),
                reason: format!(
                    "{linear} linear and {nonlinear} nonlinear samples; both models share one output grid"
                ),
            },
            S::Compare { context, source } => CliError::Compare { context, source },
            S::Ride {
                model,
                what,
                source,
            } => CliError::Model {
                context: format!("{model} model, {what}"),
                reason: source.to_string(),
            },
            S::Csv { path, line, reason } => CliError::Csv { path, line, reason },
            // A variant added to the study crate later: its own one-line text.
            e => CliError::Model {
                context: "the study".into(),
                reason: e.to_string(),
            },
        }
    }
}
