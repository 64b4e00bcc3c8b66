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
//!   ([`crate::report::match_modes`]).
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

const UPLOT_JS: &str = include_str!("../assets/uPlot.iife.min.js");
const UPLOT_CSS: &str = include_str!("../assets/uPlot.min.css");
const THREE_JS: &str = include_str!("../assets/three.subset.min.js");
const PAGE_JS: &str = include_str!("../assets/report.js");
const PAGE_CSS: &str = include_str!("../assets/report.css");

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

/// One CSV file of a run as [`PageRecorder`] sees it: its name, which model
/// wrote it and its value columns (the header after `t`, in file order).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PageFile {
    /// File name in the run directory (`nonlinear.csv`).
    pub file: String,
    /// `linear` or `nonlinear`.
    pub model: String,
    /// Its value columns, in file order (a row pushed holds these).
    pub names: Vec<String>,
}

impl PageFile {
    /// A file of `model` with columns `names`.
    pub fn new(file: &str, model: &str, names: &[String]) -> Self {
        Self {
            file: file.into(),
            model: model.into(),
            names: names.to_vec(),
        }
    }

    fn has(&self, c: &str) -> bool {
        self.names.iter().any(|n| n == c)
    }

    fn col(&self, c: &str) -> Option<usize> {
        self.names.iter().position(|n| n == c)
    }
}

/// A plot: series are (file, column) of the run.
struct ChartSpec {
    id: String,
    group: &'static str,
    title: String,
    unit: String,
    /// Display factor (e.g. 1000 for mm) and display unit.
    scale: f64,
    display_unit: String,
    series: Vec<(usize, String)>,
    /// Charts with the same key share their y range.
    shared_y: Option<String>,
}

fn unit_of(name: &str) -> (&'static str, f64, &'static str) {
    match name {
        "phi" | "theta" | "phi3" => ("rad", 1e3, "mrad"),
        "z" | "z1" | "z2" | "z3" => ("m", 1e3, "mm"),
        n if n.ends_with("_az") => ("m/s²", 1.0, "m/s²"),
        n if n.ends_with("_roll_acc") || n.ends_with("_pitch_acc") => ("rad/s²", 1.0, "rad/s²"),
        n if n.ends_with("_force") => ("N", 1e-3, "kN"),
        n if n.ends_with("_contact") => ("1", 1.0, "on road (1) / off (0)"),
        n if n.ends_with("_travel") || n.ends_with("_deflection") => ("m", 1e3, "mm"),
        n if n.ends_with("_rate") || n.ends_with("_velocity") => ("m/s", 1.0, "m/s"),
        _ => ("", 1.0, ""),
    }
}

/// One series of a plot: where its values come from.
#[derive(Debug, Clone, serde::Serialize)]
struct SeriesRef {
    file: String,
    model: String,
    column: String,
}

/// One plot as the page reads it.
#[derive(Debug, Clone, serde::Serialize)]
struct ChartData {
    id: String,
    group: &'static str,
    title: String,
    unit: String,
    scale: f64,
    display_unit: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    shared_y: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    file: Option<String>,
    series: Vec<SeriesRef>,
    #[serde(skip_serializing_if = "Option::is_none")]
    idx: Option<Vec<usize>>,
    x: Vec<f64>,
    y: Vec<Vec<f64>>,
}

/// Every chart of a run: the paper's figures 6–9 (linear and nonlinear side by
/// side, shared scales, and overlaid), then every channel of every file, both
/// models overlaid where both have it (pose columns are the 3D view's, not plotted).
fn chart_specs(files: &[PageFile]) -> Vec<ChartSpec> {
    let mut out = Vec::new();
    let find = |model: &str, col: &str| files.iter().position(|f| f.model == model && f.has(col));
    for (c, n, title) in crate::cmd::study::FIGURES {
        let (unit, scale, du) = unit_of(c);
        for model in ["linear", "nonlinear"] {
            if let Some(f) = find(model, c) {
                out.push(ChartSpec {
                    id: format!("fig{n}_{model}"),
                    group: "paper",
                    title: format!("Fig. {n} ({model} model): {title}"),
                    unit: unit.into(),
                    scale,
                    display_unit: du.into(),
                    series: vec![(f, c.to_string())],
                    shared_y: Some(format!("fig{n}")),
                });
            }
        }
    }
    // Every channel once, in file order; the other model's same channel beside it.
    let mut seen = std::collections::BTreeSet::new();
    for f in files {
        for c in &f.names {
            if is_pose(c) || !seen.insert(c.clone()) {
                continue;
            }
            let mut series = Vec::new();
            for model in ["linear", "nonlinear"] {
                if let Some(i) = find(model, c) {
                    series.push((i, c.clone()));
                }
            }
            let (unit, scale, du) = unit_of(c);
            out.push(ChartSpec {
                id: format!("ch_{c}"),
                group: "channels",
                title: c.clone(),
                unit: unit.into(),
                scale,
                display_unit: du.into(),
                series,
                shared_y: None,
            });
        }
    }
    out
}

/// A body pose column (`body_<b>_x` … `_rz`, see `trolleybus::channels`).
pub fn is_pose(c: &str) -> bool {
    c.starts_with("body_")
        && trolleybus::channels::POSE_COMPONENTS
            .iter()
            .any(|k| c.ends_with(&format!("_{k}")))
        && !c.ends_with("_az")
}

/// Highest frequency of the PSD plots (Hz): the vehicle's modes of interest lie
/// below 20 Hz, the rods' above 100 Hz.
pub const PSD_MAX_HZ: f64 = 50.0;

/// Longest Welch segment of the PSD plots (samples): 8.2 s at 1 kHz, bins of
/// 0.12 Hz, finer than the plots' log axis shows below 50 Hz. It bounds the page
/// data's memory (one segment per PSD series) whatever the record's length.
pub const PSD_MAX_SEGMENT: usize = 8192;

/// The Welch segment of the PSD plots for a record of `n` samples: the largest
/// power of two with at least four segments (as `tbus psd`), at most
/// [`PSD_MAX_SEGMENT`]; `None` if the record is too short.
fn psd_segment(n: usize) -> Option<usize> {
    let mut seg = 2;
    while seg * 2 * 4 <= n && seg * 2 <= PSD_MAX_SEGMENT {
        seg *= 2;
    }
    (seg <= n).then_some(seg)
}

/// A chart and, per series of it that a file holds, (series slot, column in the file's rows).
type ChartSlots = (usize, Vec<(usize, usize)>);

/// A sample kept for a plot: row index, time and the chart's series values.
#[derive(Debug, Clone)]
struct Kept {
    row: usize,
    t: f64,
    v: Vec<f64>,
}

/// A row waiting for the other files of its chart.
#[derive(Debug, Clone)]
struct Pending {
    t: f64,
    v: Vec<f64>,
    filled: usize,
}

/// One time plot being recorded: the min/max envelope per display column.
struct ChartAcc {
    spec: ChartSpec,
    /// Distinct files of its series.
    n_files: usize,
    /// Rows not yet complete (all files of the chart pushed), from row `base`.
    pending: std::collections::VecDeque<Pending>,
    base: usize,
    /// Per series, its minimum and maximum in the current column.
    cand: Vec<(Kept, Kept)>,
    column: Option<usize>,
    /// Rows kept whatever the envelope (the first, the last).
    forced: Vec<Kept>,
    last: Option<Kept>,
    /// The row being taken (one-file charts).
    scratch: Vec<f64>,
    idx: Vec<usize>,
    x: Vec<f64>,
    y: Vec<Vec<f64>>,
}

/// The envelope's column of time `t`, as [`envelope_indices`] computes it.
#[derive(Debug, Clone, Copy)]
struct Columns {
    t0: f64,
    width: f64,
    keep_all: bool,
}

impl Columns {
    fn new(t0: f64, t_end: f64, n_rows: usize) -> Self {
        Self {
            t0,
            width: (t_end - t0) / COLUMNS as f64,
            keep_all: n_rows <= 2 * COLUMNS,
        }
    }

    fn of(&self, x: f64) -> usize {
        if self.width > 0.0 {
            (((x - self.t0) / self.width) as usize).min(COLUMNS - 1)
        } else {
            0
        }
    }
}

impl ChartAcc {
    fn new(spec: ChartSpec) -> Self {
        let mut fs: Vec<usize> = spec.series.iter().map(|s| s.0).collect();
        fs.sort_unstable();
        fs.dedup();
        let ns = spec.series.len();
        Self {
            spec,
            n_files: fs.len(),
            pending: Default::default(),
            base: 0,
            cand: Vec::new(),
            column: None,
            forced: Vec::new(),
            last: None,
            scratch: Vec::new(),
            idx: Vec::new(),
            x: Vec::new(),
            y: vec![Vec::new(); ns],
        }
    }

    /// Values `vals` (slot, value) of row `row` from one file.
    fn fill(
        &mut self,
        row: usize,
        t: f64,
        vals: impl Iterator<Item = (usize, f64)>,
        cols: &Columns,
    ) {
        let ns = self.spec.series.len();
        if self.n_files == 1 && self.pending.is_empty() && row == self.base {
            // One file: the row is complete at once (no allocation per row).
            let mut v = std::mem::take(&mut self.scratch);
            v.clear();
            v.resize(ns, f64::NAN);
            for (s, x) in vals {
                v[s] = x;
            }
            self.base += 1;
            self.take(row, t, &v, cols);
            self.scratch = v;
            return;
        }
        while self.base + self.pending.len() <= row {
            self.pending.push_back(Pending {
                t,
                v: vec![f64::NAN; ns],
                filled: 0,
            });
        }
        if row < self.base {
            return;
        }
        let p = &mut self.pending[row - self.base];
        for (s, v) in vals {
            p.v[s] = v;
        }
        p.filled += 1;
        while self
            .pending
            .front()
            .is_some_and(|p| p.filled >= self.n_files)
        {
            let p = self.pending.pop_front().expect("front exists");
            let r = self.base;
            self.base += 1;
            self.take(r, p.t, &p.v, cols);
        }
    }

    fn emit(&mut self, k: &Kept) {
        self.idx.push(k.row);
        self.x.push(k.t);
        for (y, v) in self.y.iter_mut().zip(&k.v) {
            y.push(*v);
        }
    }

    fn flush(&mut self) {
        let mut rows: Vec<Kept> = self
            .cand
            .drain(..)
            .flat_map(|(a, b)| [a, b])
            .chain(self.forced.drain(..))
            .collect();
        rows.sort_by_key(|k| k.row);
        rows.dedup_by_key(|k| k.row);
        for k in &rows {
            self.emit(k);
        }
    }

    /// A complete row: index, time and the chart's series values.
    fn take(&mut self, row: usize, t: f64, v: &[f64], cols: &Columns) {
        let set = |k: &mut Kept| {
            k.row = row;
            k.t = t;
            k.v.copy_from_slice(v);
        };
        if cols.keep_all {
            self.idx.push(row);
            self.x.push(t);
            for (y, x) in self.y.iter_mut().zip(v) {
                y.push(*x);
            }
            return;
        }
        let k = || Kept {
            row,
            t,
            v: v.to_vec(),
        };
        let c = cols.of(t);
        if self.column != Some(c) {
            self.flush();
            self.column = Some(c);
            self.cand = (0..v.len()).map(|_| (k(), k())).collect();
        } else {
            for s in 0..v.len() {
                // NaN never wins a comparison; it is kept by its own column's first sample.
                if v[s] < self.cand[s].0.v[s] {
                    set(&mut self.cand[s].0);
                }
                if v[s] > self.cand[s].1.v[s] {
                    set(&mut self.cand[s].1);
                }
            }
        }
        if row == 0 {
            self.forced.push(k());
        }
        match &mut self.last {
            Some(l) => set(l),
            None => self.last = Some(k()),
        }
    }

    fn finish(mut self, files: &[PageFile], cols: &Columns) -> ChartData {
        // Rows some file never pushed: NaN for its series.
        while let Some(p) = self.pending.pop_front() {
            let r = self.base;
            self.base += 1;
            self.take(r, p.t, &p.v, cols);
        }
        if !cols.keep_all {
            if let Some(l) = self.last.take() {
                self.forced.push(l);
            }
            self.flush();
        }
        let s = self.spec;
        ChartData {
            id: s.id,
            group: s.group,
            title: s.title,
            unit: s.unit,
            scale: s.scale,
            display_unit: s.display_unit,
            shared_y: s.shared_y,
            file: s.series.first().map(|(f, _)| files[*f].file.clone()),
            series: s
                .series
                .iter()
                .map(|(f, c)| SeriesRef {
                    file: files[*f].file.clone(),
                    model: files[*f].model.clone(),
                    column: c.clone(),
                })
                .collect(),
            idx: Some(self.idx),
            x: self.x,
            y: self.y,
        }
    }
}

/// One PSD plot being recorded: a streaming Welch per model.
struct PsdAcc {
    column: String,
    series: Vec<(usize, ride::WelchStream)>,
}

/// The data of one page, as [`PageRecorder::finish`] leaves them: bounded by
/// the number of plots times [`COLUMNS`], the PSD bins and [`MAX_FRAMES`]
/// frames, whatever the run's length.
#[derive(Debug, Clone, Default)]
pub struct PageData {
    charts: Vec<ChartData>,
    motion: Value,
}

/// The page's data gathered row by row: [`Self::push`] each file's rows in
/// lockstep (row k of every file, then row k + 1; files of one time grid), then
/// [`Self::finish`]. Memory is bounded whatever the number of rows: per plot
/// and series the current column's minimum and maximum and the kept samples
/// (≤ 2 per column and series), one Welch segment per PSD series
/// ([`ride::WelchStream`]), and the 3D view's frames (≤ [`MAX_FRAMES`]).
/// Pushed out of lockstep, rows wait for the other files of their plot (memory
/// then grows with the lag). Every value kept is a pushed value, unchanged.
pub struct PageRecorder {
    files: Vec<PageFile>,
    cols: Columns,
    rows: Vec<usize>,
    charts: Vec<ChartAcc>,
    /// Per file: (chart, [(series slot, column)]).
    by_file: Vec<Vec<ChartSlots>>,
    psd: Vec<PsdAcc>,
    /// Per file: (psd, series, column).
    psd_by_file: Vec<Vec<(usize, usize, usize)>>,
    frame_step: usize,
    frame_t: Vec<f64>,
    frame_idx: Vec<usize>,
    /// Per file: (model, name, column) of the 3D view's channels.
    motion_by_file: Vec<Vec<(usize, String, usize)>>,
    motion: [std::collections::BTreeMap<String, Vec<f64>>; 2],
    pose_names: Vec<String>,
    pose_t: Vec<f64>,
    poses: Vec<Vec<f64>>,
}

impl std::fmt::Debug for PageRecorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PageRecorder")
            .field("files", &self.files)
            .field("rows", &self.rows)
            .field("frame_step", &self.frame_step)
            .finish()
    }
}

/// Row step between the 3D view's frames for `n_rows` rows from `t0` to `t_end`
/// (s): at most [`FRAME_RATE`] frames per second and [`MAX_FRAMES`] in all.
pub fn frame_step(t0: f64, t_end: f64, n_rows: usize) -> usize {
    if n_rows < 2 {
        return 1;
    }
    let dt = (t_end - t0) / (n_rows - 1) as f64;
    let per_rate = if dt > 0.0 {
        ((1.0 / FRAME_RATE) / dt).floor().max(1.0) as usize
    } else {
        1
    };
    per_rate.max(n_rows.div_ceil(MAX_FRAMES))
}

impl PageRecorder {
    /// A recorder for `files` (rows of one time grid: `n_rows` rows from `t0` to
    /// `t_end`, the last row's time, s).
    pub fn new(files: Vec<PageFile>, t0: f64, t_end: f64, n_rows: usize) -> Self {
        let cols = Columns::new(t0, t_end, n_rows);
        let specs = chart_specs(&files);
        let mut by_file: Vec<Vec<ChartSlots>> = vec![Vec::new(); files.len()];
        for (ci, s) in specs.iter().enumerate() {
            for (slot, (f, c)) in s.series.iter().enumerate() {
                let Some(col) = files[*f].col(c) else {
                    continue;
                };
                match by_file[*f].iter_mut().find(|(k, _)| *k == ci) {
                    Some((_, v)) => v.push((slot, col)),
                    None => by_file[*f].push((ci, vec![(slot, col)])),
                }
            }
        }
        let charts: Vec<ChartAcc> = specs.into_iter().map(ChartAcc::new).collect();
        // PSDs: every channel but the contact flags and poses, per model the first
        // file that has it.
        let fs = if n_rows >= 2 && t_end > t0 {
            (n_rows - 1) as f64 / (t_end - t0)
        } else {
            0.0
        };
        let mut psd = Vec::new();
        let mut psd_by_file = vec![Vec::new(); files.len()];
        if let Some(seg) = psd_segment(n_rows) {
            let mut seen = std::collections::BTreeSet::new();
            for f in &files {
                for c in &f.names {
                    if c.ends_with("_contact") || is_pose(c) || !seen.insert(c.clone()) {
                        continue;
                    }
                    let mut series = Vec::new();
                    for model in ["linear", "nonlinear"] {
                        let Some(g) = files.iter().position(|g| g.model == model && g.has(c))
                        else {
                            continue;
                        };
                        let Ok(w) = ride::WelchStream::new(fs, &ride::WelchOptions::new(seg))
                        else {
                            continue;
                        };
                        psd_by_file[g].push((
                            psd.len(),
                            series.len(),
                            files[g].col(c).unwrap_or(0),
                        ));
                        series.push((g, w));
                    }
                    if !series.is_empty() {
                        psd.push(PsdAcc {
                            column: c.clone(),
                            series,
                        });
                    }
                }
            }
        }
        let mut motion_by_file = vec![Vec::new(); files.len()];
        for (mi, model) in ["linear", "nonlinear"].iter().enumerate() {
            let mut have = std::collections::BTreeSet::new();
            for (fi, f) in files.iter().enumerate().filter(|(_, f)| f.model == *model) {
                for (ci, name) in f.names.iter().enumerate() {
                    let wanted = crate::history::STUDY_COLUMNS.contains(&name.as_str())
                        || (name.starts_with("tyre_") && name.ends_with("_contact"));
                    if wanted && have.insert(name.clone()) {
                        motion_by_file[fi].push((mi, name.clone(), ci));
                    }
                }
            }
        }
        Self {
            rows: vec![0; files.len()],
            cols,
            charts,
            by_file,
            psd,
            psd_by_file,
            frame_step: frame_step(t0, t_end, n_rows),
            frame_t: Vec::new(),
            frame_idx: Vec::new(),
            motion_by_file,
            motion: Default::default(),
            pose_names: Vec::new(),
            pose_t: Vec::new(),
            poses: Vec::new(),
            files,
        }
    }

    /// Row step between the 3D view's frames: rows 0, step, 2·step, … are frames.
    pub fn frame_step(&self) -> usize {
        self.frame_step
    }

    /// Whether row `row` is a frame of the 3D view (the rows whose poses
    /// [`Self::push_poses`] wants, and that `poses.csv` holds).
    pub fn is_frame(&self, row: usize) -> bool {
        row.is_multiple_of(self.frame_step)
    }

    /// The next row of file `file` (index into the files of [`Self::new`]): its
    /// time (s) and the values of its columns, in file order.
    pub fn push(&mut self, file: usize, t: f64, row: &[f64]) {
        let Some(k) = self.rows.get(file).copied() else {
            return;
        };
        self.rows[file] += 1;
        let cols = self.cols;
        for (ci, slots) in &self.by_file[file] {
            self.charts[*ci].fill(
                k,
                t,
                slots
                    .iter()
                    .map(|&(s, c)| (s, row.get(c).copied().unwrap_or(f64::NAN))),
                &cols,
            );
        }
        for &(p, s, c) in &self.psd_by_file[file] {
            self.psd[p].series[s]
                .1
                .push(row.get(c).copied().unwrap_or(f64::NAN));
        }
        if self.is_frame(k) {
            if file == 0 {
                self.frame_t.push(t);
                self.frame_idx.push(k);
            }
            for (m, name, c) in &self.motion_by_file[file] {
                self.motion[*m]
                    .entry(name.clone())
                    .or_default()
                    .push(row.get(*c).copied().unwrap_or(f64::NAN));
            }
        }
    }

    /// The body pose columns (`trolleybus::channels::pose_channels`) of the
    /// rows [`Self::push_poses`] will give.
    pub fn set_pose_names(&mut self, names: &[String]) {
        self.pose_names = names.to_vec();
        self.poses = vec![Vec::new(); names.len()];
    }

    /// The body poses at the next frame (time t, s; values in the order of
    /// [`Self::set_pose_names`]), one call per frame ([`Self::is_frame`]).
    pub fn push_poses(&mut self, t: f64, row: &[f64]) {
        if self.pose_t.len() >= MAX_FRAMES {
            return;
        }
        self.pose_t.push(t);
        for (p, v) in self.poses.iter_mut().zip(row) {
            p.push(*v);
        }
    }

    /// The page's data.
    pub fn finish(self) -> PageData {
        let files = self.files;
        let cols = self.cols;
        let mut charts: Vec<ChartData> = self
            .charts
            .into_iter()
            .map(|c| c.finish(&files, &cols))
            .collect();
        for p in self.psd {
            let mut series = Vec::new();
            let mut x: Option<Vec<f64>> = None;
            let mut ys = Vec::new();
            for (g, w) in p.series {
                let Ok(psd) = w.finish() else { continue };
                // f = 0 has no place on a log axis.
                let keep: Vec<usize> = (1..psd.frequency.len())
                    .filter(|&k| psd.frequency[k] <= PSD_MAX_HZ)
                    .collect();
                if x.is_none() {
                    x = Some(keep.iter().map(|&k| psd.frequency[k]).collect());
                }
                ys.push(keep.iter().map(|&k| psd.density[k]).collect::<Vec<f64>>());
                series.push(SeriesRef {
                    file: files[g].file.clone(),
                    model: files[g].model.clone(),
                    column: p.column.clone(),
                });
            }
            let Some(x) = x else { continue };
            if ys.iter().any(|y| y.len() != x.len()) {
                continue;
            }
            let c = &p.column;
            let (unit, scale, du) = unit_of(c);
            charts.push(ChartData {
                id: format!("psd_{c}"),
                group: "psd",
                title: format!("PSD of {c}"),
                unit: format!("({unit})²/Hz"),
                scale: scale * scale,
                display_unit: format!("({du})²/Hz"),
                shared_y: None,
                file: None,
                series,
                idx: None,
                x,
                y: ys,
            });
        }
        let mut m = serde_json::Map::new();
        m.insert("t".into(), json!(self.frame_t));
        m.insert("idx".into(), json!(self.frame_idx));
        for (mi, model) in ["linear", "nonlinear"].iter().enumerate() {
            m.insert((*model).into(), json!(self.motion[mi]));
        }
        if !self.pose_names.is_empty() {
            let poses: serde_json::Map<String, Value> = self
                .pose_names
                .iter()
                .zip(self.poses)
                .map(|(n, v)| (n.clone(), json!(v)))
                .collect();
            m.insert("pose_t".into(), json!(self.pose_t));
            m.insert("poses".into(), Value::Object(poses));
        }
        PageData {
            charts,
            motion: Value::Object(m),
        }
    }
}

/// Adds FRF plots (`group: "frf"`, log axes) to a page's data: one per output,
/// the series `(label, model, f (Hz), |H|)`.
pub fn add_frf_chart(
    data: &mut PageData,
    id: &str,
    title: &str,
    unit: &str,
    series: Vec<(String, String, Vec<f64>, Vec<f64>)>,
) {
    let Some(x) = series.first().map(|s| s.2.clone()) else {
        return;
    };
    if series
        .iter()
        .any(|s| s.2.len() != x.len() || s.3.len() != x.len())
    {
        return;
    }
    data.charts.push(ChartData {
        id: id.into(),
        group: "frf",
        title: title.into(),
        unit: unit.into(),
        scale: 1.0,
        display_unit: unit.into(),
        shared_y: None,
        file: None,
        series: series
            .iter()
            .map(|s| SeriesRef {
                file: String::new(),
                model: s.1.clone(),
                column: s.0.clone(),
            })
            .collect(),
        idx: None,
        x,
        y: series.into_iter().map(|s| s.3).collect(),
    });
}

/// Data for the 3D view and the mode animation, computed from the models.
#[derive(Debug, Clone, Default)]
pub struct Extras {
    /// The model at equilibrium (see the module docs).
    pub scene: Option<Value>,
    /// Modes with shapes and the match.
    pub modes: Option<Value>,
    /// Transmissibility plots ([`frf_plots`]).
    pub frf: Option<Vec<FrfPlot>>,
}

/// One FRF plot of the page: |H| of both models per metre of road height.
#[derive(Debug, Clone)]
pub struct FrfPlot {
    /// Plot id (`frf_z`).
    pub id: String,
    /// Title.
    pub title: String,
    /// Unit of |H| (`m/m`, `rad/m`, `(m/s²)/m`).
    pub unit: String,
    /// Frequencies (Hz).
    pub f: Vec<f64>,
    /// Per series: label, model (`linear`, `nonlinear`) and |H| on `f`.
    pub series: Vec<(String, String, Vec<f64>)>,
}

fn add_frfs(data: &mut PageData, plots: &[FrfPlot]) {
    for p in plots {
        add_frf_chart(
            data,
            &p.id,
            &p.title,
            &p.unit,
            p.series
                .iter()
                .map(|(l, m, h)| (l.clone(), m.clone(), p.f.clone(), h.clone()))
                .collect(),
        );
    }
}

/// Points of the FRF plots: log-spaced from 0.5 to 50 Hz.
pub const FRF_POINTS: usize = 200;

/// The page's FRF plots at `speed` (m/s): the transmissibility |H| per metre of
/// road height of φ (anti-phase road), θ and z (in-phase road) and the seat's
/// vertical acceleration (in-phase), for the 7-DOF model (`linear7`, exact) and
/// the 29-body model linearised about static equilibrium (`trolleybus::frf`).
/// The 29-body model has no φ, θ, z channel: its φ, θ, z transmissibilities are
/// those of the car-body roll and pitch accelerations and of the sprung CoG's
/// vertical acceleration divided by −ω² (exact for a linear model, whose
/// acceleration is −ω² times its displacement at every frequency).
///
/// # Errors
/// The linearisation and transmissibility errors of both models.
pub fn frf_plots(
    tb: &trolleybus::Trolleybus,
    lin: &linear7::Model,
    speed: f64,
) -> Result<Vec<FrfPlot>> {
    let f = trolleybus::frf::log_grid(0.5, 50.0, FRF_POINTS);
    let nl = tb
        .linearise()
        .map_err(CliError::model("linearised 29-body model"))?;
    let layout = tb.layout();
    let seat = layout.points.iter().find(|p| p.name == "seat");
    let mut out = Vec::new();
    // The 29-body responses: one solve per frequency and input for all channels.
    let in_phase = ["body_pitch_acc", "body_az", "seat_az"];
    let h_in = nl
        .transmissibility(&in_phase, trolleybus::frf::FrfInput::InPhase, speed, &f)
        .map_err(CliError::model("29-body transmissibility"))?;
    let h_anti = nl
        .transmissibility(
            &["body_roll_acc"],
            trolleybus::frf::FrfInput::AntiPhase,
            speed,
            &f,
        )
        .map_err(CliError::model("29-body transmissibility"))?;
    let plots: [(&str, &str, &str, usize, &str, bool); 4] = [
        (
            "phi",
            "roll φ, anti-phase road",
            "rad/m",
            0,
            "body_roll_acc",
            true,
        ),
        (
            "theta",
            "pitch θ, in-phase road",
            "rad/m",
            1,
            "body_pitch_acc",
            false,
        ),
        (
            "z",
            "bounce z (sprung CoG), in-phase road",
            "m/m",
            2,
            "body_az",
            false,
        ),
        (
            "seat_az",
            "seat vertical acceleration, in-phase road",
            "(m/s²)/m",
            99,
            "seat_az",
            false,
        ),
    ];
    for (id, title, unit, coord, channel, anti) in plots {
        let li = if anti {
            linear7::RoadInput::AntiPhase
        } else {
            linear7::RoadInput::InPhase
        };
        let output = if coord < 7 {
            linear7::Output::Coordinate(coord)
        } else {
            let Some(p) = seat else { continue };
            linear7::Output::Point {
                x: p.position[0] - lin.params.cog_x,
                y: p.position[1] - lin.params.cog_y,
            }
        };
        let mut hl = Vec::with_capacity(f.len());
        for &fk in &f {
            let v = lin
                .transmissibility(output, li, speed, fk)
                .map_err(CliError::model(format!("7-DOF transmissibility of {id}")))?;
            let w2 = (std::f64::consts::TAU * fk).powi(2);
            // A point output is its displacement: the acceleration is −ω² times it.
            hl.push(if coord < 7 { v.norm() } else { v.norm() * w2 });
        }
        let h = if anti {
            &h_anti.h[0]
        } else {
            match in_phase.iter().position(|c| *c == channel) {
                Some(i) => &h_in.h[i],
                None => continue,
            }
        };
        let hn: Vec<f64> = h
            .iter()
            .zip(&f)
            .map(|(v, fk)| {
                let w2 = (std::f64::consts::TAU * fk).powi(2);
                if coord < 7 { v.norm() / w2 } else { v.norm() }
            })
            .collect();
        out.push(FrfPlot {
            id: format!("frf_{id}"),
            title: format!("|H| of {title}"),
            unit: unit.into(),
            f: f.clone(),
            series: vec![
                ("7-DOF".into(), "linear".into(), hl),
                ("29-body (linearised)".into(), "nonlinear".into(), hn),
            ],
        });
    }
    Ok(out)
}

fn carrier_of(topology: &trolleybus::topology::Topology, body: &str) -> &'static str {
    let mut name = body.to_string();
    loop {
        match name.as_str() {
            "front_half_axle_left" => return "fl",
            "front_half_axle_right" => return "fr",
            "rear_axle" => return "rear",
            "car_body" => return "body",
            _ => {}
        }
        match topology.joint_of(&name).and_then(|j| j.parent.clone()) {
            Some(p) => name = p,
            None => return "ground",
        }
    }
}

/// Edges (m) of the uniform box of mass `m` (kg) with the principal moments
/// `i` = [I_xx, I_yy, I_zz] (kg·m², about its centre): from I_xx = m (b² + c²)/12
/// and its two companions, a = √(6 (I_yy + I_zz − I_xx) / m) and so on; at least
/// 2 cm, so that thin rods stay visible.
pub fn box_edges(m: f64, i: [f64; 3]) -> [f64; 3] {
    let edge = |a: f64, b: f64, c: f64| (6.0 * (b + c - a) / m).max(0.0).sqrt().max(0.02);
    [
        edge(i[0], i[1], i[2]),
        edge(i[1], i[0], i[2]),
        edge(i[2], i[0], i[1]),
    ]
}

/// The 29-body model at static equilibrium and the road under each tyre track
/// at `frames` (s), as the page's `scene` block.
pub fn scene(
    tb: &trolleybus::Trolleybus,
    passage: &road::Passage,
    frames: &[f64],
) -> Result<Value> {
    let model = tb.model();
    let spec = model.spec();
    let mut sys = mbs::System::flat(model.clone());
    let y0 = tb.equilibrium_state();
    let com = sys.body_positions(&y0);
    let names = model.body_names();
    let topo = tb.topology();
    // Body frames at equilibrium: every drawn point is fixed in a body by its
    // body coordinates R0ᵀ (p − o0), which the page moves with the body's pose.
    let frames0 = sys.body_frames(&y0).map_err(CliError::model("3D scene"))?;
    let frame_of = |body: &str| names.iter().position(|n| *n == body).map(|b| frames0[b]);
    let local = |body: &str, p: [f64; 3]| -> [f64; 3] {
        match frame_of(body) {
            Some(f) => std::array::from_fn(|j| {
                (0..3)
                    .map(|i| f.rotation[i][j] * (p[i] - f.origin[i]))
                    .sum()
            }),
            None => p,
        }
    };
    let mut bodies = Vec::new();
    for (b, name) in names.iter().enumerate() {
        let Some(bs) = spec.bodies.iter().find(|s| s.name == *name) else {
            continue;
        };
        let i = [bs.inertia[0][0], bs.inertia[1][1], bs.inertia[2][2]];
        let f = frames0[b];
        bodies.push(json!({
            "name": name,
            "carrier": carrier_of(topo, name),
            "o0": f.origin,
            "r0": trolleybus::channels::bryant_angles(&f.rotation),
            "com_local": local(name, com[b]),
            "p": com[b],
            "size": box_edges(bs.mass, i),
            "mass": bs.mass,
        }));
    }
    let carrier = |body: &str| {
        if body == "ground" {
            "ground"
        } else {
            carrier_of(topo, body)
        }
    };
    let mut elements = Vec::new();
    let mut tyres = Vec::new();
    for e in &spec.elements {
        match e {
            mbs::ElementSpec::SpringDamper { name, a, b, .. }
            | mbs::ElementSpec::Bushing { name, a, b, .. } => {
                let p = sys
                    .marker_positions(
                        &[
                            (&a.body, a.marker.as_deref()),
                            (&b.body, b.marker.as_deref()),
                        ],
                        &y0,
                    )
                    .map_err(CliError::model("3D scene"))?;
                let kind = name.split('.').next().unwrap_or("element");
                elements.push(json!({
                    "name": name, "kind": kind,
                    "a": { "carrier": carrier(&a.body), "p": p[0], "body": a.body, "local": local(&a.body, p[0]) },
                    "b": { "carrier": carrier(&b.body), "p": p[1], "body": b.body, "local": local(&b.body, p[1]) },
                }));
            }
            mbs::ElementSpec::Tyre {
                name,
                wheel,
                radius,
                road_tyre,
                ..
            } => {
                let p = sys
                    .marker_position(&wheel.body, wheel.marker.as_deref(), &y0)
                    .map_err(CliError::model("3D scene"))?;
                let short = name.strip_prefix("tyre.").unwrap_or(name);
                // Drawn on the body the wheel spins on (a cylinder shows no spin).
                let hub = topo
                    .joint_of(&wheel.body)
                    .and_then(|j| j.parent.clone())
                    .unwrap_or_else(|| wheel.body.clone());
                tyres.push(json!({
                    "name": short, "road_tyre": road_tyre, "radius": radius,
                    "carrier": carrier(&wheel.body), "p": p,
                    "body": hub, "local": local(&hub, p),
                }));
            }
            _ => {}
        }
    }
    let mut roads = Vec::new();
    for (i, t) in passage.tyres().iter().enumerate() {
        let h: Vec<f64> = frames.iter().map(|&s| passage.excitation(i, s).h).collect();
        roads.push(json!({ "name": t.name, "offset": t.offset, "y": t.y, "h": h }));
    }
    // Joints at their points (vehicle frame, design position), on the child's carrier.
    let joints: Vec<Value> = topo
        .joints
        .iter()
        .map(|j| {
            let p = [j.point.x, j.point.y, j.point.z];
            json!({
                "child": j.child, "kind": j.kind.name(),
                "carrier": carrier_of(topo, &j.child),
                "p": p, "body": j.child, "local": local(&j.child, p),
            })
        })
        .collect();
    let sprung = tb.sprung_cog();
    let mut pivot = |body: &str, m: &str| sys.marker_position(body, Some(m), &y0).ok();
    Ok(json!({
        "bodies": bodies,
        "elements": elements,
        "joints": joints,
        "tyres": tyres,
        "roads": roads,
        "speed": passage.motion().state(0.0).1,
        "pivots": {
            "body": sprung,
            "fl": pivot("front_wheel_left", "centre"),
            "fr": pivot("front_wheel_right", "centre"),
            "rear": pivot("rear_axle", "centre"),
        },
    }))
}

/// The paper's seven coordinates [φ, θ, z, z1, z2, z3, φ3] of the 29-body model as
/// functions of its joint coordinates, as `trolleybus` defines them (car-body roll
/// and pitch joint coordinates; heights of the sprung CoG, of the front wheel
/// centres and of the rear axle centre; the rear axle's roll from its two roll
/// markers).
fn seven_of(
    sys: &mut mbs::System,
    rx: usize,
    ry: usize,
    y: &[f64],
) -> std::result::Result<[f64; 7], mbs::MbsError> {
    let p = sys.marker_positions(
        &[
            ("car_body", Some("sprung_cog")),
            ("front_wheel_left", Some("centre")),
            ("front_wheel_right", Some("centre")),
            ("rear_axle", Some("centre")),
            ("rear_axle", Some("roll.left")),
            ("rear_axle", Some("roll.right")),
        ],
        y,
    )?;
    let (l, r) = (p[4], p[5]);
    let phi3 = (l[2] - r[2]).atan2(l[1] - r[1]);
    Ok([y[rx], y[ry], p[0][2], p[1][2], p[2][2], p[3][2], phi3])
}

/// A mode with its shape over the seven coordinates (rad, m; complex as
/// `[re, im]`, largest weighted component 1).
#[derive(Debug, Clone)]
pub struct SevenShape {
    /// Frequency, damping and dominant coordinate.
    pub row: crate::models::ModeRow,
    /// A pair of real roots.
    pub overdamped: bool,
    /// Shape over [φ, θ, z, z1, z2, z3, φ3].
    pub shape: [[f64; 2]; 7],
    /// Share of the mode's kinetic energy in the joint coordinates the seven
    /// describe (car body z, roll, pitch; front half-axle travels; rear axle z,
    /// roll): near 1 for a mode of the car body or an axle, small for a local
    /// mode (a rod, the steering, a seat, lateral axle motion).
    pub visibility: f64,
    /// The 29-body shape over all joint coordinates (`[re, im]` per coordinate
    /// of the model, the left-out spins 0; same scale as `shape`); `None` for a
    /// 7-DOF mode.
    pub full: Option<Vec<[f64; 2]>>,
}

/// Phases per cycle at which a 29-body mode's body poses are computed for the
/// page (the animation interpolates between them).
pub const MODE_PHASES: usize = 12;

/// Body poses of a 29-body mode at [`MODE_PHASES`] phases φ: the state
/// q0 + Re(c·v·e^{iφ}) (v the full shape, c the complex display factor, at most
/// `cap` m or rad in any coordinate) through the forward kinematics; per phase
/// the bodies' [x, y, z, rx, ry, rz] (m, rad) in body order, rounded to 1e-7.
fn mode_poses(
    sys: &mut mbs::System,
    y0: &[f64],
    full: &[[f64; 2]],
    c: [f64; 2],
    cap: f64,
) -> Option<Vec<Vec<f64>>> {
    let amp: Vec<[f64; 2]> = full
        .iter()
        .map(|v| [c[0] * v[0] - c[1] * v[1], c[0] * v[1] + c[1] * v[0]])
        .collect();
    let big = amp.iter().map(|a| a[0].hypot(a[1])).fold(0.0, f64::max);
    if big == 0.0 {
        return None;
    }
    let k = if big > cap { cap / big } else { 1.0 };
    let round = |x: f64| (x * 1e7).round() / 1e7;
    let mut out = Vec::with_capacity(MODE_PHASES);
    for p in 0..MODE_PHASES {
        let ph = std::f64::consts::TAU * p as f64 / MODE_PHASES as f64;
        let (sn, cs) = ph.sin_cos();
        let mut y = y0.to_vec();
        for (i, a) in amp.iter().enumerate() {
            y[i] += k * (a[0] * cs - a[1] * sn);
        }
        let frames = sys.body_frames(&y).ok()?;
        let mut row = Vec::with_capacity(6 * frames.len());
        for f in frames {
            let r = trolleybus::channels::bryant_angles(&f.rotation);
            row.extend(f.origin.iter().chain(&r).map(|&x| round(x)));
        }
        out.push(row);
    }
    Some(out)
}

/// The 29-body model's damped modes about static equilibrium (free spins, i.e.
/// coordinates without stiffness or damping, left out; rigid-body modes below
/// 1e-3 Hz left out, as `trolleybus::Trolleybus::modes` does), each projected
/// onto the seven coordinates by the Jacobian of `seven_of` (central
/// differences, step 1e-6 m or rad: truncation ~1e-12, rounding ~1e-10).
pub fn body_modes_on_seven(tb: &trolleybus::Trolleybus) -> Result<Vec<SevenShape>> {
    let err = |e: mbs::MbsError| CliError::Model {
        context: "29-body mode shapes".into(),
        reason: e.to_string(),
    };
    let model = tb.model();
    let n = model.dof();
    let q0 = tb.equilibrium().q.clone();
    let mut sys = mbs::System::flat(model.clone());
    let lin = mbs::linearize(&mut sys, &q0).map_err(err)?;
    // The unrestrained coordinates `trolleybus` leaves out of its modes: the car
    // body's x, y and yaw, the wheels' spins, the ball-jointed rods' own spins.
    let mut spin = Vec::new();
    for j in &tb.topology().joints {
        let ks: &[usize] = match (j.kind, j.child.as_str()) {
            (trolleybus::JointKind::Bunc, "car_body") => &[0, 1, 5],
            (trolleybus::JointKind::Rev2, c) if c.contains("wheel") => &[0],
            (trolleybus::JointKind::Bsph, "drag_link") => &[0],
            (trolleybus::JointKind::Bsph, "tie_rod") => &[1],
            _ => &[],
        };
        spin.extend(
            ks.iter()
                .filter_map(|&k| model.coordinate_index(&j.child, k)),
        );
    }
    let keep: Vec<usize> = (0..n).filter(|i| !spin.contains(i)).collect();
    let sub = |a: &nalgebra::DMatrix<f64>| a.select_rows(&keep).select_columns(&keep);
    let reduced = mbs::Linearization {
        q: keep.iter().map(|&k| lin.q[k]).collect(),
        m: sub(&lin.m),
        b: sub(&lin.b),
        k: sub(&lin.k),
    };
    let modal = mbs::modal_analysis(&reduced).map_err(err)?;
    let rx = model.coordinate_index("car_body", 3).unwrap_or(0);
    let ry = model.coordinate_index("car_body", 4).unwrap_or(0);
    let mut y = tb.equilibrium_state();
    let h = 1e-6;
    let mut jac = vec![[0.0; 7]; keep.len()];
    for (c, &k) in keep.iter().enumerate() {
        let x = y[k];
        y[k] = x + h;
        let a = seven_of(&mut sys, rx, ry, &y).map_err(err)?;
        y[k] = x - h;
        let b = seven_of(&mut sys, rx, ry, &y).map_err(err)?;
        y[k] = x;
        for i in 0..7 {
            jac[c][i] = (a[i] - b[i]) / (2.0 * h);
        }
    }
    let mut out = Vec::new();
    // Reduced positions of the joint coordinates behind the seven: the car body's
    // z, roll, pitch; each front half axle's travel; the rear axle's z and roll.
    let seen: Vec<usize> = [
        ("car_body", 2),
        ("car_body", 3),
        ("car_body", 4),
        ("front_half_axle_left", 0),
        ("front_half_axle_right", 0),
        ("rear_axle", 2),
        ("rear_axle", 3),
    ]
    .iter()
    .filter_map(|&(j, k)| model.coordinate_index(j, k))
    .filter_map(|c| keep.iter().position(|&k| k == c))
    .collect();
    for m in modal.iter().filter(|m| m.frequency >= 1e-3) {
        // mbs scales the largest component of the shape to 1.
        let v = &m.shape;
        let vmax = v
            .iter()
            .map(|c| c.norm())
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        let mut s = [[0.0; 2]; 7];
        for (c, row) in jac.iter().enumerate() {
            for i in 0..7 {
                s[i][0] += row[i] * v[c].re / vmax;
                s[i][1] += row[i] * v[c].im / vmax;
            }
        }
        // Kinetic-energy parts Re(v̄_i (M v)_i) per reduced coordinate, as
        // `trolleybus` names its modes; the share in the joint coordinates the
        // seven describe is the visibility.
        let nk = keep.len();
        let mut parts = vec![0.0; nk];
        for i in 0..nk {
            let mut mv = nalgebra::Complex::new(0.0, 0.0);
            for j in 0..nk {
                mv += v[j] * reduced.m[(i, j)];
            }
            parts[i] = (v[i].conj() * mv).re;
        }
        let total: f64 = parts.iter().sum();
        let visibility = if total > 0.0 {
            seen.iter().map(|&i| parts[i]).sum::<f64>() / total
        } else {
            0.0
        };
        out.push(SevenShape {
            row: crate::models::ModeRow {
                frequency_hz: m.frequency,
                damped_hz: m.damped_frequency,
                damping_ratio: m.damping_ratio,
                dominant: String::new(),
            },
            overdamped: m.damped_frequency == 0.0,
            shape: s,
            visibility,
            full: Some({
                let mut full = vec![[0.0; 2]; n];
                for (c, &k) in keep.iter().enumerate() {
                    full[k] = [v[c].re / vmax, v[c].im / vmax];
                }
                full
            }),
        });
    }
    Ok(out)
}

/// The 7-DOF model's modes with their shapes.
pub fn seven_dof_modes(model: &linear7::Model) -> Vec<SevenShape> {
    model
        .modes()
        .iter()
        .map(|m| SevenShape {
            row: crate::models::ModeRow {
                frequency_hz: m.undamped_hz,
                damped_hz: m.damped_hz,
                damping_ratio: m.damping_ratio,
                dominant: m.dominant.to_string(),
            },
            overdamped: m.overdamped,
            shape: std::array::from_fn(|i| [m.shape[i].re, m.shape[i].im]),
            visibility: 1.0,
            full: None,
        })
        .collect()
}

/// The display frames of a run with output times `t`: every
/// [`frame_step`]-th row (indices into the run's rows).
pub fn frame_indices(t: &[f64]) -> Vec<usize> {
    let (Some(&t0), Some(&t1)) = (t.first(), t.last()) else {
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
    let read = |name: &str| History::read(&dir.join(name));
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
    let sc = crate::scenario::Scenario::from_common(c)?;
    let passage = sc.passage(tb.road_tyres())?;
    let mut modes = crate::report::Modes {
        linear: crate::models::linear_modes(&lin),
        nonlinear: crate::models::trolleybus_modes(&tb)?,
        pairs: Vec::new(),
    };
    let shapes = body_modes_on_seven(&tb)?;
    extras(&tb, &lin, &passage, t, &mut modes, shapes)
}

/// Lever arms (m) that weight the rotations in the MAC: half the front track for
/// φ and φ3 (roll moves the wheels by ±y·φ), half the wheelbase for θ.
fn lever_arms(tb: &trolleybus::Trolleybus) -> [f64; 7] {
    let t = tb.road_tyres();
    let half_track = t.iter().map(|t| t.y.abs()).fold(0.0, f64::max).max(0.1);
    let half_base = 0.5 * t.iter().map(|t| t.offset).fold(0.0, f64::max).max(0.2);
    [half_track, half_base, 1.0, 1.0, 1.0, 1.0, half_track]
}

/// The page's 3D scene and mode data for a study whose output times are `t`,
/// with the 29-body shapes `body` ([`body_modes_on_seven`]); fills `modes.pairs` with the match by shape when the 29-body shapes line up
/// with `modes.nonlinear` (same modes, same order: frequencies within 1e-6
/// relative), else leaves it empty.
pub fn extras(
    tb: &trolleybus::Trolleybus,
    lin: &linear7::Model,
    passage: &road::Passage,
    t: &[f64],
    modes: &mut crate::report::Modes,
    body: Vec<SevenShape>,
) -> Result<Extras> {
    let frames: Vec<f64> = frame_indices(t).iter().map(|&i| t[i]).collect();
    let speed = passage.motion().state(0.0).1;
    // The FRFs (a linearisation and 400 complex solves) beside the scene.
    let (scene, frf) = rayon::join(|| scene(tb, passage, &frames), || frf_plots(tb, lin, speed));
    let scene = scene?;
    let seven = seven_dof_modes(lin);
    let w = lever_arms(tb);
    let lines_up = body.len() == modes.nonlinear.len()
        && body.iter().zip(&modes.nonlinear).all(|(a, b)| {
            (a.row.frequency_hz - b.frequency_hz).abs() <= 1e-6 * b.frequency_hz.max(1e-9)
        });
    let lin_shapes: Vec<([[f64; 2]; 7], bool)> =
        seven.iter().map(|m| (m.shape, m.overdamped)).collect();
    let non_shapes: Vec<([[f64; 2]; 7], f64, bool)> = body
        .iter()
        .map(|m| (m.shape, m.visibility, m.overdamped))
        .collect();
    let pairs = crate::report::match_modes(&lin_shapes, &non_shapes, &w);
    if lines_up {
        modes.pairs = pairs.clone();
    }
    // Shapes for display: largest weighted component 0.05 m (rotations: 0.05 m
    // at the lever arm), phase of that component zero.
    let display = |s: &[[f64; 2]; 7]| -> [[f64; 2]; 7] {
        let k = (0..7)
            .max_by(|&a, &b| {
                let n = |i: usize| (s[i][0].hypot(s[i][1])) * w[i];
                n(a).total_cmp(&n(b))
            })
            .unwrap_or(2);
        let (re, im) = (s[k][0], s[k][1]);
        let mag = re.hypot(im) * w[k];
        if mag == 0.0 {
            return [[0.0; 2]; 7];
        }
        // s · conj(s_k)/|s_k| · 0.05 / (|s_k| w_k)
        let f = 0.05 / (mag * re.hypot(im));
        std::array::from_fn(|i| {
            let (a, b) = (s[i][0], s[i][1]);
            [f * (a * re + b * im), f * (b * re - a * im)]
        })
    };
    // The complex factor `display` multiplies a shape by.
    let factor = |s: &[[f64; 2]; 7]| -> Option<[f64; 2]> {
        let k = (0..7).max_by(|&a, &b| {
            let n = |i: usize| (s[i][0].hypot(s[i][1])) * w[i];
            n(a).total_cmp(&n(b))
        })?;
        let (re, im) = (s[k][0], s[k][1]);
        let mag = re.hypot(im) * w[k];
        (mag > 0.0).then(|| {
            let f = 0.05 / (mag * re.hypot(im));
            [f * re, -f * im]
        })
    };
    let mut fk = mbs::System::flat(tb.model().clone());
    let y0 = tb.equilibrium_state();
    let mut poses_of = |m: &SevenShape| -> Option<Vec<Vec<f64>>> {
        let full = m.full.as_ref()?;
        mode_poses(&mut fk, &y0, full, factor(&m.shape)?, 0.05)
    };
    let body_poses: Vec<Option<Vec<Vec<f64>>>> = body.iter().map(&mut poses_of).collect();
    let row = |m: &SevenShape, dominant: &str, poses: Option<&Vec<Vec<f64>>>| {
        json!({
            "poses": poses,
            "frequency_hz": m.row.frequency_hz,
            "damped_hz": m.row.damped_hz,
            "damping_ratio": m.row.damping_ratio,
            "overdamped": m.overdamped,
            "dominant": dominant,
            "shape": m.shape,
            "shape_display": display(&m.shape),
            "visibility": m.visibility,
        })
    };
    let pair_rows: Vec<Value> = pairs
        .iter()
        .map(|p| {
            let l = p
                .linear
                .map(|i| row(&seven[i], &seven[i].row.dominant, None));
            let n = p.nonlinear.map(|j| {
                let dom = if lines_up {
                    modes.nonlinear[j].dominant.as_str()
                } else {
                    ""
                };
                row(&body[j], dom, body_poses[j].as_ref())
            });
            json!({ "linear": l, "nonlinear": n, "mac": p.mac })
        })
        .collect();
    Ok(Extras {
        frf: Some(frf?),
        scene: Some(scene),
        modes: Some(json!({
            "pairs": pair_rows,
            "weights": w,
            "bodies": tb.model().body_names(),
            "note": format!(
                "Each 7-DOF mode with the 29-body mode of largest MAC (shapes over φ, θ, z, z1, z2, z3, φ3; \
                 rotations weighted by lever arms {:.2} m (φ, φ3) and {:.2} m (θ)); 29-body modes whose \
                 seven-coordinate part is below {} of the largest are local and listed unmatched. \
                 Click a row to animate it: solid the 29-body mode, ghost the 7-DOF mode (largest \
                 motion 5 cm, 1.5 s per cycle).",
                w[0], w[1], crate::report::VISIBLE_SHARE
            ),
        })),
    })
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
        assert_eq!(ft.len(), frame_indices(&a.t).len());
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
        let pairs = crate::report::match_modes(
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
