//! Cost of the metrics on a history the size of the default study's (9 s at 1 kHz).
//! Baseline: `extremes`, a single pass over the samples.

use std::f64::consts::PI;

fn history() -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..=9000).map(|i| i as f64 * 1e-3).collect();
    let v = t
        .iter()
        .map(|&s| (-0.6 * s).exp() * (2.0 * PI * 1.2 * s).sin() + 0.1 * (2.0 * PI * 9.0 * s).sin())
        .collect();
    (t, v)
}

fn main() {
    divan::main();
}

#[divan::bench]
fn extremes(b: divan::Bencher) {
    let (t, v) = history();
    b.bench(|| compare::extremes(divan::black_box(&t), divan::black_box(&v)));
}

#[divan::bench]
fn summarize(b: divan::Bencher) {
    let (t, v) = history();
    let o = compare::DecayOptions::default();
    b.bench(|| compare::summarize(divan::black_box(&t), divan::black_box(&v), 0.0, 9.0, &o));
}

#[divan::bench]
fn time_shift_half_second(b: divan::Bencher) {
    let (t, v) = history();
    let w: Vec<f64> = t
        .iter()
        .map(|&s| s.sin() * 0.01)
        .zip(&v)
        .map(|(a, b)| a + b)
        .collect();
    b.bench(|| compare::time_shift(&t, &v, &t, divan::black_box(&w), 0.5));
}
