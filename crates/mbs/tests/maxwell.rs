//! The Maxwell damper (spring k in series with damper c, one internal state)
//! against closed forms: the free response of a mass on a spring k1 and a
//! Maxwell element (a third-order linear ODE) with all three integrators,
//! the static equilibrium (damper force zero), the roots of the
//! characteristic cubic and the extra root −k/c of a fixed base in the
//! modes, the element Jacobian against finite differences, and the model
//! file and its errors.

use mbs::ode::{Method, Options};
use mbs::{
    BodySpec, ElementSpec, EquilibriumOptions, JointSpec, JointType, MarkerRef, Model,
    ModelBuilder, System, linearize_states, static_equilibrium,
};
use nalgebra::{Complex, DMatrix, DVector};

const M: f64 = 10.0; // kg
const K1: f64 = 1000.0; // N/m, parallel spring
const K: f64 = 4000.0; // N/m, Maxwell spring
const C: f64 = 200.0; // N·s/m, Maxwell damper (k/c = 20 1/s)

/// A mass on a vertical slider (coordinate x, up) below a ground marker at
/// z = 1 m, held by a spring k1 and a Maxwell element, both from that
/// marker; `fixed_maxwell` adds a second Maxwell element (k2, c2) between
/// the ground and a welded body. With w = −u (u the damper elongation,
/// s = −x the elongation of the element):
/// `m ẍ = −k1 x − k (x − w)`, `c ẇ = k (x − w)`.
fn model(gravity: f64, fixed_maxwell: Option<(f64, f64)>) -> Model {
    let mut b = ModelBuilder::new("maxwell")
        .gravity([0.0, 0.0, -gravity])
        .ground_marker("top", [0.0, 0.0, 1.0])
        .body(BodySpec::new("mass", M, [0.0; 3], [1.0, 1.0, 1.0]))
        .joint(JointSpec::new("slider", JointType::Pri3, "ground", "mass"))
        .element(ElementSpec::linear_spring_damper(
            "spring",
            MarkerRef::new("ground", "top"),
            MarkerRef::body("mass"),
            None,
            K1,
            0.0,
        ))
        .element(ElementSpec::maxwell(
            "maxwell",
            MarkerRef::new("ground", "top"),
            MarkerRef::body("mass"),
            K,
            C,
        ));
    if let Some((k2, c2)) = fixed_maxwell {
        b = b
            .ground_marker("side", [1.0, 0.0, 0.0])
            .body(BodySpec::new("block", 1.0, [0.0; 3], [1.0, 1.0, 1.0]))
            .joint(JointSpec::new("weld", JointType::Fixed, "ground", "block"))
            .element(ElementSpec::maxwell(
                "base",
                MarkerRef::new("ground", "side"),
                MarkerRef::body("block"),
                k2,
                c2,
            ));
    }
    b.build().unwrap()
}

/// Roots of `m c s³ + m k s² + (k1 + k) c s + k1 k`: the real root by
/// bisection on [−k/c, 0] (p(−k/c) = −k² < 0, p(0) = k1 k > 0), then the
/// quadratic left after deflation.
fn cubic_roots() -> [Complex<f64>; 3] {
    let (a3, a2, a1, a0) = (M * C, M * K, (K1 + K) * C, K1 * K);
    let p = |s: f64| ((a3 * s + a2) * s + a1) * s + a0;
    let (mut lo, mut hi) = (-K / C, 0.0);
    assert!(p(lo) < 0.0 && p(hi) > 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if p(mid) < 0.0 { lo = mid } else { hi = mid }
    }
    let r = 0.5 * (lo + hi);
    // a3 s³ + a2 s² + a1 s + a0 = (s − r)(a3 s² + b1 s + b0).
    let b1 = a2 + a3 * r;
    let b0 = a1 + b1 * r;
    let disc = b1 * b1 - 4.0 * a3 * b0;
    assert!(disc < 0.0, "complex pair expected");
    let re = -b1 / (2.0 * a3);
    let im = (-disc).sqrt() / (2.0 * a3);
    [
        Complex::new(r, 0.0),
        Complex::new(re, im),
        Complex::new(re, -im),
    ]
}

/// x(t) and w(t) from x(0) = x0, ẋ(0) = 0, w(0) = 0 as Σ a_i e^{λ_i t}:
/// a from the Vandermonde system on x, ẋ, ẍ at 0; w_i = (k/c)/(λ_i + k/c) x_i.
fn closed_form(x0: f64, t: f64) -> (f64, f64) {
    let l = cubic_roots();
    let xdd0 = (-K1 * x0 - K * x0) / M;
    let v = DMatrix::from_fn(3, 3, |i, j| l[j].powi(i as i32));
    let rhs = DVector::from_vec(vec![
        Complex::new(x0, 0.0),
        Complex::new(0.0, 0.0),
        Complex::new(xdd0, 0.0),
    ]);
    let a = v.lu().solve(&rhs).unwrap();
    let (mut x, mut w) = (Complex::new(0.0, 0.0), Complex::new(0.0, 0.0));
    for i in 0..3 {
        let e = a[i] * (l[i] * t).exp();
        x += e;
        w += e * (K / C) / (l[i] + K / C);
    }
    (x.re, w.re)
}

#[test]
fn free_response_matches_the_third_order_closed_form_with_every_integrator() {
    let model = model(0.0, None);
    assert_eq!(model.n_states(), 1);
    assert_eq!(model.state_names(), vec!["maxwell.damper".to_string()]);
    let mut sys = System::flat(model);
    let x0 = 0.01;
    let mut y0 = sys.model().initial_state();
    assert_eq!(y0.len(), 3, "state [x, ẋ, u]");
    y0[0] = x0;
    let times: Vec<f64> = (0..=200).map(|i| 0.01 * f64::from(i)).collect();
    // Tolerances (m, on a 0.01 m amplitude): about 10× the largest error
    // measured at these settings (DOPRI5 rtol 1e-10: 3.0e-13; ESDIRK and
    // BDF rtol 1e-8: 5.2e-10 and 8.6e-10), so that a change of the method's
    // accuracy shows; the closed form itself is exact to round-off.
    for (method, rtol, tol) in [
        (Method::Dopri5, 1e-10, 3e-12),
        (Method::Esdirk, 1e-8, 5e-9),
        (Method::Bdf, 1e-8, 1e-8),
    ] {
        let opts = Options {
            method,
            rtol,
            atol: 1e-12,
            ..Options::default()
        };
        let run = sys.simulate(0.0, &y0, &times, &opts).unwrap();
        let mut worst = 0.0f64;
        for (t, y) in run.t.iter().zip(&run.y) {
            let (x, w) = closed_form(x0, *t);
            // z = u = −w.
            worst = worst.max((y[0] - x).abs()).max((y[2] + w).abs());
        }
        assert!(worst < tol, "{method:?}: worst error {worst:e} m");
        // The channel reports the tension k (s − u) = −k (x − w).
        let f = run.channel(1);
        let (x, w) = closed_form(x0, run.t[50]);
        assert!((f[50].force + K * (x - w)).abs() < K * tol * 2.0);
    }
}

#[test]
fn the_damper_relaxes_at_static_equilibrium() {
    let g = 9.81;
    let mut sys = System::flat(model(g, None));
    let q0 = sys.model().q0().to_vec();
    let eq = static_equilibrium(&mut sys, &q0, &EquilibriumOptions::default()).unwrap();
    // The Maxwell element carries nothing at rest: the spring k1 alone
    // holds the weight. Tolerance 1e-10 m: the residual tolerance
    // 1e-9·m g ≈ 1e-7 N over k1 = 1000 N/m.
    assert!((eq.q[0] + M * g / K1).abs() < 1e-10, "{eq:?}");
    // u = s = −x: the damper took the whole elongation.
    assert_eq!(eq.z.len(), 1);
    assert!((eq.z[0] - M * g / K1).abs() < 1e-10, "{eq:?}");
    // A run from there stays there (ż = 0, q̈ = 0 up to the residual): the
    // residual ≤ 1e-7 N over k1 moves it by ≤ 1e-10 m, oscillating about
    // the exact equilibrium; 1e-9 m over 1 s.
    let run = sys
        .simulate(
            0.0,
            &eq.state(),
            &[1.0],
            &Options {
                rtol: 1e-10,
                atol: 1e-13,
                ..Options::default()
            },
        )
        .unwrap();
    assert!((run.y[0][0] - eq.q[0]).abs() < 1e-9, "{:?}", run.y);
    assert!((run.y[0][2] - eq.z[0]).abs() < 1e-9, "{:?}", run.y);
}

#[test]
fn modes_have_the_cubic_roots_and_the_fixed_base_root() {
    let (k2, c2) = (3000.0, 50.0);
    let mut sys = System::flat(model(0.0, Some((k2, c2))));
    let q = sys.model().q0().to_vec();
    let sl = linearize_states(&mut sys, &q).unwrap();
    assert_eq!(sl.z.len(), 2);
    let modes = sl.modes().unwrap();
    let mut want: Vec<Complex<f64>> = cubic_roots().into_iter().filter(|l| l.im >= 0.0).collect();
    want.push(Complex::new(-k2 / c2, 0.0));
    assert_eq!(modes.len(), want.len(), "{modes:?}");
    // Tolerance 1e-6 relative: central differences with h ≈ 6e-6 on a
    // linear model leave ~1e-10 relative in the matrices; the eigenvalues
    // of a 5×5 state matrix with well-separated roots amplify that little.
    for w in &want {
        let best = modes
            .iter()
            .map(|m| (m.eigenvalue - w).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(best < 1e-6 * w.norm(), "root {w} missing: {modes:?}");
    }
}

#[test]
fn linearised_dynamic_stiffness_is_the_complex_maxwell_stiffness() {
    // Eliminating δz from the linearisation at frequency ω gives the
    // dynamic stiffness D(ω) = −ω²M + iωB + K + K_z (iω − R_z)⁻¹ (R_q + iω R_v);
    // for the slider it must be −ω² m + k1 + k·iωc/(k + iωc), the series
    // spring-damper's complex stiffness.
    let mut sys = System::flat(model(0.0, None));
    let q = sys.model().q0().to_vec();
    let sl = linearize_states(&mut sys, &q).unwrap();
    let c = |x: f64| Complex::new(x, 0.0);
    for omega in [1.0, 20.0, 100.0] {
        let iw = Complex::new(0.0, omega);
        let zx = (c(sl.rq[(0, 0)]) + iw * sl.rv[(0, 0)]) / (iw - sl.rz[(0, 0)]);
        let d = c(-omega * omega * sl.lin.m[(0, 0)])
            + iw * sl.lin.b[(0, 0)]
            + c(sl.lin.k[(0, 0)])
            + c(sl.kz[(0, 0)]) * zx;
        let want = c(-omega * omega * M + K1) + c(K) * iw * C / (c(K) + iw * C);
        // Tolerance 1e-8 relative: central differences of a linear model
        // (truncation error zero, rounding ≈ ε·|Q|/h ≈ 1e-10 relative).
        assert!(
            (d - want).norm() < 1e-8 * want.norm(),
            "ω = {omega}: {d} vs {want}"
        );
    }
}

#[test]
fn element_jacobian_matches_finite_differences() {
    let mut sys = System::flat(model(9.81, Some((3000.0, 50.0))));
    let mut y = sys.model().initial_state();
    // Away from equilibrium: displaced, moving, dampers loaded.
    y[0] = 0.02;
    y[1] = -0.3;
    y[2] = 0.004;
    y[3] = -0.001;
    let d = y.len();
    let (mut je, mut jf) = (DMatrix::zeros(d, d), DMatrix::zeros(d, d));
    sys.element_jacobian(0.0, &y, &mut je).unwrap();
    mbs::ode::finite_difference_jacobian(&mut sys, 0.0, &y, &mut jf).unwrap();
    let scale = jf.amax();
    // Tolerance 1e-6 of the largest entry: forward differences of a model
    // linear along the slider (the force lines stay on the axis, so no
    // geometric stiffness is omitted) have only their truncation and
    // rounding error, ~1e-8 relative.
    assert!(
        (&je - &jf).amax() < 1e-6 * scale,
        "element\n{je}\nfinite differences\n{jf}"
    );
}

#[test]
fn model_file_and_its_errors() {
    let text = r#"
        ground_markers = [{ name = "top", position = [0.0, 0.0, 1.0] }]
        [[bodies]]
        name = "mass"
        mass = 10.0
        inertia = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        [[joints]]
        name = "slider"
        type = "PRI3"
        parent = "ground"
        child = "mass"
        [[elements]]
        type = "maxwell"
        name = "mx"
        a = { body = "ground", marker = "top" }
        b = { body = "mass" }
        reference_length = 0.9
        stiffness = 4000.0
        damping = 200.0
    "#;
    let m = Model::from_toml_str(text).unwrap();
    // Relaxed at the design position: u0 = L0 − L_ref = 1 − 0.9 (exact
    // to round-off of the subtraction).
    assert!((m.z0()[0] - 0.1).abs() < 1e-15);
    assert_eq!(m.initial_state().len(), 3);
    for (bad, field) in [
        ("damping = 200.0", "damping = 0.0"),
        ("stiffness = 4000.0", "stiffness = -1.0"),
        ("reference_length = 0.9", "reference_length = -0.9"),
    ] {
        let err = Model::from_toml_str(&text.replace(bad, field))
            .unwrap_err()
            .to_string();
        let name = field.split(' ').next().unwrap();
        assert!(err.contains(&format!("elements[0].{name}")), "{err}");
    }
}
