//! Property tests over random stable parameter sets, and symmetry / rigid-lift checks.
//!
//! References are independent of the route under test: D(s) and (S⁻¹)_ji(s) are
//! evaluated directly from the 7×7 matrix S(s) by LU (not from the polynomials or the
//! residues); the frequency response by a direct complex solve.

use linear7::linalg::Lu;
use linear7::{Model, Output, Params, samples};
use num_complex::Complex64 as C;
use proptest::prelude::*;

use crate::common;

/// A random but physically sensible, stable parameter set around the reference one,
/// dampers scaled by up to ×15 (several modes then overdamped: pairs of real roots).
fn params() -> impl Strategy<Value = Params> {
    (
        prop::collection::vec(0.6f64..1.6, 8),
        (
            0.5f64..2.0,
            0.5f64..2.0,
            0.5f64..15.0,
            0.5f64..15.0,
            0.5f64..2.0,
            0.5f64..2.0,
        )
            .prop_map(|c| vec![c.0, c.1, c.2, c.3, c.4, c.5]),
        -0.3f64..0.3,
        prop::collection::vec(-0.15f64..0.15, 4),
    )
        .prop_map(|(mass, coef, dxy, pos)| {
            let mut p = samples::reference();
            p.m *= mass[0];
            p.m1 *= mass[1];
            p.m2 *= mass[2];
            p.m3 *= mass[3];
            p.ix *= mass[4];
            p.iy *= mass[5];
            p.i3x *= mass[6];
            p.dxy = dxy * (p.ix * p.iy).sqrt();
            for (k, s) in p.front_springs.iter_mut().enumerate() {
                s.k *= coef[0] * if k == 0 { mass[7] } else { 1.0 };
                s.x += pos[0];
            }
            for s in &mut p.rear_springs {
                s.k *= coef[1];
                s.y *= 1.0 + pos[1];
            }
            for d in &mut p.front_dampers {
                d.b *= coef[2];
            }
            for (k, d) in p.rear_dampers.iter_mut().enumerate() {
                d.b *= coef[3] * if k == 1 { mass[7] } else { 1.0 };
                d.x += pos[2];
            }
            for t in &mut p.front_tyres {
                t.k *= coef[4];
            }
            for t in &mut p.rear_tyres {
                t.k *= coef[5];
                t.y *= 1.0 + pos[3];
            }
            p
        })
}

/// Targeted near-repeated roots: the two-quarter-car vehicle of `common::repeated`
/// with Iy off its coincidence by a relative δ = ±10^x, x ∈ [−14, −1] (root
/// separations from round-off to 5e-2, both sides of the modal switch at 1e-3),
/// dampers and tyre stiffness scaled to move the clusters.
fn near_repeated() -> impl Strategy<Value = Params> {
    (-14.0f64..-1.0, prop::bool::ANY, 0.5f64..4.0, 0.7f64..1.4).prop_map(|(x, up, b, kt)| {
        let delta = 10f64.powf(x) * if up { 1.0 } else { -1.0 };
        let mut p = common::repeated(1.0 + delta);
        for d in p.front_dampers.iter_mut().chain(p.rear_dampers.iter_mut()) {
            d.b *= b;
        }
        for t in p.front_tyres.iter_mut().chain(p.rear_tyres.iter_mut()) {
            t.k *= kt;
        }
        p
    })
}

/// The generator of the main properties. `near_repeated()` has its own property
/// (`near_repeated_roots_*`).
fn any_params() -> impl Strategy<Value = Params> {
    params()
}

/// S(s) inverse and determinant directly from the matrix.
fn direct(model: &Model, s: C) -> (C, Vec<C>) {
    let lu = Lu::new(model.s.eval(s), 7);
    (lu.det(), lu.inverse())
}

fn points() -> Vec<C> {
    // Spread over the root region (|s| ≈ 3 … 80 /s) and off it, avoiding the roots.
    vec![
        C::new(0.7, 2.0),
        C::new(-1.0, 15.0),
        C::new(5.0, -40.0),
        C::new(-3.0, 90.0),
        C::new(20.0, 0.0),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn quadratic_factors_rebuild_the_determinant(p in any_params()) {
        let model = Model::new(&p).unwrap();
        let lead = 1.0 - p.dxy * p.dxy / (p.ix * p.iy);
        for s in points() {
            let (d, _) = direct(&model, s);
            let mut prod = C::new(lead, 0.0);
            for q in &model.quadratics {
                prod *= s * s + q.p * s + q.r;
            }
            // Polished roots reproduce det S to ~1e-13 relative; 1e-10 leaves room for
            // the spread of magnitudes over the 14 factors.
            prop_assert!((prod - d).norm() <= 1e-10 * d.norm(), "{prod} vs {d}");
        }
        // And the interpolated polynomial D̃(σ) against the characteristic polynomial of
        // the state matrix (from the raw eigenvalues), coefficient-wise relative to the
        // largest: interpolation round-off times the root spread.
        prop_assert!(model.diagnostics.charpoly_difference < 1e-9, "{:?}", model.diagnostics);
    }

    #[test]
    fn partial_fractions_equal_the_cofactor_ratio(p in any_params()) {
        let model = Model::new(&p).unwrap();
        for s in points() {
            let (_, inv) = direct(&model, s);
            let scale = inv.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for j in 0..7 {
                for i in 0..7 {
                    let pf = model.residues.eval(&model.quadratics, j, i, s);
                    // Analytic solution of (13): round-off level; 1e-10 of the largest
                    // entry of S⁻¹(s) at that s (also for the modal route below the
                    // switch, when the roots are exactly repeated or far enough apart).
                    let bound = 1e-10;
                    prop_assert!((pf - inv[j * 7 + i]).norm() <= bound * scale, "({j},{i}) at {s}: {pf} vs {}", inv[j*7+i]);
                    // The one-LU monomial solution of (13), with t_r the products of the
                    // other factors: limited by the condition number of (13) (≈ 2e7 in σ)
                    // times the interpolation error of the cofactor coefficients: ≈ 7e-11
                    // of the largest entry for the reference set (cond 1.9e7); bound
                    // 1e-15 · cond for random sets whose roots spread further (cond up
                    // to ≈ 5e8 seen). (With t_r from dividing the
                    // interpolated D̂ it was ≈ 3e-5: D̂'s remainder, ≈ 2e-8, amplified.)
                    if model.diagnostics.root_separation < linear7::roots::MODAL_SWITCH {
                        continue; // (13) is (nearly) singular: the modal residues serve
                    }
                    let sigma = s / model.determinants.rho;
                    let num = linear7::poly::eval(&model.determinants.adj[j * 7 + i], sigma);
                    let den = linear7::poly::eval(&model.determinants.d, sigma);
                    let ratio = num / den / (model.determinants.rho * model.determinants.rho);
                    let pfc = model.coefficient_residues.eval(&model.quadratics, j, i, s);
                    prop_assert!((pfc - ratio).norm() <= 1e-15 * model.diagnostics.residue_condition * scale, "coefficient route ({j},{i}) at {s}: rel {:e}, vs true {:e}", (pfc - ratio).norm() / scale, (pfc - inv[j * 7 + i]).norm() / scale);
                }
            }
        }
    }

    #[test]
    fn modal_and_paper_routes_agree(p in any_params()) {
        let model = Model::new(&p).unwrap();
        // The bound: ≤ 1e-9 relative.
        prop_assert!(model.diagnostics.routes_difference <= 1e-9, "{:?}", model.diagnostics);
        prop_assert!(model.diagnostics.rank1_residual <= 1e-9);
        // The one-LU monomial solution of (13) against the modal route: its forward error
        // is the condition number of (13) times the interpolation error of the cofactor
        // coefficients (≈ 1e-17 relative per unit of condition: 2.6e-10 at cond 1.9e7 for
        // the reference set, 1.6e-8 at cond 5.2e8 for a random set); bound 1e-15 · cond.
        let d = &model.diagnostics;
        if d.root_separation >= linear7::roots::MODAL_SWITCH {
            prop_assert!(d.coefficient_route_difference <= 1e-15 * d.residue_condition, "{:?}", d);
        }
    }

    #[test]
    fn frequency_response_equals_the_residue_sum(p in any_params(), omega in 0.5f64..150.0, tyre in 0usize..6) {
        let model = Model::new(&p).unwrap();
        let s = C::new(0.0, omega);
        let m = &model.matrices;
        for j in 0..7 {
            let direct = model.frequency_response(Output::Coordinate(j), tyre, omega).unwrap();
            let mut via = C::new(0.0, 0.0);
            for i in 0..7 {
                let f = m.gk[tyre][i] + s * m.gb[tyre][i];
                via += model.residues.eval(&model.quadratics, j, i, s) * f / m.m[i][i];
            }
            let scale = (0..7).map(|k| model.frequency_response(Output::Coordinate(k), tyre, omega).unwrap().norm()).fold(0.0, f64::max);
            prop_assert!((direct - via).norm() <= 1e-9 * scale, "j {j}: {direct} vs {via}");
        }
    }
}

#[test]
fn symmetric_vehicle_roll_decouples_under_symmetric_excitation() {
    let p = samples::symmetric();
    let model = Model::new(&p).unwrap();
    // Both-sides obstacle only.
    let track = road::Track {
        name: "one obstacle II under both sides".into(),
        obstacles: vec![road::Placed {
            x: 10.0,
            lateral: road::Lateral::Both,
            shape: road::Shape::obstacle_ii(),
        }],
    };
    let passage = road::Passage::new(
        track,
        road::Motion::constant(40.0 / 3.6).unwrap(),
        model.tyres(),
    )
    .unwrap();
    let times: Vec<f64> = (0..=500).map(|n| n as f64 * 0.01).collect();
    let r = model.response(&passage, &times).unwrap();
    let peak = |j: usize| r.q.iter().map(|q| q[j].abs()).fold(0.0, f64::max);
    // Roll is excited only through round-off: 1e-12 of the bounce peak (radians vs
    // metres compared at a 1 m lever).
    assert!(
        peak(0) <= 1e-12 * peak(2) && peak(6) <= 1e-12 * peak(2),
        "phi {:e} phi3 {:e} z {:e}",
        peak(0),
        peak(6),
        peak(2)
    );
    assert!((0..r.q.len()).all(|n| (r.q[n][3] - r.q[n][4]).abs() <= 1e-12 * peak(3)));
    // Frequency domain: the roll modes have no bounce/pitch in their shapes.
    for m in model.modes() {
        let roll = m.shape[0].norm() + m.shape[6].norm() + (m.shape[3] - m.shape[4]).norm();
        let bounce = m.shape[1].norm()
            + m.shape[2].norm()
            + (m.shape[3] + m.shape[4]).norm()
            + m.shape[5].norm();
        assert!(
            roll.min(bounce) <= 1e-9 * roll.max(bounce),
            "mixed mode {m:?}"
        );
    }
}

#[test]
fn constant_unit_lift_ends_in_a_rigid_unit_lift() {
    let p = samples::reference();
    let model = Model::new(&p).unwrap();
    // Static gain of the summed inputs: every body rises by exactly 1, no rotation.
    let mut q0 = [C::new(0.0, 0.0); 7];
    for w in 0..6 {
        for (j, q) in q0.iter_mut().enumerate() {
            *q += model
                .frequency_response(Output::Coordinate(j), w, 0.0)
                .unwrap();
        }
    }
    let want = [0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0];
    for j in 0..7 {
        // Linear solve of a well-conditioned K: 1e-12.
        assert!((q0[j] - want[j]).norm() < 1e-12, "static {j}: {}", q0[j]);
    }
    // Time domain: a 1 m chamfered step under every tyre, then 60 s of settling.
    let track = road::Track {
        name: "unit step".into(),
        obstacles: vec![road::Placed {
            x: 2.0,
            lateral: road::Lateral::Both,
            shape: road::Shape::step(1.0, 0.5).unwrap(),
        }],
    };
    let passage =
        road::Passage::new(track, road::Motion::constant(10.0).unwrap(), model.tyres()).unwrap();
    let times: Vec<f64> = (0..=600).map(|n| n as f64 * 0.1).collect();
    let r = model.response(&passage, &times).unwrap();
    let last = r.q.last().unwrap();
    for j in 0..7 {
        // Slowest decay rate β ≈ 0.6 /s: after ~58 s the transient is e^{-35} ≈ 1e-15;
        // 1e-9 covers quadrature round-off accumulated over 600 intervals.
        assert!((last[j] - want[j]).abs() < 1e-9, "final {j}: {}", last[j]);
    }
    // Element deflections of the springs vanish in a rigid lift.
    for (e, el) in model.matrices.elements.iter().enumerate() {
        let d = model.output(&r, Output::Deflection(e)).unwrap();
        assert!(
            d.last().unwrap().abs() < 1e-9,
            "{}: {}",
            el.name,
            d.last().unwrap()
        );
    }
}

#[test]
fn a_sample_does_not_depend_on_the_other_sample_times() {
    // An irregular grid with many distinct steps (the decay-factor cache must never mix
    // them up) against each time computed alone (one closed-form decay from rest, one
    // quadrature per piece): the same q, q̇, q̈ to round-off. Braking too, so the
    // excitation is not the constant-speed one.
    let model = Model::new(&samples::reference()).unwrap();
    let passage = road::Passage::new(
        road::Track::skoda_vyzkum(),
        road::Motion::new(0.0, 13.0, -0.4).unwrap(),
        model.tyres(),
    )
    .unwrap();
    let mut times = Vec::new();
    let mut t = 0.0;
    for k in 0u64..6000 {
        // 53 distinct steps 0.2 … 1.8 ms, in a scrambled order; some repeated times.
        let step = 2e-4 + 3e-5 * ((k * 7919) % 53) as f64;
        t += if k % 97 == 0 { 0.0 } else { step };
        times.push(t);
    }
    let r = model.response(&passage, &times).unwrap();
    let peak = |s: &[[f64; 7]], j: usize| s.iter().fold(0.0f64, |m, q| m.max(q[j].abs()));
    for n in (0..times.len()).step_by(37) {
        let one = model.response(&passage, &times[n..=n]).unwrap();
        for j in 0..7 {
            for (all, single) in [(&r.q, &one.q), (&r.qd, &one.qd), (&r.qdd, &one.qdd)] {
                let err = (all[n][j] - single[0][j]).abs();
                assert!(
                    err <= 1e-12 * peak(all, j),
                    "t = {}, coordinate {j}: {err:e}",
                    times[n]
                );
            }
        }
    }
}

#[test]
fn a_reused_response_buffer_gives_the_fresh_result() {
    // One buffer through runs that shrink and grow it, switch derivatives on and
    // off and change the passage: each time exactly the fresh call's numbers (the
    // same code path on cleared buffers, so bit-for-bit; compared within 1e-15 of
    // peak all the same), no leftover samples or excitation entries.
    let model = Model::new(&samples::reference()).unwrap();
    let passage = |v: f64| {
        road::Passage::new(
            road::Track::skoda_vyzkum(),
            road::Motion::constant(v).unwrap(),
            model.tyres(),
        )
        .unwrap()
    };
    let grid = |n: usize, dt: f64| (0..n).map(|k| k as f64 * dt).collect::<Vec<_>>();
    let mut out = linear7::Response::default();
    for (v, times, derivatives) in [
        (11.1, grid(9001, 1e-3), true),
        (8.0, grid(700, 7e-3), false),
        (13.0, grid(3000, 2e-3), true),
        (11.1, grid(10, 0.5), false),
    ] {
        let p = passage(v);
        model
            .response_into(&p, &times, derivatives, &mut out)
            .unwrap();
        let fresh = if derivatives {
            model.response(&p, &times).unwrap()
        } else {
            model.displacements(&p, &times).unwrap()
        };
        assert_eq!(out.t.len(), fresh.t.len());
        assert_eq!(out.q.len(), fresh.q.len());
        assert_eq!(out.qd.len(), fresh.qd.len());
        assert_eq!(out.qdd.len(), fresh.qdd.len());
        assert_eq!(out.excitation.len(), fresh.excitation.len());
        for (a, b) in out.excitation.iter().zip(&fresh.excitation) {
            assert_eq!(a.len(), b.len());
        }
        for (a, b) in [
            (&out.q, &fresh.q),
            (&out.qd, &fresh.qd),
            (&out.qdd, &fresh.qdd),
        ] {
            let peak = b.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
            for (x, y) in a.iter().flatten().zip(b.iter().flatten()) {
                assert!((x - y).abs() <= 1e-15 * peak, "{x} vs {y}");
            }
        }
    }
    // A bad call leaves the buffer as it was (the same bits: nothing was written).
    let bits = |r: &linear7::Response| -> Vec<u64> {
        r.t.iter()
            .chain(r.q.iter().flatten())
            .map(|x| x.to_bits())
            .collect()
    };
    let before = bits(&out);
    assert!(
        model
            .response_into(&passage(11.1), &[0.0, -1.0], false, &mut out)
            .is_err()
    );
    assert_eq!(bits(&out), before);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Near-repeated but distinct roots, separations ≈ 1e-14 … 0.1 (and exactly
    /// repeated ones), with the modal route: residues from the full eigenvector basis
    /// and its inverse, close roots' vectors refined (see `residues::modal_route`).
    /// Tolerance 3e-10 of the largest entry of S⁻¹: 4 000 draws of this generator
    /// measured at most 1.3e-10 (2 above 1e-10, both exactly repeated roots), and
    /// proptest's shrinking found 1.8e-10 (separation 4.6e-4); the reference itself,
    /// a 7×7 LU inverse, is good to ≈ 1e-14. The former per-vector residues lost up
    /// to 5e-8 here.
    #[test]
    fn near_repeated_roots_partial_fractions_equal_the_direct_inverse(p in near_repeated()) {
        let model = Model::new(&p).unwrap();
        prop_assert!(model.diagnostics.rank1_residual <= 1e-9, "{:?}", model.diagnostics);
        for s in points() {
            let (_, inv) = direct(&model, s);
            let scale = inv.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for ji in 0..49 {
                let pf = model.residues.eval(&model.quadratics, ji / 7, ji % 7, s);
                prop_assert!((pf - inv[ji]).norm() <= 3e-10 * scale, "sep {:e}: {ji} at {s}: {:e}", model.diagnostics.root_separation, (pf - inv[ji]).norm() / scale);
            }
        }
    }
}
