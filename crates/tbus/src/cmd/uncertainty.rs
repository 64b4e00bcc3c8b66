//! `tbus uncertainty`: which of the paper's findings survive the estimated data.
//!
//! The command maps its options to [`crate::uncertainty::Settings`], runs every
//! point of the [`crate::uncertainty::Plan`] on a thread pool (`--jobs`) and
//! writes what [`crate::uncertainty::aggregate`] makes of the outcomes; the
//! Python package runs the same three steps on any executor or a Dask cluster.
//! See [`crate::uncertainty`] for the study itself.
//!
//! Output directory (published whole, like `study`): `report.md`, `report.json`,
//! `samples.csv` (one row per vehicle: parameter values, metrics, verdicts,
//! message) and `hist_<metric>.svg` per headline metric.

use std::collections::BTreeMap;
use std::time::Instant;

use rayon::prelude::*;

use crate::cli::{Common, SamplingMethod, UncertaintyArgs, UncertaintyModels};
use crate::error::{CliError, Result};
use crate::models;
use crate::uncertainty::{Context, Plan, Settings, aggregate, summary};
use study::Scenario;

/// The study's settings from the command's options.
#[must_use]
pub fn settings(a: &UncertaintyArgs) -> Settings {
    Settings {
        samples: a.samples,
        seed: a.seed,
        method: match a.sampling {
            SamplingMethod::Lhs => sensitivity::Method::Lhs,
            SamplingMethod::Sobol => sensitivity::Method::Sobol,
        },
        sobol_indices: a.sobol_indices,
        both: a.models == UncertaintyModels::Both,
        rankings: a.rankings,
        vary_public: a.vary_public,
        bootstrap: a.bootstrap,
        control_factor: a.control_factor,
    }
}

/// Runs the command; returns the text for stdout.
pub fn run(sc: &Scenario, c: &Common, a: &UncertaintyArgs) -> Result<String> {
    let start = Instant::now();
    let s = settings(a);
    let ctx = Context::new(models::vehicle(c)?, sc, &s)?;
    let plan = Plan::new(&ctx, &s)?;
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
    let pb = crate::progress::bar(
        (plan.units.len() + plan.control_units.len()) as u64,
        "uncertainty",
    );
    let t_runs = Instant::now();
    let outcomes: Vec<_> = pool.install(|| {
        plan.units
            .par_iter()
            .map(|u| {
                let o = ctx.evaluate(u).1;
                pb.inc(1);
                o
            })
            .collect()
    });
    let runs_s = t_runs.elapsed().as_secs_f64();
    let t_control = Instant::now();
    let control: Vec<_> = pool.install(|| {
        plan.control_units
            .par_iter()
            .map(|u| {
                let o = ctx.evaluate_linear(u);
                pb.inc(1);
                o
            })
            .collect()
    });
    let control_s = t_control.elapsed().as_secs_f64();
    pb.finish_and_clear();
    let mut timing = BTreeMap::new();
    timing.insert("runs_s".to_string(), runs_s);
    timing.insert("control_runs_s".to_string(), control_s);
    timing.insert("threads".to_string(), threads as f64);
    let mut out = aggregate(&ctx, &s, &plan, outcomes, control, timing)?;
    out.report
        .timing
        .insert("total_s".to_string(), start.elapsed().as_secs_f64());
    let files: Vec<_> = out
        .files
        .into_iter()
        .map(|(name, bytes)| (a.out.join(name), bytes))
        .collect();
    crate::output::write_all(&files)?;
    Ok(format!(
        "{}wrote {} files to {}",
        summary(&out.report),
        files.len(),
        a.out.display()
    ))
}
