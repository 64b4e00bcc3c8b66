//! Property tests of the metrics against closed-form or defining properties.

use compare::*;
use proptest::prelude::*;
use std::f64::consts::PI;

fn grid(n: usize, dt: f64) -> Vec<f64> {
    (0..n).map(|i| i as f64 * dt).collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn extremes_bound_every_sample(v in prop::collection::vec(-1e3f64..1e3, 1..200)) {
        let t = grid(v.len(), 0.01);
        let e = extremes(&t, &v).unwrap();
        prop_assert!(v.iter().all(|&x| x <= e.max && x >= e.min));
        prop_assert!(e.peak_to_peak >= 0.0);
        let i = t.iter().position(|&s| s == e.t_max).unwrap();
        prop_assert!(v[i] == e.max);
    }

    #[test]
    fn rms_is_absolutely_homogeneous(v in prop::collection::vec(-10f64..10.0, 2..200), k in -5f64..5.0) {
        let t = grid(v.len(), 0.003);
        let r = rms(&t, &v).unwrap();
        let kv: Vec<f64> = v.iter().map(|x| k * x).collect();
        // one multiplication and a square root per term: a few ulps relative
        prop_assert!((rms(&t, &kv).unwrap() - k.abs() * r).abs() <= 1e-12 * (1.0 + k.abs() * r));
        let c = vec![k; v.len()];
        prop_assert!((rms(&t, &c).unwrap() - k.abs()).abs() <= 1e-12 * (1.0 + k.abs()));
    }

    #[test]
    fn a_history_does_not_differ_from_itself(v in prop::collection::vec(-1f64..1.0, 2..200)) {
        prop_assume!(v.iter().any(|&x| x != 0.0));
        let t = grid(v.len(), 0.01);
        let d = difference(&t, &v, &t, &v).unwrap();
        prop_assert!(d.max_abs_diff == 0.0 && d.rms_diff == 0.0);
        // ∫a² / √(∫a²∫a²) is 1 up to rounding
        prop_assert!((d.correlation.unwrap() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn decrement_of_any_damped_sinusoid(zeta in 0.01f64..0.4, f in 0.5f64..8.0, phase in 0.0f64..std::f64::consts::TAU) {
        let fs = 1000.0;
        let w = 2.0 * PI * f;
        let wd = w * (1.0 - zeta * zeta).sqrt();
        // long enough for 3 maxima above the 1 % floor at the heaviest damping
        let t = grid(6001, 1.0 / fs);
        let v: Vec<f64> = t.iter().map(|&s| (-zeta * w * s).exp() * (wd * s + phase).sin()).collect();
        let d = log_decrement(&t, &v, &DecayOptions::default()).unwrap();
        let exact = 2.0 * PI * zeta / (1.0 - zeta * zeta).sqrt();
        // parabolic peak error O((ω h)²) relative per peak: ≤ 3e-3·δ over this range
        prop_assert!((d.delta - exact).abs() < 3e-3 * exact, "δ {} vs {}", d.delta, exact);
    }

    #[test]
    fn shift_of_a_shifted_transient(s in -0.2f64..0.2, f in 0.8f64..5.0) {
        let pulse = |x: f64| if x < 1.0 { 0.0 } else {
            let u = x - 1.0;
            (1.0 - (-30.0 * u * u).exp()) * (-u).exp() * (2.0 * PI * f * u).sin()
        };
        let t = grid(5001, 1e-3);
        let a: Vec<f64> = t.iter().map(|&x| pulse(x)).collect();
        let b: Vec<f64> = t.iter().map(|&x| pulse(x - s)).collect();
        let ts = time_shift(&t, &a, &t, &b, 0.3).unwrap();
        // sub-sample parabola: better than a tenth of the 1 ms step up to 5 Hz
        prop_assert!((ts.shift - s).abs() < 1e-4, "{} vs {}", ts.shift, s);
    }

    #[test]
    fn after_the_settling_time_the_history_stays_in_the_band(
        v in prop::collection::vec(-1f64..1.0, 2..300), band in 0.05f64..1.5
    ) {
        let t = grid(v.len(), 0.01);
        if let Some(ts) = settling_time(&t, &v, 0.0, band, 0.0).unwrap() {
            for (&x, &y) in t.iter().zip(&v) {
                if x > ts + 1e-12 { prop_assert!(y.abs() <= band); }
            }
        } else {
            prop_assert!(v[v.len() - 1].abs() > band);
        }
    }
}
