//! The study's metrics accumulated row by row, in memory independent of the
//! record length: a study feeds its rows here as the models compute them, and
//! the whole-history functions ([`coord_metrics`], [`ride_figures`],
//! [`crate::build`]) feed theirs, so both give the same numbers.
//!
//! What is kept: running extremes, RMS and difference sums
//! ([`compare::stream`]), a ±0.2 s lag window for the time shift, the weighted
//! comfort and wheel-load accumulators ([`ride::stream`]), and the samples of the
//! decay windows only (the final free window of the body coordinates, at most
//! [`DECAY_WINDOW_MAX`] long, and the unsprung windows of at most
//! [`crate::UNSPRUNG_WINDOW`] each), which the track's obstacles bound,
//! not the record length. The windows and the decay fit are defined in the
//! [`crate::report`] module's documentation.

use std::collections::BTreeMap;

use compare::{DifferenceAcc, ExtremesAcc, RmsAcc, TimeShiftAcc};

use crate::error::{Result, StudyError};
use crate::history::{History, STUDY_COLUMNS};
use crate::report::{
    Comfort, ComfortTable, CoordMetrics, Coverage, Decay, Load, LoadTable, Modes, PEAK_FLOOR,
    PairMetrics, Report, UNSPRUNG_DETREND, UNSPRUNG_WINDOW, Window, WindowExtremes,
};
use crate::scenario::{AxleEvent, Scenario};

/// Longest window of a decay fit over the end of a run or, with no obstacle,
/// over its start (s): twenty periods of the 1 Hz body modes, by when the free
/// motion has fallen far below the peak floor. It bounds the samples a decay fit
/// keeps; the default run's final window (the decay time after the last
/// obstacle) is well inside it.
pub const DECAY_WINDOW_MAX: f64 = 20.0;

/// Search range of the time shift (s).
const MAX_SHIFT: f64 = 0.2;

/// The body coordinates; the others are unsprung.
const SPRUNG: [&str; 3] = ["phi", "theta", "z"];

/// The column `c` of `h` (an error naming the model if it is missing).
pub fn column<'a>(h: &'a History, c: &str, model: &str) -> Result<&'a [f64]> {
    h.column(c).ok_or_else(|| StudyError::MissingColumn {
        model: model.to_string(),
        column: c.to_string(),
    })
}

fn ctx(model: &str, c: &str) -> String {
    format!("{model} model, {c}")
}

/// Centred moving average over `width` seconds (uniform grid assumed), removed.
fn detrend(t: &[f64], v: &[f64], width: f64) -> Vec<f64> {
    if t.len() < 3 {
        return v.to_vec();
    }
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let half = ((0.5 * width / dt).round() as usize).max(1);
    let mut prefix = vec![0.0; v.len() + 1];
    for i in 0..v.len() {
        prefix[i + 1] = prefix[i] + v[i];
    }
    (0..v.len())
        .map(|i| {
            let a = i.saturating_sub(half);
            let b = (i + half + 1).min(v.len());
            v[i] - (prefix[b] - prefix[a]) / (b - a) as f64
        })
        .collect()
}

fn decay_in(t: &[f64], v: &[f64], t0: f64, t1: f64, detrend_width: Option<f64>) -> Result<Decay> {
    let (tw, vw) = compare::window(t, v, t0, t1).map_err(StudyError::compare("decay window"))?;
    let vw: Vec<f64> = match detrend_width {
        Some(w) => detrend(tw, vw, w),
        None => vw.to_vec(),
    };
    // The moving average is exact (linear, time-invariant: a damped exponential keeps
    // its rate) only where its whole width lies inside the window: search there.
    let edge = detrend_width.map_or(0.0, |w| 0.5 * w);
    let opts = compare::DecayOptions::default()
        .floor_rel(PEAK_FLOOR)
        .window(t0 + edge, (t1 - edge).max(t0 + edge));
    let env = if tw.len() >= 3 {
        compare::envelope(tw, &vw, &opts).ok()
    } else {
        None
    };
    let dec = if tw.len() >= 3 {
        compare::log_decrement(tw, &vw, &opts).ok()
    } else {
        None
    };
    Ok(Decay {
        t0,
        t1,
        envelope_rate: env.map(|e| e.rate),
        log_decrement: dec.map(|d| d.delta),
        period: dec.map(|d| d.period),
        peaks: env.map_or(0, |e| e.peaks),
    })
}

/// The free windows (between the end of one event and the start of the next).
fn free_windows(events: &[AxleEvent], t_end: f64) -> Vec<(String, f64, f64)> {
    let mut out = Vec::new();
    for (k, e) in events.iter().enumerate() {
        let next = events
            .iter()
            .skip(k + 1)
            .map(|n| n.t0)
            .find(|&s| s >= e.t1)
            .unwrap_or(t_end);
        if next > e.t1 {
            out.push((e.axle.clone(), e.t1, next));
        }
    }
    out
}

fn own_axle(c: &str) -> &'static str {
    match c {
        "z1" | "z2" => "front",
        _ => "rear",
    }
}

/// Where a coordinate's decay is fitted.
#[derive(Debug, Clone)]
enum DecayPlan {
    /// One window, detrended or not.
    One(f64, f64, Option<f64>),
    /// The unsprung windows; the one where the coordinate moves most is used.
    Largest(Vec<(f64, f64)>),
}

/// The metrics of one coordinate of one model ([`CoordMetrics`]), row by row.
#[derive(Debug, Clone)]
pub struct CoordAcc {
    ext: ExtremesAcc,
    rms: RmsAcc,
    plan: DecayPlan,
    /// The samples inside any window of the plan, in time order.
    kept: (Vec<f64>, Vec<f64>),
    spans: Vec<(f64, f64)>,
}

impl CoordAcc {
    /// An accumulator for coordinate `c` (a name of [`STUDY_COLUMNS`]: `phi`,
    /// `theta` and `z` are the body's, the others unsprung) of a run to `t_end`
    /// (s) with the axle `events` (module docs of [`crate::report`] for the
    /// windows).
    pub fn new(c: &str, events: &[AxleEvent], t_end: f64) -> Self {
        let plan = if SPRUNG.contains(&c) {
            let t0 = events.iter().map(|e| e.t1).fold(0.0, f64::max);
            DecayPlan::One(t0, t_end.min(t0 + DECAY_WINDOW_MAX), None)
        } else {
            let windows: Vec<(f64, f64)> = free_windows(events, t_end)
                .into_iter()
                .filter(|w| w.0 == own_axle(c))
                .map(|(_, a, b)| (a, b.min(a + UNSPRUNG_WINDOW)))
                .collect();
            if windows.is_empty() {
                DecayPlan::One(0.0, t_end.min(DECAY_WINDOW_MAX), Some(UNSPRUNG_DETREND))
            } else {
                DecayPlan::Largest(windows)
            }
        };
        let spans = match &plan {
            DecayPlan::One(a, b, _) => vec![(*a, *b)],
            DecayPlan::Largest(w) => w.clone(),
        };
        Self {
            ext: ExtremesAcc::default(),
            rms: RmsAcc::default(),
            plan,
            kept: (Vec::new(), Vec::new()),
            spans,
        }
    }

    /// Adds the value `v` at time `t` (times increasing).
    pub fn push(&mut self, t: f64, v: f64) {
        self.ext.push(t, v);
        self.rms.push(t, v);
        if self.spans.iter().any(|&(a, b)| a <= t && t <= b) {
            self.kept.0.push(t);
            self.kept.1.push(v);
        }
    }

    /// The metrics; `c` and `model` name the coordinate in errors.
    pub fn finish(&self, c: &str, model: &str) -> Result<CoordMetrics> {
        let e = self
            .ext
            .finish()
            .map_err(StudyError::compare(ctx(model, c)))?;
        let rms = self
            .rms
            .finish()
            .map_err(StudyError::compare(ctx(model, c)))?;
        let (t, v) = (&self.kept.0, &self.kept.1);
        let decay = match &self.plan {
            DecayPlan::One(a, b, d) => decay_in(t, v, *a, *b, *d)?,
            DecayPlan::Largest(windows) => {
                let mut best: Option<(f64, Decay)> = None;
                for &(a, b) in windows {
                    let amp = compare::extremes_in(t, v, a, b)
                        .map(|x| x.max_abs())
                        .unwrap_or(0.0);
                    if best.as_ref().is_none_or(|(m, _)| amp > *m) {
                        best = Some((amp, decay_in(t, v, a, b, Some(UNSPRUNG_DETREND))?));
                    }
                }
                match best {
                    Some((_, d)) => d,
                    None => unreachable!("a Largest plan has at least one window"),
                }
            }
        };
        Ok(CoordMetrics {
            max: e.max,
            t_max: e.t_max,
            min: e.min,
            t_min: e.t_min,
            peak_to_peak: e.peak_to_peak,
            max_abs: e.max_abs(),
            rms,
            decay,
        })
    }
}

/// The metrics of one coordinate `c` of one history (times `t` in s, values `v`
/// in m or rad; extremes, RMS, decay as in the module documentation of
/// [`crate::report`]); `model` names it in errors.
pub fn coord_metrics(
    t: &[f64],
    v: &[f64],
    events: &[AxleEvent],
    c: &str,
    model: &str,
    t_end: f64,
) -> Result<CoordMetrics> {
    let mut acc = CoordAcc::new(c, events, t_end);
    for (&t, &v) in t.iter().zip(v) {
        acc.push(t, v);
    }
    acc.finish(c, model)
}

/// Both models' metrics of one paper coordinate and their comparison.
#[derive(Debug, Clone)]
struct PairAcc {
    lin: CoordAcc,
    non: CoordAcc,
    diff: DifferenceAcc,
    shift: Option<TimeShiftAcc>,
    /// Per axle event, the extremes of both models in its window.
    windows: Vec<(ExtremesAcc, ExtremesAcc)>,
}

/// The study's report metrics ([`Report::metrics`] and [`Report::windows`]) from
/// the two models' paper columns ([`STUDY_COLUMNS`]), row by row.
#[derive(Debug, Clone)]
pub struct StudyPass {
    coords: Vec<PairAcc>,
    /// Per axle event, its window `[t0, t1]`.
    spans: Vec<(f64, f64)>,
}

impl StudyPass {
    /// A pass over the `n` samples of `sc`'s output grid ([`Scenario::times`])
    /// with the axle `events` ([`crate::axle_events`] of the linear model's
    /// passage).
    pub fn new(sc: &Scenario, events: &[AxleEvent], n: usize) -> Result<Self> {
        // The whole-history search took its step from the grid's ends; the grid
        // is i/fs, so its last time is (n − 1)/fs.
        let dt = if n >= 2 {
            ((n - 1) as f64 / sc.sample_rate) / (n - 1) as f64
        } else {
            1.0 / sc.sample_rate
        };
        let spans = events
            .iter()
            .enumerate()
            .map(|(k, e)| (e.t0, events.get(k + 1).map_or(sc.t_end, |n| n.t0)))
            .collect::<Vec<_>>();
        let coords = STUDY_COLUMNS
            .iter()
            .map(|c| PairAcc {
                lin: CoordAcc::new(c, events, sc.t_end),
                non: CoordAcc::new(c, events, sc.t_end),
                diff: DifferenceAcc::default(),
                shift: TimeShiftAcc::new(n, dt, MAX_SHIFT).ok(),
                windows: vec![(ExtremesAcc::default(), ExtremesAcc::default()); spans.len()],
            })
            .collect();
        Ok(Self { coords, spans })
    }

    /// Adds one sample: the paper columns of the linear and the nonlinear model
    /// at time `t`.
    pub fn push(&mut self, t: f64, lin: &[f64; 7], non: &[f64; 7]) {
        for (k, p) in self.coords.iter_mut().enumerate() {
            let (a, b) = (lin[k], non[k]);
            p.lin.push(t, a);
            p.non.push(t, b);
            p.diff.push(t, a, b);
            if let Some(s) = &mut p.shift {
                s.push(a, b);
            }
            for (w, &(t0, t1)) in p.windows.iter_mut().zip(&self.spans) {
                if t0 <= t && t <= t1 {
                    w.0.push(t, a);
                    w.1.push(t, b);
                }
            }
        }
    }

    /// The report of the run: metrics, windows and the paper's conclusions
    /// decided ([`crate::conclusions`]); no ride figures yet ([`RideAcc`] gives
    /// them) and no warnings (a caller with some adds them).
    pub fn report(
        &self,
        sc: &Scenario,
        coverage: Coverage,
        events: Vec<AxleEvent>,
        modes: Modes,
        timing: BTreeMap<String, f64>,
    ) -> Result<Report> {
        let mut metrics = BTreeMap::new();
        for (c, p) in STUDY_COLUMNS.iter().zip(&self.coords) {
            let ml = p.lin.finish(c, "linear")?;
            let mn = p.non.finish(c, "nonlinear")?;
            let d = p
                .diff
                .finish()
                .map_err(StudyError::compare(format!("difference of {c}")))?;
            let shift = p
                .shift
                .as_ref()
                .and_then(|s| s.finish().ok())
                .map(|s| s.shift);
            metrics.insert(
                c.to_string(),
                PairMetrics {
                    extreme_ratio: if ml.max_abs > 0.0 {
                        mn.max_abs / ml.max_abs
                    } else {
                        f64::NAN
                    },
                    linear: ml,
                    nonlinear: mn,
                    max_abs_diff: d.max_abs_diff,
                    rms_diff: d.rms_diff,
                    rel_rms_diff: d.rel_rms_diff,
                    correlation: d.correlation,
                    time_shift: shift,
                },
            );
        }
        let mut windows = Vec::new();
        for (k, e) in events.iter().enumerate() {
            let mut coordinates = BTreeMap::new();
            for (c, p) in STUDY_COLUMNS.iter().zip(&self.coords) {
                let (Ok(x), Ok(y)) = (p.windows[k].0.finish(), p.windows[k].1.finish()) else {
                    continue;
                };
                coordinates.insert(
                    c.to_string(),
                    WindowExtremes {
                        linear: [x.max, x.min],
                        nonlinear: [y.max, y.min],
                    },
                );
            }
            windows.push(Window {
                axle: e.axle.clone(),
                t0: e.t0,
                t1: self.spans[k].1,
                coordinates,
            });
        }
        Ok(crate::report::assemble(
            sc, coverage, events, modes, metrics, windows, timing,
        ))
    }
}

/// One model's comfort and wheel-load figures ([`ride_figures`]), row by row.
pub struct RideAcc {
    model: String,
    /// Per comfort channel: its name, its column in the row, the weighting
    /// stream and the accumulator of the weighted samples.
    comfort: Option<Vec<(String, usize, ride::WeightingStream, ride::ComfortAcc)>>,
    /// Per tyre: `tyre_<n>`, the force column, the contact column, the accumulator.
    loads: Vec<(String, usize, Option<usize>, ride::WheelLoadAcc)>,
}

impl RideAcc {
    /// The figures of the acceleration channels `channels` and the tyres
    /// `static_loads` (name, static force N) of one model's rows with the columns
    /// `names`, at output rate `fs` (Hz). `contact`: use the `tyre_<n>_contact`
    /// columns (the nonlinear model), else F ≤ 0 counts as off the road.
    pub fn new(
        names: &[String],
        fs: f64,
        channels: &[String],
        static_loads: &[(String, f64)],
        contact: bool,
        model: &str,
    ) -> Result<Self> {
        let col = |c: &str| -> Result<usize> {
            names
                .iter()
                .position(|n| n == c)
                .ok_or_else(|| StudyError::MissingColumn {
                    model: model.to_string(),
                    column: c.to_string(),
                })
        };
        let ride_err = |what: String| {
            move |source: ride::RideError| StudyError::Ride {
                model: model.to_string(),
                what,
                source,
            }
        };
        let comfort = if fs >= 2.5 * 100.0 {
            let running = ride::RunningRms::default();
            let mut v = Vec::with_capacity(channels.len());
            for c in channels {
                v.push((
                    c.clone(),
                    col(c)?,
                    ride::WeightingStream::new(ride::Weighting::Wk, fs)
                        .map_err(ride_err(c.clone()))?,
                    ride::ComfortAcc::new(fs, &running).map_err(ride_err(c.clone()))?,
                ));
            }
            Some(v)
        } else {
            None
        };
        let mut loads = Vec::with_capacity(static_loads.len());
        for (name, f) in static_loads {
            loads.push((
                format!("tyre_{name}"),
                col(&format!("tyre_{name}_force"))?,
                if contact {
                    Some(col(&format!("tyre_{name}_contact"))?)
                } else {
                    None
                },
                ride::WheelLoadAcc::new(fs, *f).map_err(ride_err(format!("tyre {name}")))?,
            ));
        }
        Ok(Self {
            model: model.to_string(),
            comfort,
            loads,
        })
    }

    /// Adds one row (the columns given to [`RideAcc::new`]).
    pub fn push(&mut self, row: &[f64]) {
        if let Some(c) = &mut self.comfort {
            for (_, j, w, acc) in c.iter_mut() {
                w.push(row[*j], &mut |a| acc.push(a));
            }
        }
        for (_, f, c, acc) in &mut self.loads {
            acc.push(row[*f], c.map(|c| row[c] > 0.5));
        }
    }

    /// The comfort table (`None` below the 250 Hz the Wk weighting needs) and
    /// the load table.
    pub fn finish(self) -> Result<(Option<ComfortTable>, LoadTable)> {
        let model = self.model;
        let ride_err = |what: &str| {
            let (model, what) = (model.clone(), what.to_string());
            move |source: ride::RideError| StudyError::Ride {
                model,
                what,
                source,
            }
        };
        let comfort = match self.comfort {
            None => None,
            Some(chans) => {
                let mut m = BTreeMap::new();
                for (c, _, w, mut acc) in chans {
                    w.finish(&mut |a| acc.push(a));
                    let r = acc.finish().map_err(ride_err(&c))?;
                    m.insert(
                        c,
                        Comfort {
                            a_w: r.a_w,
                            vdv: r.vdv,
                            mtvv: r.mtvv,
                            peak: r.peak,
                            crest_factor: r.crest_factor,
                            mtvv_ratio: r.mtvv_ratio,
                            vdv_ratio: r.vdv_ratio,
                            category: r
                                .categories
                                .iter()
                                .map(|k| k.label())
                                .collect::<Vec<_>>()
                                .join(" / "),
                        },
                    );
                }
                Some(m)
            }
        };
        let mut loads = BTreeMap::new();
        for (name, _, _, acc) in self.loads {
            let w = acc.finish().map_err(ride_err(&name))?;
            loads.insert(
                name,
                Load {
                    static_load: w.static_load,
                    dlc: w.dlc,
                    min: w.min,
                    max: w.max,
                    time_off_road: w.time_off_road,
                    lift_offs: w.lift_offs,
                },
            );
        }
        Ok((comfort, loads))
    }
}

/// The comfort figures of the acceleration channels `channels` and the load
/// figures of every tyre in `static_loads` (name, static force N), for one
/// model's history `h` (output rate `fs`, Hz): its rows through a [`RideAcc`].
pub fn ride_figures(
    h: &History,
    fs: f64,
    channels: &[String],
    static_loads: &[(String, f64)],
    contact: bool,
    model: &str,
) -> Result<(Option<ComfortTable>, LoadTable)> {
    let mut acc = RideAcc::new(&h.names, fs, channels, static_loads, contact, model)?;
    let mut row = vec![0.0; h.names.len()];
    for i in 0..h.len() {
        for (x, c) in row.iter_mut().zip(&h.columns) {
            *x = c[i];
        }
        acc.push(&row);
    }
    acc.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detrend_removes_a_slow_line_and_keeps_a_fast_sine() {
        // v = 0.5 t + 0.01 sin(2π·10 t): a centred 0.1 s average removes the line exactly
        // (symmetric window) and a whole period of the sine, leaving the sine.
        let t: Vec<f64> = (0..=1000).map(|i| i as f64 * 1e-3).collect();
        let v: Vec<f64> = t
            .iter()
            .map(|&x| 0.5 * x + 0.01 * (2.0 * std::f64::consts::PI * 10.0 * x).sin())
            .collect();
        let d = detrend(&t, &v, 0.1);
        for i in 100..900 {
            let want = 0.01 * (2.0 * std::f64::consts::PI * 10.0 * t[i]).sin();
            // a 101-sample window over a 100-sample period leaves ~1 % of the sine
            assert!((d[i] - want).abs() < 2e-4, "{i}: {} vs {want}", d[i]);
        }
    }
}
