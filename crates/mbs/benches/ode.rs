//! Integrator benchmarks: the stiff 47-DOF chain of
//! `mbs::ode::samples::StiffChain` (one light rod mode at λ ≈ −2 900 s⁻¹)
//! over 9 s with three base bumps, rtol 1e-6, output every 1 ms, DOPRI5 vs
//! ESDIRK (finite-difference and analytic Jacobian) vs BDF (analytic). The work statistics of
//! each configuration are printed once before timing.

use mbs::ode::samples::StiffChain;
use mbs::ode::{Method, Options, Solution, integrate};

fn main() {
    for (name, method, analytic) in CASES {
        let sol = run(StiffChain::benchmark(analytic), method);
        eprintln!("{name}: {:?}", sol.stats);
    }
    divan::main();
}

const CASES: [(&str, Method, bool); 4] = [
    ("dopri5", Method::Dopri5, false),
    ("esdirk_fd_jacobian", Method::Esdirk, false),
    ("esdirk_analytic_jacobian", Method::Esdirk, true),
    ("bdf_analytic_jacobian", Method::Bdf, true),
];

fn run(mut chain: StiffChain, method: Method) -> Solution {
    let n = chain.mass.len();
    let times: Vec<f64> = (0..=9000).map(|k| 1e-3 * f64::from(k)).collect();
    let bps = chain.breakpoints();
    let opts = Options {
        method,
        rtol: 1e-6,
        atol: 1e-9,
        ..Options::default()
    };
    integrate(&mut chain, 0.0, &vec![0.0; 2 * n], &times, &bps, &opts).expect("integrates")
}

#[divan::bench(sample_count = 10)]
fn chain47_9s_dopri5() -> Solution {
    run(StiffChain::benchmark(false), Method::Dopri5)
}

#[divan::bench(sample_count = 10)]
fn chain47_9s_esdirk_fd_jacobian() -> Solution {
    run(StiffChain::benchmark(false), Method::Esdirk)
}

#[divan::bench(sample_count = 10)]
fn chain47_9s_esdirk_analytic_jacobian() -> Solution {
    run(StiffChain::benchmark(true), Method::Esdirk)
}

#[divan::bench(sample_count = 10)]
fn chain47_9s_bdf_analytic_jacobian() -> Solution {
    run(StiffChain::benchmark(true), Method::Bdf)
}

/// The same runs with the dense (≈ µs) right-hand side, closer to the cost
/// balance of a 29-body vehicle.
#[divan::bench(sample_count = 5)]
fn chain47_9s_dense_rhs_dopri5() -> Solution {
    run(StiffChain::benchmark_dense_rhs(false), Method::Dopri5)
}

#[divan::bench(sample_count = 5)]
fn chain47_9s_dense_rhs_esdirk_fd_jacobian() -> Solution {
    run(StiffChain::benchmark_dense_rhs(false), Method::Esdirk)
}

/// One right-hand side of the chain (tridiagonal and dense), the unit of
/// the work statistics.
#[divan::bench(args = [false, true])]
fn chain47_rhs(b: divan::Bencher, dense: bool) {
    use mbs::ode::OdeSystem;
    let mut chain = if dense {
        StiffChain::benchmark_dense_rhs(false)
    } else {
        StiffChain::benchmark(false)
    };
    let n = chain.dim();
    let y: Vec<f64> = (0..n).map(|i| 1e-3 * (i as f64).sin()).collect();
    let mut dy = vec![0.0; n];
    b.bench_local(|| {
        chain
            .rhs(divan::black_box(0.51), divan::black_box(&y), &mut dy)
            .expect("rhs");
        divan::black_box(&dy);
    });
}
