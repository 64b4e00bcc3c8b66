//! `mbs::modal_analysis` (faer eigendecomposition of the state matrix)
//! against closed forms on hand-built linearisations — a 2-DOF chain with
//! Rayleigh damping, an overdamped and a critically damped oscillator, a
//! free pair with a rigid-body mode, symmetric twin masses with a repeated
//! eigenvalue — and against the nalgebra route it replaced
//! (`common/old_modes.rs`) on the example vehicle models.

#[path = "common/old_modes.rs"]
mod old_modes;

use mbs::samples::{QuarterCar, quarter_car};
use mbs::{EquilibriumOptions, Linearization, Model, System, linearize, modal_analysis};
use mbs::{Mode, static_equilibrium};
use nalgebra::{Complex, DMatrix};
use old_modes::{modal_analysis_nalgebra, residual};

type C = Complex<f64>;

fn lin(m: &[f64], b: &[f64], k: &[f64]) -> Linearization {
    let n = (m.len() as f64).sqrt().round() as usize;
    let mat = |v: &[f64]| DMatrix::from_row_slice(n, n, v);
    Linearization {
        q: vec![0.0; n],
        m: mat(m),
        b: mat(b),
        k: mat(k),
    }
}

/// Closest mode to λ.
fn nearest(modes: &[Mode], lambda: C) -> &Mode {
    modes
        .iter()
        .min_by(|p, q| {
            (p.eigenvalue - lambda)
                .norm()
                .total_cmp(&(q.eigenvalue - lambda).norm())
        })
        .unwrap()
}

#[test]
fn two_dof_chain_with_rayleigh_damping() {
    // Ground —k— m —k— m, B = αK + βM: undamped ω² = (k/m)(3 ∓ √5)/2, the
    // same real shapes x₂/x₁ = (1 ± √5)/2 (largest component 1), and
    // λ = −ζω ± iω√(1 − ζ²) with ζ = αω/2 + β/(2ω).
    let (m, k, alpha, beta) = (2.0, 800.0, 2e-3, 0.5);
    let kk = [2.0 * k, -k, -k, k];
    let mm = [m, 0.0, 0.0, m];
    let bb: Vec<f64> = kk
        .iter()
        .zip(&mm)
        .map(|(k, m)| alpha * k + beta * m)
        .collect();
    let modes = modal_analysis(&lin(&mm, &bb, &kk)).unwrap();
    assert_eq!(modes.len(), 2, "{modes:?}");
    let golden = (1.0 + 5f64.sqrt()) / 2.0;
    for (mode, (w2, ratio)) in modes.iter().zip([
        ((3.0 - 5f64.sqrt()) / 2.0 * k / m, golden),
        ((3.0 + 5f64.sqrt()) / 2.0 * k / m, 1.0 - golden),
    ]) {
        let w = w2.sqrt();
        let zeta = alpha * w / 2.0 + beta / (2.0 * w);
        let lambda = C::new(-zeta * w, w * (1.0 - zeta * zeta).sqrt());
        // Tolerance 1e-13 relative: a 4×4 state matrix with well-separated
        // eigenvalues, backward-stable solver, entries ≤ 1e3: a few ε.
        assert!(
            (mode.eigenvalue - lambda).norm() < 1e-13 * lambda.norm(),
            "{mode:?} vs {lambda}"
        );
        assert!((mode.frequency - w / std::f64::consts::TAU).abs() < 1e-13 * w);
        assert!((mode.damping_ratio - zeta).abs() < 1e-12, "{mode:?}");
        // Shape [1, ratio] or [1/ratio, 1], whichever has the larger first.
        let want = if ratio.abs() > 1.0 {
            [1.0 / ratio, 1.0]
        } else {
            [1.0, ratio]
        };
        for (s, w) in mode.shape.iter().zip(want) {
            // 1e-12: eigenvector error ≈ ε·‖A‖/gap with gap/‖A‖ ≈ 0.5.
            assert!((s - C::new(w, 0.0)).norm() < 1e-12, "{mode:?} vs {want:?}");
        }
    }
}

#[test]
fn overdamped_and_critically_damped_oscillators() {
    // m ẍ + b ẋ + k x = 0, m = 1, k = 100: b = 50 is overdamped with the
    // real roots (−b ± √(b² − 4km))/2m, each its own entry with ζ = 1.
    let modes = modal_analysis(&lin(&[1.0], &[50.0], &[100.0])).unwrap();
    assert_eq!(modes.len(), 2, "{modes:?}");
    let d = (2500.0f64 - 400.0).sqrt();
    let mut want = [(-50.0 - d) / 2.0, (-50.0 + d) / 2.0];
    want.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
    for (mode, l) in modes.iter().zip(want) {
        // 1e-14 relative: 2×2 with eigenvalues 2 apart in relative terms.
        assert!((mode.eigenvalue - C::new(l, 0.0)).norm() < 1e-14 * l.abs());
        assert_eq!(mode.eigenvalue.im, 0.0, "a real mode has Im λ = 0 exactly");
        assert_eq!(mode.damped_frequency, 0.0);
        assert!((mode.damping_ratio - 1.0).abs() < 1e-15);
        assert!((mode.shape[0] - C::new(1.0, 0.0)).norm() < 1e-15);
    }
    // b = 2√(km) = 20: λ = −10 twice, defective. Rounding splits it into
    // −10 ± δ or −10 ± iδ with δ ≈ √ε·10 ≈ 2e-7 (one complex entry or two
    // real ones); either way |λ + 10| and |ζ − 1| are O(√ε): tolerance
    // 1e-6·10 and 1e-6.
    let modes = modal_analysis(&lin(&[1.0], &[20.0], &[100.0])).unwrap();
    assert!(!modes.is_empty() && modes.len() <= 2, "{modes:?}");
    for mode in &modes {
        assert!(
            (mode.eigenvalue - C::new(-10.0, 0.0)).norm() < 1e-5,
            "{mode:?}"
        );
        assert!((mode.damping_ratio - 1.0).abs() < 1e-6, "{mode:?}");
        assert!((mode.frequency - 10.0 / std::f64::consts::TAU).abs() < 1e-6);
    }
}

#[test]
fn free_pair_has_a_rigid_body_mode() {
    // m₁ —k— m₂, no ground: λ = 0 (translation, shape [1, 1]) and
    // ω² = k (1/m₁ + 1/m₂) with x₂/x₁ = −m₁/m₂.
    let (m1, m2, k) = (3.0, 1.0, 1200.0);
    let modes = modal_analysis(&lin(&[m1, 0.0, 0.0, m2], &[0.0; 4], &[k, -k, -k, k])).unwrap();
    let rigid: Vec<&Mode> = modes.iter().filter(|m| m.frequency == 0.0).collect();
    // Defective λ = 0 (see the module docs): one or two zero entries.
    assert!(!rigid.is_empty() && rigid.len() <= 2, "{modes:?}");
    for r in &rigid {
        assert_eq!(r.eigenvalue, C::new(0.0, 0.0));
        assert_eq!(r.damping_ratio, 0.0);
        // Shape [1, 1]: the eigenvector of a defective eigenvalue carries
        // O(√ε) error; 1e-6.
        for s in &r.shape {
            assert!((s.norm() - 1.0).abs() < 1e-6, "{r:?}");
        }
        assert!((r.shape[0] - r.shape[1]).norm() < 1e-6, "{r:?}");
    }
    let elastic: Vec<&Mode> = modes.iter().filter(|m| m.frequency > 0.0).collect();
    assert_eq!(elastic.len(), 1, "{modes:?}");
    let w = (k * (1.0 / m1 + 1.0 / m2)).sqrt();
    // 1e-13 relative: simple eigenvalue, ‖A‖ ≈ 1e3.
    assert!((elastic[0].eigenvalue - C::new(0.0, w)).norm() < 1e-13 * w);
    assert!(elastic[0].damping_ratio.abs() < 1e-13);
    // Shape [−m₂/m₁, 1] (|x₂| > |x₁|).
    let want = [C::new(-m2 / m1, 0.0), C::new(1.0, 0.0)];
    for (s, w) in elastic[0].shape.iter().zip(want) {
        assert!((s - w).norm() < 1e-12, "{:?}", elastic[0]);
    }
}

#[test]
fn twin_masses_repeated_eigenvalue_satisfy_the_eigen_equation() {
    // Two identical uncoupled oscillators plus a third mass coupled to
    // both symmetrically: λ of the twins' antisymmetric motion is simple,
    // but with the twins uncoupled from the rest λ = −ζω ± iω√(1−ζ²)
    // (ω² = k/m, ζ = b/(2√(km))) is double with a 2-D eigenspace: the
    // shape is not unique, so each shape is checked by the residual of
    // (λ²M + λB + K) x = 0 and the two by their independence.
    let (m, k, b) = (5.0, 2000.0, 10.0);
    let z = 0.0;
    let mm = [m, z, z, z, m, z, z, z, 40.0];
    let kk = [k, z, z, z, k, z, z, z, 1e5];
    let bb = [b, z, z, z, b, z, z, z, 100.0];
    let l = lin(&mm, &bb, &kk);
    let modes = modal_analysis(&l).unwrap();
    assert_eq!(modes.len(), 3, "{modes:?}");
    let w = (k / m).sqrt();
    let zeta = b / (2.0 * (k * m).sqrt());
    let lambda = C::new(-zeta * w, w * (1.0 - zeta * zeta).sqrt());
    let twins: Vec<&Mode> = modes
        .iter()
        .filter(|md| (md.eigenvalue - lambda).norm() < 1e-12 * w)
        .collect();
    // Tolerance 1e-12·ω on λ: a semisimple double eigenvalue is as
    // well-conditioned as a simple one (its perturbation is O(ε‖A‖)).
    assert_eq!(twins.len(), 2, "{modes:?}");
    for t in &twins {
        let r = residual(&l, t.eigenvalue, &t.shape);
        // Backward error of a stable solver: a few ε; bound 1e-13.
        assert!(r < 1e-13, "residual {r:e}: {t:?}");
        assert!(t.shape[2].norm() < 1e-13, "the third mass is still: {t:?}");
    }
    // Independent: |det [x_a x_b]| over the twins' coordinates, both
    // scaled to a largest component 1, well away from 0 (bound 1e-3; a
    // solver giving the same vector twice would give ≈ 1e-16).
    let (a, c) = (&twins[0].shape, &twins[1].shape);
    let det = a[0] * c[1] - a[1] * c[0];
    assert!(det.norm() > 1e-3, "shapes not independent: {a:?} {c:?}");
}

#[test]
fn matches_the_nalgebra_route_on_the_example_models() {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../docs/mbs-example-model.toml");
    for model in [
        Model::from_file(&path).unwrap(),
        quarter_car(&QuarterCar::heavy()).unwrap(),
    ] {
        let mut sys = System::flat(model);
        let q0 = sys.model().q0().to_vec();
        let eq = static_equilibrium(&mut sys, &q0, &EquilibriumOptions::default()).unwrap();
        let l = linearize(&mut sys, &eq.q).unwrap();
        let new = modal_analysis(&l).unwrap();
        let old = modal_analysis_nalgebra(&l);
        let elastic = |v: &[Mode]| v.iter().filter(|m| m.frequency > 0.0).count();
        assert_eq!(elastic(&new), elastic(&old), "{new:?}\n{old:?}");
        let (mut worst_l, mut worst_s) = (0.0f64, 0.0f64);
        for m in new.iter().filter(|m| m.frequency > 0.0) {
            let o = nearest(&old, m.eigenvalue);
            let dl = (o.eigenvalue - m.eigenvalue).norm() / m.eigenvalue.norm();
            worst_l = worst_l.max(dl);
            // Both backward stable on the same matrix: 1e-9 relative
            // (measured ≤ 3e-9 on the 47-DOF trolleybus, whose max|A| is
            // far larger than these models').
            assert!(dl < 1e-9, "{m:?} vs {o:?}");
            // Shapes of isolated eigenvalues agree up to a complex factor:
            // distance of the new shape from the span of the old one.
            let sep = new
                .iter()
                .filter(|p| !std::ptr::eq(*p, m))
                .map(|p| (p.eigenvalue - m.eigenvalue).norm())
                .fold(f64::INFINITY, f64::min)
                / m.eigenvalue.norm();
            if sep > 1e-2 {
                let num: C = o
                    .shape
                    .iter()
                    .zip(&m.shape)
                    .map(|(x, y)| x.conj() * y)
                    .sum();
                let den: f64 = o.shape.iter().map(|x| x.norm_sqr()).sum();
                let alpha = num / den;
                let d: f64 = o
                    .shape
                    .iter()
                    .zip(&m.shape)
                    .map(|(x, y)| (y - alpha * x).norm_sqr())
                    .sum::<f64>()
                    .sqrt()
                    / m.shape.iter().map(|y| y.norm_sqr()).sum::<f64>().sqrt();
                worst_s = worst_s.max(d);
                // 1e-6: three inverse-iteration steps converge like
                // (sep-ratio)³, which leaves ≈ 1e-6 on the trolleybus's
                // worst isolated mode; the faer vectors are the accurate ones.
                assert!(d < 1e-6, "shape {d:e} at {m:?}");
            }
            let r_new = residual(&l, m.eigenvalue, &m.shape);
            // 1e-9: backward error ≈ ε·max|A|/|λ| for the low modes.
            assert!(r_new < 1e-9, "residual {r_new:e} at {m:?}");
        }
        eprintln!(
            "{}: max relative eigenvalue difference {worst_l:e}, max shape difference {worst_s:e}",
            sys.model().name()
        );
    }
}

#[test]
fn bad_matrices_are_errors_not_panics() {
    // M not positive definite: the Cholesky pivot of coordinate #1 fails.
    let e = modal_analysis(&lin(
        &[1.0, 0.0, 0.0, -1.0],
        &[0.0; 4],
        &[1.0, 0.0, 0.0, 1.0],
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("not positive definite") && e.contains("#1"),
        "{e}"
    );
    // A non-finite stiffness: an error naming the linearisation.
    let e = modal_analysis(&lin(&[1.0], &[0.0], &[f64::NAN]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("(linearisation)"), "{e}");
}
