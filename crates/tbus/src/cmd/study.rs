//! `tbus study` (the default): both models over the track, CSV, SVG and reports.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use crate::cli::{Common, StudyArgs};
use crate::error::{CliError, Result};
use crate::history::History;
use crate::models;
use crate::report::{self, Modes, Report};
use crate::scenario::{AxleEvent, Scenario, axle_events};
use crate::svg::{Band, Figure, Panel, Series};

/// The plotted coordinates with the paper's figure numbers and titles.
pub const FIGURES: [(&str, u32, &str); 4] = [
    ("z", 6, "vertical displacement of the trolleybus body z"),
    (
        "z1",
        7,
        "vertical displacement of the left front half axle z1",
    ),
    (
        "z2",
        8,
        "vertical displacement of the right front half axle z2",
    ),
    ("z3", 9, "vertical displacement of the rear axle z3"),
];

fn bands(events: &[AxleEvent]) -> Vec<Band> {
    events
        .iter()
        .map(|e| Band {
            t0: e.t0,
            t1: e.t1,
            label: format!("{} axle on an obstacle, {:.3}–{:.3} s", e.axle, e.t0, e.t1),
        })
        .collect()
}

fn mm(h: &History, c: &str) -> Vec<f64> {
    h.column(c).unwrap_or(&[]).iter().map(|x| x * 1e3).collect()
}

/// The paper-layout figure (linear left, nonlinear right, same scales) and the overlay.
pub fn figures(lin: &History, non: &History, events: &[AxleEvent]) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for (c, n, title) in FIGURES {
        let b = bands(events);
        let paired = Figure {
            title: format!("Fig. {n}: {title}"),
            y_label: format!("{c} (mm)"),
            x_label: "t (s)".into(),
            panels: vec![
                Panel {
                    title: "linear model".into(),
                    series: vec![Series {
                        name: format!("linear {c}"),
                        t: &lin.t,
                        v: mm(lin, c),
                        color: "#1f4e9c",
                        dashed: false,
                    }],
                    bands: b.clone(),
                },
                Panel {
                    title: "nonlinear model".into(),
                    series: vec![Series {
                        name: format!("nonlinear {c}"),
                        t: &non.t,
                        v: mm(non, c),
                        color: "#b3261e",
                        dashed: false,
                    }],
                    bands: b.clone(),
                },
            ],
        };
        out.push((format!("fig{n}_{c}.svg"), paired.render()));
        let overlay = Figure {
            title: format!("{title}: linear and nonlinear overlaid"),
            y_label: format!("{c} (mm)"),
            x_label: "t (s)".into(),
            panels: vec![Panel {
                title: "both models".into(),
                series: vec![
                    Series {
                        name: format!("linear {c}"),
                        t: &lin.t,
                        v: mm(lin, c),
                        color: "#1f4e9c",
                        dashed: false,
                    },
                    Series {
                        name: format!("nonlinear {c}"),
                        t: &non.t,
                        v: mm(non, c),
                        color: "#b3261e",
                        dashed: true,
                    },
                ],
                bands: b,
            }],
        };
        out.push((format!("overlay_{c}.svg"), overlay.render()));
    }
    out
}

/// A study's histories: each model's paper columns, the ride channels
/// ([`models::ride_channels`]) and the `--outputs` channels it computes.
pub struct Computed {
    /// The linear 7-DOF model's history.
    pub lin: History,
    /// The 29-body model's history.
    pub non: History,
    /// The report.
    pub report: Report,
    /// The `--outputs` channels of the linear model, in CSV order.
    pub lin_outputs: Vec<String>,
    /// The `--outputs` channels of the 29-body model, in CSV order.
    pub non_outputs: Vec<String>,
    /// The ride channels (`linear_ride.csv`, `nonlinear_ride.csv`).
    pub ride: Vec<String>,
    /// The 3D scene and mode shapes of `report.html`.
    pub extras: crate::html::Extras,
    /// Wall time spent on `report.html`'s data so far (s).
    pub html_s: f64,
}

/// Runs both models and builds the report (no files written); `outputs` are the
/// `--outputs` names (checked against the vehicle's channels before any run).
pub fn compute(sc: &Scenario, c: &Common, outputs: &[String]) -> Result<Computed> {
    let start = Instant::now();
    let pb = crate::progress::bar(4, "study");
    let data = models::vehicle(c)?;
    let params = models::derive_params(&data)?;
    // The analytical model and the modal analysis run beside the simulation.
    let tb = models::trolleybus_model(&data, trolleybus::Variant::Nonlinear)?;
    let layout = tb.layout().clone();
    let (lin_out, non_out) = crate::cmd::outputs::split(&layout, &tb.channels(), outputs)?;
    let ride = models::ride_channels(&layout);
    let with = |extra: &[String]| -> Vec<String> {
        let mut v = ride.clone();
        for n in extra {
            if !v.contains(n) {
                v.push(n.clone());
            }
        }
        v
    };
    let (lin_names, mut non_names) = (with(&lin_out), with(&non_out));
    // report.html's 3D view: every body's pose (poses.csv, at the frames only).
    non_names.extend(trolleybus::channels::pose_channels(&tb));
    models::check_road(&data, sc, &tb.road_tyres())?;
    crate::checks::memory(sc, crate::checks::STUDY_BYTES_PER_SAMPLE, "the study")?;
    pb.inc(1);
    let ((lin_res, t_lin), (non_res, t_non, modes_res)) = rayon::join(
        || {
            let t0 = Instant::now();
            let r = models::linear_model(&params).and_then(|m| {
                models::linear_channels(&m, &layout, sc, &crate::cmd::outputs::refs(&lin_names))
                    .map(|h| (m, h))
            });
            (r, t0.elapsed().as_secs_f64())
        },
        || {
            let t0 = Instant::now();
            let (h, m) = rayon::join(
                || models::trolleybus_channels(&tb, sc, &crate::cmd::outputs::refs(&non_names)),
                // report.html's mode shapes beside the modes (they share nothing).
                || {
                    rayon::join(
                        || models::trolleybus_modes(&tb),
                        || crate::html::body_modes_on_seven(&tb),
                    )
                },
            );
            (h, t0.elapsed().as_secs_f64(), m)
        },
    );
    let (modes_res, shapes) = modes_res;
    let (lin_model, lin) = lin_res?;
    let non = non_res?;
    pb.inc(2);
    let modes = Modes {
        linear: models::linear_modes(&lin_model),
        nonlinear: modes_res?,
        pairs: Vec::new(),
    };
    crate::checks::stable(&modes.linear, "linear 7-DOF model")?;
    crate::checks::stable(&modes.nonlinear, "29-body model")?;
    pb.inc(1);
    let passage = sc.passage(lin_model.tyres())?;
    let events = axle_events(&passage, sc.t_end);
    let coverage = report::Coverage {
        paper_track: sc.track == road::Track::skoda_vyzkum(),
        last_obstacle_end: crate::scenario::last_obstacle_end(&passage),
        t_end: sc.t_end,
    };
    let mut timing = BTreeMap::new();
    timing.insert("linear_s".to_string(), t_lin);
    timing.insert("nonlinear_s".to_string(), t_non);
    let mut r = report::build(sc, coverage, events, &lin, &non, modes, timing)?;
    let html_start = Instant::now();
    let extras = crate::html::extras(&tb, &lin_model, &passage, &lin.t, &mut r.modes, shapes?)?;
    let html_s = html_start.elapsed().as_secs_f64();
    let az = models::comfort_channels(&layout);
    let lin_static: Vec<(String, f64)> = layout
        .tyres
        .iter()
        .map(|t| (t.name.clone(), t.static_force))
        .collect();
    let non_static: Vec<(String, f64)> = tb
        .equilibrium()
        .tyres
        .iter()
        .map(|(n, _, f)| (n.clone(), *f))
        .collect();
    for (model, h, contact, statics) in [
        ("linear", &lin, false, &lin_static),
        ("nonlinear", &non, true, &non_static),
    ] {
        let (comfort, loads) =
            report::ride_figures(h, sc.sample_rate, &az, statics, contact, model)?;
        match comfort {
            Some(m) => {
                r.comfort.insert(model.to_string(), m);
            }
            None => {
                r.comfort_skipped = Some(format!(
                    "the output rate {} Hz is below the 250 Hz (2.5 × the 100 Hz band \
                     limit) that the Wk weighting needs; use --sample-rate 250 or more",
                    sc.sample_rate
                ));
            }
        }
        r.loads.insert(model.to_string(), loads);
    }
    r.timing
        .insert("total_s".into(), start.elapsed().as_secs_f64());
    pb.finish_and_clear();
    Ok(Computed {
        lin,
        non,
        report: r,
        lin_outputs: lin_out,
        non_outputs: non_out,
        ride,
        extras,
        html_s,
    })
}

/// The names of the paper's columns followed by `outputs` (`all`: every
/// non-paper column of `h`).
fn paper_and<'a>(h: &'a History, outputs: &'a [String]) -> Vec<&'a str> {
    let mut names: Vec<&str> = crate::history::STUDY_COLUMNS.to_vec();
    if outputs.iter().any(|n| n == "all") {
        names.extend(
            h.names
                .iter()
                .map(String::as_str)
                .filter(|n| !names_has(n) && !crate::html::is_pose(n)),
        );
    } else {
        names.extend(outputs.iter().map(String::as_str));
    }
    names
}

/// The CSV of the columns `names` of `h`, written straight from the history.
fn csv<'a>(h: &'a History, names: Vec<&'a str>) -> crate::output::Writer<'a> {
    Box::new(move |w| h.write_csv(&names, w))
}

fn names_has(n: &str) -> bool {
    crate::history::STUDY_COLUMNS.contains(&n)
}

/// `tbus study --out DIR`.
pub fn run(sc: &Scenario, c: &Common, a: &StudyArgs) -> Result<String> {
    let k = compute(sc, c, &a.outputs.outputs)?;
    let r = k.report;
    let ride: Vec<&str> = k.ride.iter().map(String::as_str).collect();
    let (lin_cols, non_cols) = (
        paper_and(&k.lin, &k.lin_outputs),
        paper_and(&k.non, &k.non_outputs),
    );
    let dir = &a.out;
    let mut json = serde_json::to_value(&r).map_err(CliError::model("report.json"))?;
    if let Some(p) = crate::provenance::current() {
        crate::provenance::attach(&mut json, &p);
    }
    let json = serde_json::to_string_pretty(&json).map_err(CliError::model("report.json"))? + "\n";
    let (lin, non) = (&k.lin, &k.non);
    let owned = |v: &[&str]| -> Vec<String> { v.iter().map(|s| s.to_string()).collect() };
    let (lin_names, non_names, ride_names) = (owned(&lin_cols), owned(&non_cols), owned(&ride));
    let page_files = [
        crate::html::RunFile {
            file: "linear.csv",
            model: "linear",
            history: lin,
            names: &lin_names,
        },
        crate::html::RunFile {
            file: "nonlinear.csv",
            model: "nonlinear",
            history: non,
            names: &non_names,
        },
        crate::html::RunFile {
            file: "linear_ride.csv",
            model: "linear",
            history: lin,
            names: &ride_names,
        },
        crate::html::RunFile {
            file: "nonlinear_ride.csv",
            model: "nonlinear",
            history: non,
            names: &ride_names,
        },
    ];
    // report.html is built beside the SVG text (they only read the same data).
    let (mut files, (page, page_s)) = rayon::join(
        || {
            let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
            for (name, svg) in figures(lin, non, &r.scenario.events) {
                files.push((dir.join(name), svg.into_bytes()));
            }
            files
        },
        || {
            let t0 = Instant::now();
            let page = crate::html::study_page_of(&json, &page_files, &k.extras);
            (page, t0.elapsed().as_secs_f64())
        },
    );
    files.push((dir.join("report.json"), json.into_bytes()));
    files.push((dir.join("report.md"), report::markdown(&r).into_bytes()));
    files.push((dir.join("report.html"), page?.into_bytes()));
    if let Some(p) = crate::html::poses_csv(non) {
        files.push((dir.join("poses.csv"), p.into_bytes()));
    }
    let html_s = k.html_s + page_s;
    // The CSVs are written row by row from the histories, never built as text.
    let streams: Vec<(PathBuf, crate::output::Writer<'_>)> = vec![
        (dir.join("linear.csv"), csv(lin, lin_cols.clone())),
        (dir.join("nonlinear.csv"), csv(non, non_cols.clone())),
        (dir.join("linear_ride.csv"), csv(lin, ride.clone())),
        (dir.join("nonlinear_ride.csv"), csv(non, ride.clone())),
    ];
    let n_streams = streams.len();
    crate::output::write_all_with(&files, streams)?;

    let mut s = format!(
        "study: ŠKODA 21 Tr, {} at {} km/h, {} s at {} Hz (linear {:.3} s, nonlinear {:.3} s)\n",
        sc.track_source,
        sc.speed_kmh,
        sc.t_end,
        sc.sample_rate,
        r.timing["linear_s"],
        r.timing["nonlinear_s"]
    );
    for (c, _, _) in FIGURES {
        if let Some(p) = r.metrics.get(c) {
            s += &format!(
                "  {c:<3} max|x| linear {:7.2} mm, nonlinear {:7.2} mm; correlation {}\n",
                p.linear.max_abs * 1e3,
                p.nonlinear.max_abs * 1e3,
                p.correlation.map_or("–".into(), |x| format!("{x:.3}"))
            );
        }
    }
    for k in &r.conclusions {
        s += &format!(
            "  [{}] {}\n",
            match k.holds {
                Some(true) => "holds",
                Some(false) => "fails",
                None => "undetermined",
            },
            k.statement
        );
    }
    s += &format!(
        "report.html: {:.3} s of work (mode shapes beside the modes, page beside the SVG output)\nwrote {} files to {}",
        html_s,
        files.len() + n_streams,
        dir.display()
    );
    Ok(s)
}
