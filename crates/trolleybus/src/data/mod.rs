//! The vehicle data model: bodies, characteristic tables, force elements and
//! their sources, loaded from TOML and validated.
//!
//! The reference set is `fixtures/vehicles/skoda-21tr/vehicle.toml`, embedded in
//! the crate ([`VehicleData::skoda_21tr`]). A user's file has the same schema
//! ([`VehicleData::from_file`]); everything in it is checked by
//! [`VehicleData::validate`] before any model is built from it, and each error
//! names the item at fault.
//!
//! Conventions: SI units; vehicle frame x forward, y left, z up, origin on the
//! road under the centre of the front axle, design position. Inertias are about
//! the body's own centre of mass in vehicle axes; the product of inertia is
//! `dxy = ∫ x y dm`, so the inertia tensor is `[[Ix, −Dxy, 0], [−Dxy, Iy, 0], [0, 0, Iz]]`.

use std::collections::BTreeMap;
use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::TrolleybusError;
use crate::uncertainty::Uncertainty;

/// Where a value comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Source {
    /// A published fact about the vehicle.
    Public,
    /// An engineering estimate.
    Estimate,
}

/// Published facts about the vehicle (used for checks and documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Facts {
    /// Source tag.
    pub source: Source,
    /// Overall length (m).
    pub length: f64,
    /// Overall width (m).
    pub width: f64,
    /// Wheelbase (m, > 0).
    pub wheelbase: f64,
    /// Kerb mass (kg, > 0): the bodies must add up to it.
    pub kerb_mass: f64,
    /// Front track (m).
    pub front_track: f64,
    /// Rear track between twin-tyre centres (m).
    pub rear_track: f64,
}

/// Static axle loads the mass estimates aim at.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Targets {
    /// Source tag.
    pub source: Source,
    /// Free text.
    #[serde(default)]
    pub note: Option<String>,
    /// Front axle load (kg).
    pub front_axle_load: f64,
    /// Rear axle load (kg).
    pub rear_axle_load: f64,
}

/// One rigid body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyData {
    /// Source tag.
    pub source: Source,
    /// Free text.
    #[serde(default)]
    pub note: Option<String>,
    /// Mass (kg, > 0).
    pub mass: f64,
    /// Centre of mass (m, vehicle frame). Optional for a rod with `ends`
    /// (then the mid-point).
    #[serde(default)]
    pub cog: Option<[f64; 3]>,
    /// Principal moments [Ix, Iy, Iz] about the own CoG in vehicle axes
    /// (kg·m², ≥ 0). Optional for a rod with `ends` (then slender rod).
    #[serde(default)]
    pub inertia: Option<[f64; 3]>,
    /// Product of inertia ∫ x y dm about the own CoG (kg·m²).
    #[serde(default)]
    pub dxy: f64,
    /// The two ends of a slender rod (m, vehicle frame).
    #[serde(default)]
    pub ends: Option<[[f64; 3]; 2]>,
}

impl BodyData {
    /// Centre of mass (m): `cog`, or the mid-point of `ends`.
    #[must_use]
    pub fn centre_of_mass(&self) -> Vector3<f64> {
        match (self.cog, self.ends) {
            (Some(c), _) => Vector3::from(c),
            (None, Some([a, b])) => (Vector3::from(a) + Vector3::from(b)) * 0.5,
            (None, None) => Vector3::zeros(),
        }
    }

    /// Inertia tensor about the own CoG in vehicle axes (kg·m²).
    ///
    /// Given moments: `[[Ix, −Dxy, 0], [−Dxy, Iy, 0], [0, 0, Iz]]`. A slender rod
    /// of length L along the unit vector u: `m L²/12 · (E − u uᵀ) + m r²/2 · u uᵀ`
    /// with r = [`ROD_RADIUS`] (the axial term keeps the tensor positive definite).
    #[must_use]
    pub fn inertia_tensor(&self) -> Matrix3<f64> {
        match (self.inertia, self.ends) {
            (Some([ix, iy, iz]), _) => {
                Matrix3::new(ix, -self.dxy, 0.0, -self.dxy, iy, 0.0, 0.0, 0.0, iz)
            }
            (None, Some([a, b])) => {
                let d = Vector3::from(b) - Vector3::from(a);
                let l = d.norm();
                if l == 0.0 {
                    return Matrix3::zeros();
                }
                let u = d / l;
                let uu = u * u.transpose();
                (Matrix3::identity() - uu) * (self.mass * l * l / 12.0)
                    + uu * (self.mass * ROD_RADIUS * ROD_RADIUS / 2.0)
            }
            (None, None) => Matrix3::zeros(),
        }
    }
}

/// How a table is interpolated (`"linear"`, `"pchip"` or `"spline"`): the one
/// implementation in [`road::interp`].
pub use road::interp::Interpolation;

/// A characteristic f(x), continued outside its range by its end slopes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableData {
    /// Source tag.
    pub source: Source,
    /// Free text (says what x and f are).
    #[serde(default)]
    pub note: Option<String>,
    /// Interpolation rule.
    pub interpolation: Interpolation,
    /// Abscissae, strictly increasing, at least 2.
    pub x: Vec<f64>,
    /// Force values (N), as many as `x`.
    pub f: Vec<f64>,
    /// Factor on every force value (–, finite, > 0; default 1): the law used is
    /// `scale · f`. It lets a sweep or an uncertainty study vary a whole
    /// characteristic with one number (`tables.damper_front.scale=0.8,1.2`).
    /// Loading folds it into `f` (and sets it back to 1), so the rest of the
    /// crate sees the scaled table.
    #[serde(default = "unit_scale")]
    pub scale: f64,
}

fn unit_scale() -> f64 {
    1.0
}

/// The schema version of vehicle files this build reads.
pub const SCHEMA: u32 = 1;

/// Bump and rebound stops shared by every air spring.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StopsData {
    /// Source tag.
    pub source: Source,
    /// Free text.
    #[serde(default)]
    pub note: Option<String>,
    /// Compression (m, > 0) at which the bump stop engages.
    pub bump_at: f64,
    /// Linear bump-stop coefficient (N/m).
    pub bump_k1: f64,
    /// Quadratic bump-stop coefficient (N/m²).
    pub bump_k2: f64,
    /// Extension (m, > 0) at which the rebound stop engages.
    pub rebound_at: f64,
    /// Rebound-stop stiffness (N/m).
    pub rebound_k: f64,
}

/// A two-point force element (air spring or damper).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StrutData {
    /// Element name, unique within its list.
    pub name: String,
    /// Source tag.
    pub source: Source,
    /// Characteristic table name.
    pub table: String,
    /// For dampers: the damper-rod body whose prismatic joint carries the force.
    #[serde(default)]
    pub rod: Option<String>,
    /// Body of the upper end.
    pub upper_body: String,
    /// Upper end, design position (m).
    pub upper: [f64; 3],
    /// Body of the lower end.
    pub lower_body: String,
    /// Lower end, design position (m).
    pub lower: [f64; 3],
}

impl StrutData {
    /// Design length (m).
    #[must_use]
    pub fn length(&self) -> f64 {
        (Vector3::from(self.upper) - Vector3::from(self.lower)).norm()
    }
}

/// Radial tyre law shared by several tyres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TyreModelData {
    /// Source tag.
    pub source: Source,
    /// Linear coefficient of F = k1 δ + k2 δ² (N/m, > 0).
    pub k1: f64,
    /// Quadratic coefficient (N/m², ≥ 0).
    pub k2: f64,
    /// Radial damping (N·s/m, ≥ 0).
    pub damping: f64,
    /// Wheel-centre height in the design position (m, > 0).
    pub loaded_radius: f64,
    /// Deflection in the design position (m, ≥ 0): free radius = loaded + this.
    pub static_deflection: f64,
}

/// One tyre (point contact below its wheel's centre).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TyreData {
    /// Paper's index: 1, 2, 31, 32, 41, 42.
    pub name: String,
    /// Wheel body; its CoG is the wheel centre.
    pub wheel: String,
    /// Key into `[tyre_models]`.
    pub model: String,
}

/// A linear three-direction bushing joining two bodies at one point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BushingData {
    /// Name.
    pub name: String,
    /// Source tag.
    pub source: Source,
    /// The body whose end this bushing is (a rod end, a damper top eye).
    pub body_a: String,
    /// The body it bears on.
    pub body_b: String,
    /// Common point in the design position (m).
    pub point: [f64; 3],
    /// Stiffness per direction (N/m, > 0).
    pub stiffness: f64,
    /// Damping per direction (N·s/m, ≥ 0).
    pub damping: f64,
    /// Stiffness and damping along the vehicle z axis only (damper top eyes).
    #[serde(default)]
    pub axial_only: bool,
}

/// A linear spring-damper on one joint coordinate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MountData {
    /// Source tag.
    pub source: Source,
    /// Free text.
    #[serde(default)]
    pub note: Option<String>,
    /// Stiffness (N/m, > 0).
    pub stiffness: f64,
    /// Damping (N·s/m, ≥ 0).
    pub damping: f64,
}

/// Steering elements.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteeringData {
    /// Source tag.
    pub source: Source,
    /// Free text.
    #[serde(default)]
    pub note: Option<String>,
    /// Driver's hands on the column (N·m/rad).
    pub hands_stiffness: f64,
    /// (N·m·s/rad).
    pub hands_damping: f64,
    /// Column : drop arm angle ratio (> 0).
    pub gear_ratio: f64,
    /// Gear stiffness at the drop arm (N·m/rad, > 0).
    pub gear_stiffness: f64,
    /// Drop-arm pivot (m).
    pub drop_arm_pivot: [f64; 3],
}

/// The whole vehicle data set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleData {
    /// Schema version (1).
    pub schema: u32,
    /// Vehicle name.
    pub name: String,
    /// Gravitational acceleration (m/s², > 0).
    pub gravity: f64,
    /// Public facts.
    pub facts: Facts,
    /// Target axle loads.
    pub targets: Targets,
    /// Bodies by name.
    pub bodies: BTreeMap<String, BodyData>,
    /// Tables by name.
    pub tables: BTreeMap<String, TableData>,
    /// Air-spring stops.
    pub air_spring_stops: StopsData,
    /// Air springs.
    pub air_springs: Vec<StrutData>,
    /// Dampers.
    pub dampers: Vec<StrutData>,
    /// Tyre laws by name.
    pub tyre_models: BTreeMap<String, TyreModelData>,
    /// Tyres in the workspace order.
    pub tyres: Vec<TyreData>,
    /// Bushings.
    pub bushings: Vec<BushingData>,
    /// Joint mounts by body name (`traction_motor`, `driver_seat`).
    pub mounts: BTreeMap<String, MountData>,
    /// Steering.
    pub steering: SteeringData,
    /// Ranges of the estimated items (`[[uncertainty]]`, see
    /// [`crate::uncertainty`]); empty when the file states none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub uncertainty: Vec<Uncertainty>,
}

/// Radius (m) of the thin solid cylinder that stands for a slender rod in its
/// axial moment of inertia (an estimate of ours; the sheet says "slender rod").
pub const ROD_RADIUS: f64 = 0.02;

/// The reference data set, embedded at compile time.
pub const SKODA_21TR_TOML: &str =
    include_str!("../../../../fixtures/vehicles/skoda-21tr/vehicle.toml");

/// Relative tolerance of the kerb-mass check: the sheet gives masses to 1 kg
/// in 10 950 kg, so a sum that differs by more than 0.1 % is a transcription error.
const KERB_MASS_RTOL: f64 = 1e-3;

impl VehicleData {
    /// The ŠKODA 21 Tr reference set (embedded `vehicle.toml`), validated.
    ///
    /// # Errors
    /// Only if the embedded file were broken (a test guards it).
    pub fn skoda_21tr() -> Result<VehicleData, TrolleybusError> {
        Self::from_toml_str_named(SKODA_21TR_TOML, "<embedded skoda-21tr>")
    }

    /// Parses and validates a vehicle from TOML text.
    ///
    /// # Errors
    /// [`TrolleybusError::Parse`] for bad TOML, any validation error otherwise.
    pub fn from_toml_str(s: &str) -> Result<VehicleData, TrolleybusError> {
        Self::from_toml_str_named(s, "<string>")
    }

    /// Reads, parses and validates a vehicle file.
    ///
    /// # Errors
    /// [`TrolleybusError::Io`] if unreadable, then as [`Self::from_toml_str`].
    pub fn from_file(path: impl AsRef<Path>) -> Result<VehicleData, TrolleybusError> {
        let path = path.as_ref();
        let s = std::fs::read_to_string(path).map_err(|source| TrolleybusError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str_named(&s, &path.display().to_string())
    }

    fn from_toml_str_named(s: &str, origin: &str) -> Result<VehicleData, TrolleybusError> {
        let v: VehicleData = toml::from_str(s).map_err(|e| TrolleybusError::Parse {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
        Self::folded(v)
    }

    /// This data set as a TOML document without its `[[uncertainty]]` entries:
    /// the base that [`Self::sample`] applies values to.
    ///
    /// # Errors
    /// [`TrolleybusError::Parse`] if serialisation fails (it does not for valid data).
    pub fn nominal_document(&self) -> Result<toml::Value, TrolleybusError> {
        let mut doc = toml::Value::try_from(self).map_err(|e| TrolleybusError::Parse {
            origin: "<serialise>".to_string(),
            message: e.to_string(),
        })?;
        if let Some(t) = doc.as_table_mut() {
            t.remove("uncertainty");
        }
        Ok(doc)
    }

    /// Parses and validates a vehicle from a TOML document (as
    /// [`Self::from_toml_str`], without the text).
    ///
    /// # Errors
    /// [`TrolleybusError::Parse`] for a document that does not fit the schema, any
    /// validation error otherwise.
    pub fn from_toml_value(doc: toml::Value) -> Result<VehicleData, TrolleybusError> {
        let v: VehicleData =
            doc.try_into()
                .map_err(|e: toml::de::Error| TrolleybusError::Parse {
                    origin: "<document>".to_string(),
                    message: e.to_string(),
                })?;
        Self::folded(v)
    }

    fn folded(mut v: VehicleData) -> Result<VehicleData, TrolleybusError> {
        v.validate()?;
        for t in v.tables.values_mut() {
            for f in &mut t.f {
                *f *= t.scale;
            }
            t.scale = 1.0;
        }
        Ok(v)
    }

    /// The vehicle with `values[i]` applied for `self.uncertainty[i]` to `base`
    /// (from [`Self::nominal_document`]), validated; without uncertainty entries.
    ///
    /// # Errors
    /// [`TrolleybusError::Uncertainty`] for a wrong number of values or a path that
    /// does not apply, any validation error of the resulting data.
    pub fn sample(
        &self,
        base: &toml::Value,
        values: &[f64],
    ) -> Result<VehicleData, TrolleybusError> {
        if values.len() != self.uncertainty.len() {
            return Err(TrolleybusError::Uncertainty {
                item: "uncertainty".into(),
                reason: format!(
                    "{} values for {} entries",
                    values.len(),
                    self.uncertainty.len()
                ),
            });
        }
        let mut doc = base.clone();
        for (u, &x) in self.uncertainty.iter().zip(values) {
            u.apply(&mut doc, x)?;
        }
        Self::from_toml_value(doc)
    }

    /// Serialises back to TOML (round-trips through [`Self::from_toml_str`]).
    ///
    /// # Errors
    /// [`TrolleybusError::Parse`] if serialisation fails (it does not for valid data).
    pub fn to_toml_string(&self) -> Result<String, TrolleybusError> {
        toml::to_string(self).map_err(|e| TrolleybusError::Parse {
            origin: "<serialise>".to_string(),
            message: e.to_string(),
        })
    }

    /// A body by name.
    ///
    /// # Errors
    /// [`TrolleybusError::MissingBody`] naming `item` as the referrer.
    pub fn body(&self, item: &str, name: &str) -> Result<&BodyData, TrolleybusError> {
        self.bodies
            .get(name)
            .ok_or_else(|| TrolleybusError::MissingBody {
                item: item.to_string(),
                body: name.to_string(),
            })
    }

    /// A table by name.
    ///
    /// # Errors
    /// [`TrolleybusError::MissingTable`] naming `item` as the referrer.
    pub fn table(&self, item: &str, name: &str) -> Result<&TableData, TrolleybusError> {
        self.tables
            .get(name)
            .ok_or_else(|| TrolleybusError::MissingTable {
                item: item.to_string(),
                table: name.to_string(),
            })
    }

    /// A tyre's law.
    ///
    /// # Errors
    /// [`TrolleybusError::MissingItem`] if the model name is unknown.
    pub fn tyre_model(&self, tyre: &TyreData) -> Result<&TyreModelData, TrolleybusError> {
        self.tyre_models
            .get(&tyre.model)
            .ok_or_else(|| TrolleybusError::MissingItem {
                item: format!("tyres[{}].model", tyre.name),
                name: format!("tyre_models.{}", tyre.model),
            })
    }

    /// Total mass of all bodies (kg).
    #[must_use]
    pub fn total_mass(&self) -> f64 {
        self.bodies.values().map(|b| b.mass).sum()
    }
}

mod validate;

pub use validate::MAX_COORDINATE;

#[cfg(test)]
mod tests {
    use super::*;

    fn reference() -> VehicleData {
        match VehicleData::skoda_21tr() {
            Ok(v) => v,
            Err(e) => panic!("embedded data invalid: {e}"),
        }
    }

    #[test]
    fn the_dxy_coupling_is_limited_by_the_closed_form_semi_definiteness_bound() {
        // The tensor [[ix, −dxy, 0], [−dxy, iy, 0], [0, 0, iz]] has the
        // eigenvalues iz and (ix+iy)/2 ± √(((ix−iy)/2)² + dxy²): it is positive
        // semi-definite exactly while dxy² ≤ ix·iy. ±0.1 % around that bound is
        // far outside the check's 1e-12 round-off slack and the eigenvalue
        // error (≈ ε·max moment).
        let base = reference();
        let (name, b) = base
            .bodies
            .iter()
            .find(|(_, b)| b.inertia.is_some_and(|[ix, iy, _]| ix > 0.0 && iy > 0.0))
            .expect("a body with an inertia");
        let [ix, iy, _] = b.inertia.expect("inertia");
        let bound = (ix * iy).sqrt();
        for (factor, ok) in [
            (0.999, true),
            (-0.999, true),
            (1.001, false),
            (-1.001, false),
        ] {
            let mut v = base.clone();
            // Without the uncertainty ranges, whose sampled inertias would
            // move the bound.
            v.uncertainty.clear();
            v.bodies.get_mut(name).expect("body").dxy = factor * bound;
            match v.validate() {
                Ok(()) => assert!(ok, "dxy = {factor}·√(ix·iy) accepted"),
                Err(e) => {
                    let e = e.to_string();
                    assert!(!ok, "dxy = {factor}·√(ix·iy) rejected: {e}");
                    assert!(
                        e.contains(&format!("bodies.{name}.dxy"))
                            && e.contains("not positive semi-definite"),
                        "{e}"
                    );
                }
            }
        }
    }

    #[test]
    fn embedded_set_is_valid_and_has_29_bodies() {
        let v = reference();
        assert_eq!(v.bodies.len(), 29);
        assert_eq!(v.tyres.len(), 6);
        assert_eq!(v.air_springs.len(), 6);
        assert_eq!(v.dampers.len(), 6);
    }

    #[test]
    fn masses_add_up_to_the_public_kerb_mass() {
        let v = reference();
        // The sheet's masses are integers that add up exactly to 10 950 kg;
        // 1e-9 kg covers summation round-off only.
        assert!((v.total_mass() - 10_950.0).abs() < 1e-9);
    }

    #[test]
    fn a_table_scale_multiplies_its_forces_and_must_be_positive() {
        let text = include_str!("../../../../fixtures/vehicles/skoda-21tr/vehicle.toml");
        let base = reference();
        // The shipped file states `scale = 1.0` in every table: set damper_front's.
        let at = text.find("[tables.damper_front]").expect("table");
        let k = at + text[at..].find("scale = 1.0").expect("scale key");
        let mut scaled = text.to_string();
        scaled.replace_range(k..k + "scale = 1.0".len(), "scale = 1.25");
        let v = VehicleData::from_toml_str(&scaled).expect("scaled data");
        let (a, b) = (&base.tables["damper_front"], &v.tables["damper_front"]);
        for (fa, fb) in a.f.iter().zip(&b.f) {
            // One multiplication: exact to rounding.
            assert!((fb - 1.25 * fa).abs() <= 1e-12 * fa.abs());
        }
        assert!((b.scale - 1.0).abs() < 1e-15, "folded in on load");
        assert_eq!(base.tables["damper_rear"], v.tables["damper_rear"]);
        let bad = scaled.replace("scale = 1.25", "scale = -1.0");
        let e = VehicleData::from_toml_str(&bad).unwrap_err().to_string();
        assert!(e.contains("damper_front") && e.contains("scale"), "{e}");
    }

    #[test]
    fn an_unknown_schema_version_is_refused() {
        let text = include_str!("../../../../fixtures/vehicles/skoda-21tr/vehicle.toml");
        assert!(text.contains("schema = 1\n"));
        let e = VehicleData::from_toml_str(&text.replacen("schema = 1\n", "schema = 99\n", 1))
            .unwrap_err()
            .to_string();
        assert!(e.contains("schema") && e.contains("99"), "{e}");
    }

    #[test]
    fn round_trips_through_toml() {
        let v = reference();
        let s = v.to_toml_string().expect("serialise");
        let back = VehicleData::from_toml_str(&s).expect("parse back");
        assert_eq!(v, back);
    }

    #[test]
    fn slender_rod_inertia_is_ml2_over_12_normal_to_the_rod() {
        let v = reference();
        let rod = &v.bodies["tie_rod"];
        let j = rod.inertia_tensor();
        let l: f64 = 1.6; // ends at y = ±0.80
        let i = 15.0 * l * l / 12.0;
        // Closed form; 1e-12 relative covers round-off of the outer product.
        assert!((j[(0, 0)] - i).abs() < 1e-12 * i);
        let axial = 15.0 * ROD_RADIUS * ROD_RADIUS / 2.0;
        assert!((j[(1, 1)] - axial).abs() < 1e-12 * i);
        assert!((j[(2, 2)] - i).abs() < 1e-12 * i);
        let c = rod.centre_of_mass();
        assert!((c.x + 0.25).abs() < 1e-15 && c.y.abs() < 1e-15);
    }

    fn edit(f: impl FnOnce(&mut VehicleData)) -> Result<VehicleData, TrolleybusError> {
        let mut v = reference();
        f(&mut v);
        let s = v.to_toml_string()?;
        VehicleData::from_toml_str(&s)
    }

    #[test]
    fn missing_table_names_the_spring() {
        let r = edit(|v| {
            v.tables.remove("air_spring_rear");
        });
        match r {
            Err(TrolleybusError::MissingTable { item, table }) => {
                assert_eq!(item, "air_springs[rear_front_left].table");
                assert_eq!(table, "air_spring_rear");
            }
            other => panic!("expected MissingTable, got {other:?}"),
        }
    }

    #[test]
    fn coincident_spring_ends_name_the_spring() {
        let r = edit(|v| {
            v.air_springs[1].lower = v.air_springs[1].upper;
        });
        match r {
            Err(TrolleybusError::CoincidentEnds { item, .. }) => {
                assert_eq!(item, "air_springs[front_right]");
            }
            other => panic!("expected CoincidentEnds, got {other:?}"),
        }
    }

    #[test]
    fn wheel_below_road_names_tyre_and_wheel() {
        let r = edit(|v| {
            if let Some(b) = v.bodies.get_mut("rear_wheel_41") {
                b.cog = Some([-5.70, -0.74, -0.01]);
            }
        });
        match r {
            Err(TrolleybusError::WheelBelowRoad { tyre, wheel, z }) => {
                assert_eq!(tyre, "41");
                assert_eq!(wheel, "rear_wheel_41");
                assert!(z < 0.0);
            }
            other => panic!("expected WheelBelowRoad, got {other:?}"),
        }
    }

    #[test]
    fn toml_with_a_missing_section_is_a_parse_error_naming_it() {
        let s = SKODA_21TR_TOML.replace("[steering]", "[steerin]");
        match VehicleData::from_toml_str(&s) {
            Err(TrolleybusError::Parse { message, .. }) => {
                assert!(message.contains("steerin") || message.contains("steering"));
            }
            other => panic!("expected Parse, got {other:?}"),
        }
    }

    #[test]
    fn unsorted_table_is_rejected() {
        let r = edit(|v| {
            if let Some(t) = v.tables.get_mut("damper_front") {
                t.x.swap(2, 3);
            }
        });
        assert!(
            matches!(r, Err(TrolleybusError::InvalidTable { table, .. }) if table == "damper_front")
        );
    }

    #[test]
    fn missing_file_is_an_io_error_with_the_path() {
        let r = VehicleData::from_file("/nonexistent/vehicle.toml");
        assert!(
            matches!(r, Err(TrolleybusError::Io { path, .. }) if path.ends_with("vehicle.toml"))
        );
    }

    #[test]
    fn every_uncertainty_entry_is_an_estimate_with_a_reason() {
        let v = reference();
        assert!(v.uncertainty.len() >= 10);
        let doc = v.nominal_document().unwrap();
        for u in &v.uncertainty {
            u.check_public(&doc).unwrap();
            assert!(!u.reason.is_empty());
        }
    }

    fn with_entry(entry: &str) -> Result<VehicleData, TrolleybusError> {
        VehicleData::from_toml_str(&format!("{SKODA_21TR_TOML}\n[[uncertainty]]\n{entry}\n"))
    }

    #[test]
    fn a_range_outside_the_physical_domain_names_the_entry_and_the_item() {
        let e = with_entry(
            "name = \"gap\"\nkind = \"value\"\npaths = [\"air_spring_stops.bump_at\"]\ndistribution = \"uniform\"\nmin = -0.01\nmax = 0.05\nreason = \"r\"",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("uncertainty[gap]")
                && e.contains("air_spring_stops.bump_at")
                && e.contains("min"),
            "{e}"
        );
        let e = with_entry(
            "name = \"k\"\nkind = \"value\"\npaths = [\"tyre_models.front.k1\"]\ndistribution = \"uniform\"\nmin = -1e5\nmax = 1e6\nreason = \"r\"",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("uncertainty[k]") && e.contains("tyre_models.front.k1"),
            "{e}"
        );
        let e = with_entry(
            "name = \"x\"\nkind = \"factor\"\npaths = [\"tyre_models.front.nope\"]\ndistribution = \"uniform\"\nmin = 0.9\nmax = 1.1\nreason = \"r\"",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("uncertainty[x]") && e.contains("nope"), "{e}");
        let e = with_entry(
            "name = \"f\"\nkind = \"factor\"\npaths = [\"tyre_models.front.k1\"]\ndistribution = \"uniform\"\nmin = 1.1\nmax = 0.9\nreason = \"r\"",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("uncertainty[f]") && e.contains("min < max"),
            "{e}"
        );
        let e = with_entry(
            "name = \"damper_level\"\nkind = \"factor\"\npaths = [\"gravity\"]\ndistribution = \"uniform\"\nmin = 0.9\nmax = 1.1\nreason = \"r\"",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("used twice"), "{e}");
    }

    #[test]
    fn a_sample_applies_each_value_to_its_items() {
        let v = reference();
        let base = v.nominal_document().unwrap();
        let mut x: Vec<f64> = v.uncertainty.iter().map(|u| u.median()).collect();
        let k = v
            .uncertainty
            .iter()
            .position(|u| u.name == "tyre_stiffness")
            .unwrap();
        x[k] = 1.1;
        let g = v
            .uncertainty
            .iter()
            .position(|u| u.name == "bump_gap")
            .unwrap();
        x[g] = 0.06;
        let s = v.sample(&base, &x).unwrap();
        // One multiplication / one assignment: exact to rounding.
        assert!((s.tyre_models["rear"].k2 - 1.1 * v.tyre_models["rear"].k2).abs() < 1e-6);
        assert!((s.air_spring_stops.bump_at - 0.06).abs() < 1e-15);
        assert!(s.uncertainty.is_empty());
        assert!(v.sample(&base, &x[1..]).is_err());
    }
}
