//! The benchmark problem (stiff 47-DOF chain over three bumps, 9 s) at the
//! benchmark tolerance: both methods against a tight reference run, so the
//! timings of `benches/ode.rs` are quoted at a known accuracy.

use mbs::ode::samples::{CHAIN_DOF, StiffChain};
use mbs::ode::{Method, Options, Solution, integrate};

fn run(method: Method, rtol: f64, atol: f64, analytic: bool) -> Solution {
    let mut chain = StiffChain::benchmark(analytic);
    let times: Vec<f64> = (0..=900).map(|k| 1e-2 * f64::from(k)).collect();
    let bps = chain.breakpoints();
    let opts = Options {
        method,
        rtol,
        atol,
        max_steps: 10_000_000,
        ..Options::default()
    };
    integrate(
        &mut chain,
        0.0,
        &vec![0.0; 2 * CHAIN_DOF],
        &times,
        &bps,
        &opts,
    )
    .expect("integrates")
}

fn max_displacement_error(a: &Solution, b: &Solution) -> f64 {
    a.y.iter()
        .zip(&b.y)
        .flat_map(|(ya, yb)| ya[..CHAIN_DOF].iter().zip(&yb[..CHAIN_DOF]))
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max)
}

#[test]
fn benchmark_configuration_is_accurate() {
    // Reference: ESDIRK at rtol 1e-11 (its own error ≤ N·1e-11·0.1 m ≈
    // 1e-8 m), cross-checked against DOPRI5 at rtol 1e-10 — two different
    // methods agreeing to 1e-8 m make the reference trustworthy to that.
    let reference = run(Method::Esdirk, 1e-11, 1e-14, true);
    let dopri_tight = run(Method::Dopri5, 1e-10, 1e-13, false);
    let cross = max_displacement_error(&reference, &dopri_tight);
    assert!(cross < 1e-8, "tight runs disagree by {cross:e} m");
    let peak = reference
        .y
        .iter()
        .flat_map(|y| y[..CHAIN_DOF].iter())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak > 0.01, "the bumps excite the chain: peak {peak} m");
    for (method, analytic) in [
        (Method::Dopri5, false),
        (Method::Esdirk, false),
        (Method::Esdirk, true),
        (Method::Bdf, true),
    ] {
        let sol = run(method, 1e-6, 1e-9, analytic);
        let err = max_displacement_error(&sol, &reference);
        eprintln!(
            "{method:?} (analytic J {analytic}): max displacement error {err:e} m, peak {peak:e} m, {:?}",
            sol.stats
        );
        // The trolleybus goal: body displacements within 1e-5 m of a
        // converged run at the benchmark tolerance.
        assert!(err < 1e-5, "{method:?}: {err:e} m");
    }
}
