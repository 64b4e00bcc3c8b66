//! The uncertainty study (`tbus uncertainty`, and `tbus.uncertainty` in Python):
//! which of the paper's findings survive the estimated data.
//!
//! One code path decides for both front ends, in three steps that a caller may
//! run on different machines:
//!
//! 1. [`Plan::new`]: the design. The vehicle file's `[[uncertainty]]` entries
//!    (`trolleybus::uncertainty`) are the k uncertain parameters; `samples`
//!    unit-cube points are drawn (a Latin hypercube, or an Owen-scrambled Sobol
//!    sequence, seeded), or with Sobol indices the N·(k + 2) points of a Saltelli
//!    design; with both models also a linear-only control sample of
//!    `control_factor` × the population (a Latin hypercube of its own seed).
//! 2. [`Context::evaluate`] / [`Context::evaluate_linear`]: one vehicle, both
//!    models (or the 7-DOF model alone) on the scenario of the common options,
//!    to its headline metrics, the paper's four conclusions as
//!    [`study::conclusions`] decides them and, with rankings, the four
//!    influence rankings of `tbus influence` (four more 29-body runs per vehicle).
//!    A failure or panic is the sample's one-line message, never an error.
//! 3. [`aggregate`]: the fractions with Wilson intervals, the metric
//!    distributions, what decides each outcome (Spearman's rank correlation, or
//!    first-order and total Sobol indices with bootstrap intervals), the criterion
//!    margins of a verdict that never changes, the control-variate means, and the
//!    output files (`report.md`, `report.json`, `samples.csv`, `hist_<metric>.svg`).
//!
//! The steps are deterministic: the same design evaluated anywhere in any order
//! gives the same report (`timing` apart).
//!
//! A vehicle whose run fails is recorded with its message in `samples.csv` and
//! `report.json` (`failed`) and left out of every estimate, with the count stated;
//! for the indices its whole base row is left out.

mod estimate;
mod write;

use std::collections::BTreeMap;

use serde::Serialize;
use trolleybus::VehicleData;
use trolleybus::uncertainty::Uncertainty;

use crate::error::{CliError, Result};
use crate::history::History;
use crate::models;
use study::{AxleEvent, Scenario, axle_events, last_obstacle_end};
use study::{Coverage, Modes};

pub use estimate::{Compare, Criterion, criteria, drivers, fraction};
pub use write::{histogram_svg, markdown, samples_csv};

/// What a study asks for (the options of `tbus uncertainty`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Settings {
    /// Vehicles to sample; with `sobol_indices` the base rows N of the Saltelli design.
    pub samples: usize,
    /// Seed of the design, the control sample and the bootstrap.
    pub seed: u64,
    /// How the unit-cube points are drawn.
    pub method: sensitivity::Method,
    /// Compute first-order and total Sobol indices (Saltelli design).
    pub sobol_indices: bool,
    /// Run the 29-body model too (the conclusions need it).
    pub both: bool,
    /// Check the paper's influence rankings too.
    pub rankings: bool,
    /// Allow entries on public items.
    pub vary_public: bool,
    /// Bootstrap resamples of the index intervals (≥ 10).
    pub bootstrap: usize,
    /// Linear-only control-sample vehicles per vehicle of the population (0: no
    /// control sample; used only with both models).
    pub control_factor: usize,
}

impl Settings {
    /// One-line errors for impossible settings of `k` parameters.
    ///
    /// # Errors
    /// `samples`, `bootstrap` or `control-factor` out of range.
    pub fn check(&self, k: usize) -> Result<()> {
        if self.samples == 0 {
            return Err(CliError::Option {
                name: "samples",
                reason: "needs at least 1 sample".into(),
            });
        }
        if self.bootstrap < 10 {
            return Err(CliError::Option {
                name: "bootstrap",
                reason: format!(
                    "{} resamples: a bootstrap interval needs at least 10",
                    self.bootstrap
                ),
            });
        }
        if self.sobol_indices && self.samples < sensitivity::saltelli::MIN_BASE_ROWS {
            return Err(CliError::Option {
                name: "samples",
                reason: format!(
                    "{} base rows are too few for Sobol indices of {k} parameters: need at least {} (the study then runs N·(k + 2) = {} vehicles)",
                    self.samples,
                    sensitivity::saltelli::MIN_BASE_ROWS,
                    sensitivity::saltelli::MIN_BASE_ROWS * (k + 2)
                ),
            });
        }
        if self.control_factor > 1000 {
            return Err(CliError::Option {
                name: "control-factor",
                reason: format!(
                    "{} control vehicles per vehicle: at most 1000",
                    self.control_factor
                ),
            });
        }
        Ok(())
    }
}

/// Confidence level of every interval in the report.
pub const CONFIDENCE: f64 = 0.95;

/// Coordinates whose metrics are reported (the paper's plotted ones).
const COORDS: [&str; 4] = ["z", "z1", "z2", "z3"];

/// Short names of the paper's four conclusions, in [`study::conclusions`] order.
pub const CONCLUSIONS: [&str; 4] = [
    "conclusion 1 (nonlinear extremes are higher)",
    "conclusion 2 (unsprung decay is slower in the nonlinear model)",
    "conclusion 3 (sprung decay is faster in the nonlinear model)",
    "conclusion 4 (the results are not as different as supposed)",
];

/// What every vehicle of a study shares.
pub struct Context {
    /// The vehicle data with its uncertainty entries.
    pub data: VehicleData,
    /// [`VehicleData::nominal_document`] of it.
    pub doc: toml::Value,
    /// The scenario of the common options.
    pub sc: Scenario,
    /// Run the 29-body model too.
    pub both: bool,
    /// Run the influence variants too.
    pub rankings: bool,
    /// The track is the paper's (its verdicts apply).
    pub paper_track: bool,
}

/// The results of one vehicle.
#[derive(Debug, Clone, Serialize)]
pub struct Outcome {
    /// Headline metrics by name (NaN where the metric has no value, e.g. too few
    /// peaks for a decay rate).
    pub metrics: BTreeMap<String, f64>,
    /// The four conclusions (`None`: undetermined); empty with the linear model alone.
    pub conclusions: Vec<Option<bool>>,
    /// Per ranking: our top class is one of the paper's; empty without `--rankings`.
    pub rankings: Vec<bool>,
}

impl Context {
    /// The study's context: `data` must state `[[uncertainty]]` entries (public
    /// ones only with [`Settings::vary_public`]); `sc` is the scenario of the
    /// common options (its default end time is resolved per vehicle).
    ///
    /// # Errors
    /// One-line errors naming the entry or the option.
    pub fn new(data: VehicleData, sc: &Scenario, s: &Settings) -> Result<Self> {
        if data.uncertainty.is_empty() {
            return Err(CliError::Option {
                name: "vehicle",
                reason: "the vehicle data states no [[uncertainty]] entries: nothing to sample"
                    .into(),
            });
        }
        let doc = data
            .nominal_document()
            .map_err(CliError::model("vehicle data"))?;
        if !s.vary_public {
            for u in &data.uncertainty {
                u.check_public(&doc)
                    .map_err(CliError::model("vehicle data"))?;
            }
        }
        if s.rankings && !s.both {
            return Err(CliError::Option {
                name: "rankings",
                reason: "the influence rankings need the 29-body model: use --models both".into(),
            });
        }
        Ok(Self {
            data,
            doc,
            sc: sc.clone(),
            both: s.both,
            rankings: s.rankings,
            paper_track: sc.track == road::Track::skoda_vyzkum(),
        })
    }

    /// The entries' values at the unit-cube point `u`.
    #[must_use]
    pub fn values(&self, u: &[f64]) -> Vec<f64> {
        self.data
            .uncertainty
            .iter()
            .zip(u)
            .map(|(e, &x)| e.value_at(x))
            .collect()
    }

    /// Runs one vehicle (the entries at `values`).
    ///
    /// # Errors
    /// Invalid data at these values, a failed derivation or simulation.
    pub fn run(&self, values: &[f64]) -> Result<Outcome> {
        self.run_models(values, self.both)
    }

    /// The linear 7-DOF model alone at `values` (the control sample).
    ///
    /// # Errors
    /// Invalid data at these values, a failed derivation or simulation.
    pub fn run_linear(&self, values: &[f64]) -> Result<Outcome> {
        self.run_models(values, false)
    }

    /// One vehicle at the unit-cube point `u`, a failure or panic caught as its
    /// one-line message: the entries' values and the outcome.
    pub fn evaluate(&self, u: &[f64]) -> (Vec<f64>, std::result::Result<Outcome, String>) {
        self.evaluate_with(u, self.both)
    }

    /// [`Self::evaluate`] with the linear model alone (a control-sample point).
    pub fn evaluate_linear(&self, u: &[f64]) -> std::result::Result<Outcome, String> {
        self.evaluate_with(u, false).1
    }

    fn evaluate_with(
        &self,
        u: &[f64],
        both: bool,
    ) -> (Vec<f64>, std::result::Result<Outcome, String>) {
        let values = self.values(u);
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            self.run_models(&values, both)
        }))
        .unwrap_or_else(|_| {
            Err(CliError::Model {
                context: "uncertainty sample".into(),
                reason: "the model code panicked (a bug: please report it)".into(),
            })
        })
        .map_err(|e| crate::one_line(&e.to_string()));
        (values, outcome)
    }

    fn run_models(&self, values: &[f64], both: bool) -> Result<Outcome> {
        let data = self
            .data
            .sample(&self.doc, values)
            .map_err(CliError::model("vehicle data"))?;
        let params = models::derive_params(&data)?;
        let linear = models::linear_model(&params)?;
        let sc = self.sc.clone().with_tyres(&params.tyres())?;
        let lin = models::linear_history(&linear, &sc)?;
        let passage = sc.passage(params.tyres())?;
        let events = axle_events(&passage, sc.t_end);
        let mut metrics = BTreeMap::new();
        if !both {
            for c in COORDS {
                let m = coord(&lin, c, &events, &sc, "linear")?;
                metrics.insert(format!("{c}.linear_max_abs"), m.max_abs);
                metrics.insert(
                    format!("{c}.linear_rate"),
                    m.decay.envelope_rate.unwrap_or(f64::NAN),
                );
            }
            return Ok(Outcome {
                metrics,
                conclusions: vec![],
                rankings: vec![],
            });
        }
        let non = models::nonlinear_history(&data, trolleybus::Variant::Nonlinear, &sc)?;
        let coverage = Coverage {
            paper_track: self.paper_track,
            last_obstacle_end: last_obstacle_end(&passage),
            t_end: sc.t_end,
        };
        let modes = Modes {
            linear: vec![],
            nonlinear: vec![],
            pairs: vec![],
        };
        let r = study::build(
            &sc,
            coverage,
            events.clone(),
            &lin,
            &non,
            modes,
            BTreeMap::new(),
        )?;
        for c in COORDS {
            let Some(p) = r.metrics.get(c) else { continue };
            let rate = |d: &study::Decay| d.envelope_rate.unwrap_or(f64::NAN);
            metrics.insert(format!("{c}.linear_max_abs"), p.linear.max_abs);
            metrics.insert(format!("{c}.nonlinear_max_abs"), p.nonlinear.max_abs);
            metrics.insert(format!("{c}.linear_rate"), rate(&p.linear.decay));
            metrics.insert(format!("{c}.nonlinear_rate"), rate(&p.nonlinear.decay));
            metrics.insert(format!("{c}.extreme_ratio"), p.extreme_ratio);
            metrics.insert(
                format!("{c}.correlation"),
                p.correlation.unwrap_or(f64::NAN),
            );
        }
        let conclusions = r.conclusions.iter().map(|c| c.holds).collect();
        let rankings = if self.rankings {
            self.rankings(&data, &sc, &events, &non)?
        } else {
            vec![]
        };
        Ok(Outcome {
            metrics,
            conclusions,
            rankings,
        })
    }

    /// `tbus influence`'s verdicts for one vehicle: each class of
    /// [`crate::cmd::influence::CLASSES`] made linear alone, ranked per quantity
    /// as that command ranks them; `agrees` per quantity of its `PAPER` table.
    fn rankings(
        &self,
        data: &VehicleData,
        sc: &Scenario,
        events: &[AxleEvent],
        non: &History,
    ) -> Result<Vec<bool>> {
        use crate::cmd::influence::{CLASSES, PAPER};
        let base = quantities(non, sc, events)?;
        let mut per_class = Vec::new();
        for (name, v) in CLASSES {
            let h = models::nonlinear_history(data, v, sc)?;
            per_class.push((name, quantities(&h, sc, events)?));
        }
        Ok(PAPER
            .iter()
            .enumerate()
            .map(|(k, (_, paper, _))| {
                let top = per_class
                    .iter()
                    .map(|(n, q)| (*n, ((q[k] - base[k]) / base[k]).abs()))
                    .filter(|(_, e)| e.is_finite())
                    .max_by(|a, b| a.1.total_cmp(&b.1));
                top.is_some_and(|(n, _)| paper.contains(&n))
            })
            .collect())
    }
}

fn coord(
    h: &History,
    c: &str,
    events: &[AxleEvent],
    sc: &Scenario,
    model: &str,
) -> Result<study::CoordMetrics> {
    let v = h.column(c).ok_or_else(|| CliError::Model {
        context: format!("{model} model"),
        reason: format!("no column `{c}` in its history"),
    })?;
    Ok(study::coord_metrics(&h.t, v, events, c, model, sc.t_end)?)
}

/// The four quantities of `tbus influence` (sprung and mean unsprung extreme and
/// decay rate), by the same definitions (`study::coord_metrics`).
fn quantities(h: &History, sc: &Scenario, events: &[AxleEvent]) -> Result<[f64; 4]> {
    let mut m = Vec::new();
    for c in COORDS {
        m.push(coord(h, c, events, sc, "multibody")?);
    }
    let rate = |k: usize| m[k].decay.envelope_rate.unwrap_or(f64::NAN);
    Ok([
        m[0].max_abs,
        (m[1].max_abs + m[2].max_abs + m[3].max_abs) / 3.0,
        rate(0),
        (rate(1) + rate(2) + rate(3)) / 3.0,
    ])
}

/// One vehicle of the study.
#[derive(Debug, Clone, Serialize)]
pub struct Sample {
    /// Position in the design.
    pub index: usize,
    /// Which matrix of the Saltelli design (`A`, `B`, `AB<i>`), or `sample`.
    pub matrix: String,
    /// The entries' values.
    pub values: Vec<f64>,
    /// The results, or the one-line error.
    #[serde(skip)]
    pub outcome: std::result::Result<Outcome, String>,
}

/// A parameter's influence on one outcome.
#[derive(Debug, Clone, Serialize)]
pub struct Influence {
    /// The entry.
    pub parameter: String,
    /// Spearman's rank correlation over the sample (`null`: undefined).
    pub spearman: Option<f64>,
    /// First-order Sobol index with its bootstrap interval.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first: Option<sensitivity::saltelli::Estimate>,
    /// Total Sobol index with its bootstrap interval.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub total: Option<sensitivity::saltelli::Estimate>,
}

/// What decides one outcome.
#[derive(Debug, Clone, Serialize)]
pub struct Drivers {
    /// Per parameter, in entry order.
    pub parameters: Vec<Influence>,
    /// Why there are no Sobol indices, if asked for and missing.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub indices_note: Option<String>,
    /// The parameters that decide it mainly (at most two, largest first).
    pub mainly: Vec<String>,
    /// The one parameter it hinges on, if one dominates.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hinges_on: Option<String>,
}

/// A verdict over the sample.
#[derive(Debug, Clone, Serialize)]
pub struct Fraction {
    /// What.
    pub name: String,
    /// Samples where it holds.
    pub holds: usize,
    /// Samples where it was decided.
    pub decided: usize,
    /// Samples where it was undetermined.
    pub undetermined: usize,
    /// holds / decided (`null` if none decided).
    pub fraction: Option<f64>,
    /// Wilson interval at [`CONFIDENCE`].
    pub interval: Option<(f64, f64)>,
    /// Samples needed for a ±5-point interval at this fraction (95 %).
    pub samples_for_5_points: Option<usize>,
    /// What decides it.
    pub drivers: Drivers,
    /// For a verdict that is the same in every decided vehicle: the criterion that
    /// fails by the widest margin (or, when it holds everywhere, passes by the
    /// narrowest), with its numbers.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub margin: Option<Margin>,
    /// The control-variate estimate of the fraction (the linear model as the
    /// control), when a control sample ran and the verdict varies.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub control_variate: Option<Control>,
}

/// One criterion of a conclusion over the sample: `value` against `threshold`
/// (`margin` = value − threshold for a `>` or `≥` criterion, threshold − value for
/// `<`: positive where it passes).
#[derive(Debug, Clone, Serialize)]
pub struct Margin {
    /// The criterion, e.g. `|z.extreme_ratio − 1| < 0.5`.
    pub criterion: String,
    /// The metric it tests, e.g. `z.extreme_ratio`.
    pub metric: String,
    /// The compared value's definition, e.g. `|z.extreme_ratio − 1|`.
    pub value: String,
    /// The threshold.
    pub threshold: f64,
    /// Vehicles where it fails.
    pub fails: usize,
    /// Vehicles where it could be evaluated.
    pub of: usize,
    /// Smallest, median and largest value over those vehicles.
    pub value_range: [f64; 3],
    /// Smallest, median and largest margin (positive: passes).
    pub margin_range: [f64; 3],
}

/// A control-variate estimate of a mean: the linear model's metric `control`
/// from the paired runs and, for its mean, the linear-only control sample.
#[derive(Debug, Clone, Serialize)]
pub struct Control {
    /// The linear metric used as the control (the one of the eight most
    /// correlated with the outcome over the paired runs).
    pub control: String,
    /// Its mean over the control sample.
    pub control_mean: f64,
    /// Control-sample vehicles with a value.
    pub control_samples: usize,
    /// The estimate.
    #[serde(flatten)]
    pub estimate: sensitivity::ControlVariate,
}

/// The distribution of one metric over the sample.
#[derive(Debug, Clone, Serialize)]
pub struct Distribution {
    /// Metric name (`z.nonlinear_max_abs`, …).
    pub name: String,
    /// Unit.
    pub unit: &'static str,
    /// Samples with a value.
    pub count: usize,
    /// Samples without a value (no decay rate fitted).
    pub missing: usize,
    /// Smallest.
    pub min: f64,
    /// 5, 25, 50, 75, 95 % quantiles.
    pub quantiles: [f64; 5],
    /// Largest.
    pub max: f64,
    /// Mean.
    pub mean: f64,
    /// What decides it.
    pub drivers: Drivers,
    /// The control-variate estimate of the mean (a metric of the 29-body model,
    /// when a control sample ran).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub control_variate: Option<Control>,
}

/// A failed vehicle.
#[derive(Debug, Clone, Serialize)]
pub struct Failure {
    /// Design index.
    pub index: usize,
    /// The entries' values.
    pub values: Vec<f64>,
    /// The one-line error.
    pub message: String,
}

/// `report.json`.
#[derive(Debug, Clone, Serialize)]
pub struct UncertaintyReport {
    /// `lhs` or `sobol`.
    pub method: &'static str,
    /// Seed.
    pub seed: u64,
    /// `--samples`.
    pub samples: usize,
    /// Vehicles run.
    pub runs: usize,
    /// Vehicles in the fractions and quantiles.
    pub population: usize,
    /// `linear` or `both`.
    pub models: &'static str,
    /// Whether Sobol indices were computed.
    pub sobol_indices: bool,
    /// The entries.
    pub parameters: Vec<Uncertainty>,
    /// Failed vehicles.
    pub failed: Vec<Failure>,
    /// Linear-only vehicles of the control sample (0: none ran).
    pub control_samples: usize,
    /// Control-sample vehicles that failed (left out of its means).
    pub control_failed: usize,
    /// The paper's conclusions.
    pub conclusions: Vec<Fraction>,
    /// The influence rankings (`--rankings`).
    pub rankings: Vec<Fraction>,
    /// Headline metrics.
    pub metrics: Vec<Distribution>,
    /// Wall-clock times (s).
    pub timing: BTreeMap<String, f64>,
}

/// The design of a study: every unit-cube point to run.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The design's points, in design order.
    pub units: Vec<Vec<f64>>,
    /// Per point: which matrix of the Saltelli design (`A`, `B`, `AB<i>`), or `sample`.
    pub matrices: Vec<String>,
    /// The Saltelli design, with Sobol indices.
    pub design: Option<sensitivity::saltelli::Design>,
    /// The design indices in the fractions and quantiles (all, or rows A and B).
    pub population: Vec<usize>,
    /// The linear-only control sample's points (empty without one).
    pub control_units: Vec<Vec<f64>>,
}

/// The control sample's seed: a fixed offset from the design's, so that the two
/// are independent draws.
const CONTROL_SEED_OFFSET: u64 = 0x00c0_47e0_1c0d_e5e7;

impl Plan {
    /// The design of `s` for the `k` entries of `ctx`.
    ///
    /// # Errors
    /// Impossible settings ([`Settings::check`]), a design the sampler refuses.
    pub fn new(ctx: &Context, s: &Settings) -> Result<Self> {
        let k = ctx.data.uncertainty.len();
        s.check(k)?;
        let size_err = |e: sensitivity::SensitivityError| CliError::Option {
            name: "samples",
            reason: e.to_string(),
        };
        let (design, units, matrices) = if s.sobol_indices {
            let d = sensitivity::saltelli::Design::new(s.samples, k, s.method, s.seed)
                .map_err(size_err)?;
            let pts = d.points();
            let m: Vec<String> = (0..d.runs())
                .map(|i| match i / s.samples {
                    0 => "A".to_string(),
                    1 => "B".to_string(),
                    j => format!("AB{}", j - 1),
                })
                .collect();
            (Some(d), pts, m)
        } else {
            let pts = s.method.points(s.samples, k, s.seed).map_err(size_err)?;
            let m = vec!["sample".to_string(); pts.len()];
            (None, pts, m)
        };
        let population: Vec<usize> = match &design {
            Some(d) => (0..2 * d.n()).collect(),
            None => (0..units.len()).collect(),
        };
        let control_units = if s.both && s.control_factor > 0 {
            sensitivity::latin_hypercube(
                s.control_factor * population.len(),
                k,
                s.seed.wrapping_add(CONTROL_SEED_OFFSET),
            )
            .map_err(size_err)?
        } else {
            vec![]
        };
        Ok(Self {
            units,
            matrices,
            design,
            population,
            control_units,
        })
    }
}

/// What [`aggregate`] writes: the report and the files of the output directory.
#[derive(Debug, Clone)]
pub struct Output {
    /// `report.json` as a value.
    pub report: UncertaintyReport,
    /// File names (relative to the output directory) and contents.
    pub files: Vec<(String, Vec<u8>)>,
}

/// The report of a study from its evaluated samples: `outcomes[i]` is the
/// outcome of `plan.units[i]` ([`Context::evaluate`]), `control[j]` that of
/// `plan.control_units[j]` ([`Context::evaluate_linear`]). `timing` holds at
/// least `runs_s` (wall-clock seconds of the runs) and `threads` (workers); the
/// per-vehicle costs are derived from them.
///
/// # Errors
/// Outcomes that do not match the plan, a report that cannot be serialised.
pub fn aggregate(
    ctx: &Context,
    s: &Settings,
    plan: &Plan,
    outcomes: Vec<std::result::Result<Outcome, String>>,
    control: Vec<std::result::Result<Outcome, String>>,
    mut timing: BTreeMap<String, f64>,
) -> Result<Output> {
    if outcomes.len() != plan.units.len() || control.len() != plan.control_units.len() {
        return Err(CliError::Model {
            context: "uncertainty study".into(),
            reason: format!(
                "{} outcomes and {} control outcomes for a plan of {} and {} vehicles",
                outcomes.len(),
                control.len(),
                plan.units.len(),
                plan.control_units.len()
            ),
        });
    }
    let entries = ctx.data.uncertainty.clone();
    let samples: Vec<Sample> = outcomes
        .into_iter()
        .enumerate()
        .map(|(index, outcome)| Sample {
            index,
            matrix: plan.matrices[index].clone(),
            values: ctx.values(&plan.units[index]),
            outcome,
        })
        .collect();
    let metric_names: Vec<String> = samples
        .iter()
        .find_map(|s| s.outcome.as_ref().ok())
        .map(|o| o.metrics.keys().cloned().collect())
        .unwrap_or_default();
    let failed: Vec<Failure> = samples
        .iter()
        .filter_map(|s| {
            s.outcome.as_ref().err().map(|m| Failure {
                index: s.index,
                values: s.values.clone(),
                message: m.clone(),
            })
        })
        .collect();
    let metric = |name: &str| -> Vec<f64> {
        samples
            .iter()
            .map(|s| {
                s.outcome
                    .as_ref()
                    .ok()
                    .and_then(|o| o.metrics.get(name).copied())
                    .unwrap_or(f64::NAN)
            })
            .collect()
    };
    // The control sample: per linear metric, its values over the paired runs and
    // its values over the control sample.
    let controls: Vec<estimate::ControlColumn> = if control.is_empty() {
        vec![]
    } else {
        metric_names
            .iter()
            .filter(|n| n.contains(".linear_"))
            .map(|n| estimate::ControlColumn {
                name: n.clone(),
                paired: metric(n),
                sample: control
                    .iter()
                    .filter_map(|o| o.as_ref().ok().and_then(|o| o.metrics.get(n).copied()))
                    .filter(|v| v.is_finite())
                    .collect(),
            })
            .collect()
    };
    let control_failed = control.iter().filter(|o| o.is_err()).count();
    let indicator = |v: Option<bool>| v.map_or(f64::NAN, |h| f64::from(u8::from(h)));
    let drivers_of = |y: &[f64]| {
        drivers(
            &entries,
            &plan.units,
            y,
            &plan.population,
            plan.design.as_ref(),
            s.bootstrap,
            s.seed,
        )
    };
    let mut conclusions = Vec::new();
    let mut rankings = Vec::new();
    if ctx.both {
        for (kc, name) in CONCLUSIONS.iter().enumerate() {
            let verdicts: Vec<Option<Option<bool>>> = samples
                .iter()
                .map(|s| {
                    s.outcome
                        .as_ref()
                        .ok()
                        .map(|o| o.conclusions.get(kc).copied().flatten())
                })
                .collect();
            let y: Vec<f64> = verdicts.iter().map(|v| indicator(v.flatten())).collect();
            let mut f = fraction(name, &verdicts, &plan.population, drivers_of(&y))?;
            if f.decided > 0 && (f.holds == 0 || f.holds == f.decided) {
                let rows: Vec<&BTreeMap<String, f64>> = plan
                    .population
                    .iter()
                    .filter(|&&i| verdicts[i].flatten().is_some())
                    .filter_map(|&i| samples[i].outcome.as_ref().ok().map(|o| &o.metrics))
                    .collect();
                f.margin = estimate::deciding_margin(kc, &rows, f.holds > 0);
            } else {
                f.control_variate = estimate::control(&y, &plan.population, &controls);
            }
            conclusions.push(f);
        }
    }
    if ctx.rankings {
        for (kr, (quantity, paper, _)) in crate::cmd::influence::PAPER.iter().enumerate() {
            let verdicts: Vec<Option<Option<bool>>> = samples
                .iter()
                .map(|s| s.outcome.as_ref().ok().map(|o| o.rankings.get(kr).copied()))
                .collect();
            let y: Vec<f64> = verdicts.iter().map(|v| indicator(v.flatten())).collect();
            rankings.push(fraction(
                &format!("{quantity}: {} ranked first", paper.join(" or ")),
                &verdicts,
                &plan.population,
                drivers_of(&y),
            )?);
        }
    }
    let mut metrics = Vec::new();
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    for name in &metric_names {
        let y = metric(name);
        let mut d = estimate::distribution(name, &y, &plan.population, drivers_of(&y));
        if !name.contains(".linear_") {
            d.control_variate = estimate::control(&y, &plan.population, &controls);
        }
        let plotted: Vec<f64> = plan
            .population
            .iter()
            .map(|&i| {
                if name.ends_with("max_abs") {
                    y[i] * 1e3
                } else {
                    y[i]
                }
            })
            .collect();
        files.push((
            format!("hist_{}.svg", name.replace('.', "_")),
            histogram_svg(
                &format!("{name} over {} plausible vehicles", d.count),
                &format!("{name} ({})", write::shown_unit(name)),
                &plotted,
            )
            .into_bytes(),
        ));
        metrics.push(d);
    }
    let runs_s = timing.get("runs_s").copied().unwrap_or(f64::NAN);
    let threads = timing.get("threads").copied().unwrap_or(1.0);
    let both_runs = plan.units.len() as f64;
    let control_runs = plan.control_units.len() as f64;
    // Per vehicle and thread; the control sample's linear runs are timed apart
    // (`control_runs_s`) when the caller gives it.
    timing.insert("per_vehicle_s".to_string(), runs_s * threads / both_runs);
    if let Some(c) = timing.get("control_runs_s").copied()
        && control_runs > 0.0
    {
        timing.insert(
            "per_control_vehicle_s".to_string(),
            c * threads / control_runs,
        );
    }
    let report = UncertaintyReport {
        method: s.method.name(),
        seed: s.seed,
        samples: s.samples,
        runs: plan.units.len(),
        population: plan.population.len(),
        models: if ctx.both { "both" } else { "linear" },
        sobol_indices: plan.design.is_some(),
        parameters: entries.clone(),
        failed,
        control_samples: plan.control_units.len(),
        control_failed,
        conclusions,
        rankings,
        metrics,
        timing,
    };
    let csv = samples_csv(ctx, &entries, &metric_names, &samples);
    let mut json = serde_json::to_value(&report).map_err(CliError::model("report.json"))?;
    if let Some(p) = crate::provenance::current() {
        crate::provenance::attach(&mut json, &p);
    }
    let json = serde_json::to_string_pretty(&json).map_err(CliError::model("report.json"))? + "\n";
    let md = markdown(&report);
    files.push(("samples.csv".into(), csv.into_bytes()));
    files.push(("report.json".into(), json.into_bytes()));
    files.push(("report.md".into(), md.into_bytes()));
    Ok(Output { report, files })
}

/// The lines the command prints: the counts, the time, each fraction.
#[must_use]
pub fn summary(report: &UncertaintyReport) -> String {
    use std::fmt::Write as _;
    let mut out = format!(
        "uncertainty: {} vehicles ({} {}), {} failed, {:.1} s ({:.3} s per vehicle and thread)\n",
        report.runs,
        report.method,
        if report.sobol_indices {
            "Saltelli design"
        } else {
            "samples"
        },
        report.failed.len(),
        report.timing.get("runs_s").copied().unwrap_or(f64::NAN),
        report
            .timing
            .get("per_vehicle_s")
            .copied()
            .unwrap_or(f64::NAN)
    );
    for c in report.conclusions.iter().chain(&report.rankings) {
        match (c.fraction, c.interval) {
            (Some(p), Some((lo, hi))) => {
                let _ = writeln!(
                    out,
                    "  {}: holds in {:.1} % ({:.1}–{:.1} %){}",
                    c.name,
                    100.0 * p,
                    100.0 * lo,
                    100.0 * hi,
                    if c.drivers.mainly.is_empty() {
                        String::new()
                    } else {
                        format!("; mainly {}", c.drivers.mainly.join(", "))
                    }
                );
            }
            _ => {
                let _ = writeln!(out, "  {}: decided in no vehicle", c.name);
            }
        }
    }
    out
}
