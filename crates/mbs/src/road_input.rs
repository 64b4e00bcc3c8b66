//! The road as seen by the tyres: height and its rate under each tyre.
//!
//! The model decides the vertical position of a wheel; the road input decides
//! where on the road the tyre is (longitudinal and lateral position follow
//! the vehicle's prescribed motion) and therefore the height h(t) and ḣ(t) under it.

/// Road heights under named tyres as functions of time.
pub trait RoadInput: std::fmt::Debug + Send + Sync {
    /// Index of the road tyre named `name`, if the road knows it.
    fn tyre_index(&self, name: &str) -> Option<usize>;
    /// Height h (m, up) and its rate ḣ (m/s) under tyre `i` at time `t` (s).
    fn height(&self, i: usize, t: f64) -> (f64, f64);
    /// Sorted times (s) where h or ḣ of some tyre jump or kink; the integrator
    /// restarts there.
    fn breakpoints(&self) -> Vec<f64>;
}

/// A flat road at height 0 under every tyre, whatever its name.
#[derive(Debug, Clone, Copy, Default)]
pub struct FlatRoad;

impl RoadInput for FlatRoad {
    fn tyre_index(&self, _name: &str) -> Option<usize> {
        Some(0)
    }
    fn height(&self, _i: usize, _t: f64) -> (f64, f64) {
        (0.0, 0.0)
    }
    fn breakpoints(&self) -> Vec<f64> {
        Vec::new()
    }
}

/// A `road` passage: tyre names and positions come from the passage, heights
/// from its track.
impl RoadInput for road::Passage {
    fn tyre_index(&self, name: &str) -> Option<usize> {
        road::Passage::tyre_index(self, name)
    }
    fn height(&self, i: usize, t: f64) -> (f64, f64) {
        let e = self.excitation(i, t);
        (e.h, e.hd)
    }
    fn breakpoints(&self) -> Vec<f64> {
        self.all_breakpoints()
    }
}

/// A shared road (e.g. one passage driven by several models).
impl<T: RoadInput + ?Sized> RoadInput for std::sync::Arc<T> {
    fn tyre_index(&self, name: &str) -> Option<usize> {
        (**self).tyre_index(name)
    }
    fn height(&self, i: usize, t: f64) -> (f64, f64) {
        (**self).height(i, t)
    }
    fn breakpoints(&self) -> Vec<f64> {
        (**self).breakpoints()
    }
}
