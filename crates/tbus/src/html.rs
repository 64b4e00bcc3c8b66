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
//! * `scene`: the 29-body model at static equilibrium, from the model itself:
//!   every body as a box with the principal moments of inertia of its mass
//!   (edges `a = √(6 (I_yy + I_zz − I_xx) / m)`, …), every two-marker force
//!   element (air springs, dampers, bushings) and every tyre as a line between
//!   its markers, every joint as a dot at its point, and the road height under
//!   each tyre track.
//! * `motion`: the paper's seven coordinates of both models and the tyres'
//!   contact flags at the display frames. The 3D view moves each body with the
//!   carrier it hangs from in the tree (car body: φ, θ, z about the sprung CoG;
//!   front half axles: z1, z2; rear axle: z3, φ3), which is what the seven
//!   coordinates describe; motion of a body relative to its carrier (wheel
//!   steer, rod travel, seat bounce) is not shown.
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

/// At most this many 3D frames (a run longer than 200 s gets a lower frame rate),
/// so that the page stays small for any run length.
pub const MAX_FRAMES: usize = 20_000;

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

/// A plot: series are (file, model, column) of the run.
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
#[derive(serde::Serialize)]
struct SeriesRef<'a> {
    file: &'a str,
    model: &'a str,
    column: String,
}

/// One plot as the page reads it (serialised straight to JSON text: building a
/// `serde_json::Value` of ~10⁵ numbers first would double the page's cost).
#[derive(serde::Serialize)]
struct ChartData<'a> {
    id: String,
    group: &'static str,
    title: String,
    unit: String,
    scale: f64,
    display_unit: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    shared_y: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    file: Option<&'a str>,
    series: Vec<SeriesRef<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    idx: Option<Vec<usize>>,
    x: Vec<f64>,
    y: Vec<Vec<f64>>,
}

fn chart_json<'a>(spec: &ChartSpec, files: &[RunFile<'a>]) -> ChartData<'a> {
    let cols: Vec<&[f64]> = spec
        .series
        .iter()
        .map(|(f, c)| files[*f].column(c).unwrap_or(&[]))
        .collect();
    // Series of one chart come from files of one time grid (the study's output times).
    let t = &files[spec.series[0].0].history.t;
    let idx = envelope_indices(t, &cols, COLUMNS);
    let x: Vec<f64> = idx.iter().map(|&i| t[i]).collect();
    let y: Vec<Vec<f64>> = cols
        .iter()
        .map(|v| {
            idx.iter()
                .map(|&i| v.get(i).copied().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let series = spec
        .series
        .iter()
        .map(|(f, c)| SeriesRef {
            file: files[*f].file,
            model: files[*f].model,
            column: c.clone(),
        })
        .collect();
    ChartData {
        id: spec.id.clone(),
        group: spec.group,
        title: spec.title.clone(),
        unit: spec.unit.clone(),
        scale: spec.scale,
        display_unit: spec.display_unit.clone(),
        shared_y: spec.shared_y.clone(),
        file: Some(files[spec.series[0].0].file),
        series,
        idx: Some(idx),
        x,
        y,
    }
}

/// Every chart of a run: the paper's figures 6–9 (linear and nonlinear side by
/// side, shared scales, and overlaid), then every channel of every file, both
/// models overlaid where both have it.
fn chart_specs(files: &[RunFile<'_>]) -> Vec<ChartSpec> {
    let mut out = Vec::new();
    let find = |model: &str, col: &str| {
        files
            .iter()
            .position(|f| f.model == model && f.column(col).is_some())
    };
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
        for c in f.names {
            if !seen.insert(c.clone()) {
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

/// Highest frequency of the PSD plots (Hz): the vehicle's modes of interest lie
/// below 20 Hz, the rods' above 100 Hz.
pub const PSD_MAX_HZ: f64 = 50.0;

/// Welch PSD plots (`group: "psd"`, x in Hz, log scales) of every channel but the
/// contact flags, both models overlaid: `ride::welch`, Hann window, segments of
/// the largest power of two with at least four in the record (as `tbus psd`),
/// 50 % overlap, up to [`PSD_MAX_HZ`]. Derived data: not in any CSV (`tbus psd`
/// writes them).
fn psd_charts<'a>(files: &[RunFile<'a>]) -> Vec<ChartData<'a>> {
    let mut out = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    for f in files {
        for c in f.names {
            if c.ends_with("_contact") || !seen.insert(c.clone()) {
                continue;
            }
            let mut series = Vec::new();
            let mut x: Option<Vec<f64>> = None;
            let mut ys = Vec::new();
            for model in ["linear", "nonlinear"] {
                let Some(g) = files
                    .iter()
                    .find(|g| g.model == model && g.column(c).is_some())
                else {
                    continue;
                };
                let h = g.history;
                let Ok(fs) = ride::rate_from_times(&h.t) else {
                    continue;
                };
                let mut seg = 2;
                while seg * 2 * 4 <= h.len() {
                    seg *= 2;
                }
                if seg > h.len() {
                    continue;
                }
                let Ok(p) = ride::welch(
                    h.column(c).unwrap_or(&[]),
                    fs,
                    &ride::WelchOptions::new(seg),
                ) else {
                    continue;
                };
                // f = 0 has no place on a log axis.
                let keep: Vec<usize> = (1..p.frequency.len())
                    .filter(|&k| p.frequency[k] <= PSD_MAX_HZ)
                    .collect();
                if x.is_none() {
                    x = Some(keep.iter().map(|&k| p.frequency[k]).collect());
                }
                ys.push(keep.iter().map(|&k| p.density[k]).collect::<Vec<f64>>());
                series.push(SeriesRef {
                    file: g.file,
                    model,
                    column: c.clone(),
                });
            }
            let Some(x) = x else { continue };
            if ys.iter().any(|y| y.len() != x.len()) {
                continue;
            }
            let (unit, scale, du) = unit_of(c);
            out.push(ChartData {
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
    }
    out
}

/// Data for the 3D view and the mode animation, computed from the models.
#[derive(Debug, Clone, Default)]
pub struct Extras {
    /// The model at equilibrium (see the module docs).
    pub scene: Option<Value>,
    /// Modes with shapes and the match.
    pub modes: Option<Value>,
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
    let mut bodies = Vec::new();
    for (b, name) in names.iter().enumerate() {
        let Some(bs) = spec.bodies.iter().find(|s| s.name == *name) else {
            continue;
        };
        let i = [bs.inertia[0][0], bs.inertia[1][1], bs.inertia[2][2]];
        bodies.push(json!({
            "name": name,
            "carrier": carrier_of(topo, name),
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
                    "a": { "carrier": carrier(&a.body), "p": p[0] },
                    "b": { "carrier": carrier(&b.body), "p": p[1] },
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
                tyres.push(json!({
                    "name": short, "road_tyre": road_tyre, "radius": radius,
                    "carrier": carrier(&wheel.body), "p": p,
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
            json!({
                "child": j.child, "kind": j.kind.name(),
                "carrier": carrier_of(topo, &j.child),
                "p": [j.point.x, j.point.y, j.point.z],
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
        })
        .collect()
}

/// The display frames: every k-th output time so that at most [`FRAME_RATE`]
/// frames per second and [`MAX_FRAMES`] in all remain (indices into the run's rows).
pub fn frame_indices(t: &[f64]) -> Vec<usize> {
    if t.len() < 2 {
        return (0..t.len()).collect();
    }
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let step =
        (((1.0 / FRAME_RATE) / dt).floor().max(1.0) as usize).max(t.len().div_ceil(MAX_FRAMES));
    (0..t.len()).step_by(step).collect()
}

fn motion(files: &[RunFile<'_>], frames: &[usize]) -> Value {
    let mut m = serde_json::Map::new();
    let t: Vec<f64> = files
        .first()
        .map(|f| {
            frames
                .iter()
                .filter_map(|&i| f.history.t.get(i).copied())
                .collect()
        })
        .unwrap_or_default();
    m.insert("t".into(), json!(t));
    m.insert("idx".into(), json!(frames));
    for model in ["linear", "nonlinear"] {
        let mut cols = serde_json::Map::new();
        for f in files.iter().filter(|f| f.model == model) {
            for name in f.names {
                let Some(col) = f.column(name) else {
                    continue;
                };
                let wanted = crate::history::STUDY_COLUMNS.contains(&name.as_str())
                    || (name.starts_with("tyre_") && name.ends_with("_contact"));
                if wanted && !cols.contains_key(name) {
                    let v: Vec<f64> = frames.iter().filter_map(|&i| col.get(i).copied()).collect();
                    cols.insert(name.clone(), json!(v));
                }
            }
        }
        m.insert(model.into(), Value::Object(cols));
    }
    Value::Object(m)
}

/// The page for a run: `report` is the run's `report.json` value, `files` its
/// CSV histories (same output times), `extras` the 3D scene and mode shapes.
pub fn page(report: &Value, files: &[RunFile<'_>], extras: &Extras) -> String {
    use rayon::prelude::*;
    #[derive(serde::Serialize)]
    struct PageData<'a> {
        report: &'a Value,
        charts: Vec<ChartData<'a>>,
        motion: Value,
        scene: &'a Option<Value>,
        modes: &'a Option<Value>,
    }
    let specs = chart_specs(files);
    // The plots are independent: built on every core the caller leaves free.
    let (mut charts, psd) = rayon::join(
        || {
            specs
                .par_iter()
                .map(|s| chart_json(s, files))
                .collect::<Vec<_>>()
        },
        || psd_charts(files),
    );
    charts.extend(psd);
    let frames = files
        .first()
        .map(|f| frame_indices(&f.history.t))
        .unwrap_or_default();
    let data = PageData {
        report,
        charts,
        motion: motion(files, &frames),
        scene: &extras.scene,
        modes: &extras.modes,
    };
    // Serialising plain data cannot fail; `</` inside a JSON string would end
    // the script element early.
    let data = serde_json::to_string(&data)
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
    Ok(page(&report, &files, extras))
}

/// [`study_page`] of files that hold column subsets of the histories (what
/// `tbus study` writes, without copying the columns).
///
/// # Errors
/// A `report_json` that is not JSON.
pub fn study_page_of(report_json: &str, files: &[RunFile<'_>], extras: &Extras) -> Result<String> {
    let report: Value =
        serde_json::from_str(report_json).map_err(CliError::model("report.json"))?;
    Ok(page(&report, files, extras))
}

/// `tbus report RUN_DIR`: the page of an existing study output directory, from
/// its CSV files and `report.json` (the 3D scene and the mode shapes are rebuilt
/// from the vehicle data `c`, which must be the run's).
pub fn from_run_dir(dir: &Path, c: &crate::cli::Common) -> Result<String> {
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
    let extras = extras_for(c, &report, &non.t)?;
    Ok(page(&report, &files, &extras))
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
    let scene = scene(tb, passage, &frames)?;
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
    let row = |m: &SevenShape, dominant: &str| {
        json!({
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
            let l = p.linear.map(|i| row(&seven[i], &seven[i].row.dominant));
            let n = p.nonlinear.map(|j| {
                let dom = if lines_up {
                    modes.nonlinear[j].dominant.as_str()
                } else {
                    ""
                };
                row(&body[j], dom)
            });
            json!({ "linear": l, "nonlinear": n, "mac": p.mac })
        })
        .collect();
    Ok(Extras {
        scene: Some(scene),
        modes: Some(json!({
            "pairs": pair_rows,
            "weights": w,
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
        let html = page(&report, &files, &Extras::default());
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
