//! Modes of the example model at static equilibrium, snapshotted (rounded to
//! four significant digits) to guard the model file, the equilibrium solver,
//! the linearisation and the eigen-analysis together against silent change.

use mbs::{EquilibriumOptions, Model, System, linearize, modal_analysis, static_equilibrium};

fn round4(x: f64) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    let p = 10f64.powi(3 - x.abs().log10().floor() as i32);
    (x * p).round() / p
}

#[derive(serde::Serialize)]
struct ModeSummary {
    frequency_hz: f64,
    damping_ratio: f64,
    dominant_coordinate: String,
}

#[test]
fn example_model_modes() {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../docs/mbs-example-model.toml");
    let model = Model::from_file(&path).unwrap();
    let mut sys = System::flat(model);
    let q0 = sys.model().q0().to_vec();
    let eq = static_equilibrium(&mut sys, &q0, &EquilibriumOptions::default()).unwrap();
    let lin = linearize(&mut sys, &eq.q).unwrap();
    let modes = modal_analysis(&lin).unwrap();
    let names = sys.model().coordinate_names().to_vec();
    let summary: Vec<ModeSummary> = modes
        .iter()
        .map(|m| {
            let k = (0..m.shape.len())
                .max_by(|&a, &b| m.shape[a].norm().total_cmp(&m.shape[b].norm()))
                .unwrap_or(0);
            ModeSummary {
                frequency_hz: round4(m.frequency),
                damping_ratio: round4(m.damping_ratio),
                dominant_coordinate: names[k].clone(),
            }
        })
        .collect();
    // The wheel-hop and body modes of a heavy vehicle corner lie near 1–2 Hz
    // and 8–15 Hz (independent engineering expectation, not from the code).
    let heave = summary
        .iter()
        .find(|m| m.dominant_coordinate == "heave.z")
        .unwrap();
    assert!(
        heave.frequency_hz > 0.5 && heave.frequency_hz < 3.0,
        "{}",
        heave.frequency_hz
    );
    insta::assert_yaml_snapshot!(summary);
}
