//! Cross-model check: the 47-DOF linear variant (numerical integration on
//! `mbs`) against the analytical 7-DOF model of `linear7` with the parameters
//! derived from the same data, over the ŠKODA VÝZKUM test track at 40 km/h.
//! Two independent models and solvers: agreement means both the lumping and
//! the assembly are right; the gap that remains is the physics the lumping
//! leaves out (rods, bushings, mounts, seat, guided front half axles).

use trolleybus::{Trolleybus, Variant, VehicleData};

#[test]
fn linear_variant_follows_the_analytical_7dof_response() {
    let data = VehicleData::skoda_21tr().expect("data");
    let tb = Trolleybus::build(&data, Variant::Linear).expect("build");
    let p = trolleybus::derive_7dof(&data).expect("derive");
    let l7 = linear7::Model::new(&p).expect("linear7 model");
    let motion = road::Motion::constant(40.0 / 3.6).expect("speed");
    let track = road::Track::skoda_vyzkum();
    let times: Vec<f64> = (0..=500).map(|k| f64::from(k) * 0.01).collect();
    let p47 = road::Passage::new(track.clone(), motion, tb.road_tyres()).expect("passage");
    let p7 = road::Passage::new(track, motion, l7.tyres()).expect("passage");
    let h = tb.simulate(&p47, &times).expect("simulate");
    let r = l7.displacements(&p7, &times).expect("linear7");
    for (j, name) in ["phi", "theta", "z", "z1", "z2", "z3", "phi3"]
        .iter()
        .enumerate()
    {
        let a = h.column(name).expect(name);
        let b: Vec<f64> = r.q.iter().map(|q| q[j]).collect();
        let peak = b.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let diff = a
            .iter()
            .zip(&b)
            .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
        let peak47 = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        eprintln!(
            "{name:6} peak 7-DOF {peak:.5} 47-DOF {peak47:.5} max |diff| {diff:.5} ({:.1} % of peak)",
            100.0 * diff / peak
        );
        // Peaks within 20 %: measured 1–17 % (body z the worst: the tree's
        // body carries rods, mounts and seat elastically and has ≈ 15 % more roll
        // inertia). Point by point within 40 % of the peak: measured 11–36 %, the
        // 1–4 % differences of the modal frequencies shift the phase of the
        // decaying oscillations over 5 s. A consistency check between two
        // independent models, not an accuracy claim for either.
        assert!(
            (peak47 - peak).abs() < 0.20 * peak,
            "{name}: peaks {peak47} vs {peak}"
        );
        assert!(diff < 0.40 * peak, "{name}: max diff {diff} vs peak {peak}");
    }
}
