//! The test-track response against a direct numerical integration written
//! independently of the crate (in `common`): M, B, K and f(t) are assembled from the parameter
//! fields by hand (energy method, signed y), and M q̈ + B q̇ + K q = f is integrated by
//! classical fixed-step RK4 on the first-order system, with the step grid containing
//! every sample time and every excitation breakpoint (so no step straddles a jump of ḣ).

use crate::common;

use common::{N, integrate, peak};
use linear7::{Model, samples};

#[test]
fn test_track_response_matches_direct_integration() {
    let p = samples::reference();
    let model = Model::new(&p).unwrap();
    let passage = road::Passage::new(
        road::Track::skoda_vyzkum(),
        road::Motion::constant(40.0 / 3.6).unwrap(),
        model.tyres(),
    )
    .unwrap();
    let times: Vec<f64> = (0..=9000).map(|n| n as f64 * 1e-3).collect();
    let resp = model.response(&passage, &times).unwrap();
    // RK4 with h ≤ 1e-5 s: local error ~ (h·|λ|max)^5 with |λ|max ≈ 76 /s, i.e.
    // global ≈ 1e-13 of the peak; well below the 1e-8 asked.
    let reference = integrate(&p, &passage, &times, 1e-5);
    assert_eq!(reference.t.len(), times.len());
    for j in 0..N {
        let pk = peak(&reference.q, j);
        let pkd = peak(&reference.qd, j);
        let err = (0..times.len())
            .map(|n| (resp.q[n][j] - reference.q[n][j]).abs())
            .fold(0.0, f64::max);
        let errd = (0..times.len())
            .map(|n| (resp.qd[n][j] - reference.qd[n][j]).abs())
            .fold(0.0, f64::max);
        println!(
            "coordinate {j}: peak {pk:.4e}, max error {err:.3e} ({:.2e} of peak), q̇ {:.2e} of peak",
            err / pk,
            errd / pkd
        );
        // The requirement: every coordinate within 1e-8 of its peak.
        assert!(err <= 1e-8 * pk, "q[{j}]: {err:e} vs peak {pk:e}");
        assert!(errd <= 1e-8 * pkd, "qd[{j}]: {errd:e} vs peak {pkd:e}");
        // q̈ jumps at breakpoints (ḣ jumps); compare away from them with the same bound.
        let pkdd = peak(&reference.qdd, j);
        let bps = passage.all_breakpoints();
        let errdd = (0..times.len())
            .filter(|&n| bps.iter().all(|b| (b - times[n]).abs() > 1e-9))
            .map(|n| (resp.qdd[n][j] - reference.qdd[n][j]).abs())
            .fold(0.0, f64::max);
        assert!(errdd <= 1e-8 * pkdd, "qdd[{j}]: {errdd:e} vs peak {pkdd:e}");
    }
    assert_eq!(resp.unconverged, 0);
}

#[test]
fn overdamped_modes_use_hyperbolic_kernels_correctly() {
    // Dampers ×10: several modes become overdamped (pairs of real roots), which the
    // paper's form (Ω_k real) does not cover.
    let mut p = samples::reference();
    for d in p.front_dampers.iter_mut().chain(p.rear_dampers.iter_mut()) {
        d.b *= 10.0;
    }
    let model = Model::new(&p).unwrap();
    let over = model.modes().iter().filter(|m| m.overdamped).count();
    assert!(over >= 1, "expected overdamped modes: {:?}", model.modes());
    assert!(
        model.diagnostics.routes_difference < 1e-9,
        "{:?}",
        model.diagnostics
    );
    let passage = road::Passage::new(
        road::Track::skoda_vyzkum(),
        road::Motion::constant(40.0 / 3.6).unwrap(),
        model.tyres(),
    )
    .unwrap();
    let times: Vec<f64> = (0..=3000).map(|n| n as f64 * 1e-3).collect();
    let resp = model.response(&passage, &times).unwrap();
    // Stiffer damping raises |λ|max (≈ 300 /s here): RK4 step 2.5e-6 s keeps h·|λ| < 1e-3.
    let reference = integrate(&p, &passage, &times, 2.5e-6);
    for j in 0..N {
        let pk = peak(&reference.q, j);
        let err = (0..times.len())
            .map(|n| (resp.q[n][j] - reference.q[n][j]).abs())
            .fold(0.0, f64::max);
        println!("overdamped, coordinate {j}: {:.2e} of peak", err / pk);
        assert!(err <= 1e-8 * pk, "q[{j}]: {err:e} vs peak {pk:e}");
    }
}
