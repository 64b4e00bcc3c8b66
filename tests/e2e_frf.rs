//! End-to-end tests of `tbus frf --model linear|nonlinear|both` and its SVG
//! plot: the linearised 29-body model against the exact 7-DOF model at low
//! frequency (two independent models of one vehicle), the files written, and
//! one-line errors that write nothing.

use std::path::PathBuf;
use std::process::Output;

mod common;
use common::{column, files_in, fresh_dir, stderr, tbus};

fn temp_dir(name: &str) -> PathBuf {
    fresh_dir("frf", name)
}

fn ok(o: &Output) {
    assert!(o.status.success(), "tbus failed: {}", stderr(o));
}

#[test]
fn both_models_agree_at_low_frequency_and_plot_their_accelerations() {
    let d = temp_dir("both");
    ok(&tbus(
        &[
            "frf", "--model", "both", "--speed", "40", "--points", "120", "--out", "b.csv",
        ],
        &d,
    ));
    let text = std::fs::read_to_string(d.join("b.csv")).unwrap();
    let f = column(&text, "f");
    assert_eq!(f.len(), 120);
    // At 0.1 Hz both vehicles follow the road quasi-statically: the body
    // acceleration per metre of road is ≈ (2πf)² in both, the two models
    // differing only through their body modes' (≈ 1 Hz) quasi-static
    // corrections, O((0.1/1)²) = 1 %: a 3 % bound.
    for ch in ["body_az", "floor_front_az", "floor_rear_az"] {
        let lin = column(&text, &format!("linear_{ch}_mag"))[0];
        let non = column(&text, &format!("nonlinear_{ch}_mag"))[0];
        assert!((non / lin - 1.0).abs() < 0.03, "{ch}: {non} against {lin}");
    }
    // Every channel of the 29-body model has a transmissibility, the
    // contact flags excepted.
    assert!(text.contains("nonlinear_damper_front_left_force_mag"));
    assert!(text.contains("nonlinear_spring_rear_rear_right_travel_phase_deg"));
    assert!(!text.contains("_contact_mag"));
    // The SVG beside the CSV: one panel per model, the acceleration channels,
    // and the peaks shaded.
    let svg = std::fs::read_to_string(d.join("b.svg")).unwrap();
    assert_eq!(svg.matches(r#"class="panel""#).count(), 2);
    assert!(svg.contains(r#"data-series="seat_az""#));
    assert!(svg.contains(r#"data-label="peak of |H| at"#));
    assert_eq!(files_in(&d), vec!["b.csv", "b.svg"]);
}

#[test]
fn nonlinear_alone_and_an_explicit_svg_path() {
    let d = temp_dir("nonlinear");
    ok(&tbus(
        &[
            "frf",
            "--model",
            "nonlinear",
            "--input",
            "anti-phase",
            "--points",
            "40",
            "--out",
            "n.csv",
            "--svg",
            "plot.svg",
        ],
        &d,
    ));
    let text = std::fs::read_to_string(d.join("n.csv")).unwrap();
    assert!(text.contains("body_roll_acc_mag") && !text.contains("linear_"));
    assert_eq!(files_in(&d), vec!["n.csv", "plot.svg"]);
}

#[test]
fn an_unknown_tyre_is_one_line_and_writes_nothing() {
    let d = temp_dir("errors");
    let o = tbus(
        &[
            "frf",
            "--model",
            "nonlinear",
            "--input",
            "tyre:99",
            "--out",
            "x.csv",
        ],
        &d,
    );
    assert!(!o.status.success());
    let e = stderr(&o);
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    assert!(e.contains("`99`") && e.contains("31"), "{e}");
    assert!(files_in(&d).is_empty(), "{:?}", files_in(&d));
}

#[test]
fn spectral_writes_its_psd_plot_beside_the_csv() {
    let d = temp_dir("spectral");
    ok(&tbus(
        &[
            "spectral", "--class", "C", "--speed", "60", "--points", "200", "--out", "s.csv",
        ],
        &d,
    ));
    assert_eq!(files_in(&d), vec!["s.csv", "s.svg"]);
    let svg = std::fs::read_to_string(d.join("s.svg")).unwrap();
    assert!(svg.contains(r#"data-series="seat_az""#) && svg.contains("log10 PSD"));
}

#[test]
fn spectral_of_both_models_on_one_grid() {
    let d = temp_dir("spectral_both");
    let o = tbus(
        &[
            "spectral", "--class", "C", "--speed", "60", "--points", "400", "--model", "both",
            "--json", "--out", "b.csv",
        ],
        &d,
    );
    ok(&o);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rms = |key: &str, name: &str| {
        v[key]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == name)
            .unwrap_or_else(|| panic!("{key} {name}"))["rms"]
            .as_f64()
            .unwrap()
    };
    // Two independent models of one vehicle: their seat accelerations agree
    // within 30 % in peak over the test track (trolleybus tests/channels.rs);
    // the same bound for the RMS on a random road.
    let (l, n) = (
        rms("channels", "seat_az"),
        rms("nonlinear_channels", "seat_az"),
    );
    assert!((n / l - 1.0).abs() < 0.3, "seat_az RMS {n} against {l}");
    let text = std::fs::read_to_string(d.join("b.csv")).unwrap();
    assert_eq!(column(&text, "linear_seat_az").len(), 400);
    assert_eq!(column(&text, "nonlinear_seat_az").len(), 400);
    let svg = std::fs::read_to_string(d.join("b.svg")).unwrap();
    assert_eq!(svg.matches(r#"class="panel""#).count(), 2);
}
