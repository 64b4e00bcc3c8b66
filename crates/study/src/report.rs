//! The study report (`report.json` of the `tbus` program): modal frequencies side
//! by side, the metrics of both models, and the paper's conclusions recomputed
//! from the metrics (never typed in).
//!
//! Units: displacements in m, rotations in rad, times in s, rates in 1/s,
//! frequencies in Hz, accelerations in m/s², forces in N. The coordinates are
//! [`STUDY_COLUMNS`], positive up (φ left side up, θ nose down positive), from
//! static equilibrium.
//!
//! ## Metrics
//! Per coordinate of [`STUDY_COLUMNS`] and model: extremes and their times, RMS over
//! the whole run, and the decay of the free response:
//!
//! * body coordinates (φ, θ, z) decay in the *final free window*, from the moment the
//!   last axle leaves the last obstacle to the end of the run (at most
//!   [`crate::DECAY_WINDOW_MAX`] long; with no obstacle the unsprung ones use the first
//!   that long of the run);
//! * unsprung coordinates decay in the free window after their own axle (z1, z2:
//!   front; z3, φ3: rear) leaves an obstacle, at most [`UNSPRUNG_WINDOW`] long and
//!   ending before the next obstacle; of those windows the one where the coordinate
//!   moves most is used. The slow body motion that the axle follows is removed by
//!   subtracting a centred moving average over [`UNSPRUNG_DETREND`] seconds, which
//!   leaves the wheel-hop oscillation whose decay is meant.
//!
//! The decay figure is the exponential envelope rate σ (1/s) fitted to the peaks
//! (`compare::envelope`), with the logarithmic decrement beside it.
//!
//! ## Conclusions (section 4 of the paper)
//! 1. Nonlinear extremes are higher: `max|x|` of z, z1, z2, z3 larger in the nonlinear model.
//! 2. Unsprung decay is slower in the nonlinear model: σ of z1, z2, z3 smaller.
//! 3. Sprung decay is faster in the nonlinear model: σ of z larger.
//! 4. "Not as different as supposed", quantified: for z, z1, z2, z3 the normalised
//!    correlation of the two histories is at least [`SIMILAR_CORRELATION`] and the
//!    extremes differ by less than [`SIMILAR_EXTREME_RATIO`] (relative).

use std::collections::BTreeMap;

use serde::Serialize;

use crate::error::{Result, StudyError};
use crate::history::{History, STUDY_COLUMNS};
use crate::scenario::{AxleEvent, DECAY_TIME, Scenario};

/// Longest free window used for an unsprung decay (s): ten periods of a 10 Hz wheel hop.
pub const UNSPRUNG_WINDOW: f64 = 1.0;
/// Width of the moving average removed from unsprung histories before the decay fit (s):
/// about one wheel-hop period, so the hop averages out and the body motion stays.
pub const UNSPRUNG_DETREND: f64 = 0.1;
/// Correlation at and above which two histories count as "not very different".
pub const SIMILAR_CORRELATION: f64 = 0.8;
/// Relative difference of extremes below which they count as "not very different".
pub const SIMILAR_EXTREME_RATIO: f64 = 0.5;
/// Noise floor of the peak search (fraction of the largest peak in the window).
pub const PEAK_FLOOR: f64 = 0.02;

#[cfg(test)]
use crate::pass::coord_metrics;

/// One natural mode, the same shape of record for both models.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeRow {
    /// Undamped natural frequency (Hz); |λ|/2π for an overdamped pair.
    pub frequency_hz: f64,
    /// Damped natural frequency (Hz); 0 for an overdamped pair.
    pub damped_hz: f64,
    /// Damping ratio (–); > 1 for an overdamped pair.
    pub damping_ratio: f64,
    /// The coordinate (7-DOF name) or body that dominates the shape.
    pub dominant: String,
}

/// Decay of one coordinate in one free window.
#[derive(Debug, Clone, Serialize)]
pub struct Decay {
    /// Start of the window (s).
    pub t0: f64,
    /// End of the window (s).
    pub t1: f64,
    /// Envelope rate σ (1/s); `None` with fewer than three peaks.
    pub envelope_rate: Option<f64>,
    /// Logarithmic decrement (–); `None` with fewer than two peaks of one polarity.
    pub log_decrement: Option<f64>,
    /// Damped period of the peaks used by the decrement (s).
    pub period: Option<f64>,
    /// Peaks in the envelope fit.
    pub peaks: usize,
}

/// Metrics of one coordinate of one model.
#[derive(Debug, Clone, Serialize)]
pub struct CoordMetrics {
    /// Largest value (m or rad).
    pub max: f64,
    /// Its time (s).
    pub t_max: f64,
    /// Smallest value (m or rad).
    pub min: f64,
    /// Its time (s).
    pub t_min: f64,
    /// max − min.
    pub peak_to_peak: f64,
    /// max(|max|, |min|).
    pub max_abs: f64,
    /// RMS over the run.
    pub rms: f64,
    /// Decay of the free response (see the module docs).
    pub decay: Decay,
}

/// Nonlinear against linear, one coordinate.
#[derive(Debug, Clone, Serialize)]
pub struct PairMetrics {
    /// The linear 7-DOF model.
    pub linear: CoordMetrics,
    /// The nonlinear multibody model.
    pub nonlinear: CoordMetrics,
    /// Largest |nonlinear − linear| (m or rad).
    pub max_abs_diff: f64,
    /// RMS of nonlinear − linear.
    pub rms_diff: f64,
    /// rms_diff / rms(linear).
    pub rel_rms_diff: Option<f64>,
    /// Normalised correlation of the two histories.
    pub correlation: Option<f64>,
    /// Time shift of nonlinear against linear (s, + nonlinear lags), within ±0.2 s.
    pub time_shift: Option<f64>,
    /// nonlinear max_abs / linear max_abs.
    pub extreme_ratio: f64,
}

/// Extremes of one coordinate in one window, both models.
#[derive(Debug, Clone, Serialize)]
pub struct WindowExtremes {
    /// Linear max, min.
    pub linear: [f64; 2],
    /// Nonlinear max, min.
    pub nonlinear: [f64; 2],
}

/// The window from one axle event to the next event (or the end).
#[derive(Debug, Clone, Serialize)]
pub struct Window {
    /// Axle that enters the obstacle.
    pub axle: String,
    /// Start (s): the axle reaches the obstacle.
    pub t0: f64,
    /// End (s): the next event or the end of the run.
    pub t1: f64,
    /// Per coordinate.
    pub coordinates: BTreeMap<String, WindowExtremes>,
}

/// One of the paper's conclusions checked on our models.
#[derive(Debug, Clone, Serialize)]
pub struct Conclusion {
    /// Short key.
    pub id: String,
    /// The paper's statement.
    pub statement: String,
    /// How it is decided here.
    pub criterion: String,
    /// Whether it holds on our models; `None` (JSON `null`) when the run cannot
    /// decide it (see `reason`).
    pub holds: Option<bool>,
    /// `holds`, `does not hold` or `undetermined`.
    pub verdict: &'static str,
    /// Why the verdict is undetermined.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// The numbers that decide it.
    pub numbers: BTreeMap<String, f64>,
}

impl Conclusion {
    fn new(
        id: &str,
        statement: &str,
        criterion: String,
        decided: std::result::Result<bool, String>,
        numbers: BTreeMap<String, f64>,
    ) -> Self {
        let (holds, verdict, reason) = match decided {
            Ok(true) => (Some(true), "holds", None),
            Ok(false) => (Some(false), "does not hold", None),
            Err(why) => (None, "undetermined", Some(why)),
        };
        Self {
            id: id.into(),
            statement: statement.into(),
            criterion,
            holds,
            verdict,
            reason,
            numbers,
        }
    }
}

/// What the run covers, for deciding whether the paper's verdicts apply.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coverage {
    /// The track is the paper's obstacle track (ŠKODA VÝZKUM, three obstacle II).
    pub paper_track: bool,
    /// The time the last tyre leaves the last obstacle (s).
    pub last_obstacle_end: f64,
    /// End of the run (s).
    pub t_end: f64,
}

impl Coverage {
    /// Why no verdict applies at all, if so.
    fn unusable(&self) -> Option<String> {
        if !self.paper_track {
            return Some(
                "the paper's verdicts are defined on its obstacle track (ŠKODA VÝZKUM, three obstacle II), not on this one"
                    .into(),
            );
        }
        if self.t_end < self.last_obstacle_end {
            return Some(format!(
                "the run ends at {} s, before the last tyre leaves the last obstacle at {:.3} s",
                self.t_end, self.last_obstacle_end
            ));
        }
        None
    }

    /// Why the decay verdicts cannot be decided, if so.
    fn too_short_to_decay(&self) -> Option<String> {
        self.unusable().or_else(|| {
            let free = self.t_end - self.last_obstacle_end;
            (free < DECAY_TIME).then(|| {
                format!(
                    "the run leaves {free:.2} s of free decay after the last obstacle, less than the {} s the decay verdicts need",
                    DECAY_TIME
                )
            })
        })
    }
}

/// The natural modes of both models, each list by ascending frequency, and their
/// match by shape (`pairs`, in `report.md` and `report.html`; not in
/// `report.json`, whose shape the golden files fix).
#[derive(Debug, Clone, Serialize)]
pub struct Modes {
    /// Linear 7-DOF model.
    pub linear: Vec<ModeRow>,
    /// Nonlinear multibody model (linearised about static equilibrium).
    pub nonlinear: Vec<ModeRow>,
    /// The modes matched by shape ([`match_modes`]); empty when the shapes are
    /// not known (then the tables list the modes by frequency only).
    #[serde(skip)]
    pub pairs: Vec<ModePair>,
}

/// One row of the modes table matched by shape.
#[derive(Debug, Clone, Serialize)]
pub struct ModePair {
    /// The 7-DOF mode (index into its list), if any.
    pub linear: Option<usize>,
    /// The 29-body mode (index into its list of shapes), if any.
    pub nonlinear: Option<usize>,
    /// Modal assurance criterion of the two shapes (0–1), when both exist.
    pub mac: Option<f64>,
}

/// A 29-body mode with less than this share of its kinetic energy in the
/// coordinates the seven describe (its visibility, given to [`match_modes`]) is a
/// local mode (steering, seat, motor,
/// damper rod) that the 7-DOF model does not have: it is never matched, whatever
/// its MAC (the MAC of a tiny vector says nothing about the motion).
pub const VISIBLE_SHARE: f64 = 0.5;

/// Modal assurance criterion |aᴴ W b|² / ((aᴴ W a)(bᴴ W b)) of two complex shapes
/// over [φ, θ, z, z1, z2, z3, φ3] (`[re, im]` per coordinate), W = diag(w²): `w`
/// turns each coordinate into a length (1 for displacements, a lever arm in m for
/// rotations) so that no unit dominates. 1 for proportional shapes (any complex
/// factor), 0 for W-orthogonal ones; 0 when either shape is zero.
pub fn mac(a: &[[f64; 2]; 7], b: &[[f64; 2]; 7], w: &[f64; 7]) -> f64 {
    let (mut re, mut im, mut aa, mut bb) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..7 {
        let w2 = w[i] * w[i];
        let ([ar, ai], [br, bi]) = (a[i], b[i]);
        // conj(a) b = (ar − i ai)(br + i bi)
        re += w2 * (ar * br + ai * bi);
        im += w2 * (ar * bi - ai * br);
        aa += w2 * (ar * ar + ai * ai);
        bb += w2 * (br * br + bi * bi);
    }
    if aa == 0.0 || bb == 0.0 {
        return 0.0;
    }
    (re * re + im * im) / (aa * bb)
}

/// Matches the 7-DOF modes (`linear` shapes) with the 29-body modes (`nonlinear`
/// shapes projected onto the seven coordinates, with their visibility): greedily by descending MAC, each mode at
/// most once, 29-body modes with a visibility below [`VISIBLE_SHARE`] excluded,
/// an oscillating mode matched only with an oscillating one and an overdamped
/// root (`true` beside the shape) only with an overdamped one. Rows: the 7-DOF modes in their order (with their match or none),
/// then the unmatched 29-body modes in theirs.
pub fn match_modes(
    linear: &[([[f64; 2]; 7], bool)],
    nonlinear: &[([[f64; 2]; 7], f64, bool)],
    w: &[f64; 7],
) -> Vec<ModePair> {
    let mut cand = Vec::new();
    for (i, (a, a_over)) in linear.iter().enumerate() {
        for (j, (b, vis, b_over)) in nonlinear.iter().enumerate() {
            if *vis >= VISIBLE_SHARE && a_over == b_over {
                cand.push((mac(a, b, w), i, j));
            }
        }
    }
    cand.sort_by(|x, y| y.0.total_cmp(&x.0));
    let mut lin_of = vec![None; linear.len()];
    let mut taken = vec![false; nonlinear.len()];
    for (m, i, j) in cand {
        if lin_of[i].is_none() && !taken[j] {
            lin_of[i] = Some((j, m));
            taken[j] = true;
        }
    }
    let mut rows: Vec<ModePair> = lin_of
        .iter()
        .enumerate()
        .map(|(i, m)| ModePair {
            linear: Some(i),
            nonlinear: m.map(|x| x.0),
            mac: m.map(|x| x.1),
        })
        .collect();
    rows.extend(
        (0..nonlinear.len())
            .filter(|&j| !taken[j])
            .map(|j| ModePair {
                linear: None,
                nonlinear: Some(j),
                mac: None,
            }),
    );
    rows
}

/// Scenario facts recorded in the report.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioFacts {
    /// Track source.
    pub track: String,
    /// Speed (km/h).
    pub speed_kmh: f64,
    /// Output sample rate (Hz).
    pub sample_rate_hz: f64,
    /// End time (s).
    pub t_end_s: f64,
    /// Integrator of the 29-body run.
    pub integrator: IntegratorFacts,
    /// Axle passages over the non-flat road.
    pub events: Vec<AxleEvent>,
}

/// The integrator settings of the 29-body run.
#[derive(Debug, Clone, Serialize)]
pub struct IntegratorFacts {
    /// `dopri5`, `esdirk` or `bdf`.
    pub method: String,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance (m, rad, m/s, rad/s).
    pub atol: f64,
}

/// The whole report (`report.json`).
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// What was run.
    pub scenario: ScenarioFacts,
    /// Natural modes of both models.
    pub modes: Modes,
    /// Per coordinate.
    pub metrics: BTreeMap<String, PairMetrics>,
    /// Extremes between successive axle events.
    pub windows: Vec<Window>,
    /// The paper's conclusions.
    pub conclusions: Vec<Conclusion>,
    /// Warnings of the run: results that deserve a second look (empty from this
    /// crate; the `tbus` program puts its run's warnings here).
    pub warnings: Vec<String>,
    /// ISO 2631-1 comfort figures: `comfort.<model>.<channel>` for the vertical
    /// acceleration channels (`…_az`) of `linear` and `nonlinear`; empty when the
    /// output rate is below the 250 Hz the Wk weighting needs (see
    /// `comfort_skipped`).
    pub comfort: BTreeMap<String, ComfortTable>,
    /// Why no comfort figures were computed, if none were.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub comfort_skipped: Option<String>,
    /// Wheel loads: `loads.<model>.tyre_<n>` for every tyre of both models.
    pub loads: BTreeMap<String, LoadTable>,
    /// Wall-clock times (s); ignored by the golden comparison.
    pub timing: BTreeMap<String, f64>,
}

/// ISO 2631-1 comfort figures of one acceleration channel, Wk-weighted
/// (`ride::weighted_comfort_metrics`, running RMS τ = 1 s, linear integration)
/// over the whole record, which starts from rest at t = 0.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comfort {
    /// Frequency-weighted RMS a_w (m/s²).
    pub a_w: f64,
    /// Vibration dose value (m/s^1.75).
    pub vdv: f64,
    /// Maximum transient vibration value, largest 1 s running RMS (m/s²).
    pub mtvv: f64,
    /// Largest |a_w(t)| (m/s²).
    pub peak: f64,
    /// Crest factor peak / a_w (–); `null` for a zero a_w.
    pub crest_factor: Option<f64>,
    /// MTVV / a_w (–); above 1.5 ISO 2631-1 §6.3.3 asks for MTVV besides a_w.
    pub mtvv_ratio: Option<f64>,
    /// VDV / (a_w·T^¼) (–); above 1.75 §6.3.3 asks for VDV besides a_w.
    pub vdv_ratio: Option<f64>,
    /// ISO 2631-1 Annex C comfort band(s) of a_w (they overlap: one or two).
    pub category: String,
}

/// Comfort figures of one model by channel.
pub type ComfortTable = BTreeMap<String, Comfort>;

/// Wheel-load figures of one model by tyre (`tyre_<n>`).
pub type LoadTable = BTreeMap<String, Load>;

/// Wheel-load figures of one tyre (`ride::wheel_load_metrics`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Load {
    /// Static load F_static (N): the tyre's force at the model's static
    /// equilibrium (linear: the lumped vehicle's; nonlinear: the 29-body one's).
    pub static_load: f64,
    /// Dynamic load coefficient σ_F / F_static (–), σ_F about the record mean.
    pub dlc: f64,
    /// Smallest force (N).
    pub min: f64,
    /// Largest force (N).
    pub max: f64,
    /// Time off the road (s): nonlinear model, samples out of contact; linear
    /// model (bilateral tyres), samples with F ≤ 0, where a real tyre would lift.
    pub time_off_road: f64,
    /// Number of lift-offs (a sample off the road after one on it).
    pub lift_offs: usize,
}

/// Builds the report from the two histories (same output grid, the columns
/// [`STUDY_COLUMNS`]) and the modes: their rows fed to a [`crate::StudyPass`]
/// (a streaming study feeds one as it runs). `coverage` says which verdicts the
/// run can decide, `events` are the linear model's axle events
/// ([`crate::axle_events`]), `timing` is copied into [`Report::timing`]. The
/// report has no ride figures and no warnings.
pub fn build(
    sc: &Scenario,
    coverage: Coverage,
    events: Vec<AxleEvent>,
    lin: &History,
    non: &History,
    modes: Modes,
    timing: BTreeMap<String, f64>,
) -> Result<Report> {
    let mut pass = crate::pass::StudyPass::new(sc, &events, lin.len())?;
    fn cols<'a>(h: &'a History, model: &str) -> Result<Vec<&'a [f64]>> {
        STUDY_COLUMNS
            .iter()
            .map(|c| crate::pass::column(h, c, model))
            .collect()
    }
    let (a, b) = (cols(lin, "linear")?, cols(non, "nonlinear")?);
    if lin.t.len() != non.t.len() {
        return Err(StudyError::GridMismatch {
            linear: lin.len(),
            nonlinear: non.len(),
        });
    }
    let (mut ra, mut rb) = ([0.0; 7], [0.0; 7]);
    for i in 0..lin.len() {
        for j in 0..7 {
            ra[j] = a[j][i];
            rb[j] = b[j][i];
        }
        pass.push(lin.t[i], &ra, &rb);
    }
    pass.report(sc, coverage, events, modes, timing)
}

/// The report of a run from its metrics, windows and modes (the conclusions
/// decided here, the ride figures and warnings still empty).
pub(crate) fn assemble(
    sc: &Scenario,
    coverage: Coverage,
    events: Vec<AxleEvent>,
    modes: Modes,
    metrics: BTreeMap<String, PairMetrics>,
    windows: Vec<Window>,
    timing: BTreeMap<String, f64>,
) -> Report {
    let conclusions = conclusions(&metrics, &coverage);
    Report {
        scenario: ScenarioFacts {
            track: sc.track_source.clone(),
            speed_kmh: sc.speed_kmh,
            sample_rate_hz: sc.sample_rate,
            t_end_s: sc.t_end,
            integrator: {
                let o = sc.integrator.for_vehicle();
                IntegratorFacts {
                    method: sc.integrator.method_name(),
                    rtol: o.rtol,
                    atol: o.atol,
                }
            },
            events,
        },
        modes,
        metrics,
        windows,
        conclusions,
        warnings: Vec::new(),
        comfort: BTreeMap::new(),
        comfort_skipped: None,
        loads: BTreeMap::new(),
        timing,
    }
}

/// The paper's four conclusions (see the module documentation), decided by the
/// metrics `m` (by coordinate name) where the run covers what they need
/// (`coverage`), else undetermined with the reason; in the order
/// `extremes_higher_nonlinear`, `unsprung_decay_slower_nonlinear`,
/// `sprung_decay_faster_nonlinear`, `not_as_different_as_supposed`.
pub fn conclusions(m: &BTreeMap<String, PairMetrics>, coverage: &Coverage) -> Vec<Conclusion> {
    let mut out = Vec::new();
    let plotted = ["z", "z1", "z2", "z3"];
    let missing = |c: &str| format!("no metrics for {c}");

    let mut numbers = BTreeMap::new();
    let mut decided = Ok(true);
    for c in plotted {
        if let Some(p) = m.get(c) {
            numbers.insert(format!("{c}.linear_max_abs"), p.linear.max_abs);
            numbers.insert(format!("{c}.nonlinear_max_abs"), p.nonlinear.max_abs);
            numbers.insert(format!("{c}.ratio"), p.extreme_ratio);
            decided = decided.map(|h| h && p.nonlinear.max_abs > p.linear.max_abs);
        } else {
            decided = Err(missing(c));
        }
    }
    if let Some(why) = coverage.unusable() {
        decided = Err(why);
    }
    out.push(Conclusion::new(
        "extremes_higher_nonlinear",
        "In the nonlinear model the extreme values of the vertical displacements are higher.",
        "max|x| nonlinear > max|x| linear for each of z, z1, z2, z3".into(),
        decided,
        numbers,
    ));

    let rate = |p: &CoordMetrics| p.decay.envelope_rate;
    let mut numbers = BTreeMap::new();
    let mut decided = Ok(true);
    for c in ["z1", "z2", "z3"] {
        match m.get(c).map(|p| (rate(&p.linear), rate(&p.nonlinear))) {
            Some((Some(a), Some(b))) => {
                numbers.insert(format!("{c}.linear_rate"), a);
                numbers.insert(format!("{c}.nonlinear_rate"), b);
                decided = decided.map(|h| h && b < a);
            }
            Some(_) => {
                decided = Err(format!(
                    "the free window of {c} has fewer than three peaks above the noise floor: no decay rate"
                ));
            }
            None => decided = Err(missing(c)),
        }
    }
    if let Some(why) = coverage.too_short_to_decay() {
        decided = Err(why);
    }
    out.push(Conclusion::new(
        "unsprung_decay_slower_nonlinear",
        "The decay of the dynamic responses of the unsprung masses is slower in the nonlinear model.",
        "envelope rate σ nonlinear < σ linear for each of z1, z2, z3 (free window after the own axle's obstacle, body motion removed)".into(),
        decided,
        numbers,
    ));

    let mut numbers = BTreeMap::new();
    let mut decided = match m.get("z").map(|p| (rate(&p.linear), rate(&p.nonlinear))) {
        Some((Some(a), Some(b))) => {
            numbers.insert("z.linear_rate".into(), a);
            numbers.insert("z.nonlinear_rate".into(), b);
            Ok(b > a)
        }
        Some(_) => Err(
            "the final free window of z has fewer than three peaks above the noise floor: no decay rate"
                .into(),
        ),
        None => Err(missing("z")),
    };
    if let Some(why) = coverage.too_short_to_decay() {
        decided = Err(why);
    }
    out.push(Conclusion::new(
        "sprung_decay_faster_nonlinear",
        "The decay of the dynamic response of the sprung mass is faster in the nonlinear model.",
        "envelope rate σ of z nonlinear > linear (final free window after the last obstacle)"
            .into(),
        decided,
        numbers,
    ));

    let mut numbers = BTreeMap::new();
    let mut decided = Ok(true);
    for c in plotted {
        match m.get(c) {
            Some(p) => {
                let rel = (p.extreme_ratio - 1.0).abs();
                numbers.insert(format!("{c}.extreme_rel_diff"), rel);
                if let Some(r) = p.rel_rms_diff {
                    numbers.insert(format!("{c}.rel_rms_diff"), r);
                }
                match p.correlation {
                    Some(corr) => {
                        numbers.insert(format!("{c}.correlation"), corr);
                        decided = decided.map(|h| {
                            h && corr >= SIMILAR_CORRELATION && rel < SIMILAR_EXTREME_RATIO
                        });
                    }
                    None => {
                        decided = Err(format!(
                            "no correlation of {c} (a history without variance)"
                        ));
                    }
                }
            }
            None => decided = Err(missing(c)),
        }
    }
    if let Some(why) = coverage.unusable() {
        decided = Err(why);
    }
    out.push(Conclusion::new(
        "not_as_different_as_supposed",
        "But the results are not as different as it was supposed.",
        format!(
            "for each of z, z1, z2, z3: correlation ≥ {SIMILAR_CORRELATION} and |extreme ratio − 1| < {SIMILAR_EXTREME_RATIO}"
        ),
        decided,
        numbers,
    ));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mac_is_one_for_proportional_shapes_and_zero_for_orthogonal_ones() {
        let w = [1.0; 7];
        let mut a = [[0.0; 2]; 7];
        a[2] = [1.0, 0.0];
        a[3] = [0.3, 0.1];
        // b = (0.5 − 2i) a: proportional, MAC 1 (to rounding, 1e-12).
        let b: [[f64; 2]; 7] =
            std::array::from_fn(|i| [0.5 * a[i][0] + 2.0 * a[i][1], 0.5 * a[i][1] - 2.0 * a[i][0]]);
        assert!((mac(&a, &b, &w) - 1.0).abs() < 1e-12);
        let mut c = [[0.0; 2]; 7];
        c[0] = [1.0, 0.0];
        assert!(mac(&a, &c, &w).abs() < 1e-15);
        // [1, 1] against [1, 0]: cos² 45° = 1/2 exactly; weight 2 on the second: 1/5.
        let mut d = [[0.0; 2]; 7];
        d[0] = [1.0, 0.0];
        d[1] = [1.0, 0.0];
        assert!((mac(&c, &d, &w) - 0.5).abs() < 1e-15);
        let mut w2 = w;
        w2[1] = 2.0;
        assert!((mac(&c, &d, &w2) - 0.2).abs() < 1e-15);
    }

    #[test]
    fn matching_recovers_a_permutation_and_skips_invisible_modes() {
        // Three 7-DOF shapes; the 29-body list holds them perturbed, in another
        // order, plus a tiny "local" mode that equals shape 0 exactly (MAC 1) but is
        // below the visibility share: it must stay unmatched.
        let unit = |k: usize, e: f64| -> [[f64; 2]; 7] {
            std::array::from_fn(|i| [if i == k { 1.0 } else { e }, 0.0])
        };
        // An overdamped root equal to shape 1 is not matched with that oscillating mode.
        let lin = vec![
            (unit(0, 0.0), false),
            (unit(2, 0.0), false),
            (unit(5, 0.0), false),
        ];
        let non = vec![
            (unit(0, 0.0), 0.01, false),
            (unit(5, 0.1), 1.0, false),
            (unit(0, 0.1), 0.8, false),
            (unit(2, 0.1), 0.9, false),
            (unit(2, 0.0), 1.0, true),
        ];
        let p = match_modes(&lin, &non, &[1.0; 7]);
        let got: Vec<(Option<usize>, Option<usize>)> =
            p.iter().map(|r| (r.linear, r.nonlinear)).collect();
        assert_eq!(
            got,
            vec![
                (Some(0), Some(2)),
                (Some(1), Some(3)),
                (Some(2), Some(1)),
                (None, Some(0)),
                (None, Some(4))
            ]
        );
        // MAC of a unit vector against itself plus 0.1 in six others: 1 / (1 + 6·0.01).
        assert!((p[0].mac.unwrap() - 1.0 / 1.06).abs() < 1e-12);
    }

    fn damped(zeta: f64, f: f64, a: f64) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..=9000).map(|i| i as f64 * 1e-3).collect();
        let w = 2.0 * std::f64::consts::PI * f;
        let v = t
            .iter()
            .map(|&x| {
                if x < 1.0 {
                    0.0
                } else {
                    a * (-zeta * w * (x - 1.0)).exp() * (w * (x - 1.0)).sin()
                }
            })
            .collect();
        (t, v)
    }

    #[test]
    fn conclusions_follow_the_metrics() {
        // Nonlinear = larger, slower-decaying unsprung, faster-decaying sprung: all
        // four conclusions hold; swap the models and the first three fail.
        let ev = vec![
            AxleEvent {
                axle: "front".into(),
                t0: 0.95,
                t1: 1.0,
            },
            AxleEvent {
                axle: "rear".into(),
                t0: 0.95,
                t1: 1.0,
            },
        ];
        let mk = |zs: f64, zu: f64, a: f64| {
            let mut m = BTreeMap::new();
            for c in ["z", "z1", "z2", "z3"] {
                let (zeta, f) = if c == "z" { (zs, 1.2) } else { (zu, 10.0) };
                let (t, v) = damped(zeta, f, a);
                m.insert(
                    c,
                    (
                        t.clone(),
                        v.clone(),
                        coord_metrics(&t, &v, &ev, c, "x", 9.0).unwrap(),
                    ),
                );
            }
            m
        };
        let lin = mk(0.10, 0.20, 0.010);
        let non = mk(0.15, 0.12, 0.011);
        let pair = |a: &BTreeMap<&str, (Vec<f64>, Vec<f64>, CoordMetrics)>,
                    b: &BTreeMap<&str, (Vec<f64>, Vec<f64>, CoordMetrics)>| {
            let mut m = BTreeMap::new();
            for c in ["z", "z1", "z2", "z3"] {
                let (ta, va, ma) = &a[c];
                let (_, vb, mb) = &b[c];
                let d = compare::difference(ta, va, ta, vb).unwrap();
                m.insert(
                    c.to_string(),
                    PairMetrics {
                        extreme_ratio: mb.max_abs / ma.max_abs,
                        linear: ma.clone(),
                        nonlinear: mb.clone(),
                        max_abs_diff: d.max_abs_diff,
                        rms_diff: d.rms_diff,
                        rel_rms_diff: d.rel_rms_diff,
                        correlation: d.correlation,
                        time_shift: None,
                    },
                );
            }
            m
        };
        let full = Coverage {
            paper_track: true,
            last_obstacle_end: 1.0,
            t_end: 9.0,
        };
        let c = conclusions(&pair(&lin, &non), &full);
        assert!(c.iter().all(|x| x.holds == Some(true)), "{c:#?}");
        let c = conclusions(&pair(&non, &lin), &full);
        assert!(c[..3].iter().all(|x| x.holds == Some(false)), "{c:#?}");
        // A run that ends before the last obstacle is passed decides nothing; one
        // with too little free decay after it decides the extremes only; another
        // track decides nothing. Each says why.
        let cut = Coverage {
            t_end: 0.98,
            ..full
        };
        let c = conclusions(&pair(&lin, &non), &cut);
        assert!(
            c.iter()
                .all(|x| x.holds.is_none() && x.verdict == "undetermined")
        );
        assert!(
            c[0].reason
                .as_deref()
                .unwrap()
                .contains("before the last tyre leaves")
        );
        let short = Coverage { t_end: 3.0, ..full };
        let c = conclusions(&pair(&lin, &non), &short);
        assert_eq!(c[0].holds, Some(true));
        assert!(c[1].holds.is_none() && c[2].holds.is_none());
        assert!(c[1].reason.as_deref().unwrap().contains("free decay"));
        let other = Coverage {
            paper_track: false,
            ..full
        };
        let c = conclusions(&pair(&lin, &non), &other);
        assert!(c.iter().all(|x| x.holds.is_none()));
        assert!(c[3].reason.as_deref().unwrap().contains("obstacle track"));
        // The decay rates found are the envelope rates ζω of the synthetic histories
        // (the 10 Hz one after removing a 0.1 s moving average, which scales the
        // oscillation but not its decay): within 3 %.
        let z1 = &lin["z1"].2.decay;
        let want = 0.20 * 2.0 * std::f64::consts::PI * 10.0;
        assert!(
            (z1.envelope_rate.unwrap() - want).abs() < 0.03 * want,
            "{z1:?}"
        );
        let z = &lin["z"].2.decay;
        let want = 0.10 * 2.0 * std::f64::consts::PI * 1.2;
        assert!(
            (z.envelope_rate.unwrap() - want).abs() < 0.03 * want,
            "{z:?}"
        );
    }
}
