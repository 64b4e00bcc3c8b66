//! Snapshot of the reference set's modal report and test-track peaks, rounded to four
//! significant digits so that round-off never changes it. It protects the published
//! numbers (README, report) against unnoticed changes of data or method.

use linear7::{Model, samples};
use std::collections::BTreeMap;

fn r4(x: f64) -> String {
    format!("{x:.4e}")
}

#[test]
fn reference_modes_and_peaks() {
    let model = Model::new(&samples::reference()).unwrap();
    let mut modes = Vec::new();
    for (k, m) in model.modes().iter().enumerate() {
        let mut e = BTreeMap::new();
        e.insert("index".to_string(), k.to_string());
        e.insert("dominant".to_string(), m.dominant.to_string());
        e.insert("undamped_hz".to_string(), r4(m.undamped_hz));
        e.insert("damped_hz".to_string(), r4(m.damped_hz));
        e.insert("damping_ratio".to_string(), r4(m.damping_ratio));
        modes.push(e);
    }
    insta::assert_yaml_snapshot!("reference_modes", modes);

    let passage = road::Passage::new(
        road::Track::skoda_vyzkum(),
        road::Motion::constant(40.0 / 3.6).unwrap(),
        model.tyres(),
    )
    .unwrap();
    let times: Vec<f64> = (0..=9000).map(|n| n as f64 * 1e-3).collect();
    let r = model.response(&passage, &times).unwrap();
    let mut peaks = BTreeMap::new();
    for (j, name) in linear7::COORDINATE_NAMES.iter().enumerate() {
        let max = r.q.iter().map(|q| q[j]).fold(f64::NEG_INFINITY, f64::max);
        let min = r.q.iter().map(|q| q[j]).fold(f64::INFINITY, f64::min);
        peaks.insert(format!("{name}_max"), r4(max));
        peaks.insert(format!("{name}_min"), r4(min));
    }
    insta::assert_yaml_snapshot!("reference_test_track_peaks", peaks);
}
