//! The rigid-wheel envelope: closed form for the circular segment checked against
//! the numerical construction, and the numerical one against its definition.

use road::envelope::{numeric_wheel_envelope, wheel_envelope};
use road::{Profile, Shape, Track};

const R_WHEEL: f64 = 0.47;

#[test]
fn segment_envelope_closed_form_matches_the_numerical_envelope() {
    let s = Shape::obstacle_ii();
    let exact = wheel_envelope(&s, R_WHEEL).unwrap();
    let num = numeric_wheel_envelope(&s, R_WHEEL, 2001).unwrap();
    let (a, b) = exact.support();
    let dx = (num.u()[1] - num.u()[0]).abs();
    for k in 0..=5000 {
        let x = -0.8 + 1.6 * k as f64 / 5000.0;
        let (e, n) = (exact.sample(x), num.sample(x));
        // PCHIP over nodes Δx ≈ 0.72 mm apart: at the two kinks (x = ±0.345 m, slope
        // jump 0.36) the error is ≲ Δx·0.36/2 ≈ 1.3e-4 m; elsewhere the interpolation
        // error is O(Δx³·h_e''') and the golden-section maximum is good to ~1e-9 m.
        let near_kink = (x - a).abs() < 3.0 * dx || (x - b).abs() < 3.0 * dx;
        let tol = if near_kink { 1.5e-4 } else { 1e-6 };
        assert!(
            (e.h - n.h).abs() < tol,
            "x = {x}: exact {} numeric {}",
            e.h,
            n.h
        );
    }
    // The envelope is longer and gentler than the point-contact profile: its support
    // half-length is √(h(2(R + r) − h)) = 0.3449 m and its edge slope 0.359 vs 0.509.
    assert!((b - (0.06f64 * (2.0 * (0.551 + R_WHEEL) - 0.06)).sqrt()).abs() < 1e-15);
    assert!((exact.sample(a).dh - 0.3589).abs() < 1e-3);
    assert!((s.sample(s.support().0).dh - 0.5093).abs() < 1e-3);
}

#[test]
fn numerical_envelope_touches_but_never_penetrates() {
    for shape in [
        Shape::haversine(0.05, 0.8).unwrap(),
        Shape::trapezoid(0.08, 0.1, 0.3, 0.0).unwrap(),
        Shape::pothole(Shape::half_sine(0.05, 0.3).unwrap()).unwrap(),
    ] {
        let env = numeric_wheel_envelope(&shape, R_WHEEL, 1501).unwrap();
        for k in 0..=300 {
            let x = -1.0 + 2.0 * k as f64 / 300.0;
            let zc = env.sample(x).h + R_WHEEL;
            // Gap between the wheel circle and the road, on a fine ξ grid of its own.
            let mut min_gap = f64::INFINITY;
            for j in 0..=4000 {
                let xi = x - R_WHEEL + 2.0 * R_WHEEL * j as f64 / 4000.0;
                let d = xi - x;
                let circle = zc - (R_WHEEL * R_WHEEL - d * d).max(0.0).sqrt();
                min_gap = min_gap.min(circle - shape.sample(xi).h);
            }
            // Never below the road by more than the interpolation error (≤ 2e-4 m at the
            // kinks of a 1501-node table, see above), and touching it within the same.
            assert!(
                min_gap > -2e-4 && min_gap < 2e-4,
                "{shape:?} x = {x}: gap {min_gap}"
            );
        }
    }
    // Point contact falls 50 mm into a 0.3 m pothole that the wheel bridges: resting on
    // both edges, its centre sinks only r − √(r² − (L/2)²) = 24.6 mm.
    let hole = Shape::pothole(Shape::half_sine(0.05, 0.3).unwrap()).unwrap();
    let env = numeric_wheel_envelope(&hole, R_WHEEL, 1501).unwrap();
    let sink = R_WHEEL - (R_WHEEL * R_WHEEL - 0.15f64 * 0.15).sqrt();
    // Smooth at the centre: PCHIP + golden section, 1e-6 m.
    assert!(
        (env.sample(0.0).h + sink).abs() < 1e-6,
        "{}",
        env.sample(0.0).h
    );
}

#[test]
fn the_track_envelope_is_opt_in_and_steps_are_a_typed_error() {
    let t = Track::skoda_vyzkum().with_wheel_envelope(R_WHEEL).unwrap();
    assert!(
        matches!(t.obstacles[0].shape, Shape::CircularSegment { radius, .. } if (radius - 1.021).abs() < 1e-12)
    );
    let mut s = Track::skoda_vyzkum();
    s.obstacles[2].shape = Shape::step(0.1, 0.0).unwrap();
    let e = s.with_wheel_envelope(R_WHEEL).unwrap_err();
    assert!(e.to_string().starts_with("obstacles[2].type"), "{e}");
    assert!(Track::skoda_vyzkum().with_wheel_envelope(0.0).is_err());
}
