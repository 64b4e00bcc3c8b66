//! `report.html`: one self-contained page to explore a study — interactive plots
//! of every output channel of both models and the 29-body model moving in 3D.
//!
//! The page inlines everything it needs (no network): the vendored uPlot and
//! three.js builds (`crates/tbus/assets/`, see its README), the page's own script
//! and style (`assets/report.js`, `assets/report.css`) and one JSON data block
//! (`<script type="application/json" id="tbus-data">`).
//!
//! ## Data
//! * `charts`: one per plot. Each names the CSV file and column of every series
//!   (`series[s].file`, `.column`), the sample indices it keeps (`idx`, into the
//!   file's rows) and the values at those indices (`y[s]`), in SI units exactly as
//!   written to the CSV (shortest round-trip decimal on both sides, so a value
//!   read back from the page equals the CSV's). Long histories are decimated for
//!   display only: per chart, the time axis is split into [`COLUMNS`] columns and
//!   each series keeps the samples of its minimum and maximum in every column
//!   (the union over the chart's series, in time order), so every peak stays
//!   visible; the full data stay in the CSV files. `x` holds the times (s) of
//!   the kept samples, so the page's size is bounded by the number of plots
//!   times [`COLUMNS`], whatever the run's length.
//! The data are gathered row by row by [`PageRecorder`] (memory bounded
//! whatever the run's length); [`page`] writes the page from them.
//!
//! * `scene`: the 29-body model at static equilibrium, from the model itself
//!   (each body's frame `o0`, `r0` and every drawn point in body coordinates):
//!   every body as a box with the principal moments of inertia of its mass
//!   (edges `a = √(6 (I_yy + I_zz − I_xx) / m)`, …), every two-marker force
//!   element (air springs, dampers, bushings) and every tyre as a line between
//!   its markers, every joint as a dot at its point, and the road height under
//!   each tyre track.
//! * `motion`: the 3D view's frames (every [`frame_step`]-th row: at most
//!   [`FRAME_RATE`] per second and [`MAX_FRAMES`] in all): their times `t`,
//!   the paper's seven coordinates of both models and the tyres' contact flags,
//!   and `poses`, every 29-body body's pose at the frames (the study's
//!   `poses.csv`: `body_<b>_x/_y/_z` in m and Bryant angles `_rx/_ry/_rz` in rad,
//!   see `trolleybus::channels`). The 3D view moves each body by its own pose
//!   (displacements and rotations from rest × the display scale), so it shows
//!   the full 47-coordinate state; the 7-DOF ghost and the mode animation move
//!   the bodies with the carrier each hangs from by the seven coordinates.
//! * `frf` plots (`group: "frf"`, [`frf_plots`]): |H| per metre of road of φ,
//!   θ, z and the seat acceleration for both models.
//! * `modes`: both models' modes, the 7-DOF shapes and the 29-body shapes
//!   projected onto the seven coordinates, and the match by shape
//!   ([`study::match_modes`]).
//!
//! * PSD plots (`group: "psd"`) of every channel but the contact flags, both
//!   models, computed here (`ride::welch`) — derived data, not in any CSV.
//!
//! Figures 6–9 are drawn at load; the other plots when they come near the
//! viewport, which keeps the page interactive within 2 s.
//!
//! ## Test hook
//! `window.__tbus` exposes the data, `ready` and `readyAt` (ms after navigation
//! start: figures 6–9 and the 3D view drawn, every control live), `charts` (each
//! with its uPlot `u` and `canvas`, built on first access), `setTime(t)`,
//! `frameTime()` and `three.toCanvas([x, y, z])` (a world point, m, in the 3D
//! canvas's pixels); `tests/browser` uses it.

use std::fmt::Write as _;
use std::path::Path;

use serde_json::{Value, json};

use crate::error::{CliError, Result};
use crate::history::History;

/// Display columns per chart: the time axis is split into this many columns and
/// each series keeps its minimum and maximum in each (about 2 px on a 1000 px
/// wide plot, as the SVGs do with half-pixel columns).
pub const COLUMNS: usize = 1000;

/// Frames of the 3D animation per second of run (at most; fewer when the output
/// rate is lower).
pub const FRAME_RATE: f64 = 100.0;

/// At most this many 3D frames (a run longer than 20 s gets a lower frame rate),
/// so that the page (174 pose values per frame) stays small for any run length.
pub const MAX_FRAMES: usize = 2000;

const UPLOT_JS: &str = include_str!("../../assets/uPlot.iife.min.js");
const UPLOT_CSS: &str = include_str!("../../assets/uPlot.min.css");
const THREE_JS: &str = include_str!("../../assets/three.subset.min.js");
const PAGE_JS: &str = include_str!("../../assets/report.js");
const PAGE_CSS: &str = include_str!("../../assets/report.css");

/// One output file of a run: its name (`nonlinear.csv`), which model wrote it
/// and its history.
#[derive(Debug, Clone, Copy)]
pub struct RunFile<'a> {
    /// File name in the run directory.
    pub file: &'a str,
    /// `linear` or `nonlinear`.
    pub model: &'a str,
    /// The history its columns come from.
    pub history: &'a History,
    /// The columns written to it (names of `history`'s columns, in file order).
    pub names: &'a [String],
}

impl<'a> RunFile<'a> {
    /// A file holding every column of `history`.
    pub fn whole(file: &'a str, model: &'a str, history: &'a History) -> Self {
        Self {
            file,
            model,
            history,
            names: &history.names,
        }
    }

    /// Column `c`, if this file holds it.
    pub fn column(&self, c: &str) -> Option<&'a [f64]> {
        if self.names.iter().any(|n| n == c) {
            self.history.column(c)
        } else {
            None
        }
    }
}

/// Sample indices that keep, for every series, its minimum and maximum in each
/// of `columns` equal time columns of `t` (sorted, no repeats; first and last
/// sample always kept).
pub fn envelope_indices(t: &[f64], series: &[&[f64]], columns: usize) -> Vec<usize> {
    let n = t.len();
    if n <= 2 * columns.max(1) {
        return (0..n).collect();
    }
    let (t0, t1) = (t[0], t[n - 1]);
    let width = (t1 - t0) / columns as f64;
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let col = |x: f64| {
        if width > 0.0 {
            (((x - t0) / width) as usize).min(columns - 1)
        } else {
            0
        }
    };
    for v in series {
        let mut i = 0;
        while i < n {
            let c = col(t[i]);
            let (mut lo, mut hi) = (i, i);
            let mut j = i;
            while j < n && col(t[j]) == c {
                // NaN never wins a comparison; it is kept by its own column's first sample.
                if v[j] < v[lo] {
                    lo = j;
                }
                if v[j] > v[hi] {
                    hi = j;
                }
                j += 1;
            }
            keep[lo] = true;
            keep[hi] = true;
            i = j;
        }
    }
    (0..n).filter(|&i| keep[i]).collect()
}

mod recorder;
mod scene;

pub use recorder::*;
pub use scene::*;

/// The display frames of a run with output times `t`: every
/// [`frame_step`]-th row (indices into the run's rows).
pub fn frame_indices(t: road::Times<'_>) -> Vec<usize> {
    let (Some(t0), Some(t1)) = (t.first(), t.last()) else {
        return Vec::new();
    };
    (0..t.len()).step_by(frame_step(t0, t1, t.len())).collect()
}

/// Feeds the histories of `files` (one time grid) to a [`PageRecorder`] row by
/// row in lockstep, with the pose columns of the `nonlinear` history at the
/// frames when it has them.
pub fn record(files: &[RunFile<'_>]) -> PageData {
    let Some(first) = files.first() else {
        return PageData::default();
    };
    let t = &first.history.t;
    let n = t.len();
    let (t0, t1) = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(0.0),
    );
    let page_files: Vec<PageFile> = files
        .iter()
        .map(|f| PageFile::new(f.file, f.model, f.names))
        .collect();
    let mut rec = PageRecorder::new(page_files, t0, t1, n);
    let cols: Vec<Vec<&[f64]>> = files
        .iter()
        .map(|f| f.names.iter().map(|c| f.column(c).unwrap_or(&[])).collect())
        .collect();
    // Poses: from the nonlinear history, if it has them.
    let pose_src = files
        .iter()
        .find(|f| f.model == "nonlinear" && f.history.names.iter().any(|c| is_pose(c)))
        .map(|f| f.history);
    let pose_names: Vec<String> = pose_src
        .map(|h| h.names.iter().filter(|c| is_pose(c)).cloned().collect())
        .unwrap_or_default();
    let pose_cols: Vec<&[f64]> = pose_src
        .map(|h| {
            pose_names
                .iter()
                .map(|c| h.column(c).unwrap_or(&[]))
                .collect()
        })
        .unwrap_or_default();
    if !pose_names.is_empty() {
        rec.set_pose_names(&pose_names);
    }
    let mut row = Vec::new();
    for k in 0..n {
        for (fi, f) in files.iter().enumerate() {
            row.clear();
            row.extend(
                cols[fi]
                    .iter()
                    .map(|c| c.get(k).copied().unwrap_or(f64::NAN)),
            );
            rec.push(fi, f.history.t.get(k).copied().unwrap_or(f64::NAN), &row);
        }
        if !pose_names.is_empty() && rec.is_frame(k) {
            row.clear();
            row.extend(
                pose_cols
                    .iter()
                    .map(|c| c.get(k).copied().unwrap_or(f64::NAN)),
            );
            rec.push_poses(t[k], &row);
        }
    }
    rec.finish()
}

/// The page for a run: `report` is the run's `report.json` value, `data` what
/// [`PageRecorder::finish`] gathered, `extras` the 3D scene and mode shapes.
pub fn page(report: &Value, data: &PageData, extras: &Extras) -> String {
    #[derive(serde::Serialize)]
    struct Out<'a> {
        report: &'a Value,
        charts: &'a [ChartData],
        motion: &'a Value,
        scene: &'a Option<Value>,
        modes: &'a Option<Value>,
    }
    let out = Out {
        report,
        charts: &data.charts,
        motion: &data.motion,
        scene: &extras.scene,
        modes: &extras.modes,
    };
    // Serialising plain data cannot fail; `</` inside a JSON string would end
    // the script element early.
    let data = serde_json::to_string(&out)
        .unwrap_or_else(|_| "{}".into())
        .replace("</", "<\\/");
    let title = "ŠKODA 21 Tr: linear 7-DOF vs nonlinear 29-body model";
    let mut s = String::with_capacity(data.len() + THREE_JS.len() + 200_000);
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{title}</title>\n<style>\n{UPLOT_CSS}\n{PAGE_CSS}\n</style>\n</head>\n<body>\n\
         <h1>{title}</h1>\n<div id=\"app\"></div>\n\
         <script type=\"application/json\" id=\"tbus-data\">{data}</script>\n\
         <script>\n{UPLOT_JS}\n</script>\n<script>\n{THREE_JS}\n</script>\n\
         <script>\n{PAGE_JS}\n</script>\n</body>\n</html>\n"
    );
    s
}

/// [`page`] of the histories of `files` ([`record`]).
pub fn page_of_files(report: &Value, files: &[RunFile<'_>], extras: &Extras) -> String {
    page(report, &record(files), extras)
}

/// The page of `tbus study`: `report_json` is the text of its `report.json`, the
/// histories those of `linear.csv`, `nonlinear.csv` and the two ride files.
pub fn study_page(
    report_json: &str,
    lin: &History,
    non: &History,
    lin_ride: &History,
    non_ride: &History,
    extras: &Extras,
) -> Result<String> {
    let report: Value =
        serde_json::from_str(report_json).map_err(CliError::model("report.json"))?;
    let files = [
        RunFile::whole("linear.csv", "linear", lin),
        RunFile::whole("nonlinear.csv", "nonlinear", non),
        RunFile::whole("linear_ride.csv", "linear", lin_ride),
        RunFile::whole("nonlinear_ride.csv", "nonlinear", non_ride),
    ];
    Ok(page_of_files(&report, &files, extras))
}

/// [`study_page`] of files that hold column subsets of the histories (what
/// `tbus study` writes, without copying the columns); FRF plots from `frf`
/// ([`add_frf_chart`]'s series per plot) when given.
///
/// # Errors
/// A `report_json` that is not JSON.
pub fn study_page_of(report_json: &str, files: &[RunFile<'_>], extras: &Extras) -> Result<String> {
    let report: Value =
        serde_json::from_str(report_json).map_err(CliError::model("report.json"))?;
    let mut data = record(files);
    if let Some(f) = &extras.frf {
        add_frfs(&mut data, f);
    }
    Ok(page(&report, &data, extras))
}

/// `tbus report RUN_DIR`: the page of an existing study output directory, from
/// its CSV files, `poses.csv` (when there) and `report.json` (the 3D scene, the
/// mode shapes and the FRFs are rebuilt from the vehicle data `c`, which must
/// be the run's).
///
/// # Errors
/// A missing or unreadable `report.json`, `linear.csv` or `nonlinear.csv`; CSVs
/// of different lengths; the model errors of the vehicle data.
pub fn from_run_dir(dir: &Path, c: &crate::cli::Common) -> Result<String> {
    if !dir.is_dir() {
        return Err(CliError::Model {
            context: dir.display().to_string(),
            reason: "not a directory (expected the output directory of `tbus study`)".into(),
        });
    }
    let read = |name: &str| crate::history::read(&dir.join(name));
    let report_path = dir.join("report.json");
    let text = crate::output::read_text(&report_path)?;
    let report: Value = serde_json::from_str(&text).map_err(|e| CliError::Model {
        context: report_path.display().to_string(),
        reason: e.to_string(),
    })?;
    let lin = read("linear.csv")?;
    let non = read("nonlinear.csv")?;
    let lin_ride = read("linear_ride.csv").ok();
    let non_ride = read("nonlinear_ride.csv").ok();
    let poses = read("poses.csv").ok();
    let mut files = vec![
        RunFile::whole("linear.csv", "linear", &lin),
        RunFile::whole("nonlinear.csv", "nonlinear", &non),
    ];
    if let Some(h) = &lin_ride {
        files.push(RunFile::whole("linear_ride.csv", "linear", h));
    }
    if let Some(h) = &non_ride {
        files.push(RunFile::whole("nonlinear_ride.csv", "nonlinear", h));
    }
    for f in &files {
        if f.history.len() != lin.len() {
            return Err(CliError::Model {
                context: dir.join(f.file).display().to_string(),
                reason: format!(
                    "{} rows, but linear.csv has {} (the files of one run share their output times)",
                    f.history.len(),
                    lin.len()
                ),
            });
        }
    }
    let extras = extras_for(c, &report, &non.t)?;
    let page_files: Vec<PageFile> = files
        .iter()
        .map(|f| PageFile::new(f.file, f.model, f.names))
        .collect();
    let n = lin.len();
    let (t0, t1) = (
        lin.t.first().copied().unwrap_or(0.0),
        lin.t.last().copied().unwrap_or(0.0),
    );
    let mut rec = PageRecorder::new(page_files, t0, t1, n);
    if let Some(p) = &poses {
        rec.set_pose_names(&p.names);
    }
    let mut row = Vec::new();
    for k in 0..n {
        for (fi, f) in files.iter().enumerate() {
            row.clear();
            row.extend(
                f.history
                    .columns
                    .iter()
                    .map(|c| c.get(k).copied().unwrap_or(f64::NAN)),
            );
            rec.push(fi, f.history.t[k], &row);
        }
    }
    if let Some(p) = &poses {
        for k in 0..p.len() {
            row.clear();
            row.extend(p.columns.iter().map(|c| c[k]));
            rec.push_poses(p.t[k], &row);
        }
    }
    let mut data = rec.finish();
    if let Some(f) = &extras.frf {
        add_frfs(&mut data, f);
    }
    Ok(page(&report, &data, &extras))
}

/// The scene and the modes for a run of the vehicle and scenario in `c`.
fn extras_for(c: &crate::cli::Common, _report: &Value, t: &[f64]) -> Result<Extras> {
    let data = crate::models::vehicle(c)?;
    let params = crate::models::derive_params(&data)?;
    let lin = crate::models::linear_model(&params)?;
    let tb = crate::models::trolleybus_model(&data, trolleybus::Variant::Nonlinear)?;
    let sc = crate::scenario::from_common(c)?;
    let passage = sc.passage(tb.road_tyres())?;
    let mut modes = study::Modes {
        linear: crate::models::linear_modes(&lin),
        nonlinear: crate::models::trolleybus_modes(&tb)?,
        pairs: Vec::new(),
    };
    let shapes = body_modes_on_seven(&tb)?;
    extras(&tb, &lin, &passage, t.into(), &mut modes, shapes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_envelope_keeps_every_column_extreme() {
        // A 1 Hz sine plus one 1-sample spike, 100 000 samples over 10 s, 100
        // columns: the spike and each column's true max and min must be kept.
        let n = 100_000;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-4).collect();
        let mut v: Vec<f64> = t
            .iter()
            .map(|x| (2.0 * std::f64::consts::PI * x).sin())
            .collect();
        v[54_321] = 5.0;
        let idx = envelope_indices(&t, &[&v], 100);
        assert!(idx.contains(&54_321));
        assert!(idx.len() <= 2 * 100 + 2, "{}", idx.len());
        assert!(idx.windows(2).all(|w| w[0] < w[1]));
        for c in 0..100 {
            let (a, b) = (c * 1000, (c + 1) * 1000);
            let want_max = v[a..b].iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let kept_max = idx
                .iter()
                .filter(|&&i| i >= a && i < b)
                .map(|&i| v[i])
                .fold(f64::NEG_INFINITY, f64::max);
            // The kept sample is the column's own maximum: no rounding involved.
            assert!(kept_max >= want_max, "column {c}");
        }
        // Short histories are kept whole.
        assert_eq!(envelope_indices(&t[..150], &[&v[..150]], 100).len(), 150);
    }

    #[test]
    fn the_page_embeds_exact_csv_values_and_cannot_be_broken_by_a_name() {
        // A channel name with `</script>` in it must not end the data block early.
        let mut h = History::new(&["z", "x</script>y"]);
        for k in 0..5000 {
            let t = k as f64 * 1e-3;
            h.push(t, &[(7.0 * t).sin() * 1e-2, t.cos()]);
        }
        let report = json!({ "scenario": { "events": [] } });
        let files = [RunFile::whole("linear.csv", "linear", &h)];
        let html = page_of_files(&report, &files, &Extras::default());
        assert_eq!(
            html.matches("</script>").count(),
            4,
            "3 libraries + the data block"
        );
        let start = html.find(r#"id="tbus-data">"#).unwrap() + r#"id="tbus-data">"#.len();
        let end = start + html[start..].find("</script>").unwrap();
        let d: Value = serde_json::from_str(&html[start..end]).unwrap();
        let chart = d["charts"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["id"] == "ch_z")
            .unwrap();
        // Every kept value is the history's value at its index, written as the
        // shortest decimal that reads back as the same f64 (checked with Rust's
        // correctly rounded parser; serde_json's default parser may be 1 ulp off,
        // a browser's JSON.parse is exact).
        let idx: Vec<usize> = chart["idx"]
            .as_array()
            .unwrap()
            .iter()
            .map(|i| i.as_u64().unwrap() as usize)
            .collect();
        assert!(
            idx.len() < 5000 && idx.len() >= 2 * COLUMNS - 2,
            "{}",
            idx.len()
        );
        let want: Vec<f64> = idx.iter().map(|&i| h.columns[0][i]).collect();
        let text = serde_json::to_string(&vec![want.clone()]).unwrap();
        assert!(html.contains(&format!("\"y\":{text}")));
        let inner = &text[2..text.len() - 2];
        for (t, w) in inner.split(',').zip(&want) {
            assert_eq!(t.parse::<f64>().unwrap().to_bits(), w.to_bits(), "{t}");
        }
    }

    #[test]
    fn the_recorder_keeps_what_the_batch_envelope_keeps() {
        // Two files of one time grid pushed row by row in lockstep: every
        // chart's kept rows must be exactly envelope_indices over the whole
        // histories (the batch reference), and the kept values the histories'
        // values at those rows (exact: values are copied, never computed).
        let n = 30_001;
        let mut a = History::new(&["z", "seat_az"]);
        let mut b = History::new(&["z", "tyre_1_contact"]);
        for k in 0..n {
            let t = k as f64 * 1e-3;
            let spike = if k == 12_345 { 3.0 } else { 0.0 };
            a.push(t, &[(3.0 * t).sin() * 1e-2 + spike, (50.0 * t).cos()]);
            b.push(
                t,
                &[
                    (3.1 * t).sin() * 1.1e-2,
                    if k % 977 == 0 { 0.0 } else { 1.0 },
                ],
            );
        }
        let files = [
            RunFile::whole("linear.csv", "linear", &a),
            RunFile::whole("nonlinear.csv", "nonlinear", &b),
        ];
        let d = record(&files);
        let by_id = |id: &str| d.charts.iter().find(|c| c.id == id).unwrap();
        // ch_z overlays both files' z.
        let z = by_id("ch_z");
        let want = envelope_indices(&a.t, &[&a.columns[0], &b.columns[0]], COLUMNS);
        assert_eq!(z.idx.as_ref().unwrap(), &want);
        assert!(want.contains(&12_345));
        for (j, &i) in want.iter().enumerate() {
            assert_eq!(z.x[j].to_bits(), a.t[i].to_bits());
            assert_eq!(z.y[0][j].to_bits(), a.columns[0][i].to_bits());
            assert_eq!(z.y[1][j].to_bits(), b.columns[0][i].to_bits());
        }
        let c = by_id("ch_tyre_1_contact");
        assert_eq!(
            c.idx.as_ref().unwrap(),
            &envelope_indices(&b.t, &[&b.columns[1]], COLUMNS)
        );
        // Frames: every 16th row (⌈30 001 / 2000⌉ > the 10 rows of 1/FRAME_RATE).
        let ft = d.motion["t"].as_array().unwrap();
        assert_eq!(ft.len(), frame_indices((&a.t).into()).len());
        assert_eq!(ft.len(), (n - 1) / 16 + 1);
        // At most MAX_FRAMES frames whatever the length, FRAME_RATE per second.
        for rows in [11, 9_001, 600_001, 12_000_001] {
            let step = frame_step(0.0, (rows - 1) as f64 * 1e-3, rows);
            assert!(rows.div_ceil(step) <= MAX_FRAMES, "{rows}");
            assert!(step >= 10, "{rows}");
        }
        // The PSD of seat_az: the streaming Welch against ride::welch on the
        // whole record (same segment choice; 1e-12 relative, see ride's test).
        let p = by_id("psd_seat_az");
        let seg = psd_segment(n).unwrap();
        let w = ride::welch(&a.columns[1], 1000.0, &ride::WelchOptions::new(seg)).unwrap();
        let top = w.density.iter().cloned().fold(0.0, f64::max);
        for (j, f) in p.x.iter().enumerate() {
            let k = (f / w.resolution).round() as usize;
            assert!((p.y[0][j] - w.density[k]).abs() <= 1e-12 * top);
        }
    }

    #[test]
    fn mode_poses_move_the_sprung_cog_by_the_seven_coordinate_shape() {
        // Independent of the page: the seven-coordinate shape is J·v (J the
        // Jacobian of the paper's coordinates, by central differences), the poses
        // the forward kinematics of q0 + Re(c v e^{iφ}). For the bounce mode at a
        // small amplitude (c = 0.01, so at most 1 cm or 10 mrad per coordinate)
        // the sprung CoG's height from the car body's pose must move by
        // Re(c s_z e^{iφ}) to first order: the second-order rest is ~(1e-2)² × a
        // lever arm of a few metres, so 1e-3 × |c s_z| + 5e-6 m is ample.
        let data = trolleybus::VehicleData::skoda_21tr().unwrap();
        let tb = trolleybus::Trolleybus::build(&data, trolleybus::Variant::Nonlinear).unwrap();
        let body = body_modes_on_seven(&tb).unwrap();
        let named = crate::models::trolleybus_modes(&tb).unwrap();
        let j = named.iter().position(|m| m.dominant == "z").unwrap();
        let m = &body[j];
        let mut sys = mbs::System::flat(tb.model().clone());
        let y0 = tb.equilibrium_state();
        let c = [0.01, 0.0];
        let poses = mode_poses(&mut sys, &y0, m.full.as_ref().unwrap(), c, 1.0).unwrap();
        assert_eq!(poses.len(), MODE_PHASES);
        let cb = tb.model().body_index("car_body").unwrap();
        let f0 = sys.body_frames(&y0).unwrap()[cb];
        let cog0 = sys
            .marker_position("car_body", Some("sprung_cog"), &y0)
            .unwrap();
        let local: [f64; 3] = std::array::from_fn(|j| {
            (0..3)
                .map(|i| f0.rotation[i][j] * (cog0[i] - f0.origin[i]))
                .sum()
        });
        let sz = m.shape[2];
        for (p, row) in poses.iter().enumerate() {
            let ph = std::f64::consts::TAU * p as f64 / MODE_PHASES as f64;
            let pose = &row[6 * cb..6 * cb + 6];
            let r = mbs::spatial::bryant(&[pose[3], pose[4], pose[5]]);
            let z = pose[2] + (0..3).map(|k| r[(2, k)] * local[k]).sum::<f64>();
            let want = c[0] * (sz[0] * ph.cos() - sz[1] * ph.sin());
            let tol = 1e-3 * c[0] * sz[0].hypot(sz[1]) + 5e-6;
            assert!(
                (z - cog0[2] - want).abs() < tol,
                "phase {p}: {} vs {want}",
                z - cog0[2]
            );
        }
    }

    #[test]
    fn a_box_is_recovered_from_its_moments_of_inertia() {
        // A 2 × 0.5 × 0.3 m box of 120 kg: I = m (b² + c²) / 12 per axis.
        let (m, a, b, c) = (120.0, 2.0, 0.5, 0.3);
        let i = [
            m * (b * b + c * c) / 12.0,
            m * (a * a + c * c) / 12.0,
            m * (a * a + b * b) / 12.0,
        ];
        let e = box_edges(m, i);
        // Rounding only: the square root of a difference of ~10 kg·m² values.
        for (got, want) in e.iter().zip([a, b, c]) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        // A thin rod (b, c → 0) is drawn 2 cm thick.
        let rod = box_edges(3.0, [1e-9, 0.25, 0.25]);
        assert!((rod[1] - 0.02).abs() < 1e-15 && (rod[0] - 1.0).abs() < 1e-6);
    }

    #[test]
    fn the_body_modes_of_both_models_match_by_shape() {
        // The 7-DOF parameters are derived from the 29-body data by lumping, so
        // the sprung-mass modes (roll, pitch, bounce) must find their 29-body
        // counterparts with nearly the same shape: MAC ≥ 0.95 (the lumping moves
        // the shapes by a few per cent: 0.99 on the default vehicle) and the same
        // dominant coordinate; unmatched 29-body modes are local ones.
        let data = trolleybus::VehicleData::skoda_21tr().unwrap();
        let params = trolleybus::derive_7dof(&data).unwrap();
        let lin = linear7::Model::new(&params).unwrap();
        let tb = trolleybus::Trolleybus::build(&data, trolleybus::Variant::Nonlinear).unwrap();
        let seven = seven_dof_modes(&lin);
        let body = body_modes_on_seven(&tb).unwrap();
        let pairs = study::match_modes(
            &seven
                .iter()
                .map(|m| (m.shape, m.overdamped))
                .collect::<Vec<_>>(),
            &body
                .iter()
                .map(|m| (m.shape, m.visibility, m.overdamped))
                .collect::<Vec<_>>(),
            &lever_arms(&tb),
        );
        let named: Vec<_> = crate::models::trolleybus_modes(&tb).unwrap();
        assert_eq!(named.len(), body.len());
        for coord in ["phi", "theta", "z"] {
            let i = seven.iter().position(|m| m.row.dominant == coord).unwrap();
            let p = pairs.iter().find(|p| p.linear == Some(i)).unwrap();
            let j = p.nonlinear.unwrap();
            assert!(p.mac.unwrap() >= 0.95, "{coord}: MAC {:?}", p.mac);
            assert_eq!(named[j].dominant, coord);
        }
    }
}
