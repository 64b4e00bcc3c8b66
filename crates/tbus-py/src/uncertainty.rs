//! `tbus.uncertainty`: the three steps of [`tbus::uncertainty`] for Python — the
//! plan (the design's unit-cube points), the evaluation of any subset of points
//! (on whatever worker holds them) and the report from all outcomes. The same Rust
//! code as `tbus uncertainty` decides every number; Python only distributes.

use std::collections::BTreeMap;
use std::path::PathBuf;

use pyo3::prelude::*;

use tbus::error::CliError;
use tbus::uncertainty::{Context, Outcome, Plan, Settings};

use super::{Opts, Track, Vehicle, input_err, or_default_vehicle, or_paper_track, run};

/// The settings as Python passes them: samples, seed, sampling, Sobol indices,
/// models, rankings, vary public, bootstrap, control factor.
pub type PySettings = (usize, u64, String, bool, String, bool, bool, usize, usize);

/// The run options: speed (km/h), sample rate (Hz), end time (s), method, rtol, atol.
pub type PyOpts = (f64, f64, Option<f64>, String, f64, Option<f64>);

/// The design: the points, the control sample's points, the parameter names.
pub type PyPlan = (Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<String>);

/// One outcome: ok, metrics by name, conclusions, rankings, message ("" when ok).
pub type PyOutcome = (
    bool,
    BTreeMap<String, f64>,
    Vec<Option<bool>>,
    Vec<bool>,
    String,
);

fn settings(py: Python<'_>, s: &PySettings) -> PyResult<Settings> {
    let method = match s.2.as_str() {
        "lhs" => sensitivity::Method::Lhs,
        "sobol" => sensitivity::Method::Sobol,
        m => {
            return Err(input_err(
                py,
                "sampling",
                format!("`{m}` is not lhs or sobol"),
            ));
        }
    };
    let both = match s.4.as_str() {
        "both" => true,
        "linear" => false,
        m => {
            return Err(input_err(
                py,
                "models",
                format!("`{m}` is not linear or both"),
            ));
        }
    };
    Ok(Settings {
        samples: s.0,
        seed: s.1,
        method,
        sobol_indices: s.3,
        both,
        rankings: s.5,
        vary_public: s.6,
        bootstrap: s.7,
        control_factor: s.8,
    })
}

fn opts(py: Python<'_>, o: &PyOpts) -> PyResult<Opts> {
    Opts::integrated(py, (o.0, o.1, o.2), (&o.3, o.4, o.5))
}

/// The context and plan as `tbus uncertainty` builds them.
fn context(v: &Vehicle, t: &Track, s: &Settings, o: &Opts) -> tbus::error::Result<(Context, Plan)> {
    let sc = o.scenario(t, &v.params()?.tyres())?;
    let ctx = Context::new(v.data.clone(), &sc, s)?;
    let plan = Plan::new(&ctx, s)?;
    Ok((ctx, plan))
}

fn to_py(o: std::result::Result<Outcome, String>) -> PyOutcome {
    match o {
        Ok(o) => (true, o.metrics, o.conclusions, o.rankings, String::new()),
        Err(m) => (false, BTreeMap::new(), vec![], vec![], m),
    }
}

fn from_py(o: PyOutcome) -> std::result::Result<Outcome, String> {
    if o.0 {
        Ok(Outcome {
            metrics: o.1,
            conclusions: o.2,
            rankings: o.3,
        })
    } else {
        Err(o.4)
    }
}

/// The design: `(units, control_units, parameter names)`, every point a list of
/// k unit-cube coordinates. Bad settings or data raise `InputError`.
#[pyfunction]
#[pyo3(signature = (vehicle, track, settings, opts))]
pub fn uncertainty_plan(
    py: Python<'_>,
    vehicle: Option<PyRef<'_, Vehicle>>,
    track: Option<PyRef<'_, Track>>,
    settings: PySettings,
    opts: PyOpts,
) -> PyResult<PyPlan> {
    let s = self::settings(py, &settings)?;
    let o = self::opts(py, &opts)?;
    let v = or_default_vehicle(py, vehicle)?;
    let t = or_paper_track(py, track)?;
    run(py, || {
        let (ctx, plan) = context(v.get(), t.get(), &s, &o)?;
        let names = ctx
            .data
            .uncertainty
            .iter()
            .map(|e| e.name.clone())
            .collect();
        Ok((plan.units, plan.control_units, names))
    })
}

/// Evaluates the unit-cube points `units` (both models, or the linear model alone
/// with `linear`) on `jobs` threads (0: one per core); one outcome per point, a
/// failed vehicle an outcome with its message (never an exception).
#[pyfunction]
#[pyo3(signature = (vehicle, track, settings, opts, units, linear, jobs))]
pub fn uncertainty_evaluate(
    py: Python<'_>,
    vehicle: Option<PyRef<'_, Vehicle>>,
    track: Option<PyRef<'_, Track>>,
    settings: PySettings,
    opts: PyOpts,
    units: Vec<Vec<f64>>,
    linear: bool,
    jobs: usize,
) -> PyResult<Vec<PyOutcome>> {
    let s = self::settings(py, &settings)?;
    let o = self::opts(py, &opts)?;
    let v = or_default_vehicle(py, vehicle)?;
    let t = or_paper_track(py, track)?;
    run(py, || {
        // The context alone (a worker evaluates a chunk; the plan is not needed).
        let v = v.get();
        let sc = o.scenario(t.get(), &v.params()?.tyres())?;
        let ctx = Context::new(v.data.clone(), &sc, &s)?;
        let k = ctx.data.uncertainty.len();
        if let Some((i, u)) = units
            .iter()
            .enumerate()
            .find(|(_, u)| u.len() != k || u.iter().any(|x| !(0.0..=1.0).contains(x)))
        {
            return Err(CliError::Option {
                name: "units",
                reason: format!("point {i} is not {k} coordinates in [0, 1]: {u:?}"),
            });
        }
        let one = |u: &Vec<f64>| {
            to_py(if linear {
                ctx.evaluate_linear(u)
            } else {
                ctx.evaluate(u).1
            })
        };
        if jobs == 1 {
            Ok(units.iter().map(one).collect())
        } else {
            use rayon::prelude::*;
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(jobs)
                .build()
                .map_err(CliError::model("thread pool"))?;
            Ok(pool.install(|| units.par_iter().map(one).collect()))
        }
    })
}

/// The report of a study from the outcomes of every point of its plan (in plan
/// order) and of its control sample: `(report.json text, report.md text)`; with
/// `out`, the directory is written as `tbus uncertainty --out` writes it.
#[pyfunction]
#[pyo3(signature = (vehicle, track, settings, opts, outcomes, control, timing, out))]
pub fn uncertainty_report(
    py: Python<'_>,
    vehicle: Option<PyRef<'_, Vehicle>>,
    track: Option<PyRef<'_, Track>>,
    settings: PySettings,
    opts: PyOpts,
    outcomes: Vec<PyOutcome>,
    control: Vec<PyOutcome>,
    timing: BTreeMap<String, f64>,
    out: Option<PathBuf>,
) -> PyResult<(String, String)> {
    let s = self::settings(py, &settings)?;
    let o = self::opts(py, &opts)?;
    let v = or_default_vehicle(py, vehicle)?;
    let t = or_paper_track(py, track)?;
    run(py, || {
        let (ctx, plan) = context(v.get(), t.get(), &s, &o)?;
        let outcomes = outcomes.into_iter().map(from_py).collect();
        let control = control.into_iter().map(from_py).collect();
        let r = tbus::uncertainty::aggregate(&ctx, &s, &plan, outcomes, control, timing)?;
        let json = serde_json::to_string(&r.report).map_err(CliError::model("report.json"))?;
        let md = r
            .files
            .iter()
            .find(|(n, _)| n == "report.md")
            .map(|(_, b)| String::from_utf8_lossy(b).into_owned())
            .unwrap_or_default();
        if let Some(dir) = out {
            let files: Vec<_> = r
                .files
                .into_iter()
                .map(|(name, bytes)| (dir.join(name), bytes))
                .collect();
            tbus::output::write_all(&files)?;
        }
        Ok((json, md))
    })
}
