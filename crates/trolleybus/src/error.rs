//! The crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong while loading, validating, lumping or
/// assembling the trolleybus. Every variant names the item it is about.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TrolleybusError {
    /// The vehicle file could not be read.
    #[error("cannot read vehicle file {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// The vehicle file is not valid TOML for the data model.
    #[error("cannot parse vehicle data {origin}: {message}")]
    Parse {
        /// File path, or `<embedded>` / `<string>`.
        origin: String,
        /// The TOML decoder's message (it names the offending key).
        message: String,
    },
    /// An item refers to a table that is not in `[tables]`.
    #[error("{item}: table `{table}` is missing from [tables]")]
    MissingTable {
        /// The referring item, e.g. `air_springs[front_left].table`.
        item: String,
        /// The table name it asks for.
        table: String,
    },
    /// An item refers to a body that is not in `[bodies]`.
    #[error("{item}: body `{body}` is missing from [bodies]")]
    MissingBody {
        /// The referring item, or `topology` for a body the 29-body model needs.
        item: String,
        /// The body name.
        body: String,
    },
    /// An item refers to a tyre model or mount that does not exist.
    #[error("{item}: `{name}` is missing")]
    MissingItem {
        /// The referring item.
        item: String,
        /// What it asks for.
        name: String,
    },
    /// A spring, damper or rod whose two ends coincide (no line of action).
    #[error("{item}: its ends coincide at ({x}, {y}, {z}) m")]
    CoincidentEnds {
        /// The element, e.g. `air_springs[rear_left]`.
        item: String,
        /// The common point, x (m).
        x: f64,
        /// y (m).
        y: f64,
        /// z (m).
        z: f64,
    },
    /// A wheel centre at or below the road surface z = 0.
    #[error("tyre {tyre}: the centre of wheel `{wheel}` is at z = {z} m, at or below the road")]
    WheelBelowRoad {
        /// Tyre name (1, 2, 31, ...).
        tyre: String,
        /// Wheel body.
        wheel: String,
        /// Its centre height (m).
        z: f64,
    },
    /// A characteristic table that cannot be interpolated.
    #[error("table `{table}`: {reason}")]
    InvalidTable {
        /// The table name.
        table: String,
        /// What is wrong with it.
        reason: String,
    },
    /// An `[[uncertainty]]` entry that cannot be used: a bad range, an unknown
    /// path, a range whose end leaves the physical domain of its item.
    #[error("{item}: {reason}")]
    Uncertainty {
        /// The entry, `uncertainty[NAME]`.
        item: String,
        /// What is wrong, naming the data item.
        reason: String,
    },
    /// A number outside its allowed range (mass ≤ 0, negative stiffness, NaN ...).
    #[error("{field} = {value}: {reason}")]
    OutOfRange {
        /// Field path, e.g. `bodies.car_body.mass`.
        field: String,
        /// The offending value.
        value: f64,
        /// The allowed range.
        reason: String,
    },
    /// A static equilibrium iteration that did not converge.
    #[error(
        "static equilibrium of the {model} did not converge: residual {residual} after {iterations} iterations"
    )]
    Equilibrium {
        /// Which model.
        model: String,
        /// Last residual norm (N or N·m).
        residual: f64,
        /// Iterations spent.
        iterations: usize,
    },
    /// The vehicle left the range of motion the model represents (a body or an
    /// axle displaced or rotated far beyond any suspension travel): the run is
    /// meaningless from there on, typically because of an obstacle far larger
    /// than the tyres, or unstable data.
    #[error(
        "{output} = {value} {unit} at t = {time} s from static equilibrium, beyond the ±{limit} {unit} \
         the vehicle model represents: the run is meaningless (obstacle too large for the vehicle, or unstable data)"
    )]
    OutsideEnvelope {
        /// The paper output (`phi`, `theta`, `z`, `z1`, `z2`, `z3`, `phi3`).
        output: String,
        /// Its value (m or rad).
        value: f64,
        /// `m` or `rad`.
        unit: &'static str,
        /// Simulated time (s).
        time: f64,
        /// The limit (m or rad).
        limit: f64,
    },
    /// The multibody engine failed (model check, equilibrium, integration).
    #[error("multibody engine: {0}")]
    Mbs(#[from] mbs::MbsError),
    /// The road input failed.
    #[error("road: {0}")]
    Road(#[from] road::RoadError),
    /// The 7-DOF model failed.
    #[error("7-DOF model: {0}")]
    Linear7(#[from] linear7::Linear7Error),
    /// An output channel name this model does not compute.
    #[error("unknown output channel `{name}` for the {model}; valid: {valid}")]
    UnknownChannel {
        /// The name asked for.
        name: String,
        /// `7-DOF model` or `29-body model`.
        model: &'static str,
        /// The valid names, comma-separated.
        valid: String,
    },
    /// A part of the crate that is not implemented yet (see the README).
    #[error("not implemented: {what}")]
    Unimplemented {
        /// What is missing and why.
        what: String,
    },
}
