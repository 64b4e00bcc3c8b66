//! End-to-end tests of the trust checks: inputs that used to give a wrong answer
//! without a word now give a warning or a one-line error, and verdicts the run
//! cannot decide say so.

use std::path::PathBuf;

mod common;
use common::{column, fresh_dir, stderr, tbus};

fn temp_dir(name: &str) -> PathBuf {
    fresh_dir("trust", name)
}

#[test]
fn a_model_file_released_at_zero_tyre_deflection_stands_on_the_road() {
    // A mass on a tyre whose centre is exactly one radius above the flat road: it
    // used to fall through (−44 m after 3 s) while the CSV showed 7.9e9 N of tyre
    // force that was never applied. Now it sinks to its static deflection
    // m g / k = 500·9.81 / 1e6 = 4.9 mm and the reported force carries the weight.
    let d = temp_dir("zero-deflection");
    std::fs::write(
        d.join("mass.toml"),
        r#"
name = "mass on a tyre"
[[bodies]]
name = "wheel"
mass = 500.0
com = [0.0, 0.0, 0.5]
inertia = [[10.0, 0.0, 0.0], [0.0, 10.0, 0.0], [0.0, 0.0, 10.0]]
markers = [{ name = "centre", position = [0.0, 0.0, 0.5] }]
[[joints]]
name = "heave"
type = "PRI3"
parent = "ground"
child = "wheel"
[[elements]]
type = "tyre"
name = "tyre"
wheel = { body = "wheel", marker = "centre" }
radius = 0.5
stiffness = { type = "linear", k = 1.0e6 }
damping = 3000.0
road_tyre = "1"
"#,
    )
    .unwrap();
    std::fs::write(d.join("flat.toml"), "name = \"flat\"\nobstacles = []\n").unwrap();
    let o = tbus(
        &[
            "mbs",
            "--model",
            "mass.toml",
            "--track",
            "flat.toml",
            "--t-end",
            "3",
            "--out",
            "m.csv",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(d.join("m.csv")).unwrap();
    let z = column(&text, "q.heave.z");
    let f = column(&text, "tyre.force");
    let contact = column(&text, "tyre.contact");
    let static_deflection = 500.0 * 9.81 / 1.0e6;
    let z_end = *z.last().unwrap();
    // ζ = 3000 / (2·√(1e6·500)) = 0.067 at 7.1 Hz: after 3 s the transient is
    // e^{-8.9} of the 4.9 mm, so 1e-5 m is a safe bound.
    assert!((z_end + static_deflection).abs() < 1e-5, "z(3 s) = {z_end}");
    assert!(
        z.iter().all(|z| *z > -2.0 * static_deflection - 1e-9),
        "fell through"
    );
    assert!(contact.iter().all(|c| (*c - 1.0).abs() < 1e-12));
    // The force reported is the applied one, never above twice the weight (the
    // peak of a step response from rest) and the weight at the end.
    let w = 500.0 * 9.81;
    assert!(
        f.iter().all(|x| *x >= 0.0 && *x <= 2.0 * w + 1e-6),
        "forces {:?}",
        f.iter().copied().fold(0.0, f64::max)
    );
    assert!((f.last().unwrap() - w).abs() < 1e-3 * w);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn an_obstacle_higher_than_the_tyres_is_refused_and_a_face_warns() {
    let d = temp_dir("step");
    let step = |h: f64| {
        format!(
            "name = \"step\"\n[[obstacles]]\nx = 5.0\nlateral = \"both\"\ntype = \"step\"\nheight = {h}\nchamfer = 0.0\n"
        )
    };
    std::fs::write(d.join("big.toml"), step(10.0)).unwrap();
    let o = tbus(&["mbs", "--track", "big.toml", "--out", "x.csv"], &d);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.starts_with("tbus: error:") && e.trim_end().lines().count() == 1,
        "{e}"
    );
    assert!(e.contains("tyre") && e.contains("radius"), "{e}");
    assert!(!d.join("x.csv").exists());
    std::fs::write(d.join("kerb.toml"), step(0.1)).unwrap();
    let o = tbus(
        &[
            "linear",
            "--track",
            "kerb.toml",
            "--sample-rate",
            "100",
            "--out",
            "x.csv",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("tbus: warning:") && stderr(&o).contains("vertical face"));
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn unreached_obstacles_and_coarse_sampling_warn_into_the_report() {
    let d = temp_dir("unreached");
    std::fs::write(
        d.join("t.toml"),
        "name = \"odd\"\n\
         [[obstacles]]\nx = 10.0\nlateral = \"both\"\ntype = \"haversine\"\nheight = 0.02\nlength = 1.0\n\
         [[obstacles]]\nx = 12.0\nlateral = { y_min = 5.0, y_max = 6.0 }\ntype = \"haversine\"\nheight = 0.02\nlength = 1.0\n\
         [[obstacles]]\nx = 14.0\nlateral = \"both\"\ntype = \"waviness\"\namplitude = 0.002\nwavelength = 0.2\nlength = 2.0\n",
    )
    .unwrap();
    let o = tbus(
        &[
            "study",
            "--track",
            "t.toml",
            "--sample-rate",
            "100",
            "--out",
            "s",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("s/report.json")).unwrap()).unwrap();
    let warnings: Vec<&str> = report["warnings"]
        .as_array()
        .expect("warnings")
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("obstacle 1") && w.contains("lateral")),
        "{warnings:?}"
    );
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("obstacle 2") && w.contains("samples per period")),
        "{warnings:?}"
    );
    // Another track than the paper's: its verdicts are not applied.
    for c in report["conclusions"].as_array().unwrap() {
        assert_eq!(c["verdict"], "undetermined");
        assert!(c["holds"].is_null());
        assert!(c["reason"].as_str().unwrap().contains("obstacle track"));
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn the_default_end_time_follows_the_track_and_a_short_run_leaves_verdicts_undetermined() {
    let d = temp_dir("t-end");
    // At 20 km/h the rear axle leaves the last obstacle at (50.25 m + wheelbase) /
    // 5.56 m/s ≈ 10.2 s: the default end time is ⌈10.2 + 3.5⌉ = 14 s, and every
    // verdict is decided.
    let o = tbus(
        &[
            "study",
            "--speed",
            "20",
            "--sample-rate",
            "200",
            "--out",
            "a",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("a/report.json")).unwrap()).unwrap();
    assert!((r["scenario"]["t_end_s"].as_f64().unwrap() - 14.0).abs() < 1e-9);
    assert!(
        r["conclusions"]
            .as_array()
            .unwrap()
            .iter()
            .all(|c| c["holds"].is_boolean())
    );
    // With the old fixed 9 s the rear axle is still on the track: undetermined,
    // with the reason, not "does not hold" with no numbers.
    let o = tbus(
        &[
            "study",
            "--speed",
            "20",
            "--t-end",
            "9",
            "--sample-rate",
            "200",
            "--out",
            "b",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("b/report.json")).unwrap()).unwrap();
    for c in r["conclusions"].as_array().unwrap() {
        assert_eq!(c["verdict"], "undetermined", "{c}");
        assert!(
            c["reason"]
                .as_str()
                .unwrap()
                .contains("before the last tyre leaves")
        );
    }
    // A grid of fewer than three samples is refused.
    let o = tbus(&["linear", "--t-end", "0.001", "--out", "x.csv"], &d);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--t-end"), "{}", stderr(&o));
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_road_profile_shorter_than_the_run_warns_where_it_ends() {
    // A 30 m class C road from x = 3 m; at 40 km/h for 9 s the front axle covers
    // 100 m, so the road ends (x = 33 m) long before the run does. The same road
    // followed by a step (a discrete obstacle after it) is not a profile ending.
    let d = temp_dir("profile-end");
    let road = "name = \"short\"\n[[obstacles]]\nx = 3.0\nlateral = \"both\"\ntype = \"random-iso8608\"\nclass = \"C\"\nlength = 30.0\nseed = 4\nfade = 2.0\n";
    std::fs::write(d.join("short.toml"), road).unwrap();
    let o = tbus(
        &[
            "linear",
            "--track",
            "short.toml",
            "--t-end",
            "9",
            "--out",
            "x.csv",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("tbus: warning:") && e.contains("road profile ends at x = 33.00 m"),
        "{e}"
    );
    let with_step = format!(
        "{road}[[obstacles]]\nx = 80.0\nlateral = \"both\"\ntype = \"step\"\nheight = 0.01\nchamfer = 0.01\n"
    );
    std::fs::write(d.join("step.toml"), with_step).unwrap();
    let o = tbus(
        &[
            "linear",
            "--track",
            "step.toml",
            "--t-end",
            "9",
            "--out",
            "y.csv",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("road profile ends"), "{}", stderr(&o));
    std::fs::remove_dir_all(&d).ok();
}
