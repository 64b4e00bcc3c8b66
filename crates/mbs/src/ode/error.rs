//! The one error type of [`crate::ode`].

use thiserror::Error;

/// Why an integration stopped without reaching the last output time.
///
/// Every variant that happens during integration names the time `t` (s) at
/// which it happened, so a caller can report "non-finite state at t = 3.2 s".
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum OdeError {
    /// The step-size controller asked for a step smaller than the allowed
    /// minimum (`Options::h_min`, or 16 ulp of `t`): the problem is too stiff
    /// for the method, or the solution is singular near `t`.
    #[error("step size underflow at t = {t} s: h = {h:e} s")]
    StepSizeTooSmall {
        /// Time of the last accepted step (s).
        t: f64,
        /// The step size that was refused (s).
        h: f64,
    },
    /// The state or the right-hand side became NaN or infinite and shrinking
    /// the step did not cure it (or the initial state is not finite).
    #[error("non-finite state or derivative at t = {t} s")]
    NonFinite {
        /// Time of the last finite state (s).
        t: f64,
    },
    /// `Options::max_steps` step attempts (accepted plus rejected) were used up.
    #[error("maximum number of steps ({steps}) reached at t = {t} s")]
    MaxSteps {
        /// Time reached (s).
        t: f64,
        /// Number of attempted steps.
        steps: usize,
    },
    /// The system's `rhs` or `jacobian` returned an error.
    #[error("system error at t = {t} s: {message}")]
    System {
        /// Time of the failing evaluation (s).
        t: f64,
        /// The system's message.
        message: String,
    },
    /// The options or the arguments of `integrate` are invalid; the message
    /// names the offending field (`options.rtol`, `output_times[3]`, ...).
    #[error("invalid integrator input: {0}")]
    InvalidOptions(String),
}
