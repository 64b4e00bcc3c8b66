//! The default integrator settings against a much tighter run, over the first
//! obstacle (under the right wheels at 0.88 s, the rear axle at 1.39 s) and the
//! free motion after it: the accuracy the study relies on.

use mbs::ode::{Method, Options};
use trolleybus::{Trolleybus, Variant, VehicleData};

#[test]
fn default_options_are_within_1e_5_m_of_a_tight_reference() {
    let data = VehicleData::skoda_21tr().expect("data");
    let tb = Trolleybus::build(&data, Variant::Nonlinear).expect("build");
    let passage = road::Passage::new(
        road::Track::skoda_vyzkum(),
        road::Motion::constant(40.0 / 3.6).expect("speed"),
        tb.road_tyres(),
    )
    .expect("passage");
    let times: Vec<f64> = (0..=2500).map(|k| f64::from(k) * 1e-3).collect();
    let h = tb.simulate(&passage, &times).expect("default run");
    // The reference: rtol 1e-10, atol 1e-13, i.e. 1e4 times tighter; DOPRI5's
    // global error scales about linearly with the tolerance, so the
    // reference's own error is ~1e-10 m, far below the bound tested.
    let tight = Options {
        method: Method::Dopri5,
        rtol: 1e-10,
        atol: 1e-13,
        ..Options::default()
    };
    let r = tb
        .simulate_with(&passage, &times, &tight)
        .expect("reference run");
    let mut worst = 0.0f64; // reported on failure of the peak check below
    for name in ["z", "z1", "z2", "z3"] {
        let (a, b) = (h.column(name).expect(name), r.column(name).expect(name));
        let d = a
            .iter()
            .zip(b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        // The study's accuracy requirement: body and axle displacements within
        // 1e-5 m of a converged run (measured: ≈ 1e-6 m over the full track).
        assert!(d < 1e-5, "{name}: {d:e} m from the reference");
        worst = worst.max(d);
    }
    // The obstacle moved the axles by centimetres: the comparison is not trivial.
    let peak = r
        .column("z2")
        .expect("z2")
        .iter()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(peak > 0.03, "z2 peak {peak}, worst difference {worst:e} m");
}
