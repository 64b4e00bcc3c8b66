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
//! The first line of `FILE` is the provenance comment (`# provenance: {…}`), the
//! second the grid record, `# grid: {"points":P,"models":[…],"sha256":"…"}`: the
//! number of grid points, the models run at each, and a SHA-256 over everything
//! that decides the rows (the header, every row's prefix, the vehicle data, the
//! track, the sample rate, the end time and the integrator).
//!
//! `--shard K/N` runs only the grid points i with i mod N = K (interleaved, so the
//! shards of a sweep over speeds get similar work); the file is a sweep file of
//! those rows, its grid record carrying `"shard":"K/N"`. `tbus sweep merge PARTS…
//! --out FILE` joins shard files: it refuses parts whose grid records or headers
//! differ, a point present twice and a point present in none (naming them), and
//! writes the rows in grid order under a grid record without `shard`, so that the
//! merged file equals the unsharded sweep's byte for byte after the provenance line.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use rayon::prelude::*;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::cli::{Common, MergeArgs, SweepAction, SweepArgs, SweepModels};
use crate::error::{CliError, Result};
use crate::history::History;
use crate::models;
use study::{AxleEvent, Scenario, axle_events};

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

/// Parses `--shard K/N` (0 ≤ K < N).
pub fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let bad = || CliError::Option {
        name: "shard",
        reason: format!("`{s}` is not K/N with whole numbers 0 <= K < N"),
    };
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let k: usize = k.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if n == 0 || k >= n {
        return Err(bad());
    }
    Ok((k, n))
}

/// The grid record of a sweep file (its `# grid: {…}` line).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridRecord {
    /// Number of grid points (rows = points × models).
    pub points: usize,
    /// The models run at each point, in row order.
    pub models: Vec<String>,
    /// SHA-256 (hex) of what decides the rows (see the module documentation).
    pub sha256: String,
    /// `K/N` in a shard's file; absent in a whole (or merged) sweep.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<String>,
}

impl GridRecord {
    /// The comment line, with its newline.
    pub fn line(&self) -> String {
        let json = serde_json::to_string(self).unwrap_or_else(|_| "{}".into());
        format!("{GRID_PREFIX}{json}\n")
    }
}

/// Start of the grid record's line.
pub const GRID_PREFIX: &str = "# grid: ";

fn hex(d: &[u8]) -> String {
    d.iter().map(|x| format!("{x:02x}")).collect()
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

/// The metrics of a row, after `status` (see the module documentation).
pub const METRIC_COLUMNS: [&str; 8] = [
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
        let m = study::coord_metrics(&h.t, v, events, c, model, sc.t_end)?;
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

/// Runs grid points one at a time with the sweep's own code (the Python bindings'
/// `tbus.sweep`): the same rows as `tbus sweep` for the same points, the
/// vehicles derived once per set of parameter values.
pub struct PointRunner {
    base: toml::Value,
    axes: Vec<ParamAxis>,
    cache: DerivedCache,
}

impl PointRunner {
    /// A runner over `data` varying the numbers at `paths` (checked here: each must
    /// address a number).
    pub fn new(data: &trolleybus::VehicleData, paths: &[String]) -> Result<Self> {
        let base = base_doc(data)?;
        let axes: Vec<ParamAxis> = paths
            .iter()
            .map(|p| ParamAxis {
                path: p.clone(),
                values: vec![0.0],
            })
            .collect();
        for ax in &axes {
            let mut doc = base.clone();
            let x = get_number(&base, &ax.path).unwrap_or(0.0);
            set_path(&mut doc, &ax.path, x)?;
        }
        Ok(Self {
            base,
            axes,
            cache: Mutex::new(BTreeMap::new()),
        })
    }

    /// The metrics ([`METRIC_COLUMNS`]) of `model` (`linear` or `nonlinear`) at
    /// `speed_kmh` with the parameters at `values` (in the order of the paths).
    pub fn run(
        &self,
        sc: &Scenario,
        speed_kmh: f64,
        values: &[f64],
        model: &str,
    ) -> Result<Vec<f64>> {
        if !(speed_kmh > 0.0 && speed_kmh <= 200.0) {
            return Err(CliError::Option {
                name: "speeds",
                reason: format!("{speed_kmh} km/h is outside (0, 200] km/h"),
            });
        }
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            point_row(
                &self.cache,
                &self.base,
                &self.axes,
                sc,
                speed_kmh,
                values,
                model,
            )
        }))
        .unwrap_or_else(|_| {
            Err(CliError::Model {
                context: "sweep point".into(),
                reason: "the model code panicked (a bug: please report it)".into(),
            })
        })
    }
}

/// The number at `path`, if there is one.
fn get_number(doc: &toml::Value, path: &str) -> Option<f64> {
    let mut cur = doc;
    for part in path.split('.') {
        let (key, idx) = match part.split_once('[') {
            Some((k, rest)) => (k, Some(rest.strip_suffix(']')?.parse::<usize>().ok()?)),
            None => (part, None),
        };
        cur = cur.get(key)?;
        if let Some(i) = idx {
            cur = cur.get(i)?;
        }
    }
    cur.as_float()
        .or_else(|| cur.as_integer().map(|i| i as f64))
}

/// The vehicle data as a TOML document (for [`set_path`]).
fn base_doc(data: &trolleybus::VehicleData) -> Result<toml::Value> {
    let mut base: toml::Value = toml::from_str(
        &data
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
    Ok(base)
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
    if let Some(SweepAction::Merge(m)) = &a.action {
        return merge(m);
    }
    let shard = a.shard.as_deref().map(parse_shard).transpose()?;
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
    let base = base_doc(&base_data)?;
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
    let all_jobs: Vec<Job> = grid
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
    // The grid record: the same for every shard of one sweep.
    let mut hash = Sha256::new();
    hash.update(header.as_bytes());
    for j in &all_jobs {
        hash.update(b"\n");
        hash.update(prefix(j).as_bytes());
    }
    hash.update(b"\nvehicle\n");
    hash.update(toml::to_string(&base).unwrap_or_default().as_bytes());
    let t_end = (!sc.t_end_default).then_some(sc.t_end);
    // The track as its file text (every number round-trips), not its Debug form,
    // which would also show caches built on first use.
    let track = sc
        .track
        .to_toml_string()
        .unwrap_or_else(|_| format!("{:?}", sc.track));
    hash.update(
        format!(
            "\ntrack {track}\nsample rate {:?}\nt_end {t_end:?}\nintegrator {:?}",
            sc.sample_rate, sc.integrator
        )
        .as_bytes(),
    );
    let record = GridRecord {
        points: grid.len(),
        models: models_run.iter().map(|m| m.to_string()).collect(),
        sha256: hex(&hash.finalize()),
        shard: shard.map(|(k, n)| format!("{k}/{n}")),
    };
    let jobs: Vec<Job> = match shard {
        Some((k, n)) => all_jobs.into_iter().filter(|j| j.0 % n == k).collect(),
        None => all_jobs,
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
                            // The history CSVs' number form: scientific outside
                            // 1e-5..1e16, where `{}` writes every digit.
                            line.push(',');
                            study::history::push_f64(&mut line, x);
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
    let mut text = crate::provenance::csv_comment() + &record.line() + &header + "\n";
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
    let points = match &record.shard {
        Some(k) => format!(
            "shard {k}: {} of {}",
            jobs.len() / models_run.len(),
            grid.len()
        ),
        None => grid.len().to_string(),
    };
    Ok(format!(
        "sweep: {points} grid points × {} model(s) = {} rows ({failed} failed, {resumed} resumed): wrote {}",
        models_run.len(),
        jobs.len(),
        a.out.display()
    ))
}

/// At most this many points are named in a merge error (then `… and N more`).
const NAMED: usize = 10;

/// `a, b, c` of the first [`NAMED`] items, then `and N more`.
fn name_some(v: &[String]) -> String {
    let mut s = v.iter().take(NAMED).cloned().collect::<Vec<_>>().join(", ");
    if v.len() > NAMED {
        s += &format!(" and {} more", v.len() - NAMED);
    }
    s
}

/// One shard file: its grid record, header and rows.
struct Part {
    record: GridRecord,
    header: String,
    rows: Vec<(usize, String)>,
}

fn read_part(path: &Path) -> Result<Part> {
    let text = crate::output::read_text(path)?;
    let bad = |line: usize, reason: String| CliError::Csv {
        path: path.to_path_buf(),
        line,
        reason,
    };
    let mut record = None;
    let mut header = None;
    let mut rows = Vec::new();
    for (k, l) in text.lines().enumerate() {
        if let Some(json) = l.strip_prefix(GRID_PREFIX) {
            record = Some(
                serde_json::from_str::<GridRecord>(json)
                    .map_err(|e| bad(k + 1, format!("unreadable grid record: {e}")))?,
            );
        } else if l.starts_with('#') || l.trim().is_empty() {
        } else if header.is_none() {
            header = Some(l.to_string());
        } else {
            rows.push((k + 1, l.to_string()));
        }
    }
    let record = record.ok_or_else(|| {
        bad(
            1,
            "no `# grid:` line: not a file of `tbus sweep` (of this version)".into(),
        )
    })?;
    let header = header.ok_or_else(|| bad(1, "no header line".into()))?;
    Ok(Part {
        record,
        header,
        rows,
    })
}

/// `tbus sweep merge`: joins shard files in grid order (see the module documentation).
pub fn merge(m: &MergeArgs) -> Result<String> {
    let parts = m
        .parts
        .iter()
        .map(|p| read_part(p))
        .collect::<Result<Vec<_>>>()?;
    let first = &parts[0];
    let same_grid = |r: &GridRecord| {
        r.points == first.record.points
            && r.models == first.record.models
            && r.sha256 == first.record.sha256
    };
    for (p, path) in parts.iter().zip(&m.parts).skip(1) {
        if !same_grid(&p.record) || p.header != first.header {
            return Err(CliError::Option {
                name: "merge",
                reason: format!(
                    "{} is a part of a different sweep than {} (grid {} points, sha256 {}… \
                     against {} points, sha256 {}…)",
                    path.display(),
                    m.parts[0].display(),
                    p.record.points,
                    &p.record.sha256[..p.record.sha256.len().min(12)],
                    first.record.points,
                    &first.record.sha256[..first.record.sha256.len().min(12)],
                ),
            });
        }
    }
    let cols: Vec<&str> = first.header.split(',').collect();
    let model_col = cols
        .iter()
        .position(|c| *c == "model")
        .ok_or_else(|| CliError::Csv {
            path: m.parts[0].clone(),
            line: 1,
            reason: "no `model` column in the header".into(),
        })?;
    let models = &first.record.models;
    let n = first.record.points;
    // slots[i * models + j]: the row of grid point i with model j, and its file.
    let mut slots: Vec<Option<(String, usize)>> = vec![None; n * models.len()];
    let mut duplicated = Vec::new();
    for (pi, (p, path)) in parts.iter().zip(&m.parts).enumerate() {
        for (line, row) in &p.rows {
            let f: Vec<&str> = row.splitn(model_col + 2, ',').collect();
            let bad = |reason: &str| CliError::Csv {
                path: path.clone(),
                line: *line,
                reason: reason.to_string(),
            };
            let i: usize = f[0]
                .parse()
                .map_err(|_| bad("the first field is not a grid index"))?;
            let j = f
                .get(model_col)
                .and_then(|mo| models.iter().position(|x| x == mo))
                .ok_or_else(|| bad("unknown model"))?;
            if i >= n {
                return Err(bad(&format!(
                    "grid index {i} is beyond the grid's {n} points"
                )));
            }
            let slot = &mut slots[i * models.len() + j];
            match slot {
                Some((_, other)) => duplicated.push(format!(
                    "{i} ({}, in {} and {})",
                    models[j],
                    m.parts[*other].display(),
                    path.display()
                )),
                None => *slot = Some((row.clone(), pi)),
            }
        }
    }
    if !duplicated.is_empty() {
        return Err(CliError::Option {
            name: "merge",
            reason: format!(
                "{} duplicated point(s): {}",
                duplicated.len(),
                name_some(&duplicated)
            ),
        });
    }
    let missing: Vec<String> = slots
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_none())
        .map(|(k, _)| {
            if models.len() == 1 {
                (k / models.len()).to_string()
            } else {
                format!("{} ({})", k / models.len(), models[k % models.len()])
            }
        })
        .collect();
    if !missing.is_empty() {
        return Err(CliError::Option {
            name: "merge",
            reason: format!(
                "{} of {} row(s) missing, grid point(s) {}: run their shards (or --resume them) first",
                missing.len(),
                slots.len(),
                name_some(&missing)
            ),
        });
    }
    let record = GridRecord {
        shard: None,
        ..first.record.clone()
    };
    let mut text = crate::provenance::csv_comment() + &record.line() + &first.header + "\n";
    let mut failed = 0;
    for (row, _) in slots.iter().flatten() {
        if row.splitn(model_col + 3, ',').nth(model_col + 1) == Some("error") {
            failed += 1;
        }
        text += row;
        text += "\n";
    }
    crate::output::write_atomic(&m.out, text.as_bytes())?;
    Ok(format!(
        "sweep merge: {} part(s), {n} grid points × {} model(s) = {} rows ({failed} failed): wrote {}",
        parts.len(),
        models.len(),
        slots.len(),
        m.out.display()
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

    #[test]
    fn shards_are_k_of_n_with_k_below_n() {
        assert_eq!(parse_shard("0/3").unwrap(), (0, 3));
        assert_eq!(parse_shard(" 2 / 3 ").unwrap(), (2, 3));
        for bad in ["3/3", "1/0", "-1/2", "1", "a/b", "1/2/3"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }
}
