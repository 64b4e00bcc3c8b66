//! `tbus uncertainty`: which of the paper's findings survive the estimated data.
//!
//! The vehicle file's `[[uncertainty]]` entries (`trolleybus::uncertainty`) are the
//! k uncertain parameters. `--samples N` unit-cube points are drawn (`--sampling lhs`,
//! a Latin hypercube, or `sobol`, an Owen-scrambled Sobol sequence; seeded by
//! `--seed`), each mapped through its entry's distribution to a vehicle, and for
//! each vehicle the study's models run (both, or `--models linear` for the 7-DOF
//! model alone) on the scenario of the common options, in parallel (`--jobs`).
//!
//! Per vehicle: the headline metrics of [`crate::report`] (`max|x|` and the
//! envelope decay rate σ of z, z1, z2, z3 for each model; with both models the
//! extreme ratio nonlinear/linear and the correlation), the paper's four
//! conclusions as [`crate::report::conclusions`] decides them, and with
//! `--rankings` the four influence rankings of `tbus influence` (four more 29-body
//! runs per vehicle: each class made linear on its own).
//!
//! With `--sobol-indices`, N is the number of base rows of the Saltelli design and
//! N·(k + 2) vehicles run; the fractions and quantiles then come from its 2N
//! independent rows A and B, and the first-order and total indices (Saltelli 2010,
//! Jansen 1999; `sensitivity::saltelli`) with percentile bootstrap intervals say
//! which parameters decide each metric and each conclusion (as a 0/1 indicator).
//! Without it, Spearman's rank correlation of each parameter with the outcome is
//! the (cheaper, monotone-only) measure of influence.
//!
//! A vehicle whose run fails is recorded with its message in `samples.csv` and
//! `report.json` (`failed`) and left out of every estimate, with the count stated;
//! for the indices its whole base row is left out.
//!
//! Output directory (published whole, like `study`): `report.md`, `report.json`,
//! `samples.csv` (one row per vehicle: parameter values, metrics, verdicts,
//! message) and `hist_<metric>.svg` per headline metric.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;
use trolleybus::VehicleData;
use trolleybus::uncertainty::Uncertainty;

use crate::cli::{Common, UncertaintyArgs, UncertaintyModels};
use crate::error::{CliError, Result};
use crate::history::History;
use crate::models;
use crate::report::{self, Coverage, Modes};
use crate::scenario::{AxleEvent, Scenario, axle_events, last_obstacle_end};

/// Confidence level of every interval in the report.
pub const CONFIDENCE: f64 = 0.95;

/// Coordinates whose metrics are reported (the paper's plotted ones).
const COORDS: [&str; 4] = ["z", "z1", "z2", "z3"];

/// Short names of the paper's four conclusions, in [`report::conclusions`] order.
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
    /// The study's context from the common options (the vehicle must state
    /// `[[uncertainty]]` entries; public ones only with `vary_public`).
    ///
    /// # Errors
    /// One-line errors naming the entry.
    pub fn new(
        sc: &Scenario,
        c: &Common,
        models: UncertaintyModels,
        rankings: bool,
        vary_public: bool,
    ) -> Result<Self> {
        let data = models::vehicle(c)?;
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
        if !vary_public {
            for u in &data.uncertainty {
                u.check_public(&doc)
                    .map_err(CliError::model("vehicle data"))?;
            }
        }
        let both = models == UncertaintyModels::Both;
        if rankings && !both {
            return Err(CliError::Option {
                name: "rankings",
                reason: "the influence rankings need the 29-body model: use --models both".into(),
            });
        }
        Ok(Self {
            data,
            doc,
            sc: sc.clone(),
            both,
            rankings,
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
        if !self.both {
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
        let r = report::build(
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
            let rate = |d: &report::Decay| d.envelope_rate.unwrap_or(f64::NAN);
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
) -> Result<report::CoordMetrics> {
    let v = h.column(c).ok_or_else(|| CliError::Model {
        context: format!("{model} model"),
        reason: format!("no column `{c}` in its history"),
    })?;
    report::coord_metrics(&h.t, v, events, c, model, sc.t_end)
}

/// The four quantities of `tbus influence` (sprung and mean unsprung extreme and
/// decay rate), by the same definitions (`report::coord_metrics`).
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
    /// The paper's conclusions.
    pub conclusions: Vec<Fraction>,
    /// The influence rankings (`--rankings`).
    pub rankings: Vec<Fraction>,
    /// Headline metrics.
    pub metrics: Vec<Distribution>,
    /// Wall-clock times (s).
    pub timing: BTreeMap<String, f64>,
}

fn unit_of(metric: &str) -> &'static str {
    if metric.ends_with("max_abs") {
        "m"
    } else if metric.ends_with("rate") {
        "1/s"
    } else {
        "–"
    }
}

/// The influence of each parameter on `y` (one value per design point, NaN where
/// missing): Spearman over the population rows, Sobol indices over the design.
fn drivers(
    entries: &[Uncertainty],
    units: &[Vec<f64>],
    y: &[f64],
    population: &[usize],
    design: Option<&sensitivity::saltelli::Design>,
    bootstrap: usize,
    seed: u64,
) -> Drivers {
    let pop: Vec<usize> = population
        .iter()
        .copied()
        .filter(|&i| y[i].is_finite())
        .collect();
    let yy: Vec<f64> = pop.iter().map(|&i| y[i]).collect();
    let mut parameters: Vec<Influence> = entries
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let x: Vec<f64> = pop.iter().map(|&i| units[i][k]).collect();
            Influence {
                parameter: e.name.clone(),
                spearman: sensitivity::spearman(&x, &yy),
                first: None,
                total: None,
            }
        })
        .collect();
    let mut indices_note = None;
    let mut by_total = false;
    if let Some(d) = design {
        let n = d.n();
        let rows: Vec<usize> = (0..n)
            .filter(|&j| (0..d.k() + 2).all(|m| y[m * n + j].is_finite()))
            .collect();
        match d.indices_ci_rows(y, &rows, CONFIDENCE, bootstrap, seed) {
            Ok(ix) => {
                for (p, (f, t)) in parameters.iter_mut().zip(ix.first.iter().zip(&ix.total)) {
                    p.first = Some(*f);
                    p.total = Some(*t);
                }
                by_total = true;
            }
            Err(e) => {
                indices_note = Some(format!(
                    "no Sobol indices over {} complete base rows of {n}: {e}",
                    rows.len()
                ));
            }
        }
    }
    let score = |p: &Influence| {
        if by_total {
            p.total.map_or(0.0, |t| t.value)
        } else {
            p.spearman.map_or(0.0, f64::abs)
        }
    };
    let mut order: Vec<usize> = (0..parameters.len()).collect();
    order.sort_by(|&a, &b| score(&parameters[b]).total_cmp(&score(&parameters[a])));
    // "Mainly": the largest, and the second if it has at least half its weight;
    // none if even the largest is small (ST < 0.1, |ρ| < 0.2).
    let floor = if by_total { 0.1 } else { 0.2 };
    let mut mainly = Vec::new();
    let mut hinges_on = None;
    if let Some(&top) = order.first() {
        let s0 = score(&parameters[top]);
        if s0 >= floor {
            mainly.push(parameters[top].parameter.clone());
            let s1 = order.get(1).map_or(0.0, |&i| score(&parameters[i]));
            if s1 >= 0.5 * s0 && s1 >= floor {
                mainly.push(parameters[order[1]].parameter.clone());
            }
            // One estimate dominates: ST ≥ 0.5 (half the variance is its own and
            // its interactions), or |ρ| ≥ 0.5, and the next has under half of it.
            if s0 >= 0.5 && s1 < 0.5 * s0 {
                hinges_on = Some(parameters[top].parameter.clone());
            }
        }
    }
    Drivers {
        parameters,
        indices_note,
        mainly,
        hinges_on,
    }
}

fn fraction(
    name: &str,
    verdicts: &[Option<Option<bool>>],
    population: &[usize],
    drivers: Drivers,
) -> Result<Fraction> {
    let (mut holds, mut decided, mut undetermined) = (0, 0, 0);
    for &i in population {
        match verdicts[i] {
            Some(Some(h)) => {
                decided += 1;
                holds += usize::from(h);
            }
            Some(None) => undetermined += 1,
            None => {}
        }
    }
    let interval = if decided > 0 {
        Some(
            sensitivity::wilson(holds, decided, CONFIDENCE)
                .map_err(CliError::model("Wilson interval"))?,
        )
    } else {
        None
    };
    let fraction = (decided > 0).then(|| holds as f64 / decided as f64);
    let samples_for_5_points = fraction.map(|p| {
        let z = 1.959_963_984_540_054_f64;
        // n = z² p(1−p) / 0.05² (normal approximation), and at p = 0 or 1 the
        // Wilson interval's width z²/(n + z²) ≤ 0.05, i.e. n ≥ 19 z² (= 73).
        (z * z * p * (1.0 - p) / 0.0025).max(19.0 * z * z).ceil() as usize
    });
    Ok(Fraction {
        name: name.to_string(),
        holds,
        decided,
        undetermined,
        fraction,
        interval,
        samples_for_5_points,
        drivers,
    })
}

fn distribution(name: &str, y: &[f64], population: &[usize], drivers: Drivers) -> Distribution {
    let mut v: Vec<f64> = population
        .iter()
        .map(|&i| y[i])
        .filter(|x| x.is_finite())
        .collect();
    v.sort_by(f64::total_cmp);
    let q = |p: f64| sensitivity::quantile(&v, p).unwrap_or(f64::NAN);
    let failed_or_missing = population.len() - v.len();
    Distribution {
        name: name.to_string(),
        unit: unit_of(name),
        count: v.len(),
        missing: failed_or_missing,
        min: v.first().copied().unwrap_or(f64::NAN),
        quantiles: [q(0.05), q(0.25), q(0.5), q(0.75), q(0.95)],
        max: v.last().copied().unwrap_or(f64::NAN),
        mean: if v.is_empty() {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        },
        drivers,
    }
}

/// A histogram of `values` (already in the plotted unit) as SVG, 20 bins.
pub fn histogram_svg(title: &str, x_label: &str, values: &[f64]) -> String {
    let (w, h, ml, mr, mt, mb) = (560.0, 340.0, 64.0, 16.0, 48.0, 56.0);
    let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    let mut s = String::new();
    let _ = write!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{}\" y=\"24\" text-anchor=\"middle\" font-size=\"14\">{}</text>\n",
        w / 2.0,
        crate::svg::escape(title)
    );
    let (pw, ph) = (w - ml - mr, h - mt - mb);
    if v.is_empty() {
        let _ = write!(
            s,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">no values</text>\n</svg>\n",
            w / 2.0,
            h / 2.0
        );
        return s;
    }
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5 * lo.abs().max(1e-9), hi + 0.5 * hi.abs().max(1e-9))
    };
    let bins = 20;
    let mut counts = vec![0usize; bins];
    for x in &v {
        let b = (((x - lo) / (hi - lo)) * bins as f64).floor() as usize;
        counts[b.min(bins - 1)] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64;
    let bw = pw / bins as f64;
    for (b, &c) in counts.iter().enumerate() {
        let bh = ph * c as f64 / top;
        let _ = writeln!(
            s,
            "<rect class=\"bin\" data-count=\"{c}\" x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"#1f4e9c\" stroke=\"white\"/>",
            ml + b as f64 * bw,
            mt + ph - bh,
            bw,
            bh
        );
    }
    let _ = writeln!(
        s,
        "<line x1=\"{ml}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\"/>",
        mt + ph,
        ml + pw,
        mt + ph
    );
    for t in crate::svg::ticks(lo, hi, 6) {
        let x = ml + (t - lo) / (hi - lo) * pw;
        let _ = writeln!(
            s,
            "<text x=\"{x:.2}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
            mt + ph + 16.0,
            format_g(t)
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
        ml + pw / 2.0,
        h - 12.0,
        crate::svg::escape(x_label)
    );
    let _ = writeln!(
        s,
        "<text x=\"16\" y=\"{}\" transform=\"rotate(-90 16 {})\" text-anchor=\"middle\">vehicles (of {})</text>",
        mt + ph / 2.0,
        mt + ph / 2.0,
        v.len()
    );
    s + "</svg>\n"
}

fn format_g(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// The value of a metric for the Markdown tables: mm for displacements.
fn shown(metric: &str, x: f64) -> String {
    if metric.ends_with("max_abs") {
        format!("{:.2}", x * 1e3)
    } else {
        format!("{x:.3}")
    }
}

fn shown_unit(metric: &str) -> &'static str {
    if metric.ends_with("max_abs") {
        "mm"
    } else {
        unit_of(metric)
    }
}

fn drivers_sentence(d: &Drivers, entries: &[Uncertainty], sobol: bool) -> String {
    let mut s = String::new();
    let name_score = |n: &str| {
        let p = d.parameters.iter().find(|p| p.parameter == n);
        match (sobol, p) {
            (true, Some(Influence { total: Some(t), .. })) => {
                format!("{n} (ST = {:.2}, {:.2}–{:.2})", t.value, t.lo, t.hi)
            }
            (_, Some(p)) => format!(
                "{n} (ρ = {})",
                p.spearman.map_or("–".into(), |r| format!("{r:.2}"))
            ),
            _ => n.to_string(),
        }
    };
    if d.mainly.is_empty() {
        s += "no single estimated parameter stands out";
        s += if sobol {
            " (every total index below 0.1)"
        } else {
            " (every rank correlation below 0.2 in size)"
        };
    } else {
        s += "it is decided mainly by ";
        s += &d
            .mainly
            .iter()
            .map(|n| name_score(n))
            .collect::<Vec<_>>()
            .join(" and ");
    }
    if let Some(h) = &d.hinges_on {
        let e = entries.iter().find(|e| &e.name == h);
        s += &format!(
            ". It hinges on this one estimate; {} would settle it",
            e.and_then(|e| e.settle.clone())
                .unwrap_or_else(|| format!("a measurement of `{h}`"))
        );
    }
    if let Some(n) = &d.indices_note {
        s += &format!(" ({n})");
    }
    s
}

/// The Markdown report.
pub fn markdown(r: &UncertaintyReport) -> String {
    let mut s =
        String::from("# Uncertainty of the study: which findings survive the estimated data\n\n");
    let _ = writeln!(
        s,
        "{} vehicles ({} design, seed {}, {}), models: {}; {} failed and left out. \
         The fractions and quantiles are over {} vehicles{}. Intervals are {} %.\n",
        r.runs,
        r.method,
        r.seed,
        if r.sobol_indices {
            format!(
                "Saltelli design of {} base rows × ({} parameters + 2)",
                r.samples,
                r.parameters.len()
            )
        } else {
            format!("{} samples", r.samples)
        },
        r.models,
        r.failed.len(),
        r.population,
        if r.sobol_indices {
            " (the design's rows A and B)"
        } else {
            ""
        },
        CONFIDENCE * 100.0
    );
    s += "## Uncertain parameters\n\n| parameter | kind | distribution | range | items | reason |\n|---|---|---|---|---|---|\n";
    for e in &r.parameters {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {}–{} | {} | {} |",
            e.name,
            format!("{:?}", e.kind).to_lowercase(),
            format!("{:?}", e.distribution).to_lowercase(),
            format_g(e.min),
            format_g(e.max),
            e.paths.join(", "),
            e.reason
        );
    }
    if !r.conclusions.is_empty() {
        s += "\n## The paper's conclusions\n\n";
        for c in &r.conclusions {
            s += &fraction_line(c, &r.parameters, r.sobol_indices);
        }
    }
    if !r.rankings.is_empty() {
        s += "\n## The paper's influence rankings (our top class is the paper's)\n\n";
        for c in &r.rankings {
            s += &fraction_line(c, &r.parameters, r.sobol_indices);
        }
    }
    s += "\n## Headline metrics\n\n| metric | unit | n | missing | min | 5 % | 25 % | median | 75 % | 95 % | max | decided mainly by |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for m in &r.metrics {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            m.name,
            shown_unit(&m.name),
            m.count,
            m.missing,
            shown(&m.name, m.min),
            shown(&m.name, m.quantiles[0]),
            shown(&m.name, m.quantiles[1]),
            shown(&m.name, m.quantiles[2]),
            shown(&m.name, m.quantiles[3]),
            shown(&m.name, m.quantiles[4]),
            shown(&m.name, m.max),
            if m.drivers.mainly.is_empty() {
                "–".to_string()
            } else {
                m.drivers.mainly.join(", ")
            }
        );
    }
    if r.sobol_indices {
        s += "\n## Sobol indices (first order S / total ST, with intervals)\n\n";
        let rows: Vec<(&str, &Drivers)> = r
            .conclusions
            .iter()
            .chain(&r.rankings)
            .map(|c| (c.name.as_str(), &c.drivers))
            .chain(r.metrics.iter().map(|m| (m.name.as_str(), &m.drivers)))
            .collect();
        s += "| outcome |";
        for e in &r.parameters {
            let _ = write!(s, " {} |", e.name);
        }
        s += "\n|---|";
        s += &"---|".repeat(r.parameters.len());
        s += "\n";
        for (name, d) in rows {
            let _ = write!(s, "| {name} |");
            for p in &d.parameters {
                match (p.first, p.total) {
                    (Some(f), Some(t)) => {
                        let _ = write!(
                            s,
                            " {:.2} [{:.2}, {:.2}] / {:.2} [{:.2}, {:.2}] |",
                            f.value, f.lo, f.hi, t.value, t.lo, t.hi
                        );
                    }
                    _ => s += " – |",
                }
            }
            s += "\n";
        }
    }
    if !r.failed.is_empty() {
        s += "\n## Failed vehicles (left out)\n\n";
        for f in &r.failed {
            let _ = writeln!(s, "- {}: {}", f.index, f.message);
        }
    }
    s
}

fn fraction_line(c: &Fraction, entries: &[Uncertainty], sobol: bool) -> String {
    let constant = c.decided > 0 && (c.holds == 0 || c.holds == c.decided);
    let why = if constant {
        format!(
            "it {} in every sampled vehicle, so no estimate within its range decides it",
            if c.holds == 0 { "fails" } else { "holds" }
        )
    } else {
        drivers_sentence(&c.drivers, entries, sobol)
    };
    match (c.fraction, c.interval) {
        (Some(p), Some((lo, hi))) => format!(
            "- **{}** holds in {:.1} % of plausible vehicles ({:.1}–{:.1} %, {} of {} decided; {} undetermined); {}. \
             About {} vehicles would give ±5 points at this fraction.\n",
            c.name,
            100.0 * p,
            100.0 * lo,
            100.0 * hi,
            c.holds,
            c.decided,
            c.undetermined,
            why,
            c.samples_for_5_points.unwrap_or(0)
        ),
        _ => format!(
            "- **{}**: decided in no vehicle ({} undetermined).\n",
            c.name, c.undetermined
        ),
    }
}

/// Runs the command; returns the text for stdout.
pub fn run(sc: &Scenario, c: &Common, a: &UncertaintyArgs) -> Result<String> {
    let start = Instant::now();
    let ctx = Context::new(sc, c, a.models, a.rankings, a.vary_public)?;
    let entries = ctx.data.uncertainty.clone();
    let k = entries.len();
    if a.samples == 0 {
        return Err(CliError::Option {
            name: "samples",
            reason: "needs at least 1 sample".into(),
        });
    }
    if a.bootstrap < 10 {
        return Err(CliError::Option {
            name: "bootstrap",
            reason: format!(
                "{} resamples: a bootstrap interval needs at least 10",
                a.bootstrap
            ),
        });
    }
    let method = match a.sampling {
        crate::cli::SamplingMethod::Lhs => sensitivity::Method::Lhs,
        crate::cli::SamplingMethod::Sobol => sensitivity::Method::Sobol,
    };
    let size_err = |e: sensitivity::SensitivityError| CliError::Option {
        name: "samples",
        reason: e.to_string(),
    };
    let (design, units, matrices) = if a.sobol_indices {
        if a.samples < sensitivity::saltelli::MIN_BASE_ROWS {
            return Err(CliError::Option {
                name: "samples",
                reason: format!(
                    "{} base rows are too few for Sobol indices of {k} parameters: need at least {} (the study then runs N·(k + 2) = {} vehicles)",
                    a.samples,
                    sensitivity::saltelli::MIN_BASE_ROWS,
                    sensitivity::saltelli::MIN_BASE_ROWS * (k + 2)
                ),
            });
        }
        let d =
            sensitivity::saltelli::Design::new(a.samples, k, method, a.seed).map_err(size_err)?;
        let pts = d.points();
        let m: Vec<String> = (0..d.runs())
            .map(|i| match i / a.samples {
                0 => "A".to_string(),
                1 => "B".to_string(),
                j => format!("AB{}", j - 1),
            })
            .collect();
        (Some(d), pts, m)
    } else {
        let pts = method.points(a.samples, k, a.seed).map_err(size_err)?;
        let m = vec!["sample".to_string(); pts.len()];
        (None, pts, m)
    };
    let population: Vec<usize> = match &design {
        Some(d) => (0..2 * d.n()).collect(),
        None => (0..units.len()).collect(),
    };
    let jobs = crate::cmd::sweep::capped_jobs(a.jobs);
    let threads = if jobs == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        jobs
    };
    if ctx.both {
        crate::checks::memory(
            sc,
            crate::checks::RUN_BYTES_PER_SAMPLE * threads as f64,
            "the uncertainty runs",
        )?;
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(CliError::model("thread pool"))?;
    let pb = crate::progress::bar(units.len() as u64, "uncertainty");
    let t_runs = Instant::now();
    let samples: Vec<Sample> = pool.install(|| {
        units
            .par_iter()
            .enumerate()
            .map(|(index, u)| {
                let values = ctx.values(u);
                let outcome =
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| ctx.run(&values)))
                        .unwrap_or_else(|_| {
                            Err(CliError::Model {
                                context: "uncertainty sample".into(),
                                reason: "the model code panicked (a bug: please report it)".into(),
                            })
                        })
                        .map_err(|e| crate::one_line(&e.to_string()));
                pb.inc(1);
                Sample {
                    index,
                    matrix: matrices[index].clone(),
                    values,
                    outcome,
                }
            })
            .collect()
    });
    pb.finish_and_clear();
    let runs_s = t_runs.elapsed().as_secs_f64();

    // Outcomes as columns over the design (NaN / None where failed).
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
    let indicator = |v: Option<bool>| v.map_or(f64::NAN, |h| f64::from(u8::from(h)));
    let drivers_of = |y: &[f64]| {
        drivers(
            &entries,
            &units,
            y,
            &population,
            design.as_ref(),
            a.bootstrap,
            a.seed,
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
            conclusions.push(fraction(name, &verdicts, &population, drivers_of(&y))?);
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
                &population,
                drivers_of(&y),
            )?);
        }
    }
    let mut metrics = Vec::new();
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    for name in &metric_names {
        let y: Vec<f64> = samples
            .iter()
            .map(|s| {
                s.outcome
                    .as_ref()
                    .ok()
                    .and_then(|o| o.metrics.get(name).copied())
                    .unwrap_or(f64::NAN)
            })
            .collect();
        let d = distribution(name, &y, &population, drivers_of(&y));
        let plotted: Vec<f64> = population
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
            a.out.join(format!("hist_{}.svg", name.replace('.', "_"))),
            histogram_svg(
                &format!("{name} over {} plausible vehicles", d.count),
                &format!("{name} ({})", shown_unit(name)),
                &plotted,
            )
            .into_bytes(),
        ));
        metrics.push(d);
    }
    let mut timing = BTreeMap::new();
    timing.insert("runs_s".to_string(), runs_s);
    timing.insert(
        "per_vehicle_s".to_string(),
        runs_s * threads as f64 / units.len() as f64,
    );
    timing.insert("threads".to_string(), threads as f64);
    timing.insert("total_s".to_string(), start.elapsed().as_secs_f64());
    let report = UncertaintyReport {
        method: method.name(),
        seed: a.seed,
        samples: a.samples,
        runs: units.len(),
        population: population.len(),
        models: if ctx.both { "both" } else { "linear" },
        sobol_indices: design.is_some(),
        parameters: entries.clone(),
        failed,
        conclusions,
        rankings,
        metrics,
        timing,
    };
    // samples.csv
    let mut csv = crate::provenance::csv_comment();
    csv += "index,matrix,status";
    for e in &entries {
        csv += ",";
        csv += &e.name;
    }
    for m in &metric_names {
        csv += ",";
        csv += m;
    }
    if ctx.both {
        for kc in 1..=4 {
            let _ = write!(csv, ",conclusion_{kc}");
        }
    }
    if ctx.rankings {
        for (q, _, _) in crate::cmd::influence::PAPER {
            let _ = write!(csv, ",ranking_{}", q.replace(' ', "_"));
        }
    }
    csv += ",message\n";
    for s in &samples {
        let _ = write!(
            csv,
            "{},{},{}",
            s.index,
            s.matrix,
            if s.outcome.is_ok() { "ok" } else { "error" }
        );
        for v in &s.values {
            let _ = write!(csv, ",{v}");
        }
        match &s.outcome {
            Ok(o) => {
                for m in &metric_names {
                    let _ = write!(csv, ",{}", o.metrics.get(m).copied().unwrap_or(f64::NAN));
                }
                for v in &o.conclusions {
                    let _ = write!(csv, ",{}", v.map_or("", |h| if h { "1" } else { "0" }));
                }
                for v in &o.rankings {
                    let _ = write!(csv, ",{}", u8::from(*v));
                }
                csv += ",\n";
            }
            Err(m) => {
                let blanks = metric_names.len()
                    + if ctx.both { 4 } else { 0 }
                    + if ctx.rankings { 4 } else { 0 };
                csv += &",".repeat(blanks);
                let _ = writeln!(csv, ",\"{}\"", m.replace('"', "\"\""));
            }
        }
    }
    let mut json = serde_json::to_value(&report).map_err(CliError::model("report.json"))?;
    if let Some(p) = crate::provenance::current() {
        crate::provenance::attach(&mut json, &p);
    }
    let json = serde_json::to_string_pretty(&json).map_err(CliError::model("report.json"))? + "\n";
    let md = markdown(&report);
    files.push((a.out.join("samples.csv"), csv.into_bytes()));
    files.push((a.out.join("report.json"), json.into_bytes()));
    files.push((a.out.join("report.md"), md.into_bytes()));
    crate::output::write_all(&files)?;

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
        runs_s,
        report.timing["per_vehicle_s"]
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
    let _ = write!(out, "wrote {} files to {}", files.len(), a.out.display());
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use trolleybus::uncertainty::{Distribution as Dist, Kind};

    fn entry(name: &str) -> Uncertainty {
        Uncertainty {
            name: name.into(),
            kind: Kind::Factor,
            paths: vec!["x".into()],
            distribution: Dist::Uniform,
            min: 0.5,
            max: 1.5,
            reason: "r".into(),
            settle: Some(format!("a test of {name}")),
        }
    }

    #[test]
    fn an_outcome_driven_by_one_parameter_hinges_on_it() {
        // y = 10·u0 + 0.1·u1 on a Saltelli design: S0 = ST0 ≈ 1, the others ≈ 0
        // (closed form 100/100.01): the driver is found by the indices and by
        // Spearman, and the sentence names the data that would settle it.
        let entries = vec![entry("a"), entry("b"), entry("c")];
        let d = sensitivity::saltelli::Design::new(256, 3, sensitivity::Method::Sobol, 4).unwrap();
        let units = d.points();
        let y: Vec<f64> = units.iter().map(|u| 10.0 * u[0] + 0.1 * u[1]).collect();
        let population: Vec<usize> = (0..512).collect();
        let dr = drivers(&entries, &units, &y, &population, Some(&d), 50, 1);
        assert_eq!(dr.mainly, vec!["a".to_string()]);
        assert_eq!(dr.hinges_on.as_deref(), Some("a"));
        let t = dr.parameters[0].total.unwrap();
        // 256 Sobol rows of a linear function: ST within 0.1 of 1 (the bootstrap
        // interval of the test in `sensitivity` is about ±0.05 at this size).
        assert!((t.value - 1.0).abs() < 0.1, "{t:?}");
        assert!(dr.parameters[0].spearman.unwrap() > 0.99);
        let s = drivers_sentence(&dr, &entries, true);
        assert!(
            s.contains("mainly by a") && s.contains("a test of a"),
            "{s}"
        );
        // Without indices, Spearman decides; a constant outcome names nobody.
        let dr = drivers(
            &entries,
            &units,
            &vec![1.0; y.len()],
            &population,
            None,
            50,
            1,
        );
        assert!(dr.mainly.is_empty() && dr.hinges_on.is_none());
    }

    #[test]
    fn fractions_count_decided_samples_only() {
        let verdicts = vec![
            Some(Some(true)),
            Some(Some(false)),
            Some(None),
            None,
            Some(Some(true)),
        ];
        let d = Drivers {
            parameters: vec![],
            indices_note: None,
            mainly: vec![],
            hinges_on: None,
        };
        let f = fraction("c", &verdicts, &[0, 1, 2, 3, 4], d).unwrap();
        assert_eq!((f.holds, f.decided, f.undetermined), (2, 3, 1));
        assert!((f.fraction.unwrap() - 2.0 / 3.0).abs() < 1e-15);
        let (lo, hi) = f.interval.unwrap();
        assert!(lo < 2.0 / 3.0 && 2.0 / 3.0 < hi);
    }
}
