//! Python bindings of the `tbus` program (the extension module `tbus._tbus`; the
//! public API is the pure-Python package `tbus` in `python/tbus/`, which validates
//! the arguments and wraps these functions).
//!
//! Every run function here builds the same values the command line builds
//! (a `study::Scenario` through [`tbus::scenario::from_common`], the vehicle data,
//! the derived 7-DOF set) and calls the same `tbus::models` and `tbus::cmd`
//! functions, so a result equals the CLI's for the same inputs bit for bit. Each run
//! releases the GIL (`Python::detach`) and catches panics, which become
//! `tbus.SolverError`; errors become `tbus.InputError` (with the field: an option
//! name, a file or a parameter path) or `tbus.SolverError` (with the model and
//! time where the engine says it).
//!
//! Arrays: a history's times are a 1-D `float64` array and its values one 2-D
//! C-ordered `float64` array (samples × columns), each handed to numpy without a
//! copy (the values are copied once, from the history's columns into rows).

mod uncertainty;

use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

use study_lib::{FLAT_T_END, Scenario};
use tbus::cli::{Common, MethodArg, VariantArg};
use tbus::error::CliError;
use tbus::history::History;
use tbus::models;

/// Maps a CLI error to `tbus.InputError` / `tbus.SolverError` (defined in
/// `tbus/_errors.py`) with its field.
fn py_err(py: Python<'_>, e: CliError) -> PyErr {
    let msg = tbus::one_line(&e.to_string());
    let (kind, field): (&str, Option<String>) = match &e {
        CliError::Option { name, .. } => (
            "InputError",
            Some(match *name {
                "sample-rate" => "sample_rate".to_string(),
                "t-end" => "t_end".to_string(),
                "speeds" => "speed".to_string(),
                "n-min" => "n_min".to_string(),
                "n-max" => "n_max".to_string(),
                "class" => "cls".to_string(),
                n => n.to_string(),
            }),
        ),
        CliError::Read { path, .. } | CliError::Csv { path, .. } => {
            ("InputError", Some(path.display().to_string()))
        }
        CliError::Road { context, .. } => ("InputError", Some(context.clone())),
        CliError::Model { context, .. }
            if context.contains("simulation")
                || context.contains("response")
                || context.contains("panicked")
                || context.contains("sweep point") =>
        {
            ("SolverError", Some(context.clone()))
        }
        CliError::Model { context, .. } => ("InputError", Some(context.clone())),
        _ => ("InputError", None),
    };
    raise(py, kind, &msg, field)
}

/// An exception of `tbus._errors` (`kind`) with a message and a field.
fn raise(py: Python<'_>, kind: &str, msg: &str, field: Option<String>) -> PyErr {
    let made = py
        .import("tbus._errors")
        .and_then(|m| m.getattr(kind))
        .and_then(|cls| cls.call1((tbus::one_line(msg), field)));
    match made {
        Ok(v) => PyErr::from_value(v),
        Err(e) => e,
    }
}

fn input_err(py: Python<'_>, field: &str, msg: String) -> PyErr {
    raise(py, "InputError", &msg, Some(field.to_string()))
}

/// Runs `f` without the GIL, a panic turned into an error.
fn run<T: Send>(py: Python<'_>, f: impl FnOnce() -> tbus::error::Result<T> + Send) -> PyResult<T> {
    let r = py.detach(|| {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|_| {
            Err(CliError::Model {
                context: "tbus core".into(),
                reason: "the model code panicked (a bug: please report it)".into(),
            })
        })
    });
    r.map_err(|e| py_err(py, e))
}

/// Where a vehicle's data came from (so that the study reads it as the CLI does).
#[derive(Debug, Clone)]
enum VehicleSource {
    Embedded,
    File(PathBuf),
    Modified,
}

/// A vehicle data set (`trolleybus::VehicleData`).
#[pyclass(module = "tbus._tbus", frozen)]
pub struct Vehicle {
    data: trolleybus::VehicleData,
    source: VehicleSource,
    /// The derived 7-DOF set, derived on first use (deterministic, so a cached one
    /// equals a fresh one).
    derived: OnceLock<Arc<linear7::Params>>,
}

impl Vehicle {
    fn new(data: trolleybus::VehicleData, source: VehicleSource) -> Self {
        Self {
            data,
            source,
            derived: OnceLock::new(),
        }
    }

    fn params(&self) -> tbus::error::Result<Arc<linear7::Params>> {
        if let Some(p) = self.derived.get() {
            return Ok(p.clone());
        }
        let p = Arc::new(models::derive_params(&self.data)?);
        Ok(self.derived.get_or_init(|| p).clone())
    }
}

#[pymethods]
impl Vehicle {
    /// The embedded ŠKODA 21 Tr reference data (the CLI's default).
    #[staticmethod]
    fn default(py: Python<'_>) -> PyResult<Self> {
        let c = common_defaults();
        let data = run(py, || models::vehicle(&c))?;
        Ok(Self::new(data, VehicleSource::Embedded))
    }

    /// A vehicle data file (TOML), read as `--vehicle FILE` reads it.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let c = Common {
            vehicle: Some(path.clone()),
            ..common_defaults()
        };
        let data = run(py, || models::vehicle(&c))?;
        Ok(Self::new(data, VehicleSource::File(path)))
    }

    /// A data set from TOML text (the vehicle file schema); used to send a
    /// vehicle to another process.
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &str) -> PyResult<Self> {
        let data = trolleybus::VehicleData::from_toml_str(text)
            .map_err(|e| input_err(py, "vehicle", format!("vehicle data: {e}")))?;
        Ok(Self::new(data, VehicleSource::Modified))
    }

    /// Checks that every path addresses a number in the data set (as `tbus sweep`
    /// does before it starts).
    fn check_paths(&self, py: Python<'_>, paths: Vec<String>) -> PyResult<()> {
        for p in &paths {
            tbus::cmd::sweep::PointRunner::new(&self.data, std::slice::from_ref(p))
                .map_err(|e| input_err(py, p, tbus::one_line(&e.to_string())))?;
        }
        Ok(())
    }

    /// Whether this is the embedded data set, unmodified.
    #[getter]
    fn is_default(&self) -> bool {
        matches!(self.source, VehicleSource::Embedded)
    }

    /// A copy with the numbers at the given dotted paths set (the paths of
    /// `tbus sweep --param`); the data set is validated again.
    fn with_params(&self, py: Python<'_>, params: Vec<(String, f64)>) -> PyResult<Self> {
        let text = self
            .data
            .to_toml_string()
            .map_err(|e| input_err(py, "vehicle", e.to_string()))?;
        let mut doc: toml::Value =
            toml::from_str(&text).map_err(|e| input_err(py, "vehicle", e.to_string()))?;
        for (path, x) in &params {
            if !x.is_finite() {
                return Err(input_err(
                    py,
                    path,
                    format!("`{path}`: {x} is not a finite number"),
                ));
            }
            tbus::cmd::sweep::set_path(&mut doc, path, *x)
                .map_err(|e| input_err(py, path, tbus::one_line(&e.to_string())))?;
        }
        let text = toml::to_string(&doc).map_err(|e| input_err(py, "vehicle", e.to_string()))?;
        let ctx = params
            .iter()
            .map(|(p, x)| format!("{p}={x}"))
            .collect::<Vec<_>>()
            .join(", ");
        let data = trolleybus::VehicleData::from_toml_str(&text).map_err(|e| {
            let field = params.first().map_or("params", |p| p.0.as_str());
            input_err(py, field, format!("vehicle data with {ctx}: {e}"))
        })?;
        Ok(Self::new(data, VehicleSource::Modified))
    }

    /// The derived 7-DOF parameter set (lumped bodies, tangent stiffnesses at the
    /// nonlinear static equilibrium), as `tbus linear` uses without `--params`.
    fn seven_dof(&self, py: Python<'_>) -> PyResult<Params7> {
        let p = run(py, || self.params())?;
        Ok(Params7 {
            params: (*p).clone(),
        })
    }

    /// The data set as TOML text (the vehicle file schema).
    fn to_toml(&self, py: Python<'_>) -> PyResult<String> {
        self.data
            .to_toml_string()
            .map_err(|e| input_err(py, "vehicle", e.to_string()))
    }

    fn __repr__(&self) -> String {
        match &self.source {
            VehicleSource::Embedded => "Vehicle.default()".into(),
            VehicleSource::File(p) => format!("Vehicle.from_file({:?})", p.display().to_string()),
            VehicleSource::Modified => "Vehicle(modified by with_params)".into(),
        }
    }
}

/// A 7-DOF parameter set (`linear7::Params`).
#[pyclass(module = "tbus._tbus", frozen)]
pub struct Params7 {
    params: linear7::Params,
}

#[pymethods]
impl Params7 {
    /// A 7-DOF parameter file (TOML), read as `tbus linear --params FILE` reads it.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let c = common_defaults();
        let params = run(py, || models::linear_params(&c, Some(&path)))?;
        Ok(Self { params })
    }

    /// The set as TOML text (the `--params` schema).
    fn to_toml(&self, py: Python<'_>) -> PyResult<String> {
        self.params
            .to_toml_string()
            .map_err(|e| input_err(py, "params", e.to_string()))
    }

    fn __repr__(&self) -> String {
        "Params7(…)".into()
    }
}

/// A track (`road::Track`).
#[pyclass(module = "tbus._tbus", frozen)]
pub struct Track {
    track: road::Track,
    source: String,
}

#[pymethods]
impl Track {
    /// The paper's ŠKODA VÝZKUM test track (the CLI's default).
    #[staticmethod]
    fn paper(py: Python<'_>) -> PyResult<Self> {
        let sc = run(py, || {
            tbus::scenario::from_common(&fixed_t_end(common_defaults()))
        })?;
        Ok(Self {
            track: sc.track,
            source: sc.track_source,
        })
    }

    /// A track file (TOML, `road::Track` schema), read as `--track FILE` reads it.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let c = fixed_t_end(Common {
            track: Some(path),
            ..common_defaults()
        });
        let sc = run(py, || tbus::scenario::from_common(&c))?;
        Ok(Self {
            track: sc.track,
            source: sc.track_source,
        })
    }

    /// An ISO 8608 random road on both wheel tracks from `x0` (m) over `length`
    /// (m): class `cls` (A–H, class centre), band `n_min`…`n_max` (cycles/m),
    /// waviness `w`, the generator's `seed`, faded in and out over `fade` (m).
    #[staticmethod]
    fn iso8608(
        py: Python<'_>,
        cls: &str,
        length: f64,
        seed: u64,
        n_min: f64,
        n_max: f64,
        waviness: f64,
        x0: f64,
        fade: f64,
    ) -> PyResult<Self> {
        let class = road::Iso8608Class::from_letter(cls)
            .ok_or_else(|| input_err(py, "cls", format!("`{cls}` is not an ISO 8608 class A–H")))?;
        let mut p = road::RandomIso8608Params::class(class, length, seed);
        p.n_min = n_min;
        p.n_max = n_max;
        p.waviness = waviness;
        p.fade = fade;
        if length.is_finite() && n_max.is_finite() && n_min.is_finite() {
            p.components = ((length * (n_max - n_min)).ceil().max(64.0) as usize).min(1_000_000);
        }
        let road = road::RandomRoad::new(p).map_err(|e| input_err(py, "iso8608", e.to_string()))?;
        let track = road::Track {
            name: format!("ISO 8608 class {cls}, {length} m, seed {seed}"),
            obstacles: vec![road::Placed {
                x: x0,
                lateral: road::Lateral::Both,
                shape: road::Shape::RandomIso8608(road),
            }],
        };
        track
            .validate()
            .map_err(|e| input_err(py, "iso8608", e.to_string()))?;
        Ok(Self {
            source: track.name.clone(),
            track,
        })
    }

    /// A measured two-track profile: heights `left` and `right` (m) at the
    /// positions `x` (m, strictly increasing), linear between them, flat outside.
    #[staticmethod]
    fn from_profile(
        py: Python<'_>,
        x: Vec<f64>,
        left: Vec<f64>,
        right: Vec<f64>,
    ) -> PyResult<Self> {
        let x0 = x.first().copied().unwrap_or(0.0);
        let u: Vec<f64> = x.iter().map(|xi| xi - x0).collect();
        let side = |h: Vec<f64>, lateral, field: &str| -> PyResult<road::Placed> {
            let t = road::Tabulated::new(u.clone(), h, road::Interpolation::Linear)
                .map_err(|e| input_err(py, field, format!("{field}: {e}")))?;
            Ok(road::Placed {
                x: x0,
                lateral,
                shape: road::Shape::Tabulated(t),
            })
        };
        let track = road::Track {
            name: format!("measured profile, {} points", x.len()),
            obstacles: vec![
                side(left, road::Lateral::Left, "left")?,
                side(right, road::Lateral::Right, "right")?,
            ],
        };
        track
            .validate()
            .map_err(|e| input_err(py, "profile", e.to_string()))?;
        Ok(Self {
            source: track.name.clone(),
            track,
        })
    }

    /// A track from TOML text (the `--track` schema; CSV tables relative to the
    /// working directory); used to send a track to another process.
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &str, source: String) -> PyResult<Self> {
        let track = road::Track::from_toml_str(text)
            .map_err(|e| input_err(py, "track", format!("track: {e}")))?;
        Ok(Self { track, source })
    }

    /// Where the track came from (as reports name it).
    #[getter]
    fn source(&self) -> String {
        self.source.clone()
    }

    /// The track as TOML text (the `--track` schema).
    fn to_toml(&self, py: Python<'_>) -> PyResult<String> {
        self.track
            .to_toml_string()
            .map_err(|e| input_err(py, "track", e.to_string()))
    }

    /// The track's name.
    #[getter]
    fn name(&self) -> String {
        self.track.name.clone()
    }

    fn __repr__(&self) -> String {
        format!("Track({:?})", self.source)
    }
}

/// The CLI's defaults of the common options.
fn common_defaults() -> Common {
    Common {
        vehicle: None,
        track: None,
        speed: 40.0,
        sample_rate: 1000.0,
        t_end: None,
        method: MethodArg::Dopri5,
        rtol: 1e-6,
        atol: None,
    }
}

/// `c` with an explicit end time (so that no tyres are needed to build a scenario).
fn fixed_t_end(c: Common) -> Common {
    Common {
        t_end: Some(c.t_end.unwrap_or(FLAT_T_END)),
        ..c
    }
}

/// The options of one run, as the common options of the command line.
struct Opts {
    speed: f64,
    sample_rate: f64,
    t_end: Option<f64>,
    method: MethodArg,
    rtol: f64,
    atol: Option<f64>,
}

/// The integrator record returned beside a 29-body history: method, tolerances,
/// statistics and the `extra` fields of the run.
fn integrator_json(
    (method, rtol, atol): (impl std::fmt::Debug, f64, f64),
    stats: serde_json::Value,
    extra: &[(&str, serde_json::Value)],
) -> String {
    let mut v = serde_json::Map::new();
    v.insert("method".into(), format!("{method:?}").to_lowercase().into());
    v.insert("rtol".into(), rtol.into());
    v.insert("atol".into(), atol.into());
    v.insert("stats".into(), stats);
    for (k, x) in extra {
        v.insert((*k).into(), x.clone());
    }
    serde_json::Value::Object(v).to_string()
}

fn method(py: Python<'_>, s: &str) -> PyResult<MethodArg> {
    match s {
        "dopri5" => Ok(MethodArg::Dopri5),
        "esdirk" => Ok(MethodArg::Esdirk),
        "bdf" => Ok(MethodArg::Bdf),
        _ => Err(input_err(
            py,
            "method",
            format!("`{s}` is not one of dopri5, esdirk, bdf"),
        )),
    }
}

fn variant(py: Python<'_>, s: &str) -> PyResult<VariantArg> {
    Ok(match s {
        "nonlinear" => VariantArg::Nonlinear,
        "linear" => VariantArg::Linear,
        "linear-dampers" => VariantArg::LinearDampers,
        "linear-air-springs" => VariantArg::LinearAirSprings,
        "linear-tyre-stiffness" => VariantArg::LinearTyreStiffness,
        "no-lift-off" => VariantArg::NoLiftOff,
        _ => {
            return Err(input_err(
                py,
                "variant",
                format!(
                    "`{s}` is not one of nonlinear, linear, linear-dampers, \
                     linear-air-springs, linear-tyre-stiffness, no-lift-off"
                ),
            ));
        }
    })
}

impl Opts {
    /// A run with the integrator named by the caller (`method`, `rtol`, `atol`).
    fn integrated(
        py: Python<'_>,
        (speed, sample_rate, t_end): (f64, f64, Option<f64>),
        (method, rtol, atol): (&str, f64, Option<f64>),
    ) -> PyResult<Self> {
        Ok(Self {
            speed,
            sample_rate,
            t_end,
            method: self::method(py, method)?,
            rtol,
            atol,
        })
    }

    /// A run whose integrator is not the caller's to choose (the 7-DOF model and the
    /// excitation are closed forms): the command line's defaults.
    fn closed_form(speed: f64, sample_rate: f64, t_end: Option<f64>) -> Self {
        Self {
            speed,
            sample_rate,
            t_end,
            method: MethodArg::Dopri5,
            rtol: 1e-6,
            atol: None,
        }
    }

    /// The common options the CLI would parse (vehicle and track given apart).
    fn common(&self, vehicle: Option<PathBuf>) -> Common {
        Common {
            vehicle,
            track: None,
            speed: self.speed,
            sample_rate: self.sample_rate,
            t_end: self.t_end,
            method: self.method,
            rtol: self.rtol,
            atol: self.atol,
        }
    }

    /// The scenario `tbus::scenario::from_common` builds for these options on `track`,
    /// the default end time from `tyres` (the vehicle's, as the CLI takes them).
    fn scenario(&self, track: &Track, tyres: &[road::Tyre]) -> tbus::error::Result<Scenario> {
        // An explicit end time first, so that the checks run without tyres; then
        // the track and, without `t_end`, its default end time for these tyres.
        let mut sc = tbus::scenario::from_common(&fixed_t_end(self.common(None)))?;
        sc.track = track.track.clone();
        sc.track_source = track.source.clone();
        if self.t_end.is_none() {
            sc.t_end_default = true;
            sc = sc.with_tyres(tyres)?;
        }
        Ok(sc)
    }
}

/// A history as `(t, values, columns)` numpy arrays (one copy: columns to rows).
type PyHistory<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Vec<String>,
);

fn to_numpy(py: Python<'_>, h: History) -> PyResult<PyHistory<'_>> {
    let (n, m) = (h.t.len(), h.columns.len());
    let mut rows = Vec::with_capacity(n * m);
    for k in 0..n {
        for c in &h.columns {
            rows.push(c[k]);
        }
    }
    let values = Array2::from_shape_vec((n, m), rows)
        .map_err(|e| raise(py, "SolverError", &e.to_string(), None))?;
    Ok((h.t.into_pyarray(py), values.into_pyarray(py), h.names))
}

/// The linear 7-DOF response: the path of `tbus linear` (model, stability check,
/// road check, response).
fn linear_core(
    vehicle: &Vehicle,
    track: &Track,
    params: Option<&linear7::Params>,
    o: &Opts,
) -> tbus::error::Result<History> {
    let derived = vehicle.params()?;
    let sc = o.scenario(track, &derived.tyres())?;
    let p = params.unwrap_or(&derived);
    let model = models::linear_model(p)?;
    tbus::checks::stable(&models::linear_modes(&model), "linear 7-DOF model")?;
    models::check_road(&vehicle.data, &sc, &model.tyres())?;
    models::linear_history(&model, &sc)
}

fn or_default_vehicle(py: Python<'_>, v: Option<PyRef<'_, Vehicle>>) -> PyResult<Arc<VehicleRef>> {
    Ok(Arc::new(match v {
        Some(v) => VehicleRef::Borrowed(v.into()),
        None => VehicleRef::Owned(Box::new(Vehicle::default(py)?)),
    }))
}

fn or_paper_track(py: Python<'_>, t: Option<PyRef<'_, Track>>) -> PyResult<TrackRef> {
    Ok(match t {
        Some(t) => TrackRef::Borrowed(t.into()),
        None => TrackRef::Owned(Box::new(Track::paper(py)?)),
    })
}

/// A vehicle argument or the default one.
enum VehicleRef {
    Borrowed(Py<Vehicle>),
    Owned(Box<Vehicle>),
}

impl VehicleRef {
    fn get(&self) -> &Vehicle {
        match self {
            VehicleRef::Borrowed(p) => p.get(),
            VehicleRef::Owned(v) => v,
        }
    }
}

/// A track argument or the paper's.
enum TrackRef {
    Borrowed(Py<Track>),
    Owned(Box<Track>),
}

impl TrackRef {
    fn get(&self) -> &Track {
        match self {
            TrackRef::Borrowed(p) => p.get(),
            TrackRef::Owned(t) => t,
        }
    }
}

/// `tbus linear`: the 7-DOF model's history `(t, values, columns)`.
#[pyfunction]
#[pyo3(signature = (vehicle, track, params, speed, sample_rate, t_end))]
fn linear<'py>(
    py: Python<'py>,
    vehicle: Option<PyRef<'py, Vehicle>>,
    track: Option<PyRef<'py, Track>>,
    params: Option<PyRef<'py, Params7>>,
    speed: f64,
    sample_rate: f64,
    t_end: Option<f64>,
) -> PyResult<PyHistory<'py>> {
    let v = or_default_vehicle(py, vehicle)?;
    let t = or_paper_track(py, track)?;
    let p = params.map(|p| p.params.clone());
    let o = Opts::closed_form(speed, sample_rate, t_end);
    let h = run(py, || linear_core(v.get(), t.get(), p.as_ref(), &o))?;
    to_numpy(py, h)
}

/// Times `n` runs of the Rust side of `linear` (no Python, no numpy) and returns
/// each run's wall time (s): the baseline of the Python-overhead benchmark.
#[pyfunction]
fn _bench_linear_rust(
    py: Python<'_>,
    vehicle: PyRef<'_, Vehicle>,
    track: PyRef<'_, Track>,
    n: usize,
) -> PyResult<Vec<f64>> {
    let (v, t): (&Vehicle, &Track) = (&vehicle, &track);
    let o = Opts::closed_form(40.0, 1000.0, None);
    run(py, || {
        let mut times = Vec::with_capacity(n);
        for _ in 0..n {
            let t0 = std::time::Instant::now();
            let h = linear_core(v, t, None, &o)?;
            std::hint::black_box(&h);
            times.push(t0.elapsed().as_secs_f64());
        }
        Ok(times)
    })
}

/// `tbus mbs --variant V`: the 29-body model's history and integrator statistics
/// (JSON text).
#[pyfunction]
#[pyo3(signature = (vehicle, track, variant, speed, sample_rate, t_end, method, rtol, atol))]
fn mbs<'py>(
    py: Python<'py>,
    vehicle: Option<PyRef<'py, Vehicle>>,
    track: Option<PyRef<'py, Track>>,
    variant: &str,
    speed: f64,
    sample_rate: f64,
    t_end: Option<f64>,
    method: &str,
    rtol: f64,
    atol: Option<f64>,
) -> PyResult<(PyHistory<'py>, String)> {
    let var = models::variant(self::variant(py, variant)?);
    let o = Opts::integrated(py, (speed, sample_rate, t_end), (method, rtol, atol))?;
    let v = or_default_vehicle(py, vehicle)?;
    let t = or_paper_track(py, track)?;
    let (h, stats) = run(py, || {
        let v = v.get();
        let sc = o.scenario(t.get(), &v.params()?.tyres())?;
        let tb = models::trolleybus_model(&v.data, var)?;
        models::check_road(&v.data, &sc, &tb.road_tyres())?;
        tbus::checks::memory(&sc, tbus::checks::RUN_BYTES_PER_SAMPLE, "the 29-body run")?;
        // `models::trolleybus_history` with the statistics returned, not recorded.
        let passage = sc.passage(tb.road_tyres())?;
        let opts = sc.integrator.for_vehicle();
        let r = tb
            .simulate_with(&passage, &sc.times(), &opts)
            .map_err(CliError::model(format!(
                "29-body simulation ({})",
                var.name()
            )))?;
        let mut out = History::new(&tbus::history::STUDY_COLUMNS);
        out.t = r.t.clone();
        for (j, c) in tbus::history::STUDY_COLUMNS.iter().enumerate() {
            out.columns[j] = r
                .column(c)
                .ok_or_else(|| CliError::Model {
                    context: "29-body simulation".into(),
                    reason: format!("no output `{c}`"),
                })?
                .to_vec();
        }
        let stats = integrator_json(
            (opts.method, opts.rtol, opts.atol),
            serde_json::json!(r.stats),
            &[],
        );
        Ok((out, stats))
    })?;
    Ok((to_numpy(py, h)?, stats))
}

/// `tbus mbs --model FILE [--equilibrium]`: a generic model file's history and
/// integrator statistics (JSON text).
#[pyfunction]
#[pyo3(signature = (path, track, equilibrium, speed, sample_rate, t_end, method, rtol, atol))]
fn mbs_model<'py>(
    py: Python<'py>,
    path: PathBuf,
    track: Option<PyRef<'py, Track>>,
    equilibrium: bool,
    speed: f64,
    sample_rate: f64,
    t_end: Option<f64>,
    method: &str,
    rtol: f64,
    atol: Option<f64>,
) -> PyResult<(PyHistory<'py>, String)> {
    let o = Opts::integrated(py, (speed, sample_rate, t_end), (method, rtol, atol))?;
    let t = or_paper_track(py, track)?;
    let (h, stats) = run(py, || {
        // The model's own tyres set the default end time inside `mbs_file_run`.
        let mut sc = tbus::scenario::from_common(&fixed_t_end(o.common(None)))?;
        sc.track = t.get().track.clone();
        sc.track_source = t.get().source.clone();
        sc.t_end_default = o.t_end.is_none();
        let (h, r) = models::mbs_file_run(&path, &sc, equilibrium)?;
        let opts = sc.integrator.for_model_file();
        let stats = integrator_json(
            (opts.method, opts.rtol, opts.atol),
            serde_json::json!(r.stats),
            &[
                ("events", serde_json::json!(r.events)),
                (
                    "equilibrium_residual",
                    serde_json::json!(r.equilibrium_residual),
                ),
            ],
        );
        Ok((h, stats))
    })?;
    Ok((to_numpy(py, h)?, stats))
}

/// `tbus excitation`: h and ḣ of every tyre of the vehicle.
#[pyfunction]
#[pyo3(signature = (vehicle, track, speed, sample_rate, t_end))]
fn excitation<'py>(
    py: Python<'py>,
    vehicle: Option<PyRef<'py, Vehicle>>,
    track: Option<PyRef<'py, Track>>,
    speed: f64,
    sample_rate: f64,
    t_end: Option<f64>,
) -> PyResult<PyHistory<'py>> {
    let o = Opts::closed_form(speed, sample_rate, t_end);
    let v = or_default_vehicle(py, vehicle)?;
    let t = or_paper_track(py, track)?;
    let h = run(py, || {
        let tyres = v.get().params()?.tyres();
        let sc = o.scenario(t.get(), &tyres)?;
        tbus::cmd::excitation::history(&sc, tyres)
    })?;
    to_numpy(py, h)
}

/// A vehicle file for the functions that read one through `Common` (the study):
/// the CLI's own file or embedded set, or a temporary file of a modified set
/// (TOML round-trips every number exactly), removed on drop.
struct VehicleFile(Option<PathBuf>, bool);

impl VehicleFile {
    fn new(v: &Vehicle) -> tbus::error::Result<Self> {
        Ok(match &v.source {
            VehicleSource::Embedded => Self(None, false),
            VehicleSource::File(p) => Self(Some(p.clone()), false),
            VehicleSource::Modified => {
                use std::sync::atomic::{AtomicUsize, Ordering};
                static N: AtomicUsize = AtomicUsize::new(0);
                let p = std::env::temp_dir().join(format!(
                    "tbus-py-{}-{}.toml",
                    std::process::id(),
                    N.fetch_add(1, Ordering::SeqCst)
                ));
                let text = v
                    .data
                    .to_toml_string()
                    .map_err(CliError::model("vehicle data"))?;
                std::fs::write(&p, text).map_err(|source| CliError::Write {
                    path: p.clone(),
                    source,
                })?;
                Self(Some(p), true)
            }
        })
    }
}

impl Drop for VehicleFile {
    fn drop(&mut self) {
        if let (Some(p), true) = (&self.0, self.1) {
            let _ = std::fs::remove_file(p);
        }
    }
}

/// `tbus study`: both models and the report, as the JSON text of `report.json`
/// (without its `provenance`).
#[pyfunction]
#[pyo3(signature = (vehicle, track, speed, sample_rate, t_end, method, rtol, atol))]
fn study<'py>(
    py: Python<'py>,
    vehicle: Option<PyRef<'py, Vehicle>>,
    track: Option<PyRef<'py, Track>>,
    speed: f64,
    sample_rate: f64,
    t_end: Option<f64>,
    method: &str,
    rtol: f64,
    atol: Option<f64>,
) -> PyResult<String> {
    let o = Opts::integrated(py, (speed, sample_rate, t_end), (method, rtol, atol))?;
    let v = or_default_vehicle(py, vehicle)?;
    let t = or_paper_track(py, track)?;
    run(py, || {
        let v = v.get();
        let file = VehicleFile::new(v)?;
        let c = o.common(file.0.clone());
        let sc = o.scenario(t.get(), &v.params()?.tyres())?;
        let k = tbus::cmd::study::compute(&sc, &c, &[])?;
        serde_json::to_string(&k.report).map_err(CliError::model("report.json"))
    })
}

/// `tbus modes --json`: `{"linear": […], "nonlinear": […]}` as JSON text.
#[pyfunction]
fn modes(py: Python<'_>, vehicle: Option<PyRef<'_, Vehicle>>) -> PyResult<String> {
    let v = or_default_vehicle(py, vehicle)?;
    run(py, || {
        let v = v.get();
        // As `tbus::cmd::modes::both`.
        let lin = models::linear_modes(&models::linear_model(&*v.params()?)?);
        let non = models::nonlinear_modes(&v.data)?;
        Ok(serde_json::json!({ "linear": lin, "nonlinear": non }).to_string())
    })
}

/// `tbus spectral --class C --json`: the stationary 7-DOF response to an ISO 8608
/// road, by the command's own function; returns its JSON text and the text of the
/// PSD CSV it writes (into a temporary directory, removed after).
#[pyfunction]
#[pyo3(signature = (vehicle, cls, speed, n_min, n_max, waviness, points))]
fn spectral(
    py: Python<'_>,
    vehicle: Option<PyRef<'_, Vehicle>>,
    cls: String,
    speed: f64,
    n_min: f64,
    n_max: f64,
    waviness: f64,
    points: usize,
) -> PyResult<(String, String)> {
    let v = or_default_vehicle(py, vehicle)?;
    run(py, || {
        let file = VehicleFile::new(v.get())?;
        let c = Common {
            vehicle: file.0.clone(),
            speed,
            ..common_defaults()
        };
        in_temp_dir("spectral", |dir| {
            let a = tbus::cli::SpectralArgs {
                class: cls,
                n_min,
                n_max,
                waviness,
                points,
                json: true,
                out: dir.join("spectral.csv"),
                model: tbus::cli::FrfModels::Linear,
                svg: Some(dir.join("spectral.svg")),
            };
            let json = tbus::cmd::spectral::spectral(&c, &a)?;
            Ok((json, tbus::output::read_text(&a.out)?))
        })
    })
}

/// Runs `f` with a fresh temporary directory (`tbus-py-KIND-PID-N`) for the
/// files a command writes, and removes it afterwards, whatever `f` returned.
fn in_temp_dir<T>(
    kind: &str,
    f: impl FnOnce(&std::path::Path) -> tbus::error::Result<T>,
) -> tbus::error::Result<T> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "tbus-py-{kind}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    ));
    std::fs::create_dir_all(&dir).map_err(|source| CliError::Write {
        path: dir.clone(),
        source,
    })?;
    let r = f(&dir);
    let _ = std::fs::remove_dir_all(&dir);
    r
}

/// A `ride` error as the CLI reports it: an input error naming `field`.
fn ride_err(field: &'static str) -> impl FnOnce(ride::RideError) -> CliError {
    move |e| CliError::Option {
        name: field,
        reason: e.to_string(),
    }
}

/// ISO 2631-1 comfort figures of one acceleration record `a` (m/s², or rad/s² for
/// We) sampled at `sample_rate` Hz, weighted with `weighting` (`Wk`, `Wd`, `Wc`,
/// `We`, `Wf`, `Wj`; the `ride` crate the study's `comfort` uses): JSON.
#[pyfunction]
#[pyo3(signature = (a, sample_rate, weighting))]
fn comfort(py: Python<'_>, a: Vec<f64>, sample_rate: f64, weighting: String) -> PyResult<String> {
    let w = match weighting.as_str() {
        "Wk" => ride::Weighting::Wk,
        "Wd" => ride::Weighting::Wd,
        "Wc" => ride::Weighting::Wc,
        "We" => ride::Weighting::We,
        "Wf" => ride::Weighting::Wf,
        "Wj" => ride::Weighting::Wj,
        other => {
            return Err(input_err(
                py,
                "weighting",
                format!("weighting: `{other}` is not one of Wk, Wd, Wc, We, Wf, Wj"),
            ));
        }
    };
    run(py, || {
        let m = ride::weighted_comfort_metrics(&a, sample_rate, w, &Default::default())
            .map_err(ride_err("a"))?;
        let cats: Vec<&str> = m.categories.iter().map(|c| c.label()).collect();
        Ok(serde_json::json!({
            "weighting": w.name(),
            "duration_s": m.duration,
            "a_w": m.a_w,
            "peak": m.peak,
            "vdv": m.vdv,
            "mtvv": m.mtvv,
            "crest_factor": m.crest_factor,
            "mtvv_ratio": m.mtvv_ratio,
            "vdv_ratio": m.vdv_ratio,
            "mtvv_ratio_exceeded": m.mtvv_ratio_exceeded,
            "vdv_ratio_exceeded": m.vdv_ratio_exceeded,
            "categories": cats,
        })
        .to_string())
    })
}

/// Wheel-load figures of one tyre force record `force` (N) at `sample_rate` Hz
/// with static load `static_load` (N): JSON (`ride::wheel_load_metrics`).
#[pyfunction]
#[pyo3(signature = (force, sample_rate, static_load, contact=None))]
fn wheel_loads(
    py: Python<'_>,
    force: Vec<f64>,
    sample_rate: f64,
    static_load: f64,
    contact: Option<Vec<bool>>,
) -> PyResult<String> {
    run(py, || {
        let m = ride::wheel_load_metrics(&force, sample_rate, static_load, contact.as_deref())
            .map_err(ride_err("force"))?;
        Ok(serde_json::json!({
            "static_load": m.static_load,
            "mean": m.mean,
            "std_dev": m.std_dev,
            "dlc": m.dlc,
            "min": m.min,
            "max": m.max,
            "time_off_road": m.time_off_road,
            "lift_offs": m.lift_offs,
        })
        .to_string())
    })
}

/// Frequencies, density and the estimator's facts (JSON) of [`psd`].
type PsdResult<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, String);

/// Welch PSD of `x` at `sample_rate` Hz with segments of `segment` samples
/// (`tbus psd`'s estimator: Hann window, 50 % overlap, mean removed): the
/// frequencies (Hz), the one-sided density (unit²/Hz) and the estimator's facts
/// as JSON.
#[pyfunction]
#[pyo3(signature = (x, sample_rate, segment))]
fn psd<'py>(
    py: Python<'py>,
    x: Vec<f64>,
    sample_rate: f64,
    segment: usize,
) -> PyResult<PsdResult<'py>> {
    let p = run(py, || {
        ride::welch(&x, sample_rate, &ride::WelchOptions::new(segment)).map_err(ride_err("x"))
    })?;
    let facts = serde_json::json!({
        "window": p.window,
        "segment": p.segment_len,
        "step": p.step,
        "averages": p.averages,
        "resolution_hz": p.resolution,
        "enbw_hz": p.enbw,
    })
    .to_string();
    Ok((
        p.frequency.into_pyarray(py),
        p.density.into_pyarray(py),
        facts,
    ))
}

/// `tbus frf` in-process: the summary line and the text of the transmissibility
/// CSV it writes (into a temporary directory, removed after).
#[pyfunction]
#[pyo3(signature = (vehicle, input, speed, points, model))]
fn frf(
    py: Python<'_>,
    vehicle: Option<PyRef<'_, Vehicle>>,
    input: String,
    speed: f64,
    points: usize,
    model: String,
) -> PyResult<(String, String)> {
    let model = match model.as_str() {
        "linear" => tbus::cli::FrfModels::Linear,
        "nonlinear" => tbus::cli::FrfModels::Nonlinear,
        "both" => tbus::cli::FrfModels::Both,
        other => {
            return Err(input_err(
                py,
                "model",
                format!("model: `{other}` is not one of linear, nonlinear, both"),
            ));
        }
    };
    let v = or_default_vehicle(py, vehicle)?;
    run(py, || {
        let file = VehicleFile::new(v.get())?;
        let c = Common {
            vehicle: file.0.clone(),
            speed,
            ..common_defaults()
        };
        in_temp_dir("frf", |dir| {
            let a = tbus::cli::FrfArgs {
                input,
                points,
                model,
                out: dir.join("frf.csv"),
                svg: Some(dir.join("frf.svg")),
            };
            let line = tbus::cmd::spectral::frf(&c, &a)?;
            Ok((line, tbus::output::read_text(&a.out)?))
        })
    })
}

/// One sweep row: `(ok, metrics, message)`.
type Row = (bool, Vec<f64>, String);

/// Grid points of a sweep with the code of `tbus sweep`: `points` are
/// `(speed km/h, [(path, value), …])`; for each point and each model in `models`
/// one row `(ok, metrics, message)` (metrics: `tbus.sweep_metric_columns()`, NaN
/// when failed). `jobs` threads (0: one per core). A failing point is a row, never
/// an exception.
#[pyfunction]
#[pyo3(signature = (vehicle, track, points, models, sample_rate, t_end, method, rtol, atol, jobs))]
fn sweep_points(
    py: Python<'_>,
    vehicle: Option<PyRef<'_, Vehicle>>,
    track: Option<PyRef<'_, Track>>,
    points: Vec<(f64, Vec<(String, f64)>)>,
    models: Vec<String>,
    sample_rate: f64,
    t_end: Option<f64>,
    method: &str,
    rtol: f64,
    atol: Option<f64>,
    jobs: usize,
) -> PyResult<Vec<Row>> {
    for m in &models {
        if m != "linear" && m != "nonlinear" {
            return Err(input_err(
                py,
                "models",
                format!("`{m}` is not linear or nonlinear"),
            ));
        }
    }
    let o = Opts::integrated(py, (40.0, sample_rate, t_end), (method, rtol, atol))?;
    let v = or_default_vehicle(py, vehicle)?;
    let t = or_paper_track(py, track)?;
    let nan = || vec![f64::NAN; tbus::cmd::sweep::METRIC_COLUMNS.len()];
    run(py, || {
        let v = v.get();
        let sc = o.scenario(t.get(), &v.params()?.tyres())?;
        // The sweep's base scenario keeps the default end time per speed.
        let sc = Scenario {
            t_end_default: o.t_end.is_none(),
            ..sc
        };
        // One runner (and vehicle cache) per set of parameter paths.
        let mut runners: std::collections::BTreeMap<Vec<String>, _> = Default::default();
        for (_, p) in &points {
            let paths: Vec<String> = p.iter().map(|x| x.0.clone()).collect();
            if let std::collections::btree_map::Entry::Vacant(e) = runners.entry(paths) {
                let r = tbus::cmd::sweep::PointRunner::new(&v.data, e.key());
                e.insert(r);
            }
        }
        let one = |k: usize| -> Row {
            let (speed, p) = &points[k / models.len()];
            let model = &models[k % models.len()];
            let paths: Vec<String> = p.iter().map(|x| x.0.clone()).collect();
            let values: Vec<f64> = p.iter().map(|x| x.1).collect();
            let r = match &runners[&paths] {
                Ok(r) => r.run(&sc, *speed, &values, model),
                Err(e) => Err(CliError::Model {
                    context: "sweep point".into(),
                    reason: e.to_string(),
                }),
            };
            match r {
                Ok(m) => (true, m, String::new()),
                Err(e) => (false, nan(), tbus::one_line(&e.to_string())),
            }
        };
        let n = points.len() * models.len();
        let rows = if jobs == 1 {
            (0..n).map(one).collect()
        } else {
            use rayon::prelude::*;
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(jobs)
                .build()
                .map_err(CliError::model("thread pool"))?;
            pool.install(|| (0..n).into_par_iter().map(one).collect())
        };
        Ok(rows)
    })
}

/// The metric columns of a sweep row (as in `tbus sweep`'s CSV).
#[pyfunction]
fn sweep_metric_columns() -> Vec<&'static str> {
    tbus::cmd::sweep::METRIC_COLUMNS.to_vec()
}

/// The extension module `tbus._tbus`.
#[pymodule]
fn _tbus(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Vehicle>()?;
    m.add_class::<Params7>()?;
    m.add_class::<Track>()?;
    m.add_function(wrap_pyfunction!(linear, m)?)?;
    m.add_function(wrap_pyfunction!(_bench_linear_rust, m)?)?;
    m.add_function(wrap_pyfunction!(mbs, m)?)?;
    m.add_function(wrap_pyfunction!(mbs_model, m)?)?;
    m.add_function(wrap_pyfunction!(excitation, m)?)?;
    m.add_function(wrap_pyfunction!(study, m)?)?;
    m.add_function(wrap_pyfunction!(modes, m)?)?;
    m.add_function(wrap_pyfunction!(spectral, m)?)?;
    m.add_function(wrap_pyfunction!(comfort, m)?)?;
    m.add_function(wrap_pyfunction!(wheel_loads, m)?)?;
    m.add_function(wrap_pyfunction!(psd, m)?)?;
    m.add_function(wrap_pyfunction!(frf, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_points, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_metric_columns, m)?)?;
    m.add_function(wrap_pyfunction!(uncertainty::uncertainty_plan, m)?)?;
    m.add_function(wrap_pyfunction!(uncertainty::uncertainty_evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(uncertainty::uncertainty_report, m)?)?;
    Ok(())
}
