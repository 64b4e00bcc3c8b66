//! Sampling designs and variance-based global sensitivity analysis.
//!
//! The crate knows only functions of k independent inputs on the unit cube
//! [0, 1)ᵏ: a caller maps each unit coordinate to its parameter's distribution
//! (inverse CDF), runs its model at every point of a design and hands the outputs
//! back. It knows nothing of vehicles, files or units.
//!
//! | module | what |
//! |---|---|
//! | [`sampling`] | seeded Latin hypercube and Owen-scrambled Sobol points |
//! | [`saltelli`] | the Saltelli design A, B, A_B⁽ⁱ⁾ and the first-order (Saltelli 2010) and total (Jansen 1999) indices with bootstrap intervals |
//! | [`control`] | control-variate estimates of a mean (a cheap model's output as the control) |
//! | [`interval`] | Wilson intervals for fractions, quantiles, Spearman's rank correlation, the normal quantile |
//!
//! ```
//! use sensitivity::{Method, saltelli};
//!
//! // y = x0 + 2·x1 on the unit square: S = ST = [1/5, 4/5].
//! let d = saltelli::Design::new(1024, 2, Method::Sobol, 7)?;
//! let y: Vec<f64> = d.points().iter().map(|x| x[0] + 2.0 * x[1]).collect();
//! let ix = d.indices(&y)?;
//! assert!((ix.first[1] - 0.8).abs() < 0.02 && (ix.total[0] - 0.2).abs() < 0.02);
//! # Ok::<(), sensitivity::SensitivityError>(())
//! ```

pub mod control;
pub mod interval;
pub mod saltelli;
pub mod sampling;

pub use control::{ControlVariate, control_variate, mean_and_variance_of_mean};
pub use interval::{normal_quantile, quantile, spearman, wilson};
pub use sampling::{Method, latin_hypercube, sobol};

/// Errors of this crate (bad sizes, outputs that cannot be analysed).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SensitivityError {
    /// A size argument outside what the method supports.
    #[error("{what} = {value}: {reason}")]
    Size {
        /// Which argument.
        what: &'static str,
        /// Its value.
        value: usize,
        /// The allowed range.
        reason: String,
    },
    /// The outputs do not match the design.
    #[error("{got} outputs for a design of {want} points")]
    Outputs {
        /// Outputs given.
        got: usize,
        /// Points in the design.
        want: usize,
    },
    /// An output is NaN or infinite.
    #[error("output {index} is not finite ({value})")]
    NotFinite {
        /// Index of the point.
        index: usize,
        /// The value.
        value: f64,
    },
    /// All outputs equal: the variance, and so every index, is undefined.
    #[error("the output does not vary over the design (variance {variance:e}): no indices")]
    NoVariance {
        /// The sample variance.
        variance: f64,
    },
    /// A probability outside (0, 1).
    #[error("{what} = {value} is not in (0, 1)")]
    Probability {
        /// Which argument.
        what: &'static str,
        /// Its value.
        value: f64,
    },
}

/// Result of this crate.
pub type Result<T> = std::result::Result<T, SensitivityError>;
