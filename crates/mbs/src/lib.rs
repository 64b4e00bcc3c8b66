//! A generic tree-structured rigid multibody engine in joint coordinates.
//!
//! # What it is
//! Rigid bodies (mass, centre of mass, full inertia tensor, named markers)
//! joined to the ground by a tree of joints (BUNC, BSPH, UNI12, UNI23,
//! PRI1–3, REV1–3, FIXED), loaded by gravity and force elements
//! (point-to-point spring-dampers with tables, one-sided stops, bushings,
//! joint spring-dampers, coordinate couplings, point-contact tyres that can
//! leave the road, Maxwell dampers with an internal state). Loops are closed
//! by force elements, never by joints.
//!
//! # The mathematics in brief
//! The state is `y = [q, q̇, z]` with z the force elements' own states (a
//! Maxwell damper's damper elongation; empty for most models) and q the joint coordinates (minimal: rotations
//! of BUNC/BSPH are Bryant angles x-y-z, singular only at ±90° of the second
//! angle, far outside a road vehicle's motion). The equations of motion
//! `H(q) q̈ = τ(q, q̇, t) − C(q, q̇)` are solved recursively in world-frame
//! spatial algebra ([`spatial`]): the right-hand side by the articulated-body
//! algorithm (O(n), no mass matrix, gravity as a base acceleration); the
//! mass matrix by the composite-rigid-body algorithm with Featherstone's
//! sparse `Lᵀ L` factorisation (no fill-in for a tree) and C by recursive
//! Newton–Euler, for the element Jacobian and the static analyses
//! ([`dynamics`]). Force elements ([`elements`], one module per type) add
//! point forces to bodies or generalised forces to coordinates. Static
//! equilibrium solves `Q(q) = τ − C = 0` by a globalised Newton method, which
//! also linearises the model (M, B, K) and computes its modes ([`solve`]).
//! Time integration is [`ode`] (Dormand–Prince 5(4), ESDIRK4(3), variable-order
//! NDF/BDF 1–5) with tyre lift-off/touchdown events and the road's
//! breakpoints ([`System::simulate`]).
//!
//! # Layers
//! * [`model`] — the description ([`ModelSpec`], files, [`ModelBuilder`])
//!   compiled into an immutable [`Model`] holding every per-model constant;
//!   share it as `Arc<Model>` ([`System::shared`]).
//! * [`dynamics`] — spatial algebra and the tree recursions; their buffers
//!   are a [`Workspace`] (= [`Data`]), one per thread.
//! * [`elements`] — the force elements.
//! * [`solve`] — [`System`] (model + road + data + the hybrid contact state),
//!   simulation, events, statics, linearisation, modes.
//! * [`ode`] — the generic integrators, with typed errors
//!   ([`ode::OdeError`] carries the time and the system's own error).
//!
//! Units SI (m, kg, s, N, rad); world frame x forward, y left, z up, gravity
//! (0, 0, −9.81) m/s² unless set.
//!
//! # Example: a pendulum
//! ```
//! use mbs::{BodySpec, JointSpec, JointType, ModelBuilder, System, ode::Options};
//! // A 1 kg point-like bob 1 m below a revolute axis along y, released at 0.1 rad.
//! let model = ModelBuilder::new("pendulum")
//!     .body(BodySpec::new("bob", 1.0, [0.0, 0.0, -1.0], [1e-6, 1e-6, 1e-6]))
//!     .joint(JointSpec::new("pivot", JointType::Rev2, "ground", "bob").initial(vec![0.1], vec![0.0]))
//!     .build()?;
//! let mut sys = System::flat(model);
//! let y0 = sys.model().initial_state();
//! let period = 2.0 * std::f64::consts::PI * (1.0f64 / 9.81).sqrt();
//! let run = sys.simulate(0.0, &y0, &[period], &Options { rtol: 1e-10, atol: 1e-12, ..Options::default() })?;
//! // Small-amplitude pendulum: back near its start after one linear period
//! // (0.1 rad amplitude lengthens the period by ≈ 0.06 %, hence 1e-3 rad).
//! assert!((run.y[0][0] - 0.1).abs() < 1e-3);
//! # Ok::<(), mbs::MbsError>(())
//! ```

pub mod dynamics;
pub mod elements;
pub mod error;
pub mod model;
pub mod ode;
pub mod road_input;
pub mod samples;
pub mod solve;
pub mod table;

// The module paths of the flat layout this crate had before its folders,
// kept so that `mbs::spec::…`, `mbs::system::…` and the like still resolve.
pub use dynamics::spatial;
pub use model::spec;
pub use solve::{jacobian, simulate, system};

/// Static equilibrium, linearisation and modal analysis (the items of
/// [`solve::statics`], [`solve::linearisation`] and [`solve::modes`] under
/// their former common path).
pub mod analysis {
    pub use crate::solve::frequency::{OutputRows, Response, RoadLinearization, linearize_road};
    pub use crate::solve::linearisation::{
        Linearization, StateLinearization, linearize, linearize_states,
    };
    pub use crate::solve::modes::{Mode, modal_analysis};
    pub use crate::solve::statics::{Equilibrium, EquilibriumOptions, static_equilibrium};
}

/// Margin (rad, 5°) to the ±90° singularity of a joint's second Bryant angle
/// within which [`System::simulate`] refuses the run ([`MbsError::NearSingularAngle`]):
/// near the singularity the joint rates grow without bound and the coordinates no
/// longer describe the motion.
pub const BRYANT_LIMIT: f64 = 5.0 * std::f64::consts::PI / 180.0;

pub use analysis::{
    Equilibrium, EquilibriumOptions, Linearization, Mode, RoadLinearization, StateLinearization,
    linearize, linearize_road, linearize_states, modal_analysis, static_equilibrium,
};
pub use dynamics::{Data, Workspace};
pub use error::{MbsError, Result};
pub use jacobian::JacobianKind;
pub use model::{Model, ModelBuilder};
pub use road_input::{FlatRoad, RoadInput};
pub use simulate::{Run, Sample};
pub use spec::{
    BodySpec, CoordinateRef, ElementSpec, GROUND, JointSpec, JointType, MarkerRef, MarkerSpec,
    ModelSpec, PreloadSpec, StopTarget,
};
pub use system::{BodyFrame, Channel, ContactMode, Evaluation, System};
pub use table::{Extrapolation, Interpolation, Law, Table};
