//! Canonical cases for tests, doctests, benchmarks and fixtures across the workspace.

use crate::passage::{Motion, Passage, Tyre};
use crate::track::Track;

/// Wheelbase of the ŠKODA 21 Tr used by the study (m).
pub const WHEELBASE: f64 = 5.70;

/// The paper's test speed, 40 km/h, in m/s.
pub const SPEED_40KMH: f64 = 40.0 / 3.6;

/// End time of the paper's simulations (s).
pub const END_TIME: f64 = 9.0;

/// The six tyres of the trolleybus in the workspace's order: 1 front left,
/// 2 front right, 31 rear left outer, 32 rear left inner, 41 rear right inner,
/// 42 rear right outer. Offsets 0, 0, 5.70 ×4 m; y +0.9765, −0.9765, +1.06, +0.74,
/// −0.74, −1.06 m.
#[must_use]
pub fn trolleybus_tyres() -> Vec<Tyre> {
    vec![
        Tyre::new("1", 0.0, 0.9765),
        Tyre::new("2", 0.0, -0.9765),
        Tyre::new("31", WHEELBASE, 1.06),
        Tyre::new("32", WHEELBASE, 0.74),
        Tyre::new("41", WHEELBASE, -0.74),
        Tyre::new("42", WHEELBASE, -1.06),
    ]
}

/// The paper's run: [`Track::skoda_vyzkum`] at a constant 40 km/h, front axle at x = 0
/// at t = 0, by [`trolleybus_tyres`].
#[must_use]
pub fn skoda_passage_40kmh() -> Passage {
    let motion = Motion {
        x0: 0.0,
        v0: SPEED_40KMH,
        accel: 0.0,
    };
    // All inputs are constants checked by this crate's tests; failure is a bug here.
    Passage::new(Track::skoda_vyzkum(), motion, trolleybus_tyres())
        .expect("the canonical ŠKODA passage is valid")
}
