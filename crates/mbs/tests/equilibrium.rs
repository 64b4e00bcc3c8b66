//! Static equilibrium and modes against closed forms.

use mbs::samples::{QuarterCar, quarter_car};
use mbs::{EquilibriumOptions, System, linearize, modal_analysis, static_equilibrium};

#[test]
fn quarter_car_equilibrium_matches_hand_statics() {
    let p = QuarterCar::heavy();
    let model = quarter_car(&p).unwrap();
    let mut sys = System::flat(model);
    let q0 = sys.model().q0().to_vec();
    let eq = static_equilibrium(&mut sys, &q0, &EquilibriumOptions::default()).unwrap();
    let g = 9.81;
    // Tyre carries the whole weight, the spring the sprung weight (linear elements: exact).
    let tyre = (p.m_s + p.m_u) * g / p.k_t;
    let spring = p.m_s * g / p.k_s;
    let zb = sys.model().coordinate_by_name("body.z").unwrap();
    let zw = sys.model().coordinate_by_name("wheel.z").unwrap();
    // wheel.z is relative to the sprung mass: the spring extends by wheel.z... compression = +wheel.z.
    // Tolerance 1e-9 m: the residual tolerance 1e-9·weight over stiffness 1e5 N/m is ≈ 2e-10 m.
    assert!((eq.q[zb] - (-tyre - spring)).abs() < 1e-9, "{:?}", eq);
    assert!((eq.q[zw] - spring).abs() < 1e-9, "{:?}", eq);
    assert!(eq.residual < 1e-9 * (p.m_s + p.m_u) * g);

    // Modes of the linear quarter car: compare with the eigenvalues of the 2×2
    // problem written out here.
    let lin = linearize(&mut sys, &eq.q).unwrap();
    let modes = modal_analysis(&lin).unwrap();
    assert_eq!(modes.len(), 2);
    // Absolute coordinates z_s, z_u: M = diag, K = [[ks, −ks], [−ks, ks + kt]].
    let m = nalgebra::DMatrix::from_row_slice(2, 2, &[p.m_s, 0.0, 0.0, p.m_u]);
    let k = nalgebra::DMatrix::from_row_slice(2, 2, &[p.k_s, -p.k_s, -p.k_s, p.k_s + p.k_t]);
    let c = nalgebra::DMatrix::from_row_slice(2, 2, &[p.c_s, -p.c_s, -p.c_s, p.c_s + p.c_t]);
    let mi = m.clone().try_inverse().unwrap();
    let mut a = nalgebra::DMatrix::zeros(4, 4);
    for i in 0..2 {
        a[(i, 2 + i)] = 1.0;
        for j in 0..2 {
            a[(2 + i, j)] = -(&mi * &k)[(i, j)];
            a[(2 + i, 2 + j)] = -(&mi * &c)[(i, j)];
        }
    }
    let mut ref_f: Vec<f64> = a
        .complex_eigenvalues()
        .iter()
        .filter(|l| l.im > 0.0)
        .map(|l| l.norm() / (2.0 * std::f64::consts::PI))
        .collect();
    ref_f.sort_by(f64::total_cmp);
    for (mode, f) in modes.iter().zip(&ref_f) {
        // Tolerance 1e-6 relative: central-difference K and B (step 6e-6) are exact for linear elements
        // up to rounding ≈ ε·k/h ≈ 1e-5 N/m on 1e5–1e6 N/m.
        assert!(
            (mode.frequency - f).abs() < 1e-6 * f,
            "{} vs {}",
            mode.frequency,
            f
        );
    }
}
