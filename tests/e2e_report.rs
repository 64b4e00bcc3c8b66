//! End-to-end test of `tbus report RUN_DIR`: the page rebuilt from a study's
//! files carries the CSV values and the poses, and bad input gives one-line
//! errors. Runs the `tbus` binary as a user would.

use std::path::Path;

mod common;
use common::{column, fresh_dir, stderr, tbus};

const QUICK: [&str; 4] = ["--t-end", "2", "--sample-rate", "200"];

/// The JSON data block of a report.html.
fn page_data(html: &str) -> serde_json::Value {
    let tag = r#"id="tbus-data">"#;
    let start = html.find(tag).expect("data block") + tag.len();
    let end = start
        + html[start..]
            .find("</script>")
            .expect("end of the data block");
    serde_json::from_str(&html[start..end].replace("<\\/", "</")).expect("JSON")
}

/// Page and CSV values agree exactly: both are shortest round-trip decimals of
/// the same f64. serde_json's default float parser is not correctly rounded
/// (it may land an ulp or two off), so the page's numbers are read here from
/// their text with Rust's correctly rounded `str::parse`, like the CSV's, and
/// compared bit for bit (exactness is the property under test).
fn same(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits()
}

/// The text of the JSON array that starts at `text[at..]` (`[` … matching `]`).
fn array_text(text: &str, at: usize) -> &str {
    let mut depth = 0;
    for (i, ch) in text[at..].char_indices() {
        match ch {
            '[' => depth += 1,
            ']' => {
                depth -= 1;
                if depth == 0 {
                    return &text[at..at + i + 1];
                }
            }
            _ => {}
        }
    }
    panic!("unterminated array")
}

fn numbers(a: &str) -> Vec<f64> {
    a.trim_matches(|c| c == '[' || c == ']')
        .split(',')
        .filter(|s| !s.is_empty())
        .map(|s| {
            if s == "null" {
                f64::NAN
            } else {
                s.parse().unwrap()
            }
        })
        .collect()
}

/// Chart `id`'s `x` and `y` arrays, read from the page's text.
fn raw_xy(block: &str, id: &str) -> (Vec<f64>, Vec<Vec<f64>>) {
    let at = block.find(&format!(r#""id":"{id}""#)).expect("chart");
    let x = at + block[at..].find(r#""x":["#).unwrap() + 4;
    let y = at + block[at..].find(r#""y":[["#).unwrap() + 4;
    let ys = array_text(block, y);
    let inner = &ys[1..ys.len() - 1];
    (
        numbers(array_text(block, x)),
        inner.split("],[").map(numbers).collect(),
    )
}

fn one_line_error(o: &std::process::Output) -> String {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(1), "status, stderr: {err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(lines[0].starts_with("tbus: error: "), "{err}");
    lines[0].to_string()
}

#[test]
fn tbus_report_rebuilds_the_page_from_the_run_directory() {
    let d = fresh_dir("e2e-report", "rebuild");
    let mut a = vec!["study", "--out", "o"];
    a.extend(QUICK);
    let o = tbus(&a, &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let run = d.join("o");
    assert!(run.join("poses.csv").is_file());
    std::fs::remove_file(run.join("report.html")).unwrap();
    let mut a = vec!["report", "o"];
    a.extend(QUICK);
    let o = tbus(&a, &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(run.join("report.html")).expect("report.html rebuilt");
    let data = page_data(&html);
    let block = {
        let tag = r#"id="tbus-data">"#;
        let start = html.find(tag).unwrap() + tag.len();
        &html[start..start + html[start..].find("</script>").unwrap()]
    };
    let mut csv = std::collections::BTreeMap::new();
    let mut read = |f: &str| -> String {
        csv.entry(f.to_string())
            .or_insert_with(|| std::fs::read_to_string(run.join(f)).unwrap())
            .clone()
    };
    let mut compared = 0;
    for c in data["charts"].as_array().unwrap() {
        let group = c["group"].as_str().unwrap();
        if group == "psd" || group == "frf" {
            continue;
        }
        let idx: Vec<usize> = c["idx"]
            .as_array()
            .unwrap()
            .iter()
            .map(|i| i.as_u64().unwrap() as usize)
            .collect();
        assert!(!idx.is_empty(), "{}", c["id"]);
        let (x, y) = raw_xy(block, c["id"].as_str().unwrap());
        let text = read(c["file"].as_str().unwrap());
        let t = column(&text, "t");
        assert_eq!(x.len(), idx.len());
        for (j, &i) in idx.iter().enumerate() {
            assert!(same(x[j], t[i]), "{} t[{i}]", c["id"]);
        }
        for (k, s) in c["series"].as_array().unwrap().iter().enumerate() {
            let text = read(s["file"].as_str().unwrap());
            let v = column(&text, s["column"].as_str().unwrap());
            for (j, &i) in idx.iter().enumerate() {
                let p = y[k][j];
                assert!(
                    same(p, v[i]),
                    "{} {}[{i}]: {p} vs {}",
                    c["id"],
                    s["column"],
                    v[i]
                );
                compared += 1;
            }
        }
    }
    assert!(compared > 10_000, "{compared} samples compared");
    // The 3D view's poses are poses.csv's.
    let poses = read("poses.csv");
    let m = &data["motion"];
    for name in [
        "body_car_body_z",
        "body_driver_seat_z",
        "body_front_half_axle_left_rx",
    ] {
        let want = column(&poses, name);
        let at = block.find(&format!(r#""{name}":["#)).expect(name) + name.len() + 3;
        let got = numbers(array_text(block, at));
        assert_eq!(m["poses"][name].as_array().expect(name).len(), want.len());
        assert_eq!(got.len(), want.len(), "{name}");
        for (g, w) in got.iter().zip(&want) {
            assert!(same(*g, *w), "{name}: {g} vs {w}");
        }
    }
    // Frames at 100 Hz of a 200 Hz run: every second row, 2 s → 201 frames.
    assert_eq!(m["t"].as_array().unwrap().len(), 201);
    // FRF plots are there (derived, not in any CSV).
    assert!(
        data["charts"]
            .as_array()
            .unwrap()
            .iter()
            .any(|c| c["id"] == "frf_z")
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn tbus_report_of_a_missing_or_empty_directory_is_a_one_line_error() {
    let d = fresh_dir("e2e-report", "bad");
    let e = one_line_error(&tbus(&["report", "nowhere"], &d));
    assert!(e.contains("nowhere"), "{e}");
    std::fs::create_dir_all(d.join("empty")).unwrap();
    let e = one_line_error(&tbus(&["report", "empty"], &d));
    assert!(e.contains("report.json"), "{e}");
    // A report.json but no CSVs.
    std::fs::create_dir_all(d.join("nocsv")).unwrap();
    std::fs::write(d.join("nocsv/report.json"), "{}").unwrap();
    let e = one_line_error(&tbus(&["report", "nocsv"], &d));
    assert!(e.contains("linear.csv"), "{e}");
    assert!(!Path::new(&d.join("nocsv/report.html")).exists());
    std::fs::remove_dir_all(&d).ok();
}
