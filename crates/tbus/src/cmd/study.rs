//! `tbus study` (the default): both models over the track, CSV, SVG and reports.

use std::collections::BTreeMap;
use std::time::Instant;

use crate::cli::{Common, StudyArgs};
use crate::error::{CliError, Result};
use crate::models;
use crate::report;
use crate::svg::{Band, Figure, Panel, Series};
use study::{AxleEvent, Modes, Report, Scenario, axle_events};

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

/// A plotted coordinate's reduced series (times s, values mm) per model.
pub type Reduced = BTreeMap<String, (Vec<f64>, Vec<f64>)>;

/// The paper-layout figure (linear left, nonlinear right, same scales) and the
/// overlay, from the series [`svg::Reducer`](crate::svg::Reducer) kept (the
/// points the whole histories would draw).
pub fn figures(lin: &Reduced, non: &Reduced, events: &[AxleEvent]) -> Vec<(String, String)> {
    let empty = (Vec::new(), Vec::new());
    let mut out = Vec::new();
    for (c, n, title) in FIGURES {
        let (l, r) = (lin.get(c).unwrap_or(&empty), non.get(c).unwrap_or(&empty));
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
                        t: &l.0,
                        v: l.1.clone(),
                        color: "#1f4e9c",
                        dashed: false,
                    }],
                    bands: b.clone(),
                },
                Panel {
                    title: "nonlinear model".into(),
                    series: vec![Series {
                        name: format!("nonlinear {c}"),
                        t: &r.0,
                        v: r.1.clone(),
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
                        t: &l.0,
                        v: l.1.clone(),
                        color: "#1f4e9c",
                        dashed: false,
                    },
                    Series {
                        name: format!("nonlinear {c}"),
                        t: &r.0,
                        v: r.1.clone(),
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

/// A study set up to run: the models, the columns of each model's rows and the
/// analyses' inputs ([`prepare`]).
pub struct Prepared {
    tb: trolleybus::Trolleybus,
    lin_model: linear7::Model,
    /// The columns of the linear model's rows (the paper's, then the ride
    /// channels and its `--outputs`).
    pub lin_columns: Vec<String>,
    /// The columns of the 29-body model's rows.
    pub non_columns: Vec<String>,
    /// The `--outputs` channels of the linear model, in CSV order.
    pub lin_outputs: Vec<String>,
    /// The `--outputs` channels of the 29-body model, in CSV order.
    pub non_outputs: Vec<String>,
    /// The ride channels (`linear_ride.csv`, `nonlinear_ride.csv`).
    pub ride: Vec<String>,
    lin_names: Vec<String>,
    non_names: Vec<String>,
    /// The output grid's number of samples.
    pub samples: usize,
    /// Row step of report.html's 3D frames: the poses are computed there only.
    pub pose_every: usize,
}

/// A study's results: the report, the SVG series and the page's extras.
pub struct Computed {
    /// The report.
    pub report: Report,
    /// The `--outputs` channels of the linear model, in CSV order.
    pub lin_outputs: Vec<String>,
    /// The `--outputs` channels of the 29-body model, in CSV order.
    pub non_outputs: Vec<String>,
    /// The ride channels (`linear_ride.csv`, `nonlinear_ride.csv`).
    pub ride: Vec<String>,
    /// The plotted coordinates' reduced series, linear and nonlinear.
    pub reduced: [Reduced; 2],
    /// The 3D scene and mode shapes of `report.html`.
    pub extras: crate::html::Extras,
    /// Wall time spent on `report.html`'s data so far (s).
    pub html_s: f64,
}

/// Loads the vehicle and builds both models; `outputs` are the `--outputs`
/// names (checked against the vehicle's channels before any run).
pub fn prepare(sc: &Scenario, c: &Common, outputs: &[String]) -> Result<Prepared> {
    let data = models::vehicle(c)?;
    let params = models::derive_params(&data)?;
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
    let lin_model = models::linear_model(&params)?;
    let samples = sc.samples();
    let (lin_columns, _) =
        trolleybus::channels::seven_columns(&layout, &crate::cmd::outputs::refs(&lin_names))
            .map_err(CliError::model("linear 7-DOF response"))?;
    let (non_columns, _) = tb
        .channel_columns(&crate::cmd::outputs::refs(&non_names))
        .map_err(CliError::model("29-body simulation"))?;
    Ok(Prepared {
        tb,
        lin_model,
        lin_columns,
        non_columns,
        lin_outputs: lin_out,
        non_outputs: non_out,
        ride,
        lin_names,
        non_names,
        samples,
        pose_every: {
            let t = sc.grid();
            crate::html::frame_step(t.get(0), t.get(t.len() - 1), samples)
        },
    })
}

/// Rows of the linear model handed from its thread to the simulation's, a
/// block at a time (times, then the rows one after the other).
type Block = (Vec<f64>, Vec<f64>);

/// Where [`run_prepared`] hands each sample: time, linear row, nonlinear row.
pub type RowSink<'a> = dyn FnMut(f64, &[f64], &[f64]) -> Result<()> + 'a;

/// Rows of both models handed to the study's writer thread: times, then the
/// linear and the nonlinear rows one after the other.
type RowBlock = (Vec<f64>, Vec<f64>, Vec<f64>);

/// What the writer thread hands back: the CSV bodies, `poses.csv`'s, the page data.
type Written = (
    Vec<std::io::BufWriter<std::fs::File>>,
    Option<std::io::BufWriter<std::fs::File>>,
    crate::html::PageRecorder,
);

/// Rows per block handed between the threads.
const BLOCK_ROWS: usize = 1024;

/// Runs both models in step and builds the report (no files written; use
/// [`run`] for those): [`prepare`] and [`run_prepared`] with no sink.
pub fn compute(sc: &Scenario, c: &Common, outputs: &[String]) -> Result<Computed> {
    let prep = prepare(sc, c, outputs)?;
    run_prepared(sc, prep, &mut |_, _, _| Ok(()))
}

/// Runs a prepared study: the linear model on a thread of its own, the 29-body
/// model on this one, the modes beside them; every output sample of both (time,
/// linear row, nonlinear row: the columns of [`Prepared`]) goes, as the
/// simulation reaches it, to the report's accumulators ([`study::StudyPass`]), to the
/// figures' reducers and to `sink` (the CSV files). Nothing grows with the
/// record but the output grid itself.
pub fn run_prepared(sc: &Scenario, prep: Prepared, sink: &mut RowSink<'_>) -> Result<Computed> {
    let start = Instant::now();
    let pb = crate::progress::bar(4, "study");
    let Prepared {
        tb,
        lin_model,
        lin_columns,
        non_columns,
        lin_outputs,
        non_outputs,
        ride,
        lin_names,
        non_names,
        samples,
        pose_every,
    } = prep;
    let layout = tb.layout().clone();
    // Each model over the road with its own tyres (the 29-body model has twin
    // rear tyres where the 7-DOF one has one per side).
    let passage = sc.passage(lin_model.tyres())?;
    let non_passage = sc.passage(tb.road_tyres())?;
    let events = axle_events(&passage, sc.t_end);
    // The output grid, computed on demand (never held: memory independent of the
    // record's length).
    let times = sc.grid();
    let mut pass = study::StudyPass::new(sc, &events, samples)?;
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
    let mut ride_acc = [
        study::RideAcc::new(
            &lin_columns,
            sc.sample_rate,
            &az,
            &lin_static,
            false,
            "linear",
        )?,
        study::RideAcc::new(
            &non_columns,
            sc.sample_rate,
            &az,
            &non_static,
            true,
            "nonlinear",
        )?,
    ];
    let t_last = times.last().unwrap_or(0.0);
    let plotted: Vec<(usize, crate::svg::Reducer, crate::svg::Reducer)> = FIGURES
        .iter()
        .filter_map(|(c, _, _)| {
            crate::history::STUDY_COLUMNS
                .iter()
                .position(|s| s == c)
                .map(|j| {
                    (
                        j,
                        crate::svg::Reducer::new(times.get(0), t_last),
                        crate::svg::Reducer::new(times.get(0), t_last),
                    )
                })
        })
        .collect();
    let mut plotted = plotted;
    pb.inc(1);
    let (tx, rx) = std::sync::mpsc::sync_channel::<Block>(2);
    let lin_width = lin_columns.len();
    let non_context = format!("29-body simulation ({})", tb.variant().name());
    let (lin_res, non_res, modes_res) = std::thread::scope(|scope| {
        let lin_thread = scope.spawn(|| {
            let t0 = Instant::now();
            let mut block: Block = (Vec::with_capacity(BLOCK_ROWS), Vec::new());
            let tx = tx;
            let r = trolleybus::channels::seven_rows(
                &lin_model,
                &layout,
                &passage,
                times,
                &crate::cmd::outputs::refs(&lin_names),
                |t, row| -> std::result::Result<(), models::StreamError> {
                    block.0.push(t);
                    block.1.extend_from_slice(row);
                    if block.0.len() == BLOCK_ROWS {
                        let full = std::mem::replace(
                            &mut block,
                            (Vec::with_capacity(BLOCK_ROWS), Vec::new()),
                        );
                        // A closed channel: the simulation stopped (its error is
                        // the one reported).
                        tx.send(full).map_err(|_| {
                            models::StreamError::Cli(CliError::Model {
                                context: "linear 7-DOF response".into(),
                                reason: "the 29-body run stopped".into(),
                            })
                        })?;
                    }
                    Ok(())
                },
            );
            if r.is_ok() && !block.0.is_empty() {
                let _ = tx.send(block);
            }
            (
                r.map_err(|e| e.into_cli("linear 7-DOF response")),
                t0.elapsed().as_secs_f64(),
            )
        });
        // The modes and report.html's scene, FRFs and mode shapes need nothing of
        // the run: computed beside it, on the core the simulation leaves free.
        let modes_thread = scope.spawn(|| -> Result<(Modes, crate::html::Extras, f64)> {
            let (modes_res, shapes) = rayon::join(
                || models::trolleybus_modes(&tb),
                || crate::html::body_modes_on_seven(&tb),
            );
            let mut modes = Modes {
                linear: models::linear_modes(&lin_model),
                nonlinear: modes_res?,
                pairs: Vec::new(),
            };
            let t0 = Instant::now();
            let extras =
                crate::html::extras(&tb, &lin_model, &passage, times, &mut modes, shapes?)?;
            Ok((modes, extras, t0.elapsed().as_secs_f64()))
        });
        let t0 = Instant::now();
        let opts = sc.integrator.for_vehicle();
        let (mut current, mut at): (Block, usize) = ((Vec::new(), Vec::new()), 0);
        let (mut a7, mut b7) = ([0.0; 7], [0.0; 7]);
        let non_res = tb
            .simulate_channel_rows_posed(
                &non_passage,
                times,
                &opts,
                &crate::cmd::outputs::refs(&non_names),
                pose_every,
                |t, row| -> std::result::Result<(), models::StreamError> {
                    if at == current.0.len() {
                        current = rx.recv().map_err(|_| {
                            models::StreamError::Cli(CliError::Model {
                                context: "linear 7-DOF response".into(),
                                reason: "it ended before the 29-body run".into(),
                            })
                        })?;
                        at = 0;
                    }
                    let (tl, lin) = (
                        current.0[at],
                        &current.1[at * lin_width..(at + 1) * lin_width],
                    );
                    at += 1;
                    if (tl - t).abs() > 1e-9 * t.abs().max(1.0) {
                        return Err(models::StreamError::Cli(CliError::Model {
                            context: "the study's output grid".into(),
                            reason: format!("linear sample at {tl} s against nonlinear at {t} s"),
                        }));
                    }
                    a7.copy_from_slice(&lin[..7]);
                    b7.copy_from_slice(&row[..7]);
                    pass.push(t, &a7, &b7);
                    ride_acc[0].push(lin);
                    ride_acc[1].push(row);
                    for (j, rl, rn) in plotted.iter_mut() {
                        rl.push(t, lin[*j] * 1e3);
                        rn.push(t, row[*j] * 1e3);
                    }
                    sink(t, lin, row).map_err(models::StreamError::Cli)
                },
            )
            .map_err(|e| e.into_cli(&non_context));
        // The linear thread may wait on a full channel: closing it releases it.
        drop(rx);
        let t_non = t0.elapsed().as_secs_f64();
        let lin_res = lin_thread.join().unwrap_or_else(|_| {
            (
                Err(CliError::Model {
                    context: "linear 7-DOF response".into(),
                    reason: "its thread panicked".into(),
                }),
                0.0,
            )
        });
        let modes_res = modes_thread.join().map_err(|_| CliError::Model {
            context: "modes".into(),
            reason: "their thread panicked".into(),
        });
        (lin_res, non_res.map(|s| (s, t_non)), modes_res)
    });
    // The linear model's own error comes first: the simulation's is then only
    // that its partner stopped.
    let (lin_ok, t_lin) = lin_res;
    lin_ok?;
    let (summary, t_non) = non_res?;
    crate::provenance::record_run(
        &format!("29-body {}", tb.variant().name()),
        &sc.integrator.for_vehicle(),
        &summary.stats,
    );
    let (modes, extras, html_s) = modes_res??;
    pb.inc(2);
    crate::checks::stable(&modes.linear, "linear 7-DOF model")?;
    crate::checks::stable(&modes.nonlinear, "29-body model")?;
    pb.inc(1);
    let coverage = study::Coverage {
        paper_track: sc.track == road::Track::skoda_vyzkum(),
        last_obstacle_end: study::last_obstacle_end(&passage),
        t_end: sc.t_end,
    };
    let mut timing = BTreeMap::new();
    timing.insert("linear_s".to_string(), t_lin);
    timing.insert("nonlinear_s".to_string(), t_non);
    let mut r = pass.report(sc, coverage, events, modes, timing)?;
    r.warnings = crate::warn::all();
    let [lin_ride, non_ride] = ride_acc;
    for (model, acc) in [("linear", lin_ride), ("nonlinear", non_ride)] {
        let (comfort, loads) = acc.finish()?;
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
    let mut reduced: [Reduced; 2] = [BTreeMap::new(), BTreeMap::new()];
    for (j, rl, rn) in plotted {
        let c = crate::history::STUDY_COLUMNS[j].to_string();
        reduced[0].insert(c.clone(), rl.finish());
        reduced[1].insert(c, rn.finish());
    }
    r.timing
        .insert("total_s".into(), start.elapsed().as_secs_f64());
    pb.finish_and_clear();
    Ok(Computed {
        report: r,
        lin_outputs,
        non_outputs,
        ride,
        reduced,
        extras,
        html_s,
    })
}

/// The names of the paper's columns followed by `outputs` (`all`: every
/// non-paper column of `columns`).
fn paper_and(columns: &[String], outputs: &[String]) -> Vec<String> {
    let mut names: Vec<String> = crate::history::STUDY_COLUMNS
        .iter()
        .map(|s| s.to_string())
        .collect();
    if outputs.iter().any(|n| n == "all") {
        names.extend(
            columns
                .iter()
                .filter(|n| {
                    !crate::history::STUDY_COLUMNS.contains(&n.as_str()) && !crate::html::is_pose(n)
                })
                .cloned(),
        );
    } else {
        names.extend(outputs.iter().cloned());
    }
    names
}

/// One CSV file of a study: its name, the model whose rows it takes (0 linear,
/// 1 nonlinear), the columns (names, and their places in the row).
struct CsvFile {
    file: &'static str,
    model: usize,
    names: Vec<String>,
    cols: Vec<usize>,
}

impl CsvFile {
    fn new(file: &'static str, model: usize, names: Vec<String>, row: &[String]) -> Self {
        // As `History::write_csv`: a name the rows lack is left out.
        let (names, cols): (Vec<String>, Vec<usize>) = names
            .into_iter()
            .filter_map(|n| row.iter().position(|c| *c == n).map(|j| (n, j)))
            .unzip();
        Self {
            file,
            model,
            names,
            cols,
        }
    }
}

/// The SVG file names of a study.
fn svg_names() -> Vec<String> {
    let mut v = Vec::new();
    for (c, n, _) in FIGURES {
        v.push(format!("fig{n}_{c}.svg"));
        v.push(format!("overlay_{c}.svg"));
    }
    v
}

/// `tbus study --out DIR`: the CSVs are written into the new result directory
/// as the models compute them, the report, the SVGs and the page after the
/// run, and the whole set is then swapped in for `DIR`.
pub fn run(sc: &Scenario, c: &Common, a: &StudyArgs) -> Result<String> {
    let prep = prepare(sc, c, &a.outputs.outputs)?;
    let csvs = [
        CsvFile::new(
            "linear.csv",
            0,
            paper_and(&prep.lin_columns, &prep.lin_outputs),
            &prep.lin_columns,
        ),
        CsvFile::new(
            "nonlinear.csv",
            1,
            paper_and(&prep.non_columns, &prep.non_outputs),
            &prep.non_columns,
        ),
        CsvFile::new("linear_ride.csv", 0, prep.ride.clone(), &prep.lin_columns),
        CsvFile::new(
            "nonlinear_ride.csv",
            1,
            prep.ride.clone(),
            &prep.non_columns,
        ),
    ];
    let dir = &a.out;
    let poses = CsvFile::new(
        "poses.csv",
        1,
        prep.non_columns
            .iter()
            .filter(|n| crate::html::is_pose(n))
            .cloned()
            .collect(),
        &prep.non_columns,
    );
    let mut names = svg_names();
    names.extend(["report.json", "report.md", "report.html"].map(String::from));
    names.extend(csvs.iter().map(|f| f.file.to_string()));
    if !poses.names.is_empty() {
        names.push(poses.file.to_string());
    }
    // Entries of the staging directory are made under the interrupt lock
    // (output::DirStage); the rows are appended outside it.
    let (stage, mut bodies, mut pose_body) = crate::interrupt::critical(|| -> Result<_> {
        let stage = crate::output::DirStage::begin(dir, &names)?;
        let bodies = csvs
            .iter()
            .map(|f| stage.body(f.file))
            .collect::<Result<Vec<_>>>()?;
        let pose_body = if poses.names.is_empty() {
            None
        } else {
            Some(stage.body(poses.file)?)
        };
        Ok((stage, bodies, pose_body))
    })?;
    // report.html's data, gathered as the rows come (bounded: crate::html).
    let times = sc.grid();
    let (t0, t1) = (times.first().unwrap_or(0.0), times.last().unwrap_or(0.0));
    let mut page = crate::html::PageRecorder::new(
        csvs.iter()
            .map(|f| {
                let model = if f.model == 0 { "linear" } else { "nonlinear" };
                crate::html::PageFile::new(f.file, model, &f.names)
            })
            .collect(),
        t0,
        t1,
        prep.samples,
    );
    page.set_pose_names(&poses.names);
    // The rows go in blocks to a writer thread (CSV text, the page's data, the
    // poses at the frames), so that the simulation's thread only simulates.
    let (lin_width, non_width) = (prep.lin_columns.len(), prep.non_columns.len());
    let (tx, rx) = std::sync::mpsc::sync_channel::<RowBlock>(4);
    let (computed, written) = std::thread::scope(|scope| {
        let csvs = &csvs;
        let poses = &poses;
        let writer = scope.spawn(move || -> Result<Written> {
            let write = |w: &mut std::io::BufWriter<std::fs::File>, file: &str, line: &str| {
                std::io::Write::write_all(w, line.as_bytes()).map_err(|source| CliError::Write {
                    path: dir.join(file),
                    source,
                })
            };
            let (mut line, mut vals, mut k) = (String::new(), Vec::new(), 0usize);
            for (ts, lins, nons) in rx {
                for (i, &t) in ts.iter().enumerate() {
                    let lin = &lins[i * lin_width..(i + 1) * lin_width];
                    let non = &nons[i * non_width..(i + 1) * non_width];
                    for (fi, (f, w)) in csvs.iter().zip(bodies.iter_mut()).enumerate() {
                        let row = if f.model == 0 { lin } else { non };
                        vals.clear();
                        vals.extend(f.cols.iter().map(|&j| row[j]));
                        line.clear();
                        crate::history::push_csv_row(&mut line, t, &vals);
                        write(w, f.file, &line)?;
                        page.push(fi, t, &vals);
                    }
                    if let Some(w) = pose_body.as_mut()
                        && page.is_frame(k)
                    {
                        vals.clear();
                        vals.extend(poses.cols.iter().map(|&j| non[j]));
                        line.clear();
                        crate::history::push_csv_row(&mut line, t, &vals);
                        write(w, poses.file, &line)?;
                        page.push_poses(t, &vals);
                    }
                    k += 1;
                }
            }
            Ok((bodies, pose_body, page))
        });
        let mut block: RowBlock = (Vec::with_capacity(BLOCK_ROWS), Vec::new(), Vec::new());
        let stopped = || CliError::Model {
            context: "the study's output".into(),
            reason: "its writer stopped".into(),
        };
        let computed = run_prepared(sc, prep, &mut |t, lin, non| {
            block.0.push(t);
            block.1.extend_from_slice(lin);
            block.2.extend_from_slice(non);
            if block.0.len() == BLOCK_ROWS {
                let full = std::mem::replace(
                    &mut block,
                    (Vec::with_capacity(BLOCK_ROWS), Vec::new(), Vec::new()),
                );
                tx.send(full).map_err(|_| stopped())?;
            }
            Ok(())
        });
        let flushed = if computed.is_ok() && !block.0.is_empty() {
            tx.send(block).map_err(|_| stopped())
        } else {
            Ok(())
        };
        drop(tx);
        let written = writer.join().unwrap_or_else(|_| {
            Err(CliError::Model {
                context: "the study's output".into(),
                reason: "its writer thread panicked".into(),
            })
        });
        (computed.and_then(|c| flushed.map(|_| c)), written)
    });
    // The writer's own error first: the run's is then only that it stopped.
    let (bodies, pose_body, page) = written?;
    let computed = computed?;
    let k = computed;
    let r = k.report;
    let mut json = serde_json::to_value(&r).map_err(CliError::model("report.json"))?;
    if let Some(p) = crate::provenance::current() {
        crate::provenance::attach(&mut json, &p);
    }
    let json = serde_json::to_string_pretty(&json).map_err(CliError::model("report.json"))? + "\n";
    let t0 = Instant::now();
    let report_value: serde_json::Value =
        serde_json::from_str(&json).map_err(CliError::model("report.json"))?;
    let data = page.finish();
    let (svgs, page) = rayon::join(
        || figures(&k.reduced[0], &k.reduced[1], &r.scenario.events),
        || crate::html::page(&report_value, &data, &k.extras),
    );
    let html_s = k.html_s + t0.elapsed().as_secs_f64();
    let markdown = report::markdown(&r);
    // The provenance (with the integrator's statistics) heads every CSV.
    let comment = crate::provenance::csv_comment();
    crate::interrupt::critical(|| -> Result<()> {
        for (f, w) in csvs.iter().zip(bodies) {
            let head = comment.clone() + &crate::history::csv_header(&f.names);
            stage.finish_with_head(f.file, w, &head)?;
        }
        if let Some(w) = pose_body {
            let head = comment.clone() + &crate::history::csv_header(&poses.names);
            stage.finish_with_head(poses.file, w, &head)?;
        }
        for (name, svg) in &svgs {
            stage.write(name, svg.as_bytes())?;
        }
        stage.write("report.json", json.as_bytes())?;
        stage.write("report.md", markdown.as_bytes())?;
        stage.write("report.html", page.as_bytes())?;
        stage.publish()
    })?;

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
        names.len(),
        dir.display()
    );
    Ok(s)
}
