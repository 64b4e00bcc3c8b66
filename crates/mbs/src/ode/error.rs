//! The one error type of [`crate::ode`].

use std::fmt;

/// Why an integration stopped without reaching the last output time.
///
/// Every variant that happens during integration names the time `t` (s) at
/// which it happened, so a caller can report "non-finite state at t = 3.2 s".
/// `E` is the error type of the system ([`crate::ode::OdeSystem::Error`]),
/// carried unchanged by [`OdeError::System`]; it defaults to `String`.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum OdeError<E = String> {
    /// The step-size controller asked for a step smaller than the allowed
    /// minimum (`Options::h_min`, or 16 ulp of `t`): the problem is too stiff
    /// for the method, or the solution is singular near `t`.
    StepSizeTooSmall {
        /// Time of the last accepted step (s).
        t: f64,
        /// The step size that was refused (s).
        h: f64,
    },
    /// The state or the right-hand side became NaN or infinite and shrinking
    /// the step did not cure it (or the initial state is not finite).
    NonFinite {
        /// Time of the last finite state (s).
        t: f64,
    },
    /// `Options::max_steps` step attempts (accepted plus rejected) were used up.
    MaxSteps {
        /// Time reached (s).
        t: f64,
        /// Number of attempted steps.
        steps: usize,
    },
    /// The system's `rhs` or `jacobian` returned an error.
    System {
        /// Time of the failing evaluation (s).
        t: f64,
        /// The system's error.
        source: E,
    },
    /// The output sink of [`crate::ode::integrate_with`] refused a sample.
    Output {
        /// Time of the refused sample (s).
        t: f64,
        /// The sink's error.
        source: E,
    },
    /// The options or the arguments of `integrate` are invalid; the message
    /// names the offending field (`options.rtol`, `output_times[3]`, ...).
    InvalidOptions(String),
}

impl<E> OdeError<E> {
    /// The same error with the system's error mapped by `f`.
    pub fn map_source<F>(self, f: impl FnOnce(E) -> F) -> OdeError<F> {
        match self {
            OdeError::StepSizeTooSmall { t, h } => OdeError::StepSizeTooSmall { t, h },
            OdeError::NonFinite { t } => OdeError::NonFinite { t },
            OdeError::MaxSteps { t, steps } => OdeError::MaxSteps { t, steps },
            OdeError::System { t, source } => OdeError::System {
                t,
                source: f(source),
            },
            OdeError::Output { t, source } => OdeError::Output {
                t,
                source: f(source),
            },
            OdeError::InvalidOptions(m) => OdeError::InvalidOptions(m),
        }
    }

    /// The time (s) at which the integration failed; `None` for invalid input.
    pub fn time(&self) -> Option<f64> {
        match self {
            OdeError::StepSizeTooSmall { t, .. }
            | OdeError::NonFinite { t }
            | OdeError::MaxSteps { t, .. }
            | OdeError::System { t, .. }
            | OdeError::Output { t, .. } => Some(*t),
            OdeError::InvalidOptions(_) => None,
        }
    }
}

impl<E: fmt::Display> fmt::Display for OdeError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OdeError::StepSizeTooSmall { t, h } => {
                write!(f, "step size underflow at t = {t} s: h = {h:e} s")
            }
            OdeError::NonFinite { t } => write!(f, "non-finite state or derivative at t = {t} s"),
            OdeError::MaxSteps { t, steps } => {
                write!(f, "maximum number of steps ({steps}) reached at t = {t} s")
            }
            OdeError::System { t, source } => write!(f, "system error at t = {t} s: {source}"),
            OdeError::Output { t, source } => write!(f, "output at t = {t} s: {source}"),
            OdeError::InvalidOptions(m) => write!(f, "invalid integrator input: {m}"),
        }
    }
}

// Not `source()` chaining: `E` need not be an `std::error::Error` (the
// default is `String`). The system's error is in [`OdeError::System`].
impl<E: fmt::Display + fmt::Debug> std::error::Error for OdeError<E> {}
