//! The run every study shares: the track, the speed, the output grid, the
//! integrator of the multibody run, and the passage of a set of tyres over the
//! track with its axle events.
//!
//! Units: speeds in m/s ([`Scenario::speed`]) and km/h ([`Scenario::speed_kmh`]),
//! times in s, rates in Hz. Time starts at 0 with the front axle at x = 0 and the
//! vehicle moving at constant speed in +x.

use road::{Motion, Passage, Track, Tyre};

use crate::error::{Result, StudyError};

/// Free decay after the last obstacle in the default end time (s): about four
/// periods of a 1.1 Hz body bounce, in which a 20 %-damped body mode falls to 1 %.
/// The decay verdicts need at least this much free run after the last obstacle.
pub const DECAY_TIME: f64 = 3.5;
/// Default end time on a road without obstacles (s).
pub const FLAT_T_END: f64 = 9.0;
/// Longest run (s), given or default.
pub const MAX_T_END: f64 = 600.0;
/// Largest output grid (samples), against a rate and length that mean nothing.
pub const MAX_SAMPLES: f64 = 5.0e6;

/// A validated scenario ([`Scenario::new`]).
///
/// The fields are public so that a caller may swap the track or its label; the
/// checks of [`Scenario::new`] are then the caller's ([`Scenario::check_grid`]).
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The track.
    pub track: Track,
    /// Where the track came from, for reports (a file name, or a description of an
    /// embedded track).
    pub track_source: String,
    /// Speed (m/s).
    pub speed: f64,
    /// Speed (km/h) as given.
    pub speed_kmh: f64,
    /// Output sample rate (Hz).
    pub sample_rate: f64,
    /// End time (s).
    pub t_end: f64,
    /// Whether `t_end` is the default end time ([`default_t_end`]) rather than a
    /// given one; until [`Scenario::with_tyres`] it is [`FLAT_T_END`].
    pub t_end_default: bool,
    /// Integrator of the multibody runs.
    pub integrator: Integrator,
}

/// The integrator settings of the multibody runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integrator {
    /// Method.
    pub method: mbs::ode::Method,
    /// Relative tolerance, in [1e-13, 1e-2].
    pub rtol: f64,
    /// Absolute tolerance (m, rad, m/s, rad/s), in [1e-15, 1e-2]; `None`: the
    /// default of the kind of model.
    pub atol: Option<f64>,
}

impl Default for Integrator {
    /// DOPRI5 at rtol 1e-6, each model's default atol.
    fn default() -> Self {
        Self {
            method: mbs::ode::Method::Dopri5,
            rtol: 1e-6,
            atol: None,
        }
    }
}

impl Integrator {
    /// Options for the 29-body vehicle: [`trolleybus::Trolleybus::integrator_options`]
    /// with the chosen method and tolerances.
    pub fn for_vehicle(&self) -> mbs::ode::Options {
        self.over(trolleybus::Trolleybus::integrator_options())
    }

    /// Options for a generic model file: the engine's defaults with the
    /// chosen method and tolerances.
    pub fn for_model_file(&self) -> mbs::ode::Options {
        self.over(mbs::ode::Options::default())
    }

    /// The method's name in lower case (`dopri5`, `esdirk`, `bdf`).
    pub fn method_name(&self) -> String {
        format!("{:?}", self.method).to_lowercase()
    }

    /// `base` with the chosen method, rtol, and atol when one was given.
    fn over(&self, base: mbs::ode::Options) -> mbs::ode::Options {
        mbs::ode::Options {
            method: self.method,
            rtol: self.rtol,
            atol: self.atol.unwrap_or(base.atol),
            ..base
        }
    }
}

/// `x` in the interval from `lo` to `hi` (closed at `hi`; at `lo` open or
/// closed), else the error naming `name`, the value and the interval.
fn in_range(name: &'static str, x: f64, lo: f64, hi: f64, lo_open: bool, unit: &str) -> Result<()> {
    let ok = x.is_finite() && (if lo_open { x > lo } else { x >= lo }) && x <= hi;
    if ok {
        return Ok(());
    }
    let l = if lo_open { "(" } else { "[" };
    let f = |v: f64| {
        if v != 0.0 && v.abs() < 1e-3 {
            format!("{v:e}")
        } else {
            format!("{v}")
        }
    };
    let u = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    Err(StudyError::Setting {
        name,
        reason: format!("{}{u} is outside {l}{}, {}]{u}", f(x), f(lo), f(hi)),
    })
}

/// The default end time: the moment the last tyre leaves the last obstacle (for
/// a profile that never ends, such as a step, the moment it reaches it), plus
/// [`DECAY_TIME`], rounded up to a whole second; [`FLAT_T_END`] on a flat road.
pub fn default_t_end(passage: &Passage) -> f64 {
    let last = last_obstacle_end(passage);
    if last.is_finite() && last >= 0.0 {
        (last + DECAY_TIME).ceil()
    } else {
        FLAT_T_END
    }
}

/// The time (s) the last tyre leaves the last non-flat part of the road (for a
/// profile that never ends, the time it reaches it); −∞ on a flat road.
pub fn last_obstacle_end(passage: &Passage) -> f64 {
    let mut last = f64::NEG_INFINITY;
    for i in 0..passage.tyres().len() {
        for &(a, b) in passage.support_times(i) {
            let end = if b.is_finite() { b } else { a };
            if end.is_finite() {
                last = last.max(end);
            }
        }
    }
    last
}

impl Scenario {
    /// Checks the settings, in this order: `speed_kmh` in (0, 200] km/h,
    /// `sample_rate` in [10, 20000] Hz, `t_end` (if given) in (0, 600] s, then the
    /// integrator's `rtol` and `atol` (see [`Integrator`]). The errors are
    /// [`StudyError::Setting`], named by these parameter names.
    pub fn check_settings(
        speed_kmh: f64,
        sample_rate: f64,
        t_end: Option<f64>,
        integrator: &Integrator,
    ) -> Result<()> {
        in_range("speed_kmh", speed_kmh, 0.0, 200.0, true, "km/h")?;
        in_range("sample_rate", sample_rate, 10.0, 20000.0, false, "Hz")?;
        if let Some(t_end) = t_end {
            in_range("t_end", t_end, 0.0, MAX_T_END, true, "s")?;
        }
        in_range("rtol", integrator.rtol, 1e-13, 1e-2, false, "")?;
        if let Some(atol) = integrator.atol {
            in_range("atol", atol, 1e-15, 1e-2, false, "")?;
        }
        Ok(())
    }

    /// A scenario on `track` ([`Scenario::track_source`] says where it came from)
    /// at `speed_kmh` (km/h), sampled at `sample_rate` (Hz) to `t_end` (s).
    /// Without `t_end` the end time is the default for a vehicle's tyres, set by
    /// [`Scenario::with_tyres`] (until then [`FLAT_T_END`]). The settings are
    /// checked by [`Scenario::check_settings`], a given end time's grid by
    /// [`Scenario::check_grid`].
    pub fn new(
        track: Track,
        track_source: impl Into<String>,
        speed_kmh: f64,
        sample_rate: f64,
        t_end: Option<f64>,
        integrator: Integrator,
    ) -> Result<Self> {
        Self::check_settings(speed_kmh, sample_rate, t_end, &integrator)?;
        let sc = Self {
            track,
            track_source: track_source.into(),
            speed: speed_kmh / 3.6,
            speed_kmh,
            sample_rate,
            t_end: t_end.unwrap_or(FLAT_T_END),
            t_end_default: t_end.is_none(),
            integrator,
        };
        if !sc.t_end_default {
            sc.check_grid()?;
        }
        Ok(sc)
    }

    /// With the default end time for `tyres` ([`default_t_end`]) when no end
    /// time was given (the scenario unchanged otherwise); an error if that is
    /// beyond [`MAX_T_END`] or its grid fails [`Scenario::check_grid`].
    pub fn with_tyres(mut self, tyres: &[Tyre]) -> Result<Self> {
        if self.t_end_default {
            let t_end = default_t_end(&self.passage(tyres.to_vec())?);
            if t_end > MAX_T_END {
                return Err(StudyError::DefaultEndTooLate {
                    speed_kmh: self.speed_kmh,
                    t_end,
                    limit: MAX_T_END,
                });
            }
            self.t_end = t_end;
            self.check_grid()?;
        }
        Ok(self)
    }

    /// The output grid is neither too fine (at most [`MAX_SAMPLES`]) nor too short
    /// (at least 3 samples) to mean anything.
    pub fn check_grid(&self) -> Result<()> {
        if self.t_end * self.sample_rate > MAX_SAMPLES {
            return Err(StudyError::TooManySamples {
                sample_rate: self.sample_rate,
                t_end: self.t_end,
            });
        }
        let n = self.samples();
        if n < 3 {
            return Err(StudyError::TooFewSamples {
                t_end: self.t_end,
                sample_rate: self.sample_rate,
                samples: n,
            });
        }
        Ok(())
    }

    /// The output times `i / f_s`, `i = 0 … ⌊t_end·f_s⌋` (s), as a list
    /// ([`Self::grid`] without holding them).
    pub fn times(&self) -> Vec<f64> {
        self.grid().to_vec()
    }

    /// The output times of [`Self::times`] as a grid computed on demand (the same
    /// values, bit for bit): what the streaming runs take, so that a long record
    /// does not hold its time axis.
    #[must_use]
    pub fn grid(&self) -> road::Times<'static> {
        road::Times::uniform(self.samples(), self.sample_rate)
    }

    /// The number of output times, `⌊t_end·f_s⌋ + 1`.
    #[must_use]
    pub fn samples(&self) -> usize {
        (self.t_end * self.sample_rate + 1e-9).floor() as usize + 1
    }

    /// The passage of `tyres` over the track at the constant speed, front axle at
    /// x = 0 at t = 0.
    pub fn passage(&self, tyres: Vec<Tyre>) -> Result<Passage> {
        let motion = Motion::constant(self.speed).map_err(|source| StudyError::Motion {
            speed: self.speed,
            source,
        })?;
        Passage::new(self.track.clone(), motion, tyres).map_err(|source| StudyError::Passage {
            track: self.track_source.clone(),
            source,
        })
    }
}

/// One axle's passage over the non-flat parts of the road, for plots and windows.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AxleEvent {
    /// `"front"` or `"rear"` (or `axle at <offset> m` for other vehicles).
    pub axle: String,
    /// Start (s).
    pub t0: f64,
    /// End (s).
    pub t1: f64,
}

/// The time intervals during which each axle (tyres grouped by offset) has a tyre
/// on a non-flat part of the road, clipped to `[0, t_end]`, in time order.
pub fn axle_events(p: &Passage, t_end: f64) -> Vec<AxleEvent> {
    let mut offsets: Vec<f64> = p.tyres().iter().map(|t| t.offset).collect();
    offsets.sort_by(f64::total_cmp);
    offsets.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let mut out = Vec::new();
    for (k, &off) in offsets.iter().enumerate() {
        let mut iv: Vec<(f64, f64)> = p
            .tyres()
            .iter()
            .enumerate()
            .filter(|(_, t)| (t.offset - off).abs() < 1e-9)
            .flat_map(|(i, _)| p.support_times(i).iter().copied())
            .map(|(a, b)| (a.max(0.0), b.min(t_end)))
            .filter(|(a, b)| b > a)
            .collect();
        iv.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut merged: Vec<(f64, f64)> = Vec::new();
        for (a, b) in iv {
            match merged.last_mut() {
                Some(last) if a <= last.1 => last.1 = last.1.max(b),
                _ => merged.push((a, b)),
            }
        }
        let name = match (k, offsets.len()) {
            (0, _) => "front".to_string(),
            (1, 2) => "rear".to_string(),
            _ => format!("axle at {off} m"),
        };
        out.extend(merged.into_iter().map(|(t0, t1)| AxleEvent {
            axle: name.clone(),
            t0,
            t1,
        }));
    }
    out.sort_by(|a, b| a.t0.total_cmp(&b.t0));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper(t_end: Option<f64>) -> Result<Scenario> {
        Scenario::new(
            Track::skoda_vyzkum(),
            "paper",
            40.0,
            200.0,
            t_end,
            Integrator::default(),
        )
    }

    #[test]
    fn default_end_time_and_events_follow_the_track_geometry() {
        // Obstacle II is a circular segment h = 0.060 m, R = 0.551 m: half chord
        // √(h(2R − h)) ≈ 0.25004 m, crests at 10, 30, 50 m; the rear axle is 5.70 m
        // behind the front one. At v = 40/3.6 m/s the rear tyres leave the last
        // obstacle at (50 + half + 5.70)/v; the default end adds 3.5 s, rounded up.
        let half = (0.060_f64 * (2.0 * 0.551 - 0.060)).sqrt();
        let tyres = road::samples::trolleybus_tyres();
        let sc = paper(None).unwrap().with_tyres(&tyres).unwrap();
        let v = 40.0 / 3.6;
        let p = sc.passage(tyres).unwrap();
        // The support times are x / v of exact breakpoints: to rounding (1e-12 s).
        let last = (50.0 + half + 5.70) / v;
        assert!((last_obstacle_end(&p) - last).abs() < 1e-12);
        assert!((sc.t_end - (last + DECAY_TIME).ceil()).abs() < 1e-12);
        let ev = axle_events(&p, sc.t_end);
        assert_eq!(ev.len(), 6, "{ev:?}");
        let front: Vec<&AxleEvent> = ev.iter().filter(|e| e.axle == "front").collect();
        assert_eq!(front.len(), 3);
        for (e, crest) in front.iter().zip([10.0, 30.0, 50.0]) {
            assert!((e.t0 - (crest - half) / v).abs() < 1e-12, "{e:?}");
            assert!((e.t1 - (crest + half) / v).abs() < 1e-12, "{e:?}");
        }
        // The output grid i/fs reaches t_end exactly when t_end·fs is whole.
        let t = sc.times();
        assert_eq!(t.len(), (sc.t_end * 200.0).round() as usize + 1);
        assert!((t[t.len() - 1] - sc.t_end).abs() < 1e-12);
    }

    #[test]
    fn settings_outside_their_ranges_name_the_setting_and_the_range() {
        let e = |speed, fs, t_end, rtol| {
            let i = Integrator {
                rtol,
                ..Integrator::default()
            };
            Scenario::new(Track::skoda_vyzkum(), "p", speed, fs, t_end, i)
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            e(250.0, 200.0, None, 1e-6),
            "invalid speed_kmh: 250 km/h is outside (0, 200] km/h"
        );
        assert_eq!(
            e(40.0, 5.0, None, 1e-6),
            "invalid sample_rate: 5 Hz is outside [10, 20000] Hz"
        );
        assert_eq!(
            e(40.0, 200.0, Some(f64::NAN), 1e-6),
            "invalid t_end: NaN s is outside (0, 600] s"
        );
        assert_eq!(
            e(40.0, 200.0, None, 1e-14),
            "invalid rtol: 1e-14 is outside [1e-13, 0.01]"
        );
        // 0.01 s at 100 Hz: the samples 0 and 0.01 s only.
        assert_eq!(
            e(40.0, 100.0, Some(0.01), 1e-6),
            "0.01 s at 100 Hz gives 2 output samples; a history needs at least 3"
        );
        assert!(e(40.0, 20000.0, Some(300.0), 1e-6).contains("more than 5 million"));
        assert!(paper(Some(2.0)).is_ok());
    }
}
