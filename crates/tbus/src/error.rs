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

#[cfg(test)]
mod tests {
    use super::*;
    use study::{History, Integrator, STUDY_COLUMNS, Scenario};

    fn cli(e: study::StudyError) -> String {
        CliError::from(e).to_string()
    }

    /// The study crate's errors, mapped, read exactly as the program's own
    /// messages did before the study's logic moved there (the texts below are
    /// those messages, written out).
    #[test]
    fn study_errors_read_as_the_program_wrote_them() {
        let e = |speed: f64, fs: f64, t_end: Option<f64>, rtol: f64, atol: Option<f64>| {
            let i = Integrator {
                rtol,
                atol,
                ..Integrator::default()
            };
            let sc = Scenario::new(road::Track::skoda_vyzkum(), "x", speed, fs, t_end, i)
                .and_then(|sc| sc.with_tyres(&road::samples::trolleybus_tyres()));
            cli(sc.unwrap_err())
        };
        assert_eq!(
            e(0.0, 200.0, None, 1e-6, None),
            "invalid --speed: 0 km/h is outside (0, 200] km/h"
        );
        assert_eq!(
            e(40.0, 5.0, None, 1e-6, None),
            "invalid --sample-rate: 5 Hz is outside [10, 20000] Hz"
        );
        assert_eq!(
            e(40.0, 200.0, Some(700.0), 1e-6, None),
            "invalid --t-end: 700 s is outside (0, 600] s"
        );
        assert_eq!(
            e(40.0, 200.0, None, 1.0, None),
            "invalid --rtol: 1 is outside [1e-13, 0.01]"
        );
        assert_eq!(
            e(40.0, 200.0, None, 1e-6, Some(1e-16)),
            "invalid --atol: 1e-16 is outside [1e-15, 0.01]"
        );
        assert_eq!(
            e(40.0, 100.0, Some(0.01), 1e-6, None),
            "invalid --t-end: 0.01 s at 100 Hz gives 2 output samples; a history needs at least 3"
        );
        assert_eq!(
            e(40.0, 20000.0, Some(300.0), 1e-6, None),
            "invalid --sample-rate: 20000 Hz over 300 s is more than 5 million samples"
        );
        // At 0.1 km/h the rear tyres leave the last obstacle (crest 50 m, half
        // chord √(h(2R − h)) of obstacle II, wheelbase 5.70 m) after ~2014 s.
        let half = (0.060_f64 * (2.0 * 0.551 - 0.060)).sqrt();
        let t_end = ((50.0 + half + 5.70) / (0.1 / 3.6) + 3.5).ceil();
        assert_eq!(
            e(0.1, 200.0, None, 1e-6, None),
            format!(
                "invalid --t-end: the default end time for this track at 0.1 km/h is {t_end} s, beyond 600 s: give --t-end"
            )
        );
        let mut lin = History::new(&STUDY_COLUMNS);
        let mut non = History::new(&STUDY_COLUMNS[..6]);
        for i in 0..4 {
            lin.push(i as f64, &[0.0; 7]);
            non.push(i as f64, &[0.0; 6]);
        }
        let sc = Scenario::new(
            road::Track::skoda_vyzkum(),
            "x",
            40.0,
            10.0,
            Some(0.3),
            Integrator::default(),
        )
        .unwrap();
        let modes = || study::Modes {
            linear: vec![],
            nonlinear: vec![],
            pairs: vec![],
        };
        let cov = study::Coverage {
            paper_track: true,
            last_obstacle_end: 5.0,
            t_end: 0.3,
        };
        let build = |a: &History, b: &History| {
            cli(study::build(&sc, cov, vec![], a, b, modes(), Default::default()).unwrap_err())
        };
        assert_eq!(
            build(&lin, &non),
            "nonlinear model: no column `phi3` in its history"
        );
        let mut short = History::new(&STUDY_COLUMNS);
        short.push(0.0, &[0.0; 7]);
        assert_eq!(
            build(&lin, &short),
            "the study's histories: 4 linear and 1 nonlinear samples; both models share one output grid"
        );
        let csv = History::from_csv("t,z\n0,1\n0.1,x\n", std::path::Path::new("f.csv"));
        assert_eq!(
            cli(csv.unwrap_err()),
            "f.csv:3: `x` in column `z` is not a number"
        );
    }
}
