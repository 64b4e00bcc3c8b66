//! Rounded metrics of a canonical two-mode signal, as a reviewable snapshot.
//!
//! The signal: a 1.2 Hz body mode (ζ = 0.25) and a 9 Hz wheel-hop mode (ζ = 0.15),
//! both released at t = 1 s, sampled at 1 kHz for 9 s. The snapshot holds the
//! metrics rounded to 6 significant digits so that a change of the algorithms
//! (peak refinement, floor, fit) shows up in review; the closed-form checks live
//! in the unit and property tests.

use std::f64::consts::PI;

fn round6(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let m = x.abs().log10().floor() as i32;
    let s = 10f64.powi(5 - m);
    (x * s).round() / s
}

#[test]
fn two_mode_signal_metrics() {
    let t: Vec<f64> = (0..=9000).map(|i| i as f64 * 1e-3).collect();
    let mode = |zeta: f64, f: f64, a: f64, s: f64| {
        let w = 2.0 * PI * f;
        a * (-zeta * w * s).exp() * (w * (1.0 - zeta * zeta).sqrt() * s).sin()
    };
    let v: Vec<f64> = t
        .iter()
        .map(|&x| {
            if x < 1.0 {
                0.0
            } else {
                mode(0.25, 1.2, 0.01, x - 1.0) + mode(0.15, 9.0, 0.004, x - 1.0)
            }
        })
        .collect();
    let s = compare::summarize(&t, &v, 0.0, 9.0, &compare::DecayOptions::default()).unwrap();
    let hop =
        compare::envelope(&t, &v, &compare::DecayOptions::default().window(1.0, 1.4)).unwrap();
    let table = vec![
        ("max", round6(s.extremes.max)),
        ("t_max", round6(s.extremes.t_max)),
        ("min", round6(s.extremes.min)),
        ("t_min", round6(s.extremes.t_min)),
        ("rms", round6(s.rms)),
        (
            "dominant_hz",
            round6(s.dominant.map_or(f64::NAN, |d| d.frequency_hz)),
        ),
        (
            "envelope_rate_all",
            round6(s.envelope.map_or(f64::NAN, |e| e.rate)),
        ),
        (
            "log_decrement_all",
            round6(s.log_decrement.map_or(f64::NAN, |d| d.delta)),
        ),
        ("envelope_rate_first_0.4s", round6(hop.rate)),
    ];
    insta::assert_yaml_snapshot!(table);
}
