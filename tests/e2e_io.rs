//! End-to-end tests of what `tbus` leaves on disk and prints: outputs published
//! whole, refused output paths, interrupts, concurrent runs, sweeps, provenance,
//! closed pipes and one-line errors. They run the `tbus` binary as a user would.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

mod common;
use common::{bin, files_in, fresh_dir, stderr, tbus};

fn temp_dir(name: &str) -> PathBuf {
    fresh_dir("e2e-io", name)
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The run failed with status 1 and exactly one `tbus: error:` line, as the last
/// line of stderr (warnings of the run, one line each, may come before it).
fn one_line_error(o: &Output) -> String {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(1), "status, stderr: {err}");
    let lines: Vec<&str> = err.lines().collect();
    let (last, before) = lines.split_last().expect("an error line");
    assert!(
        before.iter().all(|l| l.starts_with("tbus: warning: ")),
        "one error line after warnings only: {err:?}"
    );
    assert!(last.starts_with("tbus: error: "), "{err}");
    last.to_string()
}

const QUICK: [&str; 4] = ["--t-end", "1", "--sample-rate", "100"];

fn study(out: &str, extra: &[&str]) -> Vec<String> {
    let mut a = vec!["study", "--out", out];
    a.extend(QUICK);
    a.extend(extra);
    a.into_iter().map(String::from).collect()
}

fn args(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

#[cfg(unix)]
fn interrupt(pid: u32) {
    let _ = Command::new("kill")
        .args(["-INT", &pid.to_string()])
        .status();
}

#[test]
fn out_naming_an_input_a_device_or_a_missing_chain_is_refused() {
    let d = temp_dir("refuse");
    let vehicle = root().join("fixtures/vehicles/skoda-21tr/vehicle.toml");
    std::fs::copy(&vehicle, d.join("v.toml")).unwrap();
    let before = std::fs::read(d.join("v.toml")).unwrap();
    let o = tbus(&["linear", "--vehicle", "v.toml", "--out", "v.toml"], &d);
    let e = one_line_error(&o);
    assert!(e.contains("input file"), "{e}");
    assert_eq!(
        std::fs::read(d.join("v.toml")).unwrap(),
        before,
        "vehicle file untouched"
    );

    #[cfg(unix)]
    {
        let e = one_line_error(&tbus(&["linear", "--out", "/dev/null"], &d));
        assert!(e.contains("not a regular file"), "{e}");
    }
    let e = one_line_error(&tbus(&["linear", "--out", "a/b/c.csv"], &d));
    assert!(e.contains("does not exist"), "{e}");
    assert!(!d.join("a").exists(), "no mkdir -p");
    // Only the last missing directory is created.
    let mut a = vec!["linear", "--out", "new/l.csv"];
    a.extend(QUICK);
    let o = tbus(&a, &d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("new/l.csv").is_file());
    assert!(
        stderr(&o).contains("created the directory new"),
        "says so: {}",
        stderr(&o)
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_study_replaces_its_directory_whole_and_refuses_foreign_files() {
    let d = temp_dir("whole");
    let o = tbus(&args(&study("o", &[])), &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let first = files_in(&d.join("o"));
    assert_eq!(first.len(), 16, "{first:?}");
    // A second run at another speed replaces every file.
    let o = tbus(&args(&study("o", &["--speed", "30"])), &d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(files_in(&d.join("o")), first);
    assert_eq!(files_in(&d), vec!["o"], "no temporaries beside it");
    let report = std::fs::read_to_string(d.join("o/report.json")).unwrap();
    assert!(report.contains("\"speed_kmh\": 30"), "new report");
    // A directory holding someone else's file is not replaced.
    std::fs::create_dir(d.join("mine")).unwrap();
    std::fs::write(d.join("mine/notes.txt"), "keep me").unwrap();
    let e = one_line_error(&tbus(&args(&study("mine", &[])), &d));
    assert!(e.contains("notes.txt"), "{e}");
    assert_eq!(files_in(&d.join("mine")), vec!["notes.txt"]);
    std::fs::remove_dir_all(&d).ok();
}

#[cfg(unix)]
#[test]
fn an_interrupted_study_leaves_the_old_set_and_no_temporaries() {
    let d = temp_dir("sigint");
    let o = tbus(&args(&study("o", &[])), &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut old = std::fs::read(d.join("o/report.json")).unwrap();
    // Interrupt runs at several moments (the run takes about 0.3 s in release):
    // whatever the moment, `o` holds one complete set and nothing else is left.
    for delay_ms in [20u64, 100, 200, 300] {
        let child = bin()
            .args(args(&study("o", &["--speed", "30"])))
            .current_dir(&d)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(delay_ms));
        interrupt(child.id());
        let out = child.wait_with_output().unwrap();
        assert!(
            out.status.success() || out.status.code() == Some(130),
            "{:?}: {}",
            out.status,
            stderr(&out)
        );
        assert_eq!(files_in(&d), vec!["o"], "after {delay_ms} ms");
        assert_eq!(files_in(&d.join("o")).len(), 16);
        let report = std::fs::read(d.join("o/report.json")).unwrap();
        // Interrupted during the publication, the run finishes it first: then the
        // new complete set is there (a whole report of this run), else the old one.
        let new_whole = serde_json::from_slice::<serde_json::Value>(&report)
            .is_ok_and(|r| r["scenario"]["speed_kmh"] == 30.0);
        assert!(
            report == old || new_whole,
            "after {delay_ms} ms: neither the old nor a whole new report"
        );
        if out.status.success() {
            assert!(new_whole);
        }
        old = report;
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn two_studies_into_one_directory_never_mix() {
    let d = temp_dir("two");
    let spawn = |speed: &str| {
        bin()
            .args(args(&study("o", &["--speed", speed])))
            .current_dir(&d)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let a = spawn("30");
    let b = spawn("50");
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    let ok = [&a, &b].iter().filter(|o| o.status.success()).count();
    assert!(ok >= 1, "{} / {}", stderr(&a), stderr(&b));
    for o in [&a, &b] {
        if !o.status.success() {
            let e = one_line_error(o);
            assert!(e.contains("another tbus run"), "{e}");
        }
    }
    // One complete set: both CSVs and the report from the same run.
    let report = std::fs::read_to_string(d.join("o/report.json")).unwrap();
    let speed = if report.contains("\"speed_kmh\": 30") {
        30.0
    } else {
        50.0
    };
    assert!(report.contains(&format!("\"speed_kmh\": {speed}")));
    assert_eq!(files_in(&d.join("o")).len(), 16);
    assert_eq!(files_in(&d), vec!["o"]);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_track_csv_is_found_beside_the_track_file() {
    let mut a = vec![
        "--track",
        "fixtures/tracks/all-shapes.toml",
        "excitation",
        "--out",
    ];
    let d = temp_dir("track");
    let out = d.join("e.csv");
    let out_s = out.to_string_lossy().into_owned();
    a.push(&out_s);
    a.extend(QUICK);
    let o = tbus(&a, &root());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.is_file());
    std::fs::remove_dir_all(&d).ok();
}

fn sweep_args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec!["sweep", "--models", "linear", "--out", out];
    a.extend(QUICK);
    a.extend(extra);
    a
}

/// The data rows of a sweep file (comment and header lines left out).
fn sweep_rows(text: &str) -> Vec<String> {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(String::from)
        .collect()
}

#[test]
fn a_sweep_keeps_grid_order_reports_failed_points_and_repeats_byte_for_byte() {
    let d = temp_dir("sweep-order");
    let a = sweep_args(
        "s.csv",
        &[
            "--speeds",
            "50,30,40",
            "--param",
            "bodies.car_body.mass=-1,8252",
            "--jobs",
            "3",
        ],
    );
    let o = tbus(&a, &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let first = std::fs::read(d.join("s.csv")).unwrap();
    let text = String::from_utf8(first.clone()).unwrap();
    let header = text.lines().find(|l| !l.starts_with('#')).unwrap();
    assert!(
        header.contains(",model,status,") && header.ends_with(",message"),
        "{header}"
    );
    let rows = sweep_rows(&text);
    assert_eq!(rows.len(), 6, "3 speeds × 2 masses");
    for (k, r) in rows.iter().enumerate() {
        assert!(r.starts_with(&format!("{k},")), "grid order: {r}");
        let f: Vec<&str> = r.split(',').collect();
        if f[2] == "-1" {
            assert_eq!(f[4], "error", "{r}");
            assert!(
                r.contains("bodies.car_body.mass"),
                "message names the field: {r}"
            );
        } else {
            assert_eq!(f[4], "ok", "{r}");
        }
    }
    let o = tbus(&a, &d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(d.join("s.csv")).unwrap(),
        first,
        "byte-identical"
    );
    assert_eq!(files_in(&d), vec!["s.csv"]);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn resume_skips_the_points_already_done() {
    let d = temp_dir("sweep-resume");
    let a = sweep_args("s.csv", &["--speeds", "30,40,50"]);
    let o = tbus(&a, &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(d.join("s.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let h = lines.iter().position(|l| !l.starts_with('#')).unwrap();
    // Keep two finished rows, one of them marked so that a recomputation shows.
    lines[h + 1] = lines[h + 1].replacen(",ok,", ",ok,12345,", 1);
    let partial = lines[..h + 3].join("\n") + "\n";
    std::fs::write(d.join("s.csv.partial"), &partial).unwrap();
    std::fs::remove_file(d.join("s.csv")).unwrap();
    let mut r = a.clone();
    r.push("--resume");
    let o = tbus(&r, &d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("2 resumed"));
    let rows = sweep_rows(&std::fs::read_to_string(d.join("s.csv")).unwrap());
    assert_eq!(rows.len(), 3);
    assert!(
        rows[0].contains(",ok,12345,"),
        "row 0 was not recomputed: {}",
        rows[0]
    );
    assert_eq!(files_in(&d), vec!["s.csv"], "the partial file is gone");
    std::fs::remove_dir_all(&d).ok();
}

#[cfg(unix)]
#[test]
fn an_interrupted_sweep_says_how_many_rows_it_kept_and_where() {
    let d = temp_dir("sweep-int");
    let speeds: Vec<String> = (0..400)
        .map(|i| format!("{}", 20.0 + 0.1 * i as f64))
        .collect();
    let speeds = speeds.join(",");
    let child = bin()
        .args(sweep_args("s.csv", &["--speeds", &speeds, "--jobs", "1"]))
        .current_dir(&d)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(700));
    interrupt(child.id());
    let out = child.wait_with_output().unwrap();
    let err = stderr(&out);
    if out.status.success() {
        // The machine was fast enough to finish: nothing to check of the interrupt.
        assert_eq!(files_in(&d), vec!["s.csv"]);
    } else {
        assert_eq!(out.status.code(), Some(130), "{err}");
        let line = err.lines().find(|l| l.contains("kept")).expect(&err);
        let n: usize = line
            .split("kept ")
            .nth(1)
            .and_then(|s| s.split(' ').next())
            .and_then(|s| s.parse().ok())
            .expect(line);
        assert!(
            line.contains("s.csv.partial") && line.contains("--resume"),
            "{line}"
        );
        let kept = std::fs::read_to_string(d.join("s.csv.partial")).unwrap();
        assert_eq!(sweep_rows(&kept).len(), n, "{line}");
        assert_eq!(files_in(&d), vec!["s.csv.partial"], "no temporary left");
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn jobs_are_capped_and_the_help_example_runs() {
    let d = temp_dir("sweep-help");
    let help = tbus(&["help", "sweep"], &d);
    let help = String::from_utf8_lossy(&help.stdout).into_owned();
    let example = help
        .split("e.g.")
        .nth(1)
        .and_then(|s| s.split('`').nth(1))
        .expect(&help)
        .to_string();
    let o = tbus(
        &sweep_args("s.csv", &["--param", &example, "--jobs", "100000"]),
        &d,
    );
    assert!(o.status.success(), "{example}: {}", stderr(&o));
    assert!(stderr(&o).contains("capped at"), "{}", stderr(&o));
    let rows = sweep_rows(&std::fs::read_to_string(d.join("s.csv")).unwrap());
    assert!(
        rows.len() >= 2 && rows.iter().all(|r| r.contains(",ok,")),
        "{rows:?}"
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn two_sweeps_into_one_file_never_mix() {
    let d = temp_dir("sweep-two");
    let spawn = |speeds: &'static str| {
        bin()
            .args(sweep_args("s.csv", &["--speeds", speeds]))
            .current_dir(&d)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let a = spawn("30,31,32,33,34,35");
    let b = spawn("60,61,62,63,64,65");
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    assert!(a.status.success() || b.status.success());
    for o in [&a, &b] {
        if !o.status.success() {
            assert!(one_line_error(o).contains("another tbus run"));
        }
    }
    let rows = sweep_rows(&std::fs::read_to_string(d.join("s.csv")).unwrap());
    assert_eq!(rows.len(), 6);
    let tens: Vec<&str> = rows
        .iter()
        .map(|r| &r.split(',').nth(1).unwrap()[..1])
        .collect();
    assert!(
        tens.iter().all(|t| *t == tens[0]),
        "one run's rows: {rows:?}"
    );
    assert_eq!(files_in(&d), vec!["s.csv"]);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_closed_stdout_pipe_ends_quietly() {
    let d = temp_dir("pipe");
    let mut child = bin()
        .args(["modes"])
        .current_dir(&d)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The reader goes away before tbus writes (as `| head` does once it has enough).
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(stderr(&out), "", "no panic message");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn argument_errors_are_one_line_with_status_1() {
    let d = temp_dir("clap");
    for (a, cause) in [
        (vec!["--speed", "abc"], "--speed"),
        (vec!["--no-such-option"], "--no-such-option"),
        (vec!["sweep", "--models", "bogus"], "bogus"),
        (vec!["compare", "only-one.csv"], "<B>"),
    ] {
        let e = one_line_error(&tbus(&a, &d));
        assert!(e.contains(cause), "{a:?}: {e}");
    }
    let o = tbus(&["--help"], &d);
    assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).contains("Usage"));
    std::fs::remove_dir_all(&d).ok();
}

/// The provenance record of a CSV file's first line.
fn csv_provenance(text: &str) -> serde_json::Value {
    let first = text.lines().next().unwrap();
    let json = first.strip_prefix("# provenance: ").expect(first);
    serde_json::from_str(json).unwrap()
}

#[test]
fn every_result_records_what_was_run() {
    let d = temp_dir("provenance");
    let vehicle = root().join("fixtures/vehicles/skoda-21tr/vehicle.toml");
    std::fs::copy(&vehicle, d.join("v.toml")).unwrap();
    let mut a = vec!["linear", "--vehicle", "v.toml", "--out", "l.csv"];
    a.extend(QUICK);
    let o = tbus(&a, &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(d.join("l.csv")).unwrap();
    let p = csv_provenance(&text);
    assert_eq!(p["schema"], 1);
    assert_eq!(p["program"], "tbus");
    assert_eq!(p["version"], env!("CARGO_PKG_VERSION"));
    assert!(p["git_revision"].as_str().is_some_and(|r| !r.is_empty()));
    let cl: Vec<&str> = p["command_line"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap())
        .collect();
    assert_eq!(cl[1..], a[..], "the exact arguments");
    assert_eq!(p["inputs"][0]["path"], "v.toml");
    assert_eq!(
        p["embedded"][0],
        "track: the embedded ŠKODA VÝZKUM test track"
    );
    assert!(p["integrator"].is_null() && p["warnings"].as_array().is_some());
    // The digest against an independent implementation, where coreutils has one.
    if let Ok(o) = Command::new("sha256sum").arg(d.join("v.toml")).output() {
        let want = String::from_utf8_lossy(&o.stdout);
        let want = want.split_whitespace().next().unwrap_or_default();
        assert_eq!(p["inputs"][0]["sha256"], want);
    }
    // tbus's own reader skips the comment.
    let o = tbus(&["compare", "l.csv", "l.csv", "--json"], &d);
    assert!(o.status.success(), "{}", stderr(&o));

    // A sweep and a study carry the same record.
    let o = tbus(&sweep_args("s.csv", &["--vehicle", "v.toml"]), &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = csv_provenance(&std::fs::read_to_string(d.join("s.csv")).unwrap());
    assert_eq!(s["inputs"][0]["sha256"], p["inputs"][0]["sha256"]);
    let o = tbus(&args(&study("o", &["--vehicle", "v.toml"])), &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("o/report.json")).unwrap()).unwrap();
    assert_eq!(
        r["provenance"]["inputs"][0]["sha256"],
        p["inputs"][0]["sha256"]
    );
    assert_eq!(r["provenance"]["schema"], 1);
    let lin = std::fs::read_to_string(d.join("o/linear.csv")).unwrap();
    assert_eq!(
        csv_provenance(&lin)["command_line"],
        r["provenance"]["command_line"]
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_panic_in_a_model_crate_is_still_one_line() {
    // An anchor at x = -1e308 passes the data validation (it is finite) and makes a
    // NaN reach trolleybus's table lookup, which panics (reported to its owner).
    // Whatever the cause of a panic, the user gets one line and status 1.
    let d = temp_dir("panic");
    let text = std::fs::read_to_string(root().join("fixtures/vehicles/skoda-21tr/vehicle.toml"))
        .unwrap()
        .replacen(
            "upper = [-5.35, 0.56, 0.95]",
            "upper = [-1e308, 0.56, 0.95]",
            1,
        );
    std::fs::write(d.join("v.toml"), text).unwrap();
    let mut a = vec!["linear", "--vehicle", "v.toml", "--out", "l.csv"];
    a.extend(QUICK);
    let o = bin()
        .args(&a)
        .current_dir(&d)
        .env_remove("RUST_BACKTRACE")
        .output()
        .unwrap();
    if !o.status.success() {
        let e = one_line_error(&o);
        assert!(e.contains("v.toml") || e.contains("internal error"), "{e}");
    }
    assert!(!d.join("l.csv").exists() || o.status.success());
    std::fs::remove_dir_all(&d).ok();
}
