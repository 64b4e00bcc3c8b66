//! Cost of the designs and estimators at the sizes of an uncertainty study
//! (12 inputs, 1000 base rows → 14 000 runs). Baseline: drawing the Latin hypercube.

use sensitivity::{Method, saltelli::Design};

fn main() {
    divan::main();
}

#[divan::bench]
fn latin_hypercube_1000x12() -> Vec<Vec<f64>> {
    sensitivity::latin_hypercube(1000, 12, divan::black_box(1)).unwrap()
}

#[divan::bench]
fn sobol_1000x12() -> Vec<Vec<f64>> {
    sensitivity::sobol(1000, 12, divan::black_box(1)).unwrap()
}

#[divan::bench]
fn indices_with_200_bootstrap_resamples(b: divan::Bencher) {
    let d = Design::new(1000, 12, Method::Sobol, 1).unwrap();
    let y: Vec<f64> = d
        .points()
        .iter()
        .map(|u| {
            u.iter()
                .enumerate()
                .map(|(i, x)| (i + 1) as f64 * x * x)
                .sum()
        })
        .collect();
    b.bench(|| d.indices_ci(divan::black_box(&y), 0.95, 200, 3).unwrap());
}
