//! Exactly repeated roots: a vehicle made of two identical decoupled quarter cars in
//! bounce and pitch (front and rear mirror images about the sprung CoG, Iy = m a²), so
//! that the body and axle-hop pairs of bounce and pitch coincide. Checked against the
//! independent RK4 of `common`, and for continuity against the same vehicle with Iy
//! perturbed by ±ε (simple, separated roots, taken by the paper's analytic residues).

use crate::common;

use common::{N, integrate, peak};
use linear7::{Linear7Error, Model, Params, residues, roots};

fn repeated(iy_factor: f64) -> Params {
    common::repeated(iy_factor)
}

fn passage(model: &Model) -> road::Passage {
    road::Passage::new(
        road::Track::skoda_vyzkum(),
        road::Motion::constant(40.0 / 3.6).unwrap(),
        model.tyres(),
    )
    .unwrap()
}

fn times() -> Vec<f64> {
    (0..=6000).map(|n| n as f64 * 1e-3).collect()
}

#[test]
fn repeated_roots_are_exact_against_rk4() {
    let p = repeated(1.0);
    let model = Model::new(&p).unwrap();
    let sep = model.diagnostics.root_separation;
    println!(
        "separation {sep:e}, modes {:#?}",
        model
            .modes()
            .iter()
            .map(|m| m.undamped_hz)
            .collect::<Vec<_>>()
    );
    // Bounce and pitch are identical 2-DOF systems: two double pairs, separated only by
    // the round-off of the eigensolver (≲ 1e-13 relative for a semisimple root).
    assert!(sep < 1e-10, "{sep:e}");
    let pass = passage(&model);
    let t = times();
    let resp = model.response(&pass, &t).unwrap();
    // RK4, h = 1e-5 s: ≈ 1e-13 of the peak (as in direct_integration.rs).
    let reference = integrate(&p, &pass, &t, 1e-5);
    for j in 0..N {
        let pk = peak(&reference.q, j);
        let err = (0..t.len())
            .map(|n| (resp.q[n][j] - reference.q[n][j]).abs())
            .fold(0.0, f64::max);
        println!("repeated, coordinate {j}: {:.2e} of peak", err / pk);
        assert!(err <= 1e-10 * pk, "q[{j}]: {err:e} vs {pk:e}");
    }
}

#[test]
fn response_is_continuous_as_the_roots_merge() {
    let base = Model::new(&repeated(1.0)).unwrap();
    let t = times();
    let r0 = base.response(&base_passage(&base), &t).unwrap();
    let pk: Vec<f64> = (0..N).map(|j| peak(&r0.q, j).max(1e-12)).collect();
    let mut last = f64::INFINITY;
    for eps in [1e-3, 1e-5, 1e-7] {
        for sign in [1.0, -1.0] {
            let m = Model::new(&repeated(1.0 + sign * eps)).unwrap();
            let r = m.response(&base_passage(&m), &t).unwrap();
            let d = (0..N)
                .map(|j| {
                    (0..t.len())
                        .map(|n| (r.q[n][j] - r0.q[n][j]).abs() / pk[j])
                        .fold(0.0, f64::max)
                })
                .fold(0.0, f64::max);
            println!(
                "ε = {:+e}: separation {:.2e}, route {}, max difference {d:.2e} of peak",
                sign * eps,
                m.diagnostics.root_separation,
                if m.diagnostics.root_separation < roots::MODAL_SWITCH {
                    "modal"
                } else {
                    "analytic"
                }
            );
            // The response is smooth in Iy: the difference is first order in ε (a unit
            // relative change of Iy moves the pitch response by O(1) of its peak), plus
            // round-off; neither route loses accuracy near the merge.
            assert!(d <= 2.0 * eps + 1e-11, "ε = {eps:e}: {d:e}");
            last = last.min(d);
        }
    }
    assert!(last < 1e-6);
}

fn base_passage(m: &Model) -> road::Passage {
    passage(m)
}

#[test]
fn a_defective_root_is_refused_naming_the_mode() {
    // M = I, K = diag(1, 4, …, 49), B = diag(2, 0.4, …): coordinate 0 is critically
    // damped (b² = 4km), a double root s = −1 with one eigenvector (a Jordan block).
    let model = Model::new(&repeated(1.0)).unwrap();
    let mut mats = model.matrices.clone();
    for i in 0..N {
        for j in 0..N {
            let d = if i == j { 1.0 } else { 0.0 };
            mats.m[i][j] = d;
            mats.k[i][j] = d * ((i + 1) * (i + 1)) as f64;
            mats.b[i][j] = d * if i == 0 { 2.0 } else { 0.2 * (i + 1) as f64 };
        }
    }
    let s = linear7::determinant::SMatrix::new(&mats);
    let rho = linear7::determinant::geometric_mean_scale(&mats).unwrap();
    let (vals, vecs) = roots::eigen(&mats).unwrap();
    let (quads, index) = roots::quadratic_factors(&s, rho, &vals).unwrap();
    let err = residues::modal_route(&mats, &quads, &vals, &vecs, &index).unwrap_err();
    assert!(matches!(err, Linear7Error::DefectiveRoot { .. }), "{err:?}");
    let msg = err.to_string();
    println!("{msg}");
    assert!(msg.contains("defective") && msg.contains("mode"), "{msg}");
    assert!(!msg.contains('\n'));
}

/// A fixed sweep of the near-repeated family (the property test's generator on a
/// grid): Iy perturbed by ±10^x, x = −14 … −1 in steps of 0.5, dampers ×0.5 and ×4
/// (the latter with overdamped, exactly or nearly repeated real roots), tyres ×0.7
/// and ×1.4. The partial fractions Σ (K s + L)/(s² + p s + r) against S(s)⁻¹ by LU at
/// five points around the roots, relative to the largest entry: 1e-10 (measured
/// worst 3.9e-12 on a finer grid of this family, steps of 0.25 and dampers ×0.5, ×1,
/// ×2, ×4; 3.7e-8 with the former per-vector residues; a direct 7×7 LU inverse is
/// accurate to ≈ 1e-14
/// there), and every residue matrix rank one to 1e-9.
#[test]
fn near_repeated_sweep_partial_fractions_equal_the_direct_inverse() {
    use linear7::linalg::Lu;
    use num_complex::Complex64 as C;
    let points = [
        C::new(0.7, 2.0),
        C::new(-1.0, 15.0),
        C::new(5.0, -40.0),
        C::new(-3.0, 90.0),
        C::new(20.0, 0.0),
    ];
    let mut worst = 0.0f64;
    for b in [0.5, 4.0] {
        for kt in [0.7, 1.4] {
            for e in 0..=26 {
                for sign in [1.0, -1.0] {
                    let x = -14.0 + 0.5 * f64::from(e);
                    let mut p = repeated(1.0 + sign * 10f64.powf(x));
                    for d in p.front_dampers.iter_mut().chain(p.rear_dampers.iter_mut()) {
                        d.b *= b;
                    }
                    for t in p.front_tyres.iter_mut().chain(p.rear_tyres.iter_mut()) {
                        t.k *= kt;
                    }
                    let model = Model::new(&p).unwrap();
                    assert!(
                        model.diagnostics.rank1_residual <= 1e-9,
                        "b ×{b}, kt ×{kt}, Iy·(1 {sign:+} 1e{x}): {:?}",
                        model.diagnostics
                    );
                    for s in points {
                        let inv = Lu::new(model.s.eval(s), 7).inverse();
                        let scale = inv.iter().map(|v| v.norm()).fold(0.0, f64::max);
                        for ji in 0..49 {
                            let pf = model.residues.eval(&model.quadratics, ji / 7, ji % 7, s);
                            worst = worst.max((pf - inv[ji]).norm() / scale);
                        }
                    }
                    assert!(
                        worst <= 1e-10,
                        "b ×{b}, kt ×{kt}, Iy·(1 {sign:+} 1e{x}): {worst:e}"
                    );
                }
            }
        }
    }
}
