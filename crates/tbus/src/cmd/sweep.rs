//! `tbus sweep`: speeds and vehicle parameters over a grid, in parallel.
//!
//! The grid is the Cartesian product of `--speeds` and every `--param PATH=v1,v2,…`.
//! A parameter path addresses any number in the vehicle data file, with dots between
//! table keys and `[i]` for array elements (`bodies.car_body.mass`,
//! `bodies.car_body.cog[2]`, `tables.damper_front.f[3]`); the paths are checked
//! before the sweep starts, and the data set is re-validated at each point.
//!
//! One row per grid point and model, in grid order (`index` is the grid index,
//! speeds outermost, then the parameters in the order given), so the file is
//! byte-identical from run to run whatever the number of threads. A point that fails
//! (invalid data at that value, a failed simulation) is a row with `status` `error`,
//! empty metrics and the one-line message in the last column, `message`; the sweep
//! goes on. Metrics: `max|x|` (m) and the envelope decay rate σ (1/s, `NaN` when no
//! decay could be fitted) of z, z1, z2, z3, as defined in [`crate::report`].
//!
//! While it runs, finished rows are appended (in completion order, flushed at once)
//! to a temporary file of this process, `.FILE.tbus-PID.rows`. On SIGINT or SIGTERM
//! that file becomes `FILE.partial` and a line on stderr says how many rows it holds;
//! `--resume` then reads `FILE.partial` (or, if there is none, a complete `FILE`) and
//! skips every point it holds, so an interrupted or extended sweep computes only the
//! missing points. At the end `FILE` is written atomically and `FILE.partial` removed.
//! The first line of `FILE` is the provenance comment (`# provenance: {…}`).

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use rayon::prelude::*;

use crate::cli::{Common, SweepArgs, SweepModels};
use crate::error::{CliError, Result};
use crate::history::History;
use crate::models;
use crate::scenario::{AxleEvent, Scenario, axle_events};

/// A parsed `--param`.
#[derive(Debug, Clone)]
pub struct ParamAxis {
    /// Dotted path.
    pub path: String,
    /// Values.
    pub values: Vec<f64>,
}

/// Parses `PATH=v1,v2,…`.
pub fn parse_param(s: &str) -> Result<ParamAxis> {
    let bad = |reason: String| CliError::Option {
        name: "param",
        reason,
    };
    let (path, vals) = s
        .split_once('=')
        .ok_or_else(|| bad(format!("`{s}` is not PATH=V1,V2,…")))?;
    let values = vals
        .split(',')
        .map(|v| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(format!("`{v}` in `{s}` is not a finite number")))
        })
        .collect::<Result<Vec<f64>>>()?;
    if path.trim().is_empty() || values.is_empty() {
        return Err(bad(format!("`{s}` needs a path and at least one value")));
    }
    Ok(ParamAxis {
        path: path.trim().to_string(),
        values,
    })
}

/// Sets the number at `path` in a TOML document.
pub fn set_path(doc: &mut toml::Value, path: &str, x: f64) -> Result<()> {
    let bad = |reason: String| CliError::Option {
        name: "param",
        reason: format!("`{path}`: {reason}"),
    };
    let mut cur = doc;
    for part in path.split('.') {
        let (key, idx) = match part.split_once('[') {
            Some((k, rest)) => {
                let i: usize = rest
                    .strip_suffix(']')
                    .and_then(|n| n.parse().ok())
                    .ok_or_else(|| bad(format!("bad index in `{part}`")))?;
                (k, Some(i))
            }
            None => (part, None),
        };
        cur = cur
            .get_mut(key)
            .ok_or_else(|| bad(format!("no key `{key}` in the vehicle data")))?;
        if let Some(i) = idx {
            cur = cur
                .get_mut(i)
                .ok_or_else(|| bad(format!("index {i} out of range at `{key}`")))?;
        }
    }
    match cur {
        toml::Value::Float(_) | toml::Value::Integer(_) => {
            *cur = toml::Value::Float(x);
            Ok(())
        }
        other => Err(bad(format!("is a {}, not a number", other.type_str()))),
    }
}

fn vehicle_at(
    base: &toml::Value,
    axes: &[ParamAxis],
    point: &[f64],
) -> Result<trolleybus::VehicleData> {
    let mut doc = base.clone();
    for (a, &x) in axes.iter().zip(point) {
        set_path(&mut doc, &a.path, x)?;
    }
    let text = toml::to_string(&doc).map_err(CliError::model("vehicle data"))?;
    let ctx = axes
        .iter()
        .zip(point)
        .map(|(a, x)| format!("{}={x}", a.path))
        .collect::<Vec<_>>()
        .join(", ");
    trolleybus::VehicleData::from_toml_str(&text)
        .map_err(CliError::model(format!("vehicle data with {ctx}")))
}

const METRIC_COLUMNS: [&str; 8] = [
    "z_max_abs",
    "z1_max_abs",
    "z2_max_abs",
    "z3_max_abs",
    "z_rate",
    "z1_rate",
    "z2_rate",
    "z3_rate",
];

/// The sweep's metrics of one history (see the module documentation): one pass
/// over each column, no comparison of the run with itself.
fn metrics_row(h: &History, sc: &Scenario, events: &[AxleEvent], model: &str) -> Result<Vec<f64>> {
    let mut max_abs = Vec::with_capacity(4);
    let mut rate = Vec::with_capacity(4);
    for c in ["z", "z1", "z2", "z3"] {
        let v = h.column(c).ok_or_else(|| CliError::Model {
            context: format!("{model} model"),
            reason: format!("no column `{c}` in its history"),
        })?;
        let m = crate::report::coord_metrics(&h.t, v, events, c, model, sc.t_end)?;
        max_abs.push(m.max_abs);
        rate.push(m.decay.envelope_rate.unwrap_or(f64::NAN));
    }
    max_abs.extend(rate);
    Ok(max_abs)
}

/// A CSV field holding free text: quoted, quotes doubled, on one line.
fn quoted(s: &str) -> String {
    format!("\"{}\"", s.replace(['\n', '\r'], " ").replace('"', "\"\""))
}

/// The largest `--jobs`: this many threads per core.
pub const JOBS_PER_CORE: usize = 4;

/// `--jobs`, capped at [`JOBS_PER_CORE`] × the number of cores (with a message).
pub fn capped_jobs(requested: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let cap = JOBS_PER_CORE * cores;
    if requested > cap {
        crate::note(&format!(
            "tbus: --jobs {requested} capped at {cap} ({JOBS_PER_CORE} per core, {cores} core(s))"
        ));
        cap
    } else {
        requested
    }
}

/// A vehicle of the grid with what every speed of it shares: its data, the
/// derived 7-DOF set and the linear model built from it.
struct Derived {
    data: trolleybus::VehicleData,
    params: linear7::Params,
    linear: linear7::Model,
}

/// The vehicles of the grid by their parameter values (bit patterns), so that the
/// speeds of one vehicle derive its 7-DOF set and build its linear model once: the
/// derivation (lumped nonlinear statics) costs about three times the linear
/// response on the paper's track. A row equals the uncached one to rounding: the
/// eigen solver's last bits vary between builds of one model (measured ≤ 1.7e-13
/// relative over a 1000-speed sweep).
type DerivedCache = Mutex<BTreeMap<Vec<u64>, Arc<Derived>>>;

fn derived(
    cache: &DerivedCache,
    base: &toml::Value,
    axes: &[ParamAxis],
    p: &[f64],
) -> Result<Arc<Derived>> {
    let key: Vec<u64> = p.iter().map(|x| x.to_bits()).collect();
    if let Some(d) = cache
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .get(&key)
    {
        return Ok(d.clone());
    }
    // Computed outside the lock: two threads may both derive one vehicle, with
    // identical results.
    let data = vehicle_at(base, axes, p)?;
    let params = models::derive_params(&data)?;
    let linear = models::linear_model(&params)?;
    let d = Arc::new(Derived {
        data,
        params,
        linear,
    });
    cache
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .insert(key, d.clone());
    Ok(d)
}

/// One grid point with one model: its row after the common prefix.
fn point_row(
    cache: &DerivedCache,
    base: &toml::Value,
    axes: &[ParamAxis],
    sc: &Scenario,
    v: f64,
    p: &[f64],
    model: &str,
) -> Result<Vec<f64>> {
    let d = derived(cache, base, axes, p)?;
    let (data, params) = (&d.data, &d.params);
    // Without --t-end each speed gets its own default end time (the last obstacle
    // passed plus the decay time), as a single run at that speed would.
    let sc_point = Scenario {
        speed: v / 3.6,
        speed_kmh: v,
        ..sc.clone()
    }
    .with_tyres(&params.tyres())?;
    let h = if model == "linear" {
        models::linear_history(&d.linear, &sc_point)?
    } else {
        models::nonlinear_history(data, trolleybus::Variant::Nonlinear, &sc_point)?
    };
    let events = axle_events(&sc_point.passage(params.tyres())?, sc_point.t_end);
    metrics_row(&h, &sc_point, &events, model)
}

/// `FILE.partial` beside `FILE`.
fn partial_path(out: &Path) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "sweep.csv".into());
    out.with_file_name(format!("{name}.partial"))
}

/// Rows of an earlier run of the same sweep, by their prefix (`index,speed,…,model`).
fn earlier_rows(path: &Path, header: &str, n_prefix: usize) -> Result<BTreeMap<String, String>> {
    let text = crate::output::read_text(path)?;
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    if lines.next() != Some(header) {
        return Err(CliError::Option {
            name: "resume",
            reason: format!(
                "{} was written by a different sweep (its header is not `{header}`)",
                path.display()
            ),
        });
    }
    let mut rows = BTreeMap::new();
    for l in lines.filter(|l| !l.trim().is_empty()) {
        let fields: Vec<&str> = l.splitn(n_prefix + 1, ',').collect();
        if fields.len() == n_prefix + 1 {
            rows.insert(fields[..n_prefix].join(","), l.to_string());
        }
    }
    Ok(rows)
}

/// Runs the command; returns the text for stdout.
pub fn run(sc: &Scenario, c: &Common, a: &SweepArgs) -> Result<String> {
    let axes = a
        .params
        .iter()
        .map(|s| parse_param(s))
        .collect::<Result<Vec<_>>>()?;
    let speeds = if a.speeds.is_empty() {
        vec![sc.speed_kmh]
    } else {
        a.speeds.clone()
    };
    for &v in &speeds {
        if !(v > 0.0 && v <= 200.0) {
            return Err(CliError::Option {
                name: "speeds",
                reason: format!("{v} km/h is outside (0, 200] km/h"),
            });
        }
    }
    let base_data = models::vehicle(c)?;
    let mut base: toml::Value = toml::from_str(
        &base_data
            .to_toml_string()
            .map_err(CliError::model("vehicle data"))?,
    )
    .map_err(CliError::model("vehicle data"))?;
    // The file's `[[uncertainty]]` ranges play no part in a sweep; without them
    // a point's data is not re-checked against every range (about ten times the
    // cost of loading the data itself).
    if let Some(t) = base.as_table_mut() {
        t.remove("uncertainty");
    }
    // Every path must address a number (a typo fails here, before any work); the
    // values are checked per point, where a bad one becomes an error row.
    for ax in &axes {
        set_path(&mut base.clone(), &ax.path, ax.values[0])?;
    }
    // The grid: speeds × axes, row-major.
    let mut grid: Vec<(f64, Vec<f64>)> = speeds.iter().map(|&v| (v, vec![])).collect();
    for ax in &axes {
        grid = grid
            .into_iter()
            .flat_map(|(v, p)| {
                ax.values
                    .iter()
                    .map(move |&x| (v, [p.clone(), vec![x]].concat()))
            })
            .collect();
    }
    let models_run: Vec<&str> = match a.models {
        SweepModels::Linear => vec!["linear"],
        SweepModels::Nonlinear => vec!["nonlinear"],
        SweepModels::Both => vec!["linear", "nonlinear"],
    };
    let mut header = vec!["index".to_string(), "speed_kmh".into()];
    header.extend(axes.iter().map(|a| a.path.clone()));
    header.push("model".into());
    header.push("status".into());
    header.extend(METRIC_COLUMNS.iter().map(|s| s.to_string()));
    header.push("message".into());
    let header = header.join(",");
    let n_prefix = 3 + axes.len();

    type Job<'a> = (usize, &'a (f64, Vec<f64>), &'a str);
    let jobs: Vec<Job> = grid
        .iter()
        .enumerate()
        .flat_map(|(i, g)| models_run.iter().map(move |m| (i, g, *m)))
        .collect();
    let prefix = |(i, (v, p), model): &Job| {
        let mut s = format!("{i},{v}");
        for x in p {
            s += &format!(",{x}");
        }
        s + "," + model
    };

    let partial = partial_path(&a.out);
    let mut earlier = BTreeMap::new();
    if a.resume {
        let from = [&partial, &a.out].into_iter().find(|p| p.is_file());
        if let Some(p) = from {
            earlier = earlier_rows(p, &header, n_prefix)?;
        }
    }
    let mut rows: Vec<Option<String>> = jobs.iter().map(|j| earlier.remove(&prefix(j))).collect();
    let resumed = rows.iter().filter(|r| r.is_some()).count();

    // The running file: header and resumed rows first, then rows as they finish.
    let out_name = a
        .out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "sweep.csv".into());
    let tmp = a
        .out
        .with_file_name(format!(".{out_name}.tbus-{}.rows", std::process::id()));
    let werr = |source| CliError::Write {
        path: tmp.clone(),
        source,
    };
    crate::output::create_parent(&a.out)?;
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)
        .map_err(werr)?;
    let count = Arc::new(AtomicUsize::new(resumed));
    let keep = crate::interrupt::KeepGuard::new(crate::interrupt::Keep {
        from: tmp.clone(),
        to: partial.clone(),
        rows: count.clone(),
        hint: "; rerun the same command with --resume to skip them".into(),
    });
    let mut start = header.clone() + "\n";
    for r in rows.iter().flatten() {
        start += r;
        start += "\n";
    }
    f.write_all(start.as_bytes())
        .and_then(|_| f.flush())
        .map_err(werr)?;
    let file = Mutex::new(f);

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(capped_jobs(a.jobs))
        .build()
        .map_err(CliError::model("thread pool"))?;
    let pending: Vec<usize> = (0..jobs.len()).filter(|&k| rows[k].is_none()).collect();
    let cache: DerivedCache = Mutex::new(BTreeMap::new());
    let pb = crate::progress::bar(pending.len() as u64, "sweep");
    let computed: Result<Vec<(usize, String)>> = pool.install(|| {
        pending
            .par_iter()
            .map(|&k| {
                let job = &jobs[k];
                let (_, (v, p), model) = job;
                let res = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    point_row(&cache, &base, &axes, sc, *v, p, model)
                }))
                .unwrap_or_else(|_| {
                    Err(CliError::Model {
                        context: "sweep point".into(),
                        reason: "the model code panicked (a bug: please report it)".into(),
                    })
                });
                let mut line = prefix(job);
                match res {
                    Ok(m) => {
                        line += ",ok";
                        for x in m {
                            line += &format!(",{x}");
                        }
                        line += ",";
                    }
                    Err(e) => {
                        line += ",error";
                        line += &",".repeat(METRIC_COLUMNS.len());
                        line += ",";
                        line += &quoted(&e.to_string());
                    }
                }
                let mut f = file.lock().map_err(|_| CliError::Model {
                    context: "sweep".into(),
                    reason: "a worker panicked".into(),
                })?;
                writeln!(f, "{line}")
                    .and_then(|_| f.flush())
                    .map_err(werr)?;
                count.fetch_add(1, Ordering::SeqCst);
                pb.inc(1);
                Ok((k, line))
            })
            .collect()
    });
    pb.finish_and_clear();
    let computed = match computed {
        Ok(c) => c,
        Err(e) => {
            // A write failed (a full disk): the finished rows are kept as on an
            // interrupt, and the error says where.
            drop(keep);
            let n = count.load(Ordering::SeqCst);
            return Err(match std::fs::rename(&tmp, &partial) {
                Ok(()) => CliError::Model {
                    context: e.to_string(),
                    reason: format!(
                        "kept {n} finished row(s) in {}; rerun with --resume to skip them",
                        partial.display()
                    ),
                },
                Err(_) => {
                    let _ = std::fs::remove_file(&tmp);
                    e
                }
            });
        }
    };
    for (k, line) in computed {
        rows[k] = Some(line);
    }
    let mut text = crate::provenance::csv_comment() + &header + "\n";
    let mut failed = 0;
    for r in rows.iter().flatten() {
        if r.splitn(n_prefix + 2, ',').nth(n_prefix) == Some("error") {
            failed += 1;
        }
        text += r;
        text += "\n";
    }
    let written = crate::output::write_atomic(&a.out, text.as_bytes());
    drop(keep);
    let _ = std::fs::remove_file(&tmp);
    written?;
    if partial.is_file() {
        let _ = std::fs::remove_file(&partial);
    }
    Ok(format!(
        "sweep: {} grid points × {} model(s) = {} rows ({failed} failed, {resumed} resumed): wrote {}",
        grid.len(),
        models_run.len(),
        jobs.len(),
        a.out.display()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_set_numbers_and_reject_the_rest() {
        let mut v: toml::Value =
            toml::from_str("a = 1.0\n[b]\nc = [1.0, 2.0]\nname = \"x\"\n").unwrap();
        set_path(&mut v, "b.c[1]", 5.0).unwrap();
        assert_eq!(v["b"]["c"][1].as_float(), Some(5.0));
        assert!(set_path(&mut v, "b.name", 1.0).is_err());
        assert!(set_path(&mut v, "b.d", 1.0).is_err());
        assert!(set_path(&mut v, "b.c[7]", 1.0).is_err());
        let p = parse_param("bodies.car_body.mass=8000,8252,8500").unwrap();
        assert_eq!(p.values.len(), 3);
        assert!(parse_param("x=1,abc").is_err());
        assert!(parse_param("noequals").is_err());
    }
}
