//! Road profiles with exact derivatives, test tracks, and the kinematic excitation
//! h(t), ḣ(t), ḧ(t) seen by each tyre of a vehicle passing over them.
//!
//! This crate knows nothing about bodies, masses or models: it is geometry and
//! kinematics of the road alone.
//!
//! * [`profile`]: the [`Profile`] trait and every [`Shape`] (circular segment,
//!   trapezoid, step, haversine, half-sine, pothole, waviness, tabulated, ISO 8608
//!   random), each with h, h', h'' in closed form, its support and its breakpoints.
//!   An ISO 8608 road is defined by its cosine sum and evaluated from a C² quintic
//!   Hermite table of it with a stated error bound ([`iso8608`]).
//! * [`measured`] and [`opencrg`]: measured longitudinal profiles (CSV) and OpenCRG
//!   surfaces sampled along a wheel track, both as tabulated profiles.
//! * [`track`]: profiles placed along x and across the width ([`Lateral`]); the
//!   ŠKODA VÝZKUM track of the paper; TOML loading with field-path errors.
//! * [`coverage`]: the profiles no tyre crosses in a run, and each profile's shortest
//!   length scale (to judge output sampling).
//! * [`passage`]: a track, a [`Motion`] and the [`Tyre`]s; the excitation of each tyre
//!   by the chain rule, its breakpoint times and the time intervals it is off flat road.
//! * [`envelope`] (optional, off by default): the envelope of a rigid wheel of radius r
//!   over a profile, to show what point contact misses.
//! * [`samples`]: canonical cases (the trolleybus tyres, the paper's 40 km/h run).
//!
//! Units are SI (m, s, m/s). Vehicle frame: x forward, y left, z up. Heights are
//! positive up, measured from the flat road.
//!
//! ```
//! use road::{samples, Passage, Motion, Track};
//!
//! let passage = samples::skoda_passage_40kmh();
//! let v = 40.0 / 3.6;
//! // Tyre 2 (front right) is on the crest of the first obstacle (x = 10 m) at t = 10/v.
//! let e = passage.excitation(1, 10.0 / v);
//! assert!((e.h - 0.060).abs() < 1e-12);
//! assert!(e.hd.abs() < 1e-12);
//! // The front left tyre does not meet that obstacle (it lies under the right wheels).
//! assert_eq!(passage.excitation(0, 10.0 / v).h, 0.0);
//! // The loaded fixture drives the same.
//! let toml = "[[obstacles]]\nx = 10\nlateral = \"right\"\ntype = \"circular-segment\"\nheight = 0.06\nradius = 0.551\n";
//! let one = Passage::new(Track::from_toml_str(toml)?, Motion::constant(v)?, samples::trolleybus_tyres())?;
//! assert_eq!(one.excitation(1, 10.0 / v), e);
//! # Ok::<(), road::RoadError>(())
//! ```

pub mod coverage;
pub mod envelope;
pub mod error;
pub mod interp;
pub mod iso8608;
pub mod measured;
pub mod opencrg;
pub mod passage;
pub mod profile;
pub mod samples;
pub mod tabulated;
pub mod times;
mod toml_io;
pub mod track;

pub use coverage::{ScaleKind, SpatialScale, Unreached};
pub use error::RoadError;
pub use iso8608::{Iso8608Class, RandomIso8608Params, RandomRoad};
pub use passage::{Excitation, Motion, Passage, Tyre};
pub use profile::{Profile, ProfileSample, Shape};
pub use tabulated::{Interpolation, Tabulated};
pub use times::Times;
pub use track::{Lateral, Placed, Track};
