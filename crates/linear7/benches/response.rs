//! Benchmarks (see the crate README for the figures they back).
//!
//! * `setup`: `Model::new` on the reference set (assembly → residues → channels).
//! * `response_full`: q, q̇, q̈ over the ŠKODA test track at 40 km/h, 9 s at 1 kHz.
//! * `displacements`: q only, same grid.
//! * `sweep_1000_speeds`: q over the same grid for 1 000 speeds 30–50 km/h, one core,
//!   one model (each speed builds its own `road::Passage`).

use linear7::{Model, samples};
use std::hint::black_box;

fn main() {
    divan::main();
}

fn times() -> Vec<f64> {
    (0..=9000).map(|n| n as f64 * 1e-3).collect()
}

fn passage(model: &Model, v: f64) -> road::Passage {
    road::Passage::new(
        road::Track::skoda_vyzkum(),
        road::Motion::constant(v).expect("positive speed"),
        model.tyres(),
    )
    .expect("valid passage")
}

#[divan::bench]
fn setup(b: divan::Bencher) {
    let p = samples::reference();
    b.bench(|| Model::new(black_box(&p)).expect("reference set is valid"));
}

#[divan::bench]
fn response_full(b: divan::Bencher) {
    let model = Model::new(&samples::reference()).expect("valid");
    let pass = passage(&model, 40.0 / 3.6);
    let t = times();
    b.bench(|| model.response(black_box(&pass), black_box(&t)).expect("ok"));
}

#[divan::bench]
fn displacements(b: divan::Bencher) {
    let model = Model::new(&samples::reference()).expect("valid");
    let pass = passage(&model, 40.0 / 3.6);
    let t = times();
    b.bench(|| {
        model
            .displacements(black_box(&pass), black_box(&t))
            .expect("ok")
    });
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn sweep_1000_speeds(b: divan::Bencher) {
    let model = Model::new(&samples::reference()).expect("valid");
    let t = times();
    b.bench(|| {
        let mut worst = 0.0f64;
        for k in 0..1000 {
            let v = (30.0 + 20.0 * k as f64 / 999.0) / 3.6;
            let r = model.displacements(&passage(&model, v), &t).expect("ok");
            worst = r.q.iter().fold(worst, |w, q| w.max(q[2].abs()));
        }
        worst
    });
}
