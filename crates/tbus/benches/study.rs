//! Wall time of the program as a user runs it (the release binary, a fresh
//! process per run, files written to a temporary directory):
//!
//! * `default_study`: `tbus study` on the embedded defaults (both models, plots,
//!   reports): the issue's ≤ 2 s goal on the 2-core machine.
//! * `nonlinear_only`: `tbus mbs` (the 47-DOF nonlinear simulation and its CSV),
//!   the baseline that bounds the study from below.
//! * `linear_only`: `tbus linear` (the analytical 7-DOF model and its CSV).
//!
//! `cargo bench -p tbus --bench study`; the ratio default_study / nonlinear_only
//! is the price of everything that is not the simulation.

use std::path::PathBuf;
use std::process::Command;

fn main() {
    divan::main();
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tbus-bench-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("scratch directory");
    d
}

fn run(args: &[&str], dir: &PathBuf) {
    let o = Command::new(env!("CARGO_BIN_EXE_tbus"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("tbus runs");
    assert!(
        o.status.success(),
        "tbus {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[divan::bench(sample_count = 7, sample_size = 1)]
fn default_study(b: divan::Bencher) {
    let d = scratch("study");
    b.bench(|| run(&["study", "--out", "out"], &d));
}

#[divan::bench(sample_count = 7, sample_size = 1)]
fn nonlinear_only(b: divan::Bencher) {
    let d = scratch("mbs");
    b.bench(|| run(&["mbs", "--out", "nonlinear.csv"], &d));
}

#[divan::bench(sample_count = 7, sample_size = 1)]
fn linear_only(b: divan::Bencher) {
    let d = scratch("linear");
    b.bench(|| run(&["linear", "--out", "linear.csv"], &d));
}
