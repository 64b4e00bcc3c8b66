//! End-to-end tests of `tbus uncertainty` (issue #17): a small study writes its
//! files, its fractions lie in [0, 1] and agree with its own samples, the seed
//! makes it reproducible, and bad input is one line naming the item.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{files_in, fresh_dir, stderr, tbus};

fn dir(name: &str) -> PathBuf {
    fresh_dir("uncertainty", name)
}

fn ok(o: &Output) {
    assert!(o.status.success(), "tbus failed: {}", stderr(o));
}

fn one_line_error(o: &Output) -> String {
    assert!(!o.status.success(), "expected a failure");
    let e = stderr(o);
    assert_eq!(e.trim_end().lines().count(), 1, "one line: {e}");
    assert!(e.starts_with("tbus: error:"), "{e}");
    e
}

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).expect("report.json")).expect("JSON")
}

/// `samples.csv` without its provenance comment.
fn rows(p: &Path) -> String {
    std::fs::read_to_string(p)
        .expect("samples.csv")
        .lines()
        .filter(|l| !l.starts_with('#'))
        .collect::<Vec<_>>()
        .join("\n")
}

const VEHICLE: &str = include_str!("../fixtures/vehicles/skoda-21tr/vehicle.toml");

#[test]
fn a_linear_study_writes_its_files_and_repeats_with_its_seed() {
    let d = dir("linear");
    let args = |out: &str| {
        vec![
            "uncertainty".to_string(),
            "--samples".into(),
            "12".into(),
            "--models".into(),
            "linear".into(),
            "--seed".into(),
            "5".into(),
            "--out".into(),
            out.into(),
        ]
    };
    let a: Vec<String> = args("a");
    let o = tbus(&a.iter().map(String::as_str).collect::<Vec<_>>(), &d);
    ok(&o);
    let files = files_in(&d.join("a"));
    for f in [
        "report.md",
        "report.json",
        "samples.csv",
        "hist_z_linear_max_abs.svg",
    ] {
        assert!(files.contains(&f.to_string()), "{f} in {files:?}");
    }
    let r = json(&d.join("a/report.json"));
    assert_eq!(r["runs"], 12);
    for m in r["metrics"].as_array().unwrap() {
        // Quantiles are order statistics: non-decreasing, inside [min, max].
        let q: Vec<f64> = m["quantiles"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let (lo, hi) = (m["min"].as_f64().unwrap(), m["max"].as_f64().unwrap());
        assert!(
            q.windows(2).all(|w| w[0] <= w[1]) && lo <= q[0] && q[4] <= hi,
            "{m}"
        );
        assert_eq!(
            m["count"].as_u64().unwrap() + m["missing"].as_u64().unwrap(),
            12
        );
    }
    // The body peak of a 7-DOF vehicle on the paper's track is millimetres.
    let z = r["metrics"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["name"] == "z.linear_max_abs")
        .unwrap();
    assert!(
        (1e-3..5e-2).contains(&z["quantiles"][2].as_f64().unwrap()),
        "{z}"
    );
    let b: Vec<String> = args("b");
    ok(&tbus(&b.iter().map(String::as_str).collect::<Vec<_>>(), &d));
    assert_eq!(
        rows(&d.join("a/samples.csv")),
        rows(&d.join("b/samples.csv"))
    );
    let mut c: Vec<String> = args("c");
    c[6] = "6".into();
    ok(&tbus(&c.iter().map(String::as_str).collect::<Vec<_>>(), &d));
    assert_ne!(
        rows(&d.join("a/samples.csv")),
        rows(&d.join("c/samples.csv"))
    );
}

#[test]
fn sobol_indices_of_the_linear_model_are_fractions_of_variance() {
    let d = dir("sobol");
    let o = tbus(
        &[
            "uncertainty",
            "--samples",
            "16",
            "--models",
            "linear",
            "--sampling",
            "sobol",
            "--sobol-indices",
            "--bootstrap",
            "50",
            "--out",
            "s",
        ],
        &d,
    );
    ok(&o);
    let r = json(&d.join("s/report.json"));
    let k = r["parameters"].as_array().unwrap().len();
    assert_eq!(r["runs"].as_u64().unwrap() as usize, 16 * (k + 2));
    let z = r["metrics"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["name"] == "z.linear_max_abs")
        .unwrap();
    let mut sum_total = 0.0;
    for p in z["drivers"]["parameters"].as_array().unwrap() {
        let t = &p["total"];
        let (v, lo, hi) = (
            t["value"].as_f64().unwrap(),
            t["lo"].as_f64().unwrap(),
            t["hi"].as_f64().unwrap(),
        );
        // Jansen's total index is a mean of squares: never negative; at 16 rows it
        // can exceed 1 by its sampling error, so 2 bounds it generously.
        assert!((0.0..2.0).contains(&v) && lo <= v && v <= hi, "{p}");
        sum_total += v;
    }
    // Σ ST ≥ 1 for any model (equality when additive), up to the estimator's
    // error at 16 rows (0.5).
    assert!(sum_total > 0.5, "Σ ST = {sum_total}");
    // The damper level moves the body peak of a linear model: it has a total index.
    assert!(
        z["drivers"]["mainly"]
            .as_array()
            .unwrap()
            .iter()
            .any(|m| m == "damper_level"),
        "{z}"
    );
}

#[test]
fn a_two_model_study_reports_fractions_that_match_its_samples() {
    let d = dir("both");
    let o = tbus(
        &["uncertainty", "--samples", "2", "--seed", "3", "--out", "u"],
        &d,
    );
    ok(&o);
    let r = json(&d.join("u/report.json"));
    let failed = r["failed"].as_array().unwrap().len();
    let conclusions = r["conclusions"].as_array().unwrap();
    assert_eq!(conclusions.len(), 4);
    let csv = rows(&d.join("u/samples.csv"));
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for (k, c) in conclusions.iter().enumerate() {
        let decided = c["decided"].as_u64().unwrap() as usize;
        assert!(decided + c["undetermined"].as_u64().unwrap() as usize + failed <= 2);
        if let Some(p) = c["fraction"].as_f64() {
            assert!((0.0..=1.0).contains(&p));
            let iv = c["interval"].as_array().unwrap();
            let (lo, hi) = (iv[0].as_f64().unwrap(), iv[1].as_f64().unwrap());
            assert!(0.0 <= lo && lo <= p && p <= hi && hi <= 1.0, "{c}");
            // The fraction is the share of 1s in the sample's column.
            let col = header
                .iter()
                .position(|h| *h == format!("conclusion_{}", k + 1))
                .unwrap();
            let ones = csv
                .lines()
                .skip(1)
                .filter(|l| l.split(',').nth(col) == Some("1"))
                .count();
            assert!((p - ones as f64 / decided as f64).abs() < 1e-12);
            // A verdict the same in every vehicle: the Wilson bound at 0 (or n)
            // is exactly 0 (or 1), and the report names the criterion that
            // decides it: one that fails in at least one vehicle, by a negative
            // margin (a conjunction that fails everywhere may fail on different
            // criteria in different vehicles), or, when it holds everywhere, one
            // that passes in every vehicle (each criterion of a conjunction must).
            if ones == 0 || ones == decided {
                let m = &c["margin"];
                assert!(m.is_object(), "no margin for a constant verdict: {c}");
                let of = m["of"].as_u64().unwrap() as usize;
                let fails = m["fails"].as_u64().unwrap() as usize;
                let mr: Vec<f64> = m["margin_range"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect();
                if ones == 0 {
                    assert_eq!(lo.to_bits(), 0.0_f64.to_bits(), "{c}");
                    assert!(fails >= 1 && fails <= of && mr[0] < 0.0, "{m}");
                } else {
                    assert_eq!(hi.to_bits(), 1.0_f64.to_bits(), "{c}");
                    assert!(fails == 0 && mr[0] > 0.0, "{m}");
                }
            }
        }
    }
    // The linear control sample: 10 linear vehicles per vehicle by default.
    assert_eq!(r["control_samples"].as_u64(), Some(20));
    let md = std::fs::read_to_string(d.join("u/report.md")).unwrap();
    assert!(md.contains("## Cost"), "{md}");
    assert!(
        md.contains("conclusion 4") && md.contains("% of plausible vehicles"),
        "{md}"
    );
}

#[test]
fn bad_input_is_one_line_naming_the_item() {
    let d = dir("bad");
    let e = one_line_error(&tbus(
        &[
            "uncertainty",
            "--samples",
            "4",
            "--sobol-indices",
            "--models",
            "linear",
        ],
        &d,
    ));
    assert!(e.contains("--samples") && e.contains("too few"), "{e}");
    let e = one_line_error(&tbus(&["uncertainty", "--samples", "0"], &d));
    assert!(e.contains("--samples"), "{e}");
    let e = one_line_error(&tbus(
        &[
            "uncertainty",
            "--rankings",
            "--models",
            "linear",
            "--samples",
            "2",
        ],
        &d,
    ));
    assert!(e.contains("--rankings"), "{e}");

    let entry = |body: &str| format!("{VEHICLE}\n[[uncertainty]]\n{body}\n");
    std::fs::write(
        d.join("public.toml"),
        entry("name = \"wb\"\nkind = \"factor\"\npaths = [\"facts.wheelbase\"]\ndistribution = \"uniform\"\nmin = 0.99\nmax = 1.01\nreason = \"test\""),
    )
    .unwrap();
    let e = one_line_error(&tbus(
        &[
            "uncertainty",
            "--vehicle",
            "public.toml",
            "--models",
            "linear",
            "--samples",
            "2",
        ],
        &d,
    ));
    assert!(
        e.contains("uncertainty[wb]")
            && e.contains("facts.wheelbase")
            && e.contains("--vary-public"),
        "{e}"
    );
    std::fs::write(
        d.join("negative.toml"),
        entry("name = \"soft\"\nkind = \"value\"\npaths = [\"bushings[0].stiffness\"]\ndistribution = \"uniform\"\nmin = -1.0e6\nmax = 1.0e7\nreason = \"test\""),
    )
    .unwrap();
    let e = one_line_error(&tbus(
        &[
            "uncertainty",
            "--vehicle",
            "negative.toml",
            "--models",
            "linear",
            "--samples",
            "2",
        ],
        &d,
    ));
    assert!(
        e.contains("uncertainty[soft]") && e.contains("bushings") && e.contains("stiffness"),
        "{e}"
    );
    std::fs::write(
        d.join("gap.toml"),
        entry("name = \"gap\"\nkind = \"value\"\npaths = [\"air_spring_stops.rebound_at\"]\ndistribution = \"uniform\"\nmin = -0.01\nmax = 0.05\nreason = \"test\""),
    )
    .unwrap();
    let e = one_line_error(&tbus(
        &[
            "uncertainty",
            "--vehicle",
            "gap.toml",
            "--models",
            "linear",
            "--samples",
            "2",
        ],
        &d,
    ));
    assert!(
        e.contains("uncertainty[gap]") && e.contains("rebound_at"),
        "{e}"
    );
    // No entries at all: nothing to sample.
    let bare = &VEHICLE[..VEHICLE.find("[[uncertainty]]").unwrap()];
    std::fs::write(d.join("bare.toml"), bare).unwrap();
    let e = one_line_error(&tbus(
        &[
            "uncertainty",
            "--vehicle",
            "bare.toml",
            "--models",
            "linear",
            "--samples",
            "2",
        ],
        &d,
    ));
    assert!(e.contains("[[uncertainty]]"), "{e}");
}
