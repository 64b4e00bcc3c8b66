#![doc = include_str!("../README.md")]

pub mod error;
pub mod history;
pub mod pass;
pub mod report;
pub mod scenario;

pub use error::{Result, StudyError};
pub use history::{History, STUDY_COLUMNS};
pub use pass::{CoordAcc, DECAY_WINDOW_MAX, RideAcc, StudyPass, coord_metrics, ride_figures};
pub use report::{
    Comfort, ComfortTable, Conclusion, CoordMetrics, Coverage, Decay, IntegratorFacts, Load,
    LoadTable, ModePair, ModeRow, Modes, PEAK_FLOOR, PairMetrics, Report, SIMILAR_CORRELATION,
    SIMILAR_EXTREME_RATIO, ScenarioFacts, UNSPRUNG_DETREND, UNSPRUNG_WINDOW, VISIBLE_SHARE, Window,
    WindowExtremes, build, conclusions, mac, match_modes,
};
pub use scenario::{
    AxleEvent, DECAY_TIME, FLAT_T_END, Integrator, MAX_SAMPLES, MAX_T_END, Scenario, axle_events,
    default_t_end, last_obstacle_end,
};
