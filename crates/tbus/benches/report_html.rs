//! What `report.html` costs the default study, each part beside its baseline in
//! the same run:
//!
//! * `page` (the JSON data block and the page text of the default study's four
//!   histories, without the 3D scene) against `csv` (the same histories as the
//!   CSV text the study writes anyway);
//! * `mode_shapes` (the 29-body modes with shapes projected on the seven
//!   coordinates, `html::body_modes_on_seven`) against `modes` (the modes the
//!   study computes anyway, `models::trolleybus_modes`); the study runs both
//!   beside the simulation;
//! * `scene` (the 3D scene from the model at equilibrium and the road profiles).
//!
//! `cargo bench -p tbus --bench report_html`. The default study's wall time is
//! `study`'s `default_study`.

use std::path::PathBuf;
use std::sync::OnceLock;

use tbus::history::History;

fn main() {
    divan::main();
}

/// The default study's histories, from one run of the binary.
fn histories() -> &'static [History; 4] {
    static H: OnceLock<[History; 4]> = OnceLock::new();
    H.get_or_init(|| {
        let d = std::env::temp_dir().join(format!("tbus-bench-html-{}", std::process::id()));
        std::fs::create_dir_all(&d).expect("scratch directory");
        let out: PathBuf = d.join("out");
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_tbus"))
            .args(["study", "--out"])
            .arg(&out)
            .output()
            .expect("tbus runs");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let read = |f: &str| tbus::history::read(&out.join(f)).expect("history");
        [
            read("linear.csv"),
            read("nonlinear.csv"),
            read("linear_ride.csv"),
            read("nonlinear_ride.csv"),
        ]
    })
}

fn vehicle() -> &'static trolleybus::Trolleybus {
    static T: OnceLock<trolleybus::Trolleybus> = OnceLock::new();
    T.get_or_init(|| {
        let data = trolleybus::VehicleData::skoda_21tr().expect("data");
        trolleybus::Trolleybus::build(&data, trolleybus::Variant::Nonlinear).expect("model")
    })
}

#[divan::bench(sample_count = 10)]
fn page(b: divan::Bencher) {
    let [a, c, e, f] = histories();
    let report = r#"{"scenario":{"events":[]}}"#;
    let extras = tbus::html::Extras::default();
    b.bench(|| tbus::html::study_page(report, a, c, e, f, &extras).expect("page"));
}

#[divan::bench(sample_count = 10)]
fn csv(b: divan::Bencher) {
    let h = histories();
    b.bench(|| {
        h.iter()
            .map(|h| tbus::history::to_csv(h).len())
            .sum::<usize>()
    });
}

#[divan::bench(sample_count = 10)]
fn mode_shapes(b: divan::Bencher) {
    let tb = vehicle();
    b.bench(|| tbus::html::body_modes_on_seven(tb).expect("shapes"));
}

#[divan::bench(sample_count = 10)]
fn modes(b: divan::Bencher) {
    let tb = vehicle();
    b.bench(|| tbus::models::trolleybus_modes(tb).expect("modes"));
}

#[divan::bench(sample_count = 10)]
fn scene(b: divan::Bencher) {
    let tb = vehicle();
    let t = &histories()[1].t;
    let frames: Vec<f64> = tbus::html::frame_indices(t.into())
        .iter()
        .map(|&i| t[i])
        .collect();
    let sc = tbus::scenario::from_common(&default_common()).expect("scenario");
    let passage = sc.passage(tb.road_tyres()).expect("passage");
    b.bench(|| tbus::html::scene(tb, &passage, &frames).expect("scene"));
}

fn default_common() -> tbus::cli::Common {
    use clap::Parser;
    tbus::cli::Cli::parse_from(["tbus"]).common
}
