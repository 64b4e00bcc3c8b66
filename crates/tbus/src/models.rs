//! The bridge between the program and the model crates: load the vehicle, derive
//! the 7-DOF parameters, run each model over a scenario into a [`History`] with the
//! study columns, and report modes in one shape for both models.
//!
//! This is the only module that knows the model crates' APIs.

use std::path::Path;

use serde::Serialize;

use crate::cli::{Common, VariantArg};
use crate::error::{CliError, Result};
use crate::history::{History, STUDY_COLUMNS};
use crate::scenario::Scenario;

/// One natural mode, the same for both models.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeRow {
    /// Undamped natural frequency (Hz).
    pub frequency_hz: f64,
    /// Damped natural frequency (Hz); 0 for an overdamped pair.
    pub damped_hz: f64,
    /// Damping ratio (–); > 1 for an overdamped pair.
    pub damping_ratio: f64,
    /// The coordinate (7-DOF name) or body that dominates the shape.
    pub dominant: String,
}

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
    let tb = trolleybus_model(data, variant)?;
    let passage = sc.passage(tb.road_tyres())?;
    let times = sc.times();
    let h = tb
        .simulate(&passage, &times)
        .map_err(CliError::model(format!(
            "29-body simulation ({})",
            variant.name()
        )))?;
    let mut out = History::new(&STUDY_COLUMNS);
    out.t = h.t.clone();
    for (j, c) in STUDY_COLUMNS.iter().enumerate() {
        out.columns[j] = h
            .column(c)
            .ok_or_else(|| CliError::Model {
                context: "29-body simulation".into(),
                reason: format!("no output `{c}`"),
            })?
            .to_vec();
    }
    Ok(out)
}

/// The 29-body model's modes about static equilibrium (free spins left out). The
/// shape is named by the largest share of the mode's kinetic energy in the body's
/// bounce, pitch and roll when that share is at least one half, else `unsprung`.
pub fn nonlinear_modes(data: &trolleybus::VehicleData) -> Result<Vec<ModeRow>> {
    let tb = trolleybus_model(data, trolleybus::Variant::Nonlinear)?;
    let modes = tb.modes().map_err(CliError::model("29-body modes"))?;
    Ok(modes
        .iter()
        .map(|m| {
            let [z, th, ph] = m.body_share;
            let dominant = if z + th + ph < 0.5 {
                "unsprung"
            } else if z >= th && z >= ph {
                "z"
            } else if th >= ph {
                "theta"
            } else {
                "phi"
            };
            let zeta = m.damping_ratio;
            ModeRow {
                frequency_hz: m.frequency,
                damped_hz: if zeta < 1.0 {
                    m.frequency * (1.0 - zeta * zeta).sqrt()
                } else {
                    0.0
                },
                damping_ratio: zeta,
                dominant: dominant.to_string(),
            }
        })
        .collect())
}

/// A generic `mbs` model file over the scenario: its named outputs as columns.
pub fn mbs_file_history(_path: &Path, _sc: &Scenario) -> Result<History> {
    Err(CliError::NotAvailable(
        "generic `mbs` model files (`mbs` has no model-file API in this build)".into(),
    ))
}
