//! [`VehicleData::validate`]: every reference, range and geometric condition of a
//! data set, checked before any model is built; each error names its item.

use super::{KERB_MASS_RTOL, SCHEMA, TableData, VehicleData};
use crate::error::TrolleybusError;

impl VehicleData {
    /// Checks every reference, range and geometric condition; the first
    /// violation is returned, naming its item.
    ///
    /// # Errors
    /// Any [`TrolleybusError`] validation variant.
    pub fn validate(&self) -> Result<(), TrolleybusError> {
        if self.schema != SCHEMA {
            return Err(TrolleybusError::OutOfRange {
                field: "schema".into(),
                value: f64::from(self.schema),
                reason: format!("this build reads vehicle files of schema {SCHEMA}"),
            });
        }
        positive("gravity", self.gravity)?;
        positive("facts.wheelbase", self.facts.wheelbase)?;
        positive("facts.kerb_mass", self.facts.kerb_mass)?;
        for (name, b) in &self.bodies {
            let field = format!("bodies.{name}");
            positive(&format!("{field}.mass"), b.mass)?;
            if b.cog.is_none() && b.ends.is_none() {
                return Err(TrolleybusError::MissingItem {
                    item: field,
                    name: "cog (or ends for a rod)".to_string(),
                });
            }
            if b.inertia.is_none() && b.ends.is_none() {
                return Err(TrolleybusError::MissingItem {
                    item: field,
                    name: "inertia (or ends for a rod)".to_string(),
                });
            }
            if let Some(c) = b.cog {
                finite3(&format!("{field}.cog"), c)?;
            }
            if let Some(i) = b.inertia {
                for (k, v) in i.iter().enumerate() {
                    non_negative(&format!("{field}.inertia[{k}]"), *v)?;
                }
                // Triangle inequality of a physical inertia tensor's principal moments
                // (the dxy coupling is checked by positive semi-definiteness below);
                // 1e-9 relative allows a flat body's equality to rounding.
                let [a, b, c] = i;
                for (k, (m, o1, o2)) in [(a, b, c), (b, a, c), (c, a, b)].into_iter().enumerate() {
                    if m > (o1 + o2) * (1.0 + 1e-9) {
                        return Err(TrolleybusError::OutOfRange {
                            field: format!("{field}.inertia[{k}]"),
                            value: m,
                            reason: format!(
                                "a principal moment cannot exceed the sum of the other two ({})",
                                o1 + o2
                            ),
                        });
                    }
                }
            }
            finite(&format!("{field}.dxy"), b.dxy)?;
            if let Some([a, e]) = b.ends {
                finite3(&format!("{field}.ends[0]"), a)?;
                finite3(&format!("{field}.ends[1]"), e)?;
                if a == e {
                    return Err(coincident(&field, a));
                }
            }
            let j = b.inertia_tensor();
            // Positive semi-definite within round-off of the largest moment
            // (faer's symmetric eigenvalues, ascending; the entries are finite
            // here, so a failed iteration is reported rather than expected).
            let scale = j.abs().max().max(1.0);
            let not_psd = |reason: &str| TrolleybusError::OutOfRange {
                field: format!("{field}.dxy"),
                value: b.dxy,
                reason: format!("the inertia tensor {reason}"),
            };
            let smallest = faer::Mat::<f64>::from_fn(3, 3, |r, c| j[(r, c)])
                .self_adjoint_eigenvalues(faer::Side::Lower)
                .map_err(|_| not_psd("has eigenvalues that did not converge"))?
                .into_iter()
                .fold(f64::INFINITY, f64::min);
            if smallest < -1e-12 * scale {
                return Err(not_psd("is not positive semi-definite"));
            }
        }
        let total = self.total_mass();
        if ((total - self.facts.kerb_mass) / self.facts.kerb_mass).abs() > KERB_MASS_RTOL {
            return Err(TrolleybusError::OutOfRange {
                field: "bodies (sum of masses)".to_string(),
                value: total,
                reason: format!(
                    "differs from facts.kerb_mass = {} kg by more than 0.1 %",
                    self.facts.kerb_mass
                ),
            });
        }
        for (name, t) in &self.tables {
            validate_table(name, t)?;
        }
        let s = &self.air_spring_stops;
        positive("air_spring_stops.bump_at", s.bump_at)?;
        positive("air_spring_stops.rebound_at", s.rebound_at)?;
        non_negative("air_spring_stops.bump_k1", s.bump_k1)?;
        non_negative("air_spring_stops.bump_k2", s.bump_k2)?;
        non_negative("air_spring_stops.rebound_k", s.rebound_k)?;
        for (list, struts) in [
            ("air_springs", &self.air_springs),
            ("dampers", &self.dampers),
        ] {
            for e in struts {
                let item = format!("{list}[{}]", e.name);
                self.table(&format!("{item}.table"), &e.table)?;
                self.body(&format!("{item}.upper_body"), &e.upper_body)?;
                self.body(&format!("{item}.lower_body"), &e.lower_body)?;
                if let Some(rod) = &e.rod {
                    self.body(&format!("{item}.rod"), rod)?;
                } else if list == "dampers" {
                    return Err(TrolleybusError::MissingItem {
                        item,
                        name: "rod".to_string(),
                    });
                }
                finite3(&format!("{item}.upper"), e.upper)?;
                finite3(&format!("{item}.lower"), e.lower)?;
                if e.length() < 1e-9 {
                    return Err(coincident(&item, e.upper));
                }
                if e.upper_body == e.lower_body {
                    return Err(TrolleybusError::OutOfRange {
                        field: format!("{item}.lower_body"),
                        value: f64::NAN,
                        reason: format!("both ends on `{}`", e.upper_body),
                    });
                }
            }
        }
        for (name, m) in &self.tyre_models {
            let f = format!("tyre_models.{name}");
            positive(&format!("{f}.k1"), m.k1)?;
            non_negative(&format!("{f}.k2"), m.k2)?;
            non_negative(&format!("{f}.damping"), m.damping)?;
            positive(&format!("{f}.loaded_radius"), m.loaded_radius)?;
            non_negative(&format!("{f}.static_deflection"), m.static_deflection)?;
        }
        if self.tyres.is_empty() {
            return Err(TrolleybusError::MissingItem {
                item: "tyres".to_string(),
                name: "at least one tyre".to_string(),
            });
        }
        for t in &self.tyres {
            let item = format!("tyres[{}]", t.name);
            let wheel = self.body(&format!("{item}.wheel"), &t.wheel)?;
            self.tyre_model(t)?;
            let z = wheel.centre_of_mass().z;
            if z <= 0.0 {
                return Err(TrolleybusError::WheelBelowRoad {
                    tyre: t.name.clone(),
                    wheel: t.wheel.clone(),
                    z,
                });
            }
        }
        for b in &self.bushings {
            let item = format!("bushings[{}]", b.name);
            self.body(&format!("{item}.body_a"), &b.body_a)?;
            self.body(&format!("{item}.body_b"), &b.body_b)?;
            finite3(&format!("{item}.point"), b.point)?;
            positive(&format!("{item}.stiffness"), b.stiffness)?;
            non_negative(&format!("{item}.damping"), b.damping)?;
        }
        for (name, m) in &self.mounts {
            self.body(&format!("mounts.{name}"), name)?;
            positive(&format!("mounts.{name}.stiffness"), m.stiffness)?;
            non_negative(&format!("mounts.{name}.damping"), m.damping)?;
        }
        let st = &self.steering;
        non_negative("steering.hands_stiffness", st.hands_stiffness)?;
        non_negative("steering.hands_damping", st.hands_damping)?;
        positive("steering.gear_ratio", st.gear_ratio)?;
        positive("steering.gear_stiffness", st.gear_stiffness)?;
        finite3("steering.drop_arm_pivot", st.drop_arm_pivot)?;
        self.validate_uncertainty()
    }

    /// The checks of [`crate::uncertainty`]: shape, unique names, and each entry's
    /// two ends applied alone give valid data.
    fn validate_uncertainty(&self) -> Result<(), TrolleybusError> {
        if self.uncertainty.is_empty() {
            return Ok(());
        }
        let mut names = std::collections::BTreeSet::new();
        for u in &self.uncertainty {
            u.check_shape()?;
            if !names.insert(u.name.as_str()) {
                return Err(TrolleybusError::Uncertainty {
                    item: format!("uncertainty[{}]", u.name),
                    reason: "the name is used twice".into(),
                });
            }
        }
        let base = self.nominal_document()?;
        for u in &self.uncertainty {
            for (end, x) in [("min", u.min), ("max", u.max)] {
                let mut doc = base.clone();
                u.apply(&mut doc, x)?;
                let at = |e: TrolleybusError| TrolleybusError::Uncertainty {
                    item: format!("uncertainty[{}]", u.name),
                    reason: format!("{end} = {x} leaves the physical domain: {e}"),
                };
                let v: VehicleData = doc.try_into().map_err(|e: toml::de::Error| {
                    at(TrolleybusError::Parse {
                        origin: "<document>".into(),
                        message: e.to_string(),
                    })
                })?;
                v.validate().map_err(at)?;
            }
        }
        Ok(())
    }
}

fn coincident(item: &str, p: [f64; 3]) -> TrolleybusError {
    TrolleybusError::CoincidentEnds {
        item: item.to_string(),
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

fn finite(field: &str, v: f64) -> Result<(), TrolleybusError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(TrolleybusError::OutOfRange {
            field: field.to_string(),
            value: v,
            reason: "must be finite".to_string(),
        })
    }
}

/// Largest |coordinate| (m) of a point of the vehicle: a road vehicle fits in a
/// 200 m cube around its front axle, so anything beyond is a typo; the bound also
/// keeps lengths and lever arms far from overflow.
pub const MAX_COORDINATE: f64 = 100.0;

/// A point of the vehicle (m): finite and within ±[`MAX_COORDINATE`] per axis.
fn finite3(field: &str, v: [f64; 3]) -> Result<(), TrolleybusError> {
    for (k, c) in v.iter().enumerate() {
        finite(&format!("{field}[{k}]"), *c)?;
        if c.abs() > MAX_COORDINATE {
            return Err(TrolleybusError::OutOfRange {
                field: format!("{field}[{k}]"),
                value: *c,
                reason: format!("a vehicle point lies within ±{MAX_COORDINATE} m of the origin"),
            });
        }
    }
    Ok(())
}

fn positive(field: &str, v: f64) -> Result<(), TrolleybusError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(TrolleybusError::OutOfRange {
            field: field.to_string(),
            value: v,
            reason: "must be finite and > 0".to_string(),
        })
    }
}

fn non_negative(field: &str, v: f64) -> Result<(), TrolleybusError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(TrolleybusError::OutOfRange {
            field: field.to_string(),
            value: v,
            reason: "must be finite and ≥ 0".to_string(),
        })
    }
}

fn validate_table(name: &str, t: &TableData) -> Result<(), TrolleybusError> {
    let bad = |reason: String| TrolleybusError::InvalidTable {
        table: name.to_string(),
        reason,
    };
    if t.x.len() < 2 {
        return Err(bad(format!("needs at least 2 points, has {}", t.x.len())));
    }
    if !(t.scale.is_finite() && t.scale > 0.0) {
        return Err(bad(format!("scale = {} must be finite and > 0", t.scale)));
    }
    if t.x.len() != t.f.len() {
        return Err(bad(format!(
            "x has {} values but f has {}",
            t.x.len(),
            t.f.len()
        )));
    }
    for (k, (x, f)) in t.x.iter().zip(&t.f).enumerate() {
        if !x.is_finite() || !f.is_finite() {
            return Err(bad(format!("point {k} is not finite")));
        }
    }
    for k in 1..t.x.len() {
        if t.x[k] <= t.x[k - 1] {
            return Err(bad(format!(
                "x must increase strictly: x[{}] = {} ≤ x[{}] = {}",
                k,
                t.x[k],
                k - 1,
                t.x[k - 1]
            )));
        }
    }
    Ok(())
}
