//! Snapshot of the paper's passage in rounded, stable numbers: when a tyre meets each
//! obstacle, how long it is on it, the crest height, and the slope jumps ḣ at entry —
//! point contact and the rigid-wheel envelope (r = 0.47 m) side by side. The values
//! are also checked by hand-derived formulas below, so the snapshot only guards
//! against unnoticed change.

use road::{Motion, Passage, Track, samples};
use serde::Serialize;

#[derive(Serialize)]
struct Hit {
    tyre: String,
    t_on: f64,
    t_off: f64,
    h_max_mm: f64,
    hd_entry: f64,
    hd_entry_rigid_wheel: f64,
}

fn round(x: f64, digits: i32) -> f64 {
    let s = 10f64.powi(digits);
    (x * s).round() / s
}

#[test]
fn skoda_passage_summary() {
    let v = samples::SPEED_40KMH;
    let point = samples::skoda_passage_40kmh();
    let wheel = Passage::new(
        Track::skoda_vyzkum().with_wheel_envelope(0.47).unwrap(),
        Motion::constant(v).unwrap(),
        samples::trolleybus_tyres(),
    )
    .unwrap();
    let mut hits = Vec::new();
    for (i, tyre) in point.tyres().iter().enumerate() {
        for (k, &(t0, t1)) in point.support_times(i).iter().enumerate() {
            let (w0, _) = wheel.support_times(i)[k];
            let mid = 0.5 * (t0 + t1);
            let hd = point.excitation_after(i, t0).hd;
            assert_eq!(point.excitation_before(i, t0).hd, 0.0);
            // Entry slope of the segment: ḣ = v·(d/2)/(R − h) = v·0.25004/0.491.
            assert!((hd - v * (0.06f64 * (1.102 - 0.06)).sqrt() / 0.491).abs() < 1e-9);
            hits.push(Hit {
                tyre: tyre.name.clone(),
                t_on: round(t0, 6),
                t_off: round(t1, 6),
                h_max_mm: round(1e3 * point.excitation(i, mid).h, 4),
                hd_entry: round(hd, 4),
                hd_entry_rigid_wheel: round(wheel.excitation_after(i, w0).hd, 4),
            });
        }
    }
    insta::assert_yaml_snapshot!(hits);
}
