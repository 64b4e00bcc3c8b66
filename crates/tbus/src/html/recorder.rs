//! The page's data gathered row by row ([`PageRecorder`]): the charts' min/max
//! envelopes, the PSDs, the 3D view's frames and poses, and the FRF charts.

use super::*;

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
pub(super) struct SeriesRef {
    file: String,
    model: String,
    column: String,
}

/// One plot as the page reads it.
#[derive(Debug, Clone, serde::Serialize)]
pub(super) struct ChartData {
    pub(super) id: String,
    pub(super) group: &'static str,
    pub(super) title: String,
    pub(super) unit: String,
    pub(super) scale: f64,
    pub(super) display_unit: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) shared_y: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) file: Option<String>,
    pub(super) series: Vec<SeriesRef>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) idx: Option<Vec<usize>>,
    pub(super) x: Vec<f64>,
    pub(super) y: Vec<Vec<f64>>,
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
pub(super) fn psd_segment(n: usize) -> Option<usize> {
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
    pub(super) charts: Vec<ChartData>,
    pub(super) motion: Value,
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
