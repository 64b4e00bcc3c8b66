//! The ŠKODA 21 Tr low-floor trolleybus: the 29-body multibody model on `mbs` and
//! the 7-DOF parameters for `linear7`, derived from one vehicle data set.
//!
//! A guided tour:
//! - [`data`]: the vehicle data model ([`VehicleData`]), loaded from TOML
//!   (`fixtures/vehicles/skoda-21tr/vehicle.toml` is embedded as
//!   [`VehicleData::skoda_21tr`]), every item tagged `public` or `estimate`, and
//!   validated with errors that name the item at fault.
//! - [`table`]: characteristic tables (piecewise linear or monotone cubic).
//! - [`elements`]: the force laws (air springs with stops, dampers, tyres with
//!   lift-off) and the model [`Variant`]s.
//! - [`topology`]: the 29-body, 29-joint, 47-DOF kinematic tree.
//! - [`lumping`]: the rules that collapse the tree to the four bodies of the
//!   7-DOF model; parallel-axis theorem for the inertias.
//! - [`seven`]: the nonlinear static equilibrium of the lumped vehicle and the
//!   derived `linear7::Params` (tangent stiffness at equilibrium, the sheet's
//!   damper rule), its undamped modes, and the same set rebuilt on `mbs`
//!   ([`seven::mbs_model`]) for cross-checks.
//! - [`model`]: the 29-body model assembled on `mbs` ([`Trolleybus`]), its
//!   variants and static equilibrium; [`run`]: simulation over a passage;
//!   [`modes`]: damped and undamped modes with their energy content; [`frf`]:
//!   frequency responses.
//! - [`svg`]: the kinematic scheme drawn from the tree.
//! - [`channels`]: named output channels (accelerations of body points, tyre
//!   forces and contact, suspension travel and element forces) with units, the
//!   same names for both models.
//!
//! Conventions: SI units; vehicle frame x forward, y left, z up; roll φ left
//! side up positive, pitch θ nose down positive; outputs are displacements from
//! static equilibrium, positive up. Tyre order: 1 front left, 2 front right,
//! 31 rear left outer, 32 rear left inner, 41 rear right inner, 42 rear right outer.
//!
//! ```
//! use trolleybus::{VehicleData, seven};
//! let data = VehicleData::skoda_21tr()?;
//! let d = seven::derive(&data)?;
//! // The tyres carry the weight at the computed static equilibrium.
//! let w = data.total_mass() * data.gravity;
//! assert!((d.statics.tyre_force_sum() - w).abs() < 1e-9 * w);
//! // Sprung mass: the car body and everything it carries, half of each rod.
//! assert!((d.params.m - 9056.5).abs() < 50.0);
//! # Ok::<(), trolleybus::TrolleybusError>(())
//! ```

pub mod channels;
pub mod data;
pub mod elements;
mod error;
pub mod frf;
pub mod lumping;
pub mod model;
pub mod modes;
pub mod run;
pub mod seven;
pub mod svg;
pub mod table;
pub mod topology;
pub mod uncertainty;

pub use data::{Source, VehicleData};
pub use elements::{Linearity, Variant};
pub use error::TrolleybusError;
pub use model::{
    ENVELOPE_DISPLACEMENT, ENVELOPE_ROTATION, Equilibrium, Histories, RunSummary, Trolleybus,
};
pub use modes::BodyMode;
pub use seven::{Derivation, derive_7dof};
pub use topology::{JointKind, Topology};
