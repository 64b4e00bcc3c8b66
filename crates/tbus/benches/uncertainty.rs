//! Per-vehicle cost of `tbus uncertainty` (issue #17): one sampled vehicle from
//! its unit-cube point to its metrics and verdicts, with the 7-DOF model alone and
//! with both models (the 29-body simulation on the paper's track dominates).
//! Baseline: the linear vehicle. Each includes deriving the vehicle's data and
//! 7-DOF set, exactly as the command runs it (the mid-range vehicle).
//!
//! The study's wall time on c cores is about N · cost / c: the goals are
//! 1000 vehicles of both models on 2 cores in 20 minutes (cost ≤ 2.4 s) and
//! 10 000 linear vehicles in 1 minute (cost ≤ 12 ms).

use clap::Parser;
use tbus::cli::{Cli, UncertaintyModels};
use tbus::uncertainty::Context;

fn main() {
    divan::main();
}

fn context(models: UncertaintyModels) -> (Context, Vec<f64>) {
    let cli = Cli::parse_from(["tbus"]);
    let sc = tbus::scenario::from_common(&cli.common).expect("default scenario");
    let a = match Cli::parse_from(["tbus", "uncertainty"]).command {
        Some(tbus::cli::Command::Uncertainty(a)) => a,
        _ => unreachable!("the uncertainty subcommand parses"),
    };
    let s = tbus::uncertainty::Settings {
        both: models == UncertaintyModels::Both,
        ..tbus::cmd::uncertainty::settings(&a)
    };
    let data = tbus::models::vehicle(&cli.common).expect("vehicle");
    let c = Context::new(data, &sc, &s).expect("context");
    let v = c.values(&vec![0.5; c.data.uncertainty.len()]);
    (c, v)
}

#[divan::bench(sample_count = 20)]
fn linear_vehicle(b: divan::Bencher) {
    let (c, v) = context(UncertaintyModels::Linear);
    b.bench(|| c.run(divan::black_box(&v)).expect("linear vehicle"));
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn both_models_vehicle(b: divan::Bencher) {
    let (c, v) = context(UncertaintyModels::Both);
    b.bench(|| c.run(divan::black_box(&v)).expect("both models"));
}
