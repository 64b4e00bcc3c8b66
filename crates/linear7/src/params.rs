//! Physical parameters of the 7-DOF model (serde / TOML).
//!
//! All lengths are in the vehicle frame (x forward, y left, z up) **relative to the
//! sprung centre of mass**, except [`Params::cog_x`] / [`Params::cog_y`], which place that
//! centre of mass in the vehicle frame (origin on the road under the centre of the front
//! axle) so that tyres can be located on the road.
//!
//! Front elements (springs, dampers, tyres) act on the **left** front half axle (z1) when
//! their y > 0 and on the **right** one (z2) when y < 0; rear elements act on the rigid
//! rear axle (z3, φ3) at their lateral position y.

use crate::Linear7Error;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A linear spring between the sprung body and an axle (N/m).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spring {
    /// Longitudinal position relative to the sprung CoG (m, + forward).
    pub x: f64,
    /// Lateral position relative to the sprung CoG (m, + left).
    pub y: f64,
    /// Stiffness (N/m, ≥ 0).
    pub k: f64,
}

/// A linear viscous damper between the sprung body and an axle (N·s/m).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Damper {
    /// Longitudinal position relative to the sprung CoG (m, + forward).
    pub x: f64,
    /// Lateral position relative to the sprung CoG (m, + left).
    pub y: f64,
    /// Damping coefficient (N·s/m, ≥ 0).
    pub b: f64,
}

/// A tyre: linear radial spring and damper between an axle and the road.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TyreParams {
    /// Name used in road::Tyre and messages (e.g. `"31"`).
    #[serde(default)]
    pub name: String,
    /// Longitudinal position of the contact point relative to the sprung CoG (m, + forward).
    pub x: f64,
    /// Lateral position of the contact point relative to the sprung CoG (m, + left).
    pub y: f64,
    /// Radial stiffness (N/m, ≥ 0).
    pub k: f64,
    /// Radial damping (N·s/m, ≥ 0).
    pub b: f64,
}

/// The complete physical data of the 7-DOF model.
///
/// Generalized coordinates q = [φ, θ, z, z1, z2, z3, φ3] (rad, rad, m, m, m, m, rad):
/// roll of the body (left side up +), pitch of the body (nose down +), bounce of the
/// body CoG, left and right front half axles, rear axle bounce and rear axle roll
/// (left side up +). All measured from static equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Free-text description of the data set.
    #[serde(default)]
    pub description: String,
    /// Provenance of values: field name → `"public"` / `"estimate"` (+ note).
    #[serde(default)]
    pub sources: BTreeMap<String, String>,
    /// Sprung mass (kg, > 0).
    pub m: f64,
    /// Left front half-axle mass (kg, > 0).
    pub m1: f64,
    /// Right front half-axle mass (kg, > 0).
    pub m2: f64,
    /// Rear axle mass (kg, > 0).
    pub m3: f64,
    /// Roll inertia of the sprung mass about its CoG (kg·m², > 0).
    pub ix: f64,
    /// Pitch inertia of the sprung mass about its CoG (kg·m², > 0).
    pub iy: f64,
    /// Roll inertia of the rear axle (kg·m², > 0).
    pub i3x: f64,
    /// Product of inertia Dxy = ∫x·y dm of the sprung mass (kg·m², |Dxy| < √(Ix·Iy)).
    pub dxy: f64,
    /// x of the sprung CoG in the vehicle frame (m); used only to place tyres on the road.
    #[serde(default)]
    pub cog_x: f64,
    /// y of the sprung CoG in the vehicle frame (m); used only to place tyres on the road.
    #[serde(default)]
    pub cog_y: f64,
    /// Front air springs (each acts on z1 if y > 0, on z2 if y < 0).
    pub front_springs: Vec<Spring>,
    /// Rear air springs (on the rear axle).
    pub rear_springs: Vec<Spring>,
    /// Front dampers (each acts on z1 if y > 0, on z2 if y < 0).
    pub front_dampers: Vec<Damper>,
    /// Rear dampers (on the rear axle).
    pub rear_dampers: Vec<Damper>,
    /// Front tyres, workspace order: left (1) then right (2).
    pub front_tyres: Vec<TyreParams>,
    /// Rear tyres, workspace order: 31 (left outer), 32 (left inner), 41 (right inner), 42 (right outer).
    pub rear_tyres: Vec<TyreParams>,
}

fn finite(field: &str, v: f64) -> Result<(), Linear7Error> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Linear7Error::NotFinite {
            field: field.to_string(),
            value: v,
        })
    }
}

fn positive(field: &str, v: f64) -> Result<(), Linear7Error> {
    finite(field, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(Linear7Error::NotPositive {
            field: field.to_string(),
            value: v,
        })
    }
}

fn non_negative(field: &str, v: f64) -> Result<(), Linear7Error> {
    finite(field, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(Linear7Error::Negative {
            field: field.to_string(),
            value: v,
        })
    }
}

impl Params {
    /// Parses a TOML parameter set and validates it.
    pub fn from_toml_str(s: &str) -> Result<Params, Linear7Error> {
        let p: Params = toml::from_str(s).map_err(|e| Linear7Error::Parse(e.to_string()))?;
        p.validate()?;
        Ok(p)
    }

    /// Reads, parses and validates a TOML parameter file.
    pub fn from_file(path: &std::path::Path) -> Result<Params, Linear7Error> {
        let s = std::fs::read_to_string(path).map_err(|e| Linear7Error::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        Params::from_toml_str(&s)
    }

    /// Serializes to TOML.
    pub fn to_toml_string(&self) -> Result<String, Linear7Error> {
        toml::to_string(self).map_err(|e| Linear7Error::Parse(e.to_string()))
    }

    /// Checks every number: finite; masses and inertias positive; coefficients
    /// non-negative; |Dxy| < √(Ix·Iy); front elements off the centre line.
    /// (A singular stiffness matrix is detected at assembly.)
    pub fn validate(&self) -> Result<(), Linear7Error> {
        for (f, v) in [
            ("m", self.m),
            ("m1", self.m1),
            ("m2", self.m2),
            ("m3", self.m3),
            ("ix", self.ix),
            ("iy", self.iy),
            ("i3x", self.i3x),
        ] {
            positive(f, v)?;
        }
        finite("dxy", self.dxy)?;
        finite("cog_x", self.cog_x)?;
        finite("cog_y", self.cog_y)?;
        let limit = (self.ix * self.iy).sqrt();
        // Strictly inside, with a margin of 1e-9 relative so that M stays numerically positive definite.
        if self.dxy.abs() >= limit * (1.0 - 1e-9) {
            return Err(Linear7Error::MassNotPositiveDefinite {
                dxy: self.dxy,
                limit,
            });
        }
        let check_xy = |list: &str, i: usize, x: f64, y: f64, front: bool| {
            finite(&format!("{list}[{i}].x"), x)?;
            finite(&format!("{list}[{i}].y"), y)?;
            if front && y == 0.0 {
                return Err(Linear7Error::AmbiguousSide {
                    field: format!("{list}[{i}]"),
                });
            }
            Ok(())
        };
        for (list, v, front) in [
            ("front_springs", &self.front_springs, true),
            ("rear_springs", &self.rear_springs, false),
        ] {
            for (i, e) in v.iter().enumerate() {
                check_xy(list, i, e.x, e.y, front)?;
                non_negative(&format!("{list}[{i}].k"), e.k)?;
            }
        }
        for (list, v, front) in [
            ("front_dampers", &self.front_dampers, true),
            ("rear_dampers", &self.rear_dampers, false),
        ] {
            for (i, e) in v.iter().enumerate() {
                check_xy(list, i, e.x, e.y, front)?;
                non_negative(&format!("{list}[{i}].b"), e.b)?;
            }
        }
        for (list, v, front) in [
            ("front_tyres", &self.front_tyres, true),
            ("rear_tyres", &self.rear_tyres, false),
        ] {
            for (i, e) in v.iter().enumerate() {
                check_xy(list, i, e.x, e.y, front)?;
                non_negative(&format!("{list}[{i}].k"), e.k)?;
                non_negative(&format!("{list}[{i}].b"), e.b)?;
            }
        }
        if self.front_tyres.is_empty() && self.rear_tyres.is_empty() {
            return Err(Linear7Error::BadLayout {
                field: "front_tyres, rear_tyres".into(),
                reason: "no tyres at all".into(),
            });
        }
        Ok(())
    }

    /// All tyres in model order: front tyres as listed, then rear tyres as listed
    /// (for the reference set: [1, 2, 31, 32, 41, 42]).
    pub fn all_tyres(&self) -> impl Iterator<Item = &TyreParams> {
        self.front_tyres.iter().chain(self.rear_tyres.iter())
    }

    /// The tyres for `road::Passage::new`, in model order, with
    /// `offset` = (x of the foremost tyre − x of this tyre) (m, ≥ 0) and `y` in the
    /// vehicle frame (`cog_y` + y, m, + left). Unnamed tyres are called `t0`, `t1`, ….
    pub fn tyres(&self) -> Vec<road::Tyre> {
        let x_front = self
            .all_tyres()
            .map(|t| t.x)
            .fold(f64::NEG_INFINITY, f64::max);
        self.all_tyres()
            .enumerate()
            .map(|(i, t)| road::Tyre {
                name: if t.name.is_empty() {
                    format!("t{i}")
                } else {
                    t.name.clone()
                },
                offset: x_front - t.x,
                y: self.cog_y + t.y,
            })
            .collect()
    }
}
