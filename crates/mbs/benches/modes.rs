//! The modal analysis of the trolleybus's 47-DOF linearisation (M, B, K of
//! the nonlinear ŠKODA 21 Tr model at static equilibrium, stored in
//! `data/trolleybus47.json` as nonzero triplets so that `mbs` needs no
//! dependency on the `trolleybus` crate): `mbs::modal_analysis` (faer:
//! Cholesky of M, one real-Schur eigendecomposition with eigenvectors of the
//! 94×94 state matrix) against the nalgebra route it replaced
//! (`complex_eigenvalues`, then three steps of inverse iteration with a
//! complex LU per eigenvalue; `tests/common/old_modes.rs`).
//!
//! Before divan's runs, both routes are timed interleaved (old, new, old,
//! new, … 15 times each) and the medians and their ratio printed, so that
//! the ratio is not skewed by load on a shared machine drifting between the
//! two divan runs.

#[path = "../tests/common/old_modes.rs"]
mod old_modes;

use std::time::Instant;

use mbs::{Linearization, modal_analysis};
use nalgebra::DMatrix;

fn main() {
    let lin = trolleybus47();
    let (new, old) = (
        modal_analysis(&lin).unwrap(),
        old_modes::modal_analysis_nalgebra(&lin),
    );
    // The two routes must agree before they are timed: each nonzero
    // eigenvalue within 1e-7 relative of one of the old ones (measured
    // 3e-9: both are backward stable on a state matrix with max|A| of
    // order 1e7; 1e-7 leaves room for another build). The number of
    // zero-frequency entries may differ by rounding (see the module docs
    // of `mbs::solve::modes`).
    let elastic = |v: &[mbs::Mode]| v.iter().filter(|m| m.frequency > 0.0).count();
    assert_eq!(elastic(&new), elastic(&old));
    for m in new.iter().filter(|m| m.frequency > 0.0) {
        let best = old
            .iter()
            .map(|o| (o.eigenvalue - m.eigenvalue).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(best <= 1e-7 * m.eigenvalue.norm(), "{m:?}");
    }
    let mut t_new = Vec::new();
    let mut t_old = Vec::new();
    for _ in 0..15 {
        let t = Instant::now();
        divan::black_box(old_modes::modal_analysis_nalgebra(divan::black_box(&lin)));
        t_old.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        divan::black_box(modal_analysis(divan::black_box(&lin)).unwrap());
        t_new.push(t.elapsed().as_secs_f64());
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (a, b) = (median(&mut t_old), median(&mut t_new));
    eprintln!(
        "interleaved medians (15 each): nalgebra + inverse iteration {:.2} ms, faer {:.2} ms, ratio old/new {:.1}",
        a * 1e3,
        b * 1e3,
        a / b
    );
    divan::main();
}

/// M, B, K of the trolleybus linearisation from the bench data file.
fn trolleybus47() -> Linearization {
    let text = include_str!("data/trolleybus47.json");
    let v: serde_json::Value = serde_json::from_str(text).expect("bench data");
    let n = v["n"].as_u64().expect("n") as usize;
    let mat = |key: &str| {
        let mut a = DMatrix::zeros(n, n);
        for t in v[key].as_array().expect("triplets") {
            let i = t[0].as_u64().expect("row") as usize;
            let j = t[1].as_u64().expect("column") as usize;
            a[(i, j)] = t[2].as_f64().expect("value");
        }
        a
    };
    Linearization {
        q: vec![0.0; n],
        m: mat("m"),
        b: mat("b"),
        k: mat("k"),
    }
}

#[divan::bench(sample_count = 20)]
fn trolleybus47_faer(bencher: divan::Bencher) {
    let lin = trolleybus47();
    bencher.bench_local(|| modal_analysis(divan::black_box(&lin)).unwrap());
}

#[divan::bench(sample_count = 10)]
fn trolleybus47_nalgebra_inverse_iteration(bencher: divan::Bencher) {
    let lin = trolleybus47();
    bencher.bench_local(|| old_modes::modal_analysis_nalgebra(divan::black_box(&lin)));
}
