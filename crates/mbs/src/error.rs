//! The crate's single error type.

use thiserror::Error;

/// Everything that can go wrong while building, loading or running a model.
///
/// Every variant names what it is about: the path of the bad field in a model
/// (`bodies[3].inertia`), the element, or the simulated time.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum MbsError {
    /// A field of a model has an invalid value.
    #[error("{path}: {message}")]
    Invalid {
        /// Path of the field, e.g. `bodies[3].inertia`.
        path: String,
        /// What is wrong with it.
        message: String,
    },
    /// A name refers to no body, marker, joint or road tyre.
    #[error("{path}: unknown {kind} `{name}`")]
    UnknownName {
        /// Path of the field holding the name.
        path: String,
        /// What kind of thing was looked up (`body`, `marker`, `joint`, `road tyre`).
        kind: String,
        /// The name that was not found.
        name: String,
    },
    /// The joints do not form a tree rooted at the ground.
    #[error("joint graph: {message}")]
    Topology {
        /// Description (cycle, body without joint, body with two joints).
        message: String,
    },
    /// A force element failed during evaluation (e.g. a table evaluated
    /// outside its range with `extrapolation = "error"`).
    #[error("element `{element}` at t = {time} s: {message}")]
    Element {
        /// Element name.
        element: String,
        /// Simulated time (s).
        time: f64,
        /// What happened.
        message: String,
    },
    /// A non-finite number appeared in the state or its derivative.
    #[error("non-finite {what} at t = {time} s")]
    NonFinite {
        /// Which quantity (e.g. `state`, `acceleration of coordinate car.z`).
        what: String,
        /// Simulated time (s).
        time: f64,
    },
    /// A Bryant angle came within [`crate::BRYANT_LIMIT`] of the ±90° at which its
    /// joint's parametrisation is singular: the run means nothing from there on.
    #[error(
        "coordinate {coordinate} reached {angle:.3} rad at t = {time} s, within {margin_deg}° of \
         the ±90° singularity of its joint's Bryant angles: the motion is beyond what the model \
         represents"
    )]
    NearSingularAngle {
        /// Name of the coordinate (the second Bryant angle of a BUNC or BSPH joint).
        coordinate: String,
        /// Its value (rad).
        angle: f64,
        /// Simulated time (s).
        time: f64,
        /// The margin to ±90° that triggers the error (degrees).
        margin_deg: f64,
    },
    /// The joint-space mass matrix lost positive definiteness.
    #[error("mass matrix not positive definite at coordinate {coordinate} (t = {time} s)")]
    SingularMassMatrix {
        /// Name of the coordinate whose pivot failed.
        coordinate: String,
        /// Simulated time (s).
        time: f64,
    },
    /// The linearised model's dynamic stiffness K − ω²M + iωB is singular at
    /// this frequency (an undamped resonance, or ω = 0 with a free coordinate).
    #[error(
        "linearised model singular at ω = {omega} rad/s (undamped resonance or free coordinate)"
    )]
    SingularLinearization {
        /// Angular frequency (rad/s).
        omega: f64,
    },
    /// Static equilibrium (or another nonlinear solve) did not converge.
    #[error("{what} did not converge: residual {residual:e} after {iterations} iterations")]
    NoConvergence {
        /// Which analysis.
        what: String,
        /// Final residual norm (N or N·m).
        residual: f64,
        /// Iterations spent.
        iterations: usize,
    },
    /// A state vector of the wrong length was passed.
    #[error("{what}: expected length {expected}, got {got}")]
    Dimension {
        /// Which argument.
        what: String,
        /// Required length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// A model file could not be parsed.
    #[error("{file}: {message}")]
    Parse {
        /// File name (or `<string>`).
        file: String,
        /// Parser message, including the path of the bad field.
        message: String,
    },
    /// A model file could not be read.
    #[error("reading {file}: {source}")]
    Io {
        /// File name.
        file: String,
        /// Underlying error.
        #[source]
        source: std::io::Error,
    },
    /// Failure of the time integrator; a failure of the model's own
    /// evaluation comes back structured in [`crate::ode::OdeError::System`].
    #[error(transparent)]
    Ode(#[from] crate::ode::OdeError<Box<MbsError>>),
}

impl From<crate::ode::OdeError<MbsError>> for MbsError {
    fn from(e: crate::ode::OdeError<MbsError>) -> MbsError {
        MbsError::Ode(e.map_source(Box::new))
    }
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, MbsError>;

pub(crate) fn invalid(path: impl Into<String>, message: impl Into<String>) -> MbsError {
    MbsError::Invalid {
        path: path.into(),
        message: message.into(),
    }
}
