//! Ranges of the estimated vehicle data: the `[[uncertainty]]` entries of a
//! vehicle file.
//!
//! Each entry names one uncertain parameter, the data items it acts on and the
//! distribution of its value, with a one-line reason:
//!
//! ```toml
//! [[uncertainty]]
//! name = "damper_level"
//! kind = "value"            # value | factor | asymmetry
//! paths = ["tables.damper_front.scale", "tables.damper_rear.scale"]
//! distribution = "uniform"  # uniform | loguniform
//! min = 0.7
//! max = 1.3
//! reason = "force level of the estimated tables; no measured damper curve"
//! settle = "a measured force–velocity curve of the dampers"   # optional
//! ```
//!
//! * `value`: every number at `paths` is set to the parameter's value x;
//! * `factor`: every number at `paths` is multiplied by x (> 0);
//! * `asymmetry`: every path names a characteristic table (`tables.NAME`); x is
//!   its rebound/compression ratio. With R = Σ f over x > 0 and C = Σ |f| over
//!   x < 0 (ratio r₀ = R/C as given), the positive side is scaled by a and the
//!   negative by b with a/b = x/r₀ and a·R + b·C = R + C: the table keeps its shape
//!   on each side and its total force, and gets the ratio x.
//!
//! Paths are dotted paths into the file as `tbus sweep --param` takes them
//! (`tyre_models.front.k1`, `bushings[3].stiffness`, `bodies.car_body.inertia[1]`).
//! An item's source is the `source` tag of the nearest table on its path; a path
//! with none (`gravity`) counts as public. Public items are fixed unless a study
//! asks to vary them ([`Uncertainty::check_public`]).
//!
//! Validation ([`crate::VehicleData::validate`]): names unique, a non-empty reason,
//! finite `min < max` (log-uniform and factor and asymmetry ranges > 0), paths
//! that address numbers (tables for `asymmetry`), and each entry's two ends applied
//! alone to the data must give valid data — so a stiffness range that reaches
//! below zero or a stop gap below zero is an error naming the entry and the item.
//! Entries are independent; two entries whose ends together leave the domain
//! fail only at the samples that combine them (a study records those samples).

use serde::{Deserialize, Serialize};

use crate::data::Source;
use crate::error::TrolleybusError;

/// What an entry's value does to its items.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// The number is replaced by the value.
    Value,
    /// The number is multiplied by the value.
    Factor,
    /// The table's rebound/compression ratio becomes the value.
    Asymmetry,
}

/// The distribution of an entry's value on [min, max].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Distribution {
    /// Uniform on [min, max].
    Uniform,
    /// ln x uniform on [ln min, ln max] (for ×/÷ ranges), min > 0.
    Loguniform,
}

/// One uncertain parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Uncertainty {
    /// Parameter name, unique among the entries.
    pub name: String,
    /// What the value does.
    pub kind: Kind,
    /// The items it acts on (dotted paths).
    pub paths: Vec<String>,
    /// Its distribution.
    pub distribution: Distribution,
    /// Lower end.
    pub min: f64,
    /// Upper end.
    pub max: f64,
    /// Why this range (one line).
    pub reason: String,
    /// Which data would settle it (one line, optional): what a study names when a
    /// conclusion hinges on this parameter.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settle: Option<String>,
}

fn bad(item: &str, reason: impl Into<String>) -> TrolleybusError {
    TrolleybusError::Uncertainty {
        item: item.to_string(),
        reason: reason.into(),
    }
}

/// The parts of a dotted path: keys and array indices.
fn steps(path: &str) -> Result<Vec<(String, Option<usize>)>, String> {
    path.split('.')
        .map(|part| match part.split_once('[') {
            Some((k, rest)) => rest
                .strip_suffix(']')
                .and_then(|n| n.parse().ok())
                .map(|i| (k.to_string(), Some(i)))
                .ok_or_else(|| format!("bad index in `{part}`")),
            None if part.is_empty() => Err("empty key".to_string()),
            None => Ok((part.to_string(), None)),
        })
        .collect()
}

/// The value at `path` in a TOML document.
///
/// # Errors
/// A message if a key or index is missing.
pub fn get_mut<'a>(doc: &'a mut toml::Value, path: &str) -> Result<&'a mut toml::Value, String> {
    let mut cur = doc;
    for (key, idx) in steps(path)? {
        cur = cur
            .get_mut(key.as_str())
            .ok_or_else(|| format!("no key `{key}` in the vehicle data"))?;
        if let Some(i) = idx {
            cur = cur
                .get_mut(i)
                .ok_or_else(|| format!("index {i} out of range at `{key}`"))?;
        }
    }
    Ok(cur)
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// The source tag of the nearest table on `path` (see the module docs).
#[must_use]
pub fn source_of(doc: &toml::Value, path: &str) -> Source {
    let Ok(st) = steps(path) else {
        return Source::Public;
    };
    let mut cur = doc;
    let mut found = Source::Public;
    for (key, idx) in st {
        let Some(next) = cur.get(key.as_str()) else {
            break;
        };
        cur = next;
        if let Some(i) = idx {
            let Some(next) = cur.get(i) else { break };
            cur = next;
        }
        match cur.get("source").and_then(toml::Value::as_str) {
            Some("estimate") => found = Source::Estimate,
            Some("public") => found = Source::Public,
            _ => {}
        }
    }
    found
}

impl Uncertainty {
    /// The value at the unit coordinate `u` in [0, 1) (inverse CDF).
    #[must_use]
    pub fn value_at(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        match self.distribution {
            Distribution::Uniform => self.min + u * (self.max - self.min),
            Distribution::Loguniform => (self.min.ln() + u * (self.max / self.min).ln()).exp(),
        }
    }

    /// The value of the data as given: the median (uniform: mid-range; log-uniform:
    /// geometric mean) is used only for reporting; the data file itself is the
    /// nominal vehicle.
    #[must_use]
    pub fn median(&self) -> f64 {
        self.value_at(0.5)
    }

    /// Applies the value `x` to its items in `doc` (a vehicle file as TOML).
    ///
    /// # Errors
    /// [`TrolleybusError::Uncertainty`] naming the entry and the path.
    pub fn apply(&self, doc: &mut toml::Value, x: f64) -> Result<(), TrolleybusError> {
        let item = format!("uncertainty[{}]", self.name);
        for path in &self.paths {
            let at = |r: String| bad(&item, format!("`{path}`: {r}"));
            let v = get_mut(doc, path).map_err(at)?;
            match self.kind {
                Kind::Value | Kind::Factor => {
                    let old = number(v)
                        .ok_or_else(|| at(format!("is a {}, not a number", v.type_str())))?;
                    *v = toml::Value::Float(if self.kind == Kind::Value { x } else { old * x });
                }
                Kind::Asymmetry => asymmetry(v, x).map_err(at)?,
            }
        }
        Ok(())
    }

    /// [`TrolleybusError::Uncertainty`] if an item of this entry is public.
    ///
    /// # Errors
    /// The first public path, with a hint at `--vary-public`.
    pub fn check_public(&self, doc: &toml::Value) -> Result<(), TrolleybusError> {
        for p in &self.paths {
            if source_of(doc, p) == Source::Public {
                return Err(bad(
                    &format!("uncertainty[{}]", self.name),
                    format!(
                        "`{p}` is a public item (published fact or constant): it stays fixed unless the study is run with --vary-public"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The structural checks of the module docs (not the domain check).
    pub(crate) fn check_shape(&self) -> Result<(), TrolleybusError> {
        let item = format!("uncertainty[{}]", self.name);
        if self.name.trim().is_empty() {
            return Err(bad("uncertainty[]", "needs a name"));
        }
        if self.reason.trim().is_empty() || self.reason.contains('\n') {
            return Err(bad(&item, "needs a one-line `reason`"));
        }
        if self.paths.is_empty() {
            return Err(bad(&item, "needs at least one path"));
        }
        if !(self.min.is_finite() && self.max.is_finite() && self.min < self.max) {
            return Err(bad(
                &item,
                format!(
                    "range [{}, {}] must be finite with min < max",
                    self.min, self.max
                ),
            ));
        }
        let positive = self.distribution == Distribution::Loguniform || self.kind != Kind::Value;
        if positive && self.min <= 0.0 {
            return Err(bad(
                &item,
                format!(
                    "min = {} must be > 0 for a {}",
                    self.min,
                    if self.kind == Kind::Value {
                        "log-uniform range"
                    } else {
                        "factor or a ratio"
                    }
                ),
            ));
        }
        Ok(())
    }
}

/// Rescales a table (`x`, `f` arrays) to the rebound/compression ratio `r`.
fn asymmetry(table: &mut toml::Value, r: f64) -> Result<(), String> {
    let nums = |t: &toml::Value, k: &str| -> Result<Vec<f64>, String> {
        t.get(k)
            .and_then(toml::Value::as_array)
            .ok_or_else(|| format!("is not a table with `{k}` values"))?
            .iter()
            .map(|v| number(v).ok_or_else(|| format!("`{k}` holds a non-number")))
            .collect()
    };
    let x = nums(table, "x")?;
    let f = nums(table, "f")?;
    let rebound: f64 = x
        .iter()
        .zip(&f)
        .filter(|(x, _)| **x > 0.0)
        .map(|(_, f)| *f)
        .sum();
    let compression: f64 = x
        .iter()
        .zip(&f)
        .filter(|(x, _)| **x < 0.0)
        .map(|(_, f)| -*f)
        .sum();
    if !(rebound > 0.0 && compression > 0.0) {
        return Err(
            "an asymmetry needs a resisting table: positive forces at positive rates and negative at negative ones"
                .into(),
        );
    }
    let r0 = rebound / compression;
    let b = (rebound + compression) / (rebound * r / r0 + compression);
    let a = b * r / r0;
    let scaled: Vec<toml::Value> = x
        .iter()
        .zip(&f)
        .map(|(x, f)| {
            toml::Value::Float(if *x > 0.0 {
                a * f
            } else if *x < 0.0 {
                b * f
            } else {
                *f
            })
        })
        .collect();
    if let Some(t) = table.as_table_mut() {
        t.insert("f".into(), toml::Value::Array(scaled));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(kind: Kind, dist: Distribution, min: f64, max: f64) -> Uncertainty {
        Uncertainty {
            name: "p".into(),
            kind,
            paths: vec!["t".into()],
            distribution: dist,
            min,
            max,
            reason: "r".into(),
            settle: None,
        }
    }

    #[test]
    fn values_follow_the_inverse_cdf() {
        let u = entry(Kind::Value, Distribution::Uniform, 2.0, 4.0);
        assert!((u.value_at(0.25) - 2.5).abs() < 1e-15);
        let l = entry(Kind::Factor, Distribution::Loguniform, 1.0 / 3.0, 3.0);
        // Geometric mean of 1/3 and 3 is 1; a quarter of the way in ln is 3^-0.5.
        assert!((l.median() - 1.0).abs() < 1e-14);
        assert!((l.value_at(0.25) - 3f64.powf(-0.5)).abs() < 1e-14);
    }

    #[test]
    fn asymmetry_sets_the_ratio_and_keeps_the_total() {
        let mut t: toml::Value =
            toml::from_str("x = [-1.0, -0.5, 0.0, 0.5, 1.0]\nf = [-2.0, -1.0, 0.0, 3.0, 5.0]\n")
                .unwrap();
        asymmetry(&mut t, 4.0).unwrap();
        let f: Vec<f64> = t["f"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| number(v).unwrap())
            .collect();
        let (r, c) = (f[3] + f[4], -(f[0] + f[1]));
        // Sums of a few products: exact to rounding (1e-12).
        assert!((r / c - 4.0).abs() < 1e-12, "{f:?}");
        assert!((r + c - 11.0).abs() < 1e-12);
        assert!((f[4] / f[3] - 5.0 / 3.0).abs() < 1e-12, "shape kept");
        let mut flat: toml::Value = toml::from_str("x = [0.0, 1.0]\nf = [0.0, 1.0]\n").unwrap();
        assert!(asymmetry(&mut flat, 2.0).is_err());
    }

    #[test]
    fn sources_come_from_the_nearest_table() {
        let doc: toml::Value = toml::from_str(
            "gravity = 9.81\n[facts]\nsource = \"public\"\nwheelbase = 5.7\n[a]\nsource = \"estimate\"\n[a.b]\nk = 1.0\n[[l]]\nsource = \"estimate\"\ns = 2.0\n",
        )
        .unwrap();
        assert_eq!(source_of(&doc, "gravity"), Source::Public);
        assert_eq!(source_of(&doc, "facts.wheelbase"), Source::Public);
        assert_eq!(source_of(&doc, "a.b.k"), Source::Estimate);
        assert_eq!(source_of(&doc, "l[0].s"), Source::Estimate);
    }
}
