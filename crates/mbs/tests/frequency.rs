//! The linearisation with road input ([`mbs::linearize_road`]) and its harmonic
//! response, against the closed-form quarter-car transmissibility.

use mbs::samples::{QuarterCar, quarter_car};
use mbs::{EquilibriumOptions, RoadLinearization, System, linearize_road, static_equilibrium};
use nalgebra::Complex;

type C = Complex<f64>;

fn linearised(p: &QuarterCar) -> (RoadLinearization, System) {
    let model = quarter_car(p).unwrap();
    let mut sys = System::flat(model);
    let q0 = sys.model().q0().to_vec();
    let eq = static_equilibrium(&mut sys, &q0, &EquilibriumOptions::default()).unwrap();
    let lin = linearize_road(&mut sys, &eq.q).unwrap();
    (lin, sys)
}

/// Closed form, absolute heights: (Zs, Zu, tyre force up on the wheel) per unit road height.
fn closed_form(p: &QuarterCar, w: f64) -> (C, C, C) {
    let s = C::new(0.0, w);
    let sus = p.k_s + s * p.c_s;
    let tyre = p.k_t + s * p.c_t;
    let a = s * s * p.m_s + sus;
    let b = s * s * p.m_u + sus + tyre;
    let den = a * b - sus * sus;
    let zs = sus * tyre / den;
    let zu = a * tyre / den;
    (zs, zu, tyre * (C::new(1.0, 0.0) - zu))
}

#[test]
fn quarter_car_frf_equals_the_closed_form() {
    let p = QuarterCar::heavy();
    let (lin, sys) = linearised(&p);
    assert_eq!(lin.road_tyres, vec!["1".to_string()]);
    let model = sys.model();
    let names = model.coordinate_names().to_vec();
    let zs_i = names.iter().position(|n| n == "body.z").unwrap();
    let zu_i = names.iter().position(|n| n == "wheel.z").unwrap();
    let tyre_ch = model.channel_index("tyre").unwrap();
    // Every law of this model is linear, so the only error is the central
    // differences' rounding, ≈ ε·|Q|/h ≈ 1e-16·2e4 N / 6e-6 m ≈ 3e-7 N/m on
    // stiffnesses of 1e5–1e6 N/m (3e-12 relative), amplified at resonance by
    // 1/(2ζ) < 10: 1e-8 relative to the peak is a safe bound.
    let mut worst: f64 = 0.0;
    for k in 0..200 {
        let f = 0.1 * 1000f64.powf(f64::from(k) / 199.0);
        let w = std::f64::consts::TAU * f;
        let r = lin.response(w, &[C::new(1.0, 0.0)]).unwrap();
        let (zs, zu, ft) = closed_form(&p, w);
        let zs_m = r.q[zs_i];
        let zu_m = r.q[zs_i] + r.q[zu_i];
        for (m, c, scale) in [
            (zs_m, zs, 2.0),
            (zu_m, zu, 2.0),
            (r.force[tyre_ch], ft, p.k_t * 2.0),
        ] {
            let e = (m - c).norm() / scale;
            worst = worst.max(e);
            assert!(e < 1e-8, "f = {f} Hz: {m} against {c}");
        }
    }
    eprintln!("worst relative deviation {worst:e}");
}

#[test]
fn low_frequency_transmissibility_tends_to_one() {
    // At ω → 0 the quarter car follows the road: |Zs/Zr − 1| = O((ω/ω_body)²)
    // ≈ (0.001 Hz / 1.2 Hz)² ≈ 7e-7; bound 1e-5.
    let p = QuarterCar::heavy();
    let (lin, sys) = linearised(&p);
    let names = sys.model().coordinate_names().to_vec();
    let zs_i = names.iter().position(|n| n == "body.z").unwrap();
    let r = lin
        .response(std::f64::consts::TAU * 1e-3, &[C::new(1.0, 0.0)])
        .unwrap();
    assert!(
        (r.q[zs_i] - C::new(1.0, 0.0)).norm() < 1e-5,
        "{}",
        r.q[zs_i]
    );
}

#[test]
fn wrong_input_length_is_an_error() {
    let (lin, _) = linearised(&QuarterCar::heavy());
    let e = lin.response(1.0, &[]).unwrap_err().to_string();
    assert!(e.contains("road input"), "{e}");
}
