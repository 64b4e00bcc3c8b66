//! The bridge between the program and the model crates: load the vehicle, derive
//! the 7-DOF parameters, run each model over a scenario into a [`History`] with the
//! study columns, and report modes in one shape for both models.
//!
//! This is the only module that knows the model crates' APIs.

use std::path::Path;

use crate::cli::{Common, VariantArg};
use crate::error::{CliError, Result};
use crate::history::{History, STUDY_COLUMNS};
use study::{ModeRow, Scenario};

/// The vehicle data: `--vehicle FILE`, or the embedded ŠKODA 21 Tr set.
pub fn vehicle(c: &Common) -> Result<trolleybus::VehicleData> {
    match &c.vehicle {
        Some(p) => {
            let text = crate::output::read_text(p)?;
            trolleybus::VehicleData::from_toml_str(&text)
                .map_err(CliError::model(p.display().to_string()))
        }
        None => trolleybus::VehicleData::skoda_21tr()
            .map_err(CliError::model("the embedded ŠKODA 21 Tr data")),
    }
}

/// The 7-DOF set derived from the vehicle data (`trolleybus::derive_7dof`: lumping
/// of the 29 bodies, tangent stiffnesses at the nonlinear static equilibrium).
pub fn derive_params(data: &trolleybus::VehicleData) -> Result<linear7::Params> {
    trolleybus::derive_7dof(data).map_err(CliError::model("7-DOF derivation"))
}

/// The 7-DOF parameters: `--params FILE` if given, else derived from the vehicle.
pub fn linear_params(c: &Common, file: Option<&Path>) -> Result<linear7::Params> {
    match file {
        Some(p) => {
            let text = crate::output::read_text(p)?;
            linear7::Params::from_toml_str(&text).map_err(CliError::model(p.display().to_string()))
        }
        None => derive_params(&vehicle(c)?),
    }
}

/// The tyres of the vehicle, for the excitation (from the derived 7-DOF set).
pub fn tyres(c: &Common) -> Result<Vec<road::Tyre>> {
    Ok(linear_params(c, None)?.tyres())
}

/// Free radius (m: loaded radius + static deflection) of each road tyre, by name
/// from the vehicle data; a tyre the data do not name gets the smallest radius in
/// them (the strictest check).
pub fn tyre_radii(data: &trolleybus::VehicleData, tyres: &[road::Tyre]) -> Vec<f64> {
    let radius = |model: &str| {
        data.tyre_models
            .get(model)
            .map(|m| m.loaded_radius + m.static_deflection)
    };
    let smallest = data
        .tyre_models
        .values()
        .map(|m| m.loaded_radius + m.static_deflection)
        .fold(f64::INFINITY, f64::min);
    tyres
        .iter()
        .map(|t| {
            data.tyres
                .iter()
                .find(|d| d.name == t.name)
                .and_then(|d| radius(&d.model))
                .unwrap_or(smallest)
        })
        .collect()
}

/// The plausibility checks of the road under the vehicle's tyres over the
/// scenario ([`crate::checks::road`]).
pub fn check_road(
    data: &trolleybus::VehicleData,
    sc: &Scenario,
    tyres: &[road::Tyre],
) -> Result<()> {
    let passage = sc.passage(tyres.to_vec())?;
    crate::checks::road(sc, &passage, &tyre_radii(data, tyres))
}

/// The linear 7-DOF model, built once (modes and kernels).
pub fn linear_model(p: &linear7::Params) -> Result<linear7::Model> {
    linear7::Model::new(p).map_err(CliError::model("linear 7-DOF model"))
}

/// The linear model's response over the scenario, columns [`STUDY_COLUMNS`].
pub fn linear_history(model: &linear7::Model, sc: &Scenario) -> Result<History> {
    let passage = sc.passage(model.tyres())?;
    let times = sc.times();
    let r = model
        .displacements(&passage, &times)
        .map_err(CliError::model("linear 7-DOF response"))?;
    let mut h = History::new(&STUDY_COLUMNS);
    h.t.reserve(times.len());
    for (t, q) in r.t.iter().zip(&r.q) {
        h.push(*t, q);
    }
    Ok(h)
}

/// The linear model's response over the scenario, columns [`STUDY_COLUMNS`],
/// written to the CSV file `out` in blocks as it is computed (memory independent
/// of the run's length; the values of [`linear_history`], bit for bit). Returns
/// the number of rows.
pub fn stream_linear_csv(
    model: &linear7::Model,
    sc: &Scenario,
    out: &std::path::Path,
) -> Result<usize> {
    let passage = sc.passage(model.tyres())?;
    let times = sc.grid();
    let mut file = crate::output::StreamFile::create(out)?;
    file.append(crate::provenance::csv_comment().as_bytes())?;
    file.append(crate::history::csv_header(&STUDY_COLUMNS).as_bytes())?;
    let mut line = String::new();
    let mut failed: Option<CliError> = None;
    let mut rows = 0;
    // 4096 samples a block: 0.5 MB of state, written in one go.
    model
        .response_blocks(&passage, times, false, 4096, &mut |_, b| {
            line.clear();
            for (t, q) in b.t.iter().zip(&b.q) {
                crate::history::push_csv_row(&mut line, *t, q);
            }
            rows += b.q.len();
            match file.append(line.as_bytes()) {
                Ok(()) => std::ops::ControlFlow::Continue(()),
                Err(e) => {
                    failed = Some(e);
                    std::ops::ControlFlow::Break(())
                }
            }
        })
        .map_err(CliError::model("linear 7-DOF response"))?;
    if let Some(e) = failed {
        return Err(e);
    }
    file.finish()?;
    Ok(rows)
}

/// The channels of `tbus study`'s `linear_ride.csv` and `nonlinear_ride.csv`:
/// every acceleration (`m/s²`, `rad/s²`) and every tyre's force and contact flag,
/// in catalogue order (all of them exist in both models).
pub fn ride_channels(layout: &trolleybus::channels::Layout) -> Vec<String> {
    layout
        .catalogue()
        .into_iter()
        .filter(|c| {
            c.models == trolleybus::channels::Models::Both
                && (c.unit == "m/s²" || c.unit == "rad/s²" || c.name.starts_with("tyre_"))
        })
        .map(|c| c.name)
        .collect()
}

/// The vertical acceleration channels (`…_az`, m/s²) whose ISO 2631-1 Wk
/// comfort figures the study reports.
pub fn comfort_channels(layout: &trolleybus::channels::Layout) -> Vec<String> {
    layout
        .catalogue()
        .into_iter()
        .filter(|c| c.models == trolleybus::channels::Models::Both && c.name.ends_with("_az"))
        .map(|c| c.name)
        .collect()
}

/// A model crate's channel history as a [`History`] (paper columns first).
fn from_histories(h: trolleybus::Histories) -> History {
    History {
        t: h.t,
        names: h.names,
        columns: h.columns,
    }
}

/// The linear model's response over the scenario: the columns [`STUDY_COLUMNS`]
/// followed by the output channels `names` (`trolleybus::channels::seven`; `all`
/// for every 7-DOF channel). `layout` gives the points and static loads.
pub fn linear_channels(
    model: &linear7::Model,
    layout: &trolleybus::channels::Layout,
    sc: &Scenario,
    names: &[&str],
) -> Result<History> {
    let passage = sc.passage(model.tyres())?;
    let h = trolleybus::channels::seven(model, layout, &passage, &sc.times(), names)
        .map_err(CliError::model("linear 7-DOF response"))?;
    Ok(from_histories(h))
}

/// The 29-body model's response over the scenario: the columns
/// [`STUDY_COLUMNS`] followed by the output channels `names` (the forces the
/// integrator applied; `all` for every channel of this variant), its integrator
/// statistics recorded in this run's provenance.
pub fn trolleybus_channels(
    tb: &trolleybus::Trolleybus,
    sc: &Scenario,
    names: &[&str],
) -> Result<History> {
    let variant = tb.variant();
    let passage = sc.passage(tb.road_tyres())?;
    let opts = sc.integrator.for_vehicle();
    let h = tb
        .simulate_channels(&passage, &sc.times(), &opts, names)
        .map_err(CliError::model(format!(
            "29-body simulation ({})",
            variant.name()
        )))?;
    crate::provenance::record_run(&format!("29-body {}", variant.name()), &opts, &h.stats);
    Ok(from_histories(h))
}

/// The number of leading columns of `tb`'s rows that are [`STUDY_COLUMNS`]
/// (`trolleybus::PAPER_OUTPUTS` come first in every row); an error if they are not.
fn paper_width(tb: &trolleybus::Trolleybus) -> Result<usize> {
    let (all, _) = tb.history_columns();
    let width = STUDY_COLUMNS.len();
    if all
        .get(..width)
        .is_none_or(|c| c.iter().zip(STUDY_COLUMNS).any(|(a, b)| a != b))
    {
        return Err(CliError::Model {
            context: "29-body simulation".into(),
            reason: format!("the model's first columns are not {STUDY_COLUMNS:?}"),
        });
    }
    Ok(width)
}

/// An error inside a streamed run: the model's, or the writing of a row.
pub enum StreamError {
    /// The model's.
    Model(trolleybus::TrolleybusError),
    /// The sink's.
    Cli(CliError),
}

impl From<trolleybus::TrolleybusError> for StreamError {
    fn from(e: trolleybus::TrolleybusError) -> Self {
        StreamError::Model(e)
    }
}

impl StreamError {
    /// The one error of the CLI: the model's named by `context`.
    pub fn into_cli(self, context: &str) -> CliError {
        match self {
            StreamError::Model(e) => CliError::model(context.to_string())(e),
            StreamError::Cli(e) => e,
        }
    }
}

/// The 29-body model's response over the scenario written to the CSV file `out`
/// as it is computed (memory independent of the run's length): the columns
/// [`STUDY_COLUMNS`], followed by the output channels `names` if any. The
/// integrator statistics are recorded in this run's provenance, which heads the
/// file. Returns the number of rows and the last time.
pub fn stream_trolleybus_csv(
    tb: &trolleybus::Trolleybus,
    sc: &Scenario,
    names: &[&str],
    out: &std::path::Path,
) -> Result<(usize, f64)> {
    let variant = tb.variant();
    let context = format!("29-body simulation ({})", variant.name());
    let passage = sc.passage(tb.road_tyres())?;
    let times = sc.grid();
    let opts = sc.integrator.for_vehicle();
    let (columns, width) = if names.is_empty() {
        let width = paper_width(tb)?;
        (STUDY_COLUMNS.iter().map(|s| s.to_string()).collect(), width)
    } else {
        let (c, _) = tb
            .channel_columns(names)
            .map_err(CliError::model(context.clone()))?;
        let width = c.len();
        (c, width)
    };
    let mut file = crate::output::StreamFile::create(out)?;
    file.append(crate::history::csv_header(&columns).as_bytes())?;
    let mut line = String::new();
    let (mut rows, mut last) = (0usize, 0.0);
    let mut sink = |t: f64, row: &[f64]| -> std::result::Result<(), StreamError> {
        line.clear();
        crate::history::push_csv_row(&mut line, t, &row[..width.min(row.len())]);
        rows += 1;
        last = t;
        file.append(line.as_bytes()).map_err(StreamError::Cli)
    };
    let summary = if names.is_empty() {
        tb.simulate_rows(&passage, times, &opts, &mut sink)
    } else {
        tb.simulate_channel_rows(&passage, times, &opts, names, &mut sink)
    };
    let summary = summary.map_err(|e| match e {
        StreamError::Model(e) => CliError::model(context)(e),
        StreamError::Cli(e) => e,
    })?;
    crate::provenance::record_run(
        &format!("29-body {}", variant.name()),
        &opts,
        &summary.stats,
    );
    file.finish_with_head(&crate::provenance::csv_comment())?;
    Ok((rows, last))
}

/// The linear model's modes.
pub fn linear_modes(model: &linear7::Model) -> Vec<ModeRow> {
    model
        .modes()
        .iter()
        .map(|m| ModeRow {
            frequency_hz: m.undamped_hz,
            damped_hz: m.damped_hz,
            damping_ratio: m.damping_ratio,
            dominant: m.dominant.to_string(),
        })
        .collect()
}

/// The multibody variant for a CLI choice.
pub fn variant(v: VariantArg) -> trolleybus::Variant {
    match v {
        VariantArg::Nonlinear => trolleybus::Variant::Nonlinear,
        VariantArg::Linear => trolleybus::Variant::Linear,
        VariantArg::LinearDampers => trolleybus::Variant::LinearDampers,
        VariantArg::LinearAirSprings => trolleybus::Variant::LinearAirSprings,
        VariantArg::LinearTyreStiffness => trolleybus::Variant::LinearTyreStiffness,
        VariantArg::NoLiftOff => trolleybus::Variant::NoLiftOff,
    }
}

/// The 29-body model in one variant, assembled and at static equilibrium.
pub fn trolleybus_model(
    data: &trolleybus::VehicleData,
    variant: trolleybus::Variant,
) -> Result<trolleybus::Trolleybus> {
    trolleybus::Trolleybus::build(data, variant).map_err(CliError::model(format!(
        "29-body model ({})",
        variant.name()
    )))
}

/// The 29-body model's response over the scenario, columns [`STUDY_COLUMNS`].
pub fn nonlinear_history(
    data: &trolleybus::VehicleData,
    variant: trolleybus::Variant,
    sc: &Scenario,
) -> Result<History> {
    trolleybus_history_as(&trolleybus_model(data, variant)?, sc, false)
}

/// The response of an assembled 29-body model over the scenario, its integrator
/// statistics recorded in this run's provenance.
pub fn trolleybus_history(tb: &trolleybus::Trolleybus, sc: &Scenario) -> Result<History> {
    trolleybus_history_as(tb, sc, true)
}

/// As [`trolleybus_history`], recording the statistics only if `record` (a sweep
/// runs many points and records none).
pub fn trolleybus_history_as(
    tb: &trolleybus::Trolleybus,
    sc: &Scenario,
    record: bool,
) -> Result<History> {
    let variant = tb.variant();
    let passage = sc.passage(tb.road_tyres())?;
    let times = sc.times();
    let opts = sc.integrator.for_vehicle();
    // Only the paper's columns, which come first, are kept.
    let width = paper_width(tb)?;
    let mut out = History::new(&STUDY_COLUMNS);
    out.t.reserve(times.len());
    out.columns.iter_mut().for_each(|c| c.reserve(times.len()));
    let summary = tb
        .simulate_rows(&passage, &times, &opts, |t, row| {
            out.push(t, &row[..width]);
            Ok::<(), trolleybus::TrolleybusError>(())
        })
        .map_err(CliError::model(format!(
            "29-body simulation ({})",
            variant.name()
        )))?;
    if record {
        crate::provenance::record_run(
            &format!("29-body {}", variant.name()),
            &opts,
            &summary.stats,
        );
    }
    Ok(out)
}

/// The 29-body model's modes about static equilibrium (free spins left out). The
/// shape is named by the largest share of the mode's kinetic energy in the body's
/// bounce, pitch and roll when that share is at least one half, else the joint coordinate with the largest share (an axle, wheel, rod, steering, seat or motor mode). Damped modes: |λ|/2π, ζ = −Re λ/|λ|, as for the 7-DOF model.
pub fn nonlinear_modes(data: &trolleybus::VehicleData) -> Result<Vec<ModeRow>> {
    trolleybus_modes(&trolleybus_model(data, trolleybus::Variant::Nonlinear)?)
}

/// The modes of an assembled 29-body model (see [`nonlinear_modes`]).
pub fn trolleybus_modes(tb: &trolleybus::Trolleybus) -> Result<Vec<ModeRow>> {
    let modes = tb.modes().map_err(CliError::model("29-body modes"))?;
    Ok(modes
        .iter()
        .map(|m| {
            let [z, th, ph] = m.body_share;
            // Below half the kinetic energy in the sprung body: an axle, wheel,
            // rod, steering, seat or motor mode, named by its dominant coordinate.
            let dominant = if z + th + ph < 0.5 {
                m.dominant.as_str()
            } else if z >= th && z >= ph {
                "z"
            } else if th >= ph {
                "theta"
            } else {
                "phi"
            };
            ModeRow {
                frequency_hz: m.frequency,
                damped_hz: m.damped_frequency,
                damping_ratio: m.damping_ratio,
                dominant: dominant.to_string(),
            }
        })
        .collect())
}

/// What a model-file run did besides its history: integrator statistics, tyre
/// contact events, and the static equilibrium it started from (if asked).
#[derive(Debug, Clone)]
pub struct FileRun {
    /// Integrator statistics.
    pub stats: mbs::ode::Stats,
    /// Tyre events: (time s, tyre name, +1 touchdown / −1 lift-off).
    pub events: Vec<(f64, String, i8)>,
    /// Largest generalised-force residual of the starting equilibrium (N, N·m).
    pub equilibrium_residual: Option<f64>,
}

/// A generic `mbs` model file (TOML or JSON, `mbs::ModelSpec` schema) over the
/// scenario, from its initial state. Columns: every joint coordinate (`q.<name>`,
/// m or rad) and every element output channel (`<channel>.deflection` m or rad,
/// `<channel>.force` N or N·m, the force the integrator applied) and every tyre's
/// contact state (`<tyre>.contact`, 1 on the road, 0 in the air). A model with tyres is driven over `--track`: each
/// tyre's `road_tyre` sits at its wheel marker's initial x (offset behind the
/// foremost tyre) and y; a model without tyres runs on a flat road.
///
/// From the file's state or, with `equilibrium`, from its static equilibrium at
/// rest.
pub fn mbs_file_run(path: &Path, sc: &Scenario, equilibrium: bool) -> Result<(History, FileRun)> {
    let mut h = History::new(&[]);
    let run = mbs_file_rows(path, sc, equilibrium, |r| {
        match r {
            FileRow::Header(names) => {
                let refs: Vec<&str> = names.iter().map(String::as_str).collect();
                h = History::new(&refs);
            }
            FileRow::Values(t, row) => h.push(t, row),
        }
        Ok(())
    })?;
    Ok((h, run))
}

/// What [`mbs_file_rows`] hands over: the column names first, then the rows.
pub enum FileRow<'a> {
    /// The column names (before the integration starts).
    Header(&'a [String]),
    /// One output time and its values.
    Values(f64, &'a [f64]),
}

/// [`mbs_file_run`] without storing the run: `sink` gets the column names
/// before the integration starts, then each output time's values as soon as
/// the integrator has passed it (memory does not grow with the run).
pub fn mbs_file_rows(
    path: &Path,
    sc: &Scenario,
    equilibrium: bool,
    mut sink: impl FnMut(FileRow<'_>) -> Result<()>,
) -> Result<FileRun> {
    let ctx = path.display().to_string();
    let text = crate::output::read_text(path)?;
    let is_json = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let model = if is_json {
        mbs::Model::from_json_str(&text)
    } else {
        mbs::Model::from_toml_str(&text)
    }
    .map_err(CliError::model(&ctx))?;
    if model.dof() == 0 {
        return Err(CliError::Model {
            context: ctx,
            reason: "the model has no degrees of freedom (no body on a moving joint): nothing to simulate".into(),
        });
    }
    let y0 = model.initial_state();
    let mut flat = mbs::System::flat(model.clone());
    let mut tyres: Vec<(String, [f64; 3])> = Vec::new();
    for e in &model.spec().elements {
        if let mbs::ElementSpec::Tyre {
            wheel, road_tyre, ..
        } = e
        {
            let p = flat
                .marker_position(&wheel.body, wheel.marker.as_deref(), &y0)
                .map_err(CliError::model(&ctx))?;
            if !tyres.iter().any(|(n, _)| n == road_tyre) {
                tyres.push((road_tyre.clone(), p));
            }
        }
    }
    let opts = sc.integrator.for_model_file();
    let road_tyres: Vec<road::Tyre> = {
        let x_front = tyres
            .iter()
            .map(|t| t.1[0])
            .fold(f64::NEG_INFINITY, f64::max);
        tyres
            .iter()
            .map(|(n, p)| road::Tyre {
                name: n.clone(),
                offset: x_front - p[0],
                y: p[1],
            })
            .collect()
    };
    // Without --t-end the end time follows from this model's own tyres.
    let sc = &sc.clone().with_tyres(&road_tyres)?;
    let times = sc.grid();
    if !road_tyres.is_empty() {
        // Radius of each road tyre: the smallest of the model's tyres on it.
        let radii: Vec<f64> = road_tyres
            .iter()
            .map(|rt| {
                model
                    .spec()
                    .elements
                    .iter()
                    .filter_map(|e| match e {
                        mbs::ElementSpec::Tyre {
                            radius, road_tyre, ..
                        } if *road_tyre == rt.name => Some(*radius),
                        _ => None,
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        crate::checks::road(sc, &sc.passage(road_tyres.clone())?, &radii)?;
    }
    let mut sys = if tyres.is_empty() {
        flat
    } else {
        mbs::System::new(model.clone(), sc.passage(road_tyres)?).map_err(CliError::model(&ctx))?
    };
    let mut names: Vec<String> = model
        .coordinate_names()
        .iter()
        .map(|n| format!("q.{n}"))
        .collect();
    for c in model.channel_names() {
        names.push(format!("{c}.deflection"));
        names.push(format!("{c}.force"));
    }
    for t in model.tyre_names() {
        names.push(format!("{t}.contact"));
    }
    sink(FileRow::Header(&names))?;
    let (y_start, equilibrium_residual) = if equilibrium {
        let q0 = model.q0().to_vec();
        let eq = mbs::static_equilibrium(&mut sys, &q0, &mbs::EquilibriumOptions::default())
            .map_err(CliError::model(format!(
                "{ctx}: equilibrium and simulation"
            )))?;
        (eq.state(), Some(eq.residual))
    } else {
        (y0.clone(), None)
    };
    let nq = model.dof();
    let mut row = Vec::with_capacity(names.len());
    let mut refused: Option<CliError> = None;
    let run = sys.simulate_into(0.0, &y_start, times, &opts, |_, s| {
        row.clear();
        row.extend_from_slice(&s.y[..nq]);
        for ch in s.outputs {
            row.push(ch.deflection);
            row.push(ch.force);
        }
        row.extend(s.contact.iter().map(|&c| if c { 1.0 } else { 0.0 }));
        sink(FileRow::Values(s.t, &row)).map_err(|e| {
            refused = Some(e);
            // Stands in for the sink's own error, which is returned instead.
            mbs::MbsError::Invalid {
                path: "output".into(),
                message: "refused a row".into(),
            }
        })
    });
    let run = match (run, refused) {
        (_, Some(e)) => return Err(e),
        (r, None) => r.map_err(CliError::model(format!(
            "{ctx}: {}",
            if equilibrium {
                "equilibrium and simulation"
            } else {
                "simulation"
            }
        )))?,
    };
    crate::provenance::record_run(&ctx, &opts, &run.stats);
    let tyre_names = model.tyre_names();
    let events = run
        .events
        .iter()
        .map(|e| {
            (
                e.t,
                tyre_names
                    .get(e.index)
                    .map_or_else(|| e.index.to_string(), |n| n.to_string()),
                e.direction,
            )
        })
        .collect();
    Ok(FileRun {
        stats: run.stats,
        events,
        equilibrium_residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_generic_mbs_file_runs_and_settles_at_its_static_sag() {
        // mbs's quarter car written as a model file: released from its unloaded
        // design position on a flat road, the sprung mass settles at the static sag
        // m_s g / k_s + (m_s + m_u) g / k_t = 0.1635 + 0.0226 m.
        let p = mbs::samples::QuarterCar::heavy();
        let model = mbs::samples::quarter_car(&p).unwrap();
        // Released exactly at zero tyre deflection (the wheel centre one radius
        // above the road): the tyre starts in contact (δ ≥ 0 touches).
        let json = serde_json::to_string(model.spec()).unwrap();
        let dir = std::env::temp_dir().join(format!("tbus-mbs-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("quarter.json");
        std::fs::write(&path, json).unwrap();
        let sc = Scenario {
            track: road::Track {
                name: "flat".into(),
                obstacles: vec![],
            },
            track_source: "flat".into(),
            speed: 10.0,
            speed_kmh: 36.0,
            sample_rate: 100.0,
            t_end: 4.0,
            t_end_default: false,
            integrator: study::Integrator::default(),
        };
        let (h, run) = mbs_file_run(&path, &sc, false).unwrap();
        assert!(run.events.is_empty() && run.stats.steps > 0);
        std::fs::remove_dir_all(&dir).ok();
        assert_eq!(h.len(), 401);
        // Coordinates, deflection and force per channel, and the tyre's contact flag.
        assert_eq!(
            h.names.len(),
            model.dof() + 2 * model.channel_names().len() + 1
        );
        let contact = h.names.iter().position(|n| n == "tyre.contact").unwrap();
        assert!(h.columns[contact].iter().all(|c| (*c - 1.0).abs() < 1e-12));
        assert!(h.columns.iter().all(|c| c.iter().all(|x| x.is_finite())));
        let z = h.columns[0][400];

        let g = 9.81;
        let sag = p.m_s * g / p.k_s + (p.m_s + p.m_u) * g / p.k_t;
        // ζ ≈ 0.26 on the 1.2 Hz body mode: after 4 s the transient is e^{-7.8} of
        // the 0.19 m initial offset, below 1e-4 m; 5e-4 m leaves margin for the tyre mode.
        assert!((z + sag).abs() < 5e-4, "z(4 s) = {z}, want {}", -sag);
    }
}
