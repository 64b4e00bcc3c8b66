//! Tracks: profiles placed along the road and across its width, and their TOML form.
//!
//! A [`Placed`] profile with reference position `x` contributes
//! `shape.sample(x_road − x)` to every tyre whose lateral position y it covers
//! ([`Lateral`]). **Overlapping profiles add**: the road height at (x, y) is the sum
//! of every covering profile, so a pothole in a random road, or a bump on a ramp, is
//! written as two obstacles.
//!
//! # TOML
//!
//! ```toml
//! name = "ŠKODA VÝZKUM"
//! [[obstacles]]
//! x = 10.0                  # m, reference point (crest, centre, foot of a step …)
//! lateral = "right"         # "left" | "right" | "both" (default) | { y_min = -0.5, y_max = 0.5 }
//! type = "circular-segment" # then the shape's fields, in SI units
//! height = 0.060
//! radius = 0.551
//! chord = 0.500
//! ```
//!
//! The full schema of every shape is in the crate README. Loading parses into plain
//! serde structs and then validates them field by field, so an error names the field
//! path and the reason (`obstacles[2].radius: 0.02 m is smaller than half the height
//! (0.06 m): no such segment`).

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{RoadError, finite, join};
use crate::iso8608::{Iso8608Class, RandomIso8608Params, RandomRoad};
use crate::profile::{Profile, ProfileSample, Shape, circular_segment_at};
use crate::tabulated::{Interpolation, Tabulated};

/// Lateral placement of a profile across the road width. y is the vehicle-frame
/// lateral coordinate of a tyre (m, +left). `Left` = every tyre with y > 0,
/// `Right` = y < 0, `Both` = all, `Interval` = y_min ≤ y ≤ y_max.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lateral {
    /// Tyres with y > 0 (the left wheel track).
    Left,
    /// Tyres with y < 0 (the right wheel track).
    Right,
    /// Every tyre.
    Both,
    /// Tyres with y_min ≤ y ≤ y_max (m).
    Interval {
        /// Lower bound (m).
        y_min: f64,
        /// Upper bound (m), ≥ y_min.
        y_max: f64,
    },
}

impl Lateral {
    /// Does this placement cover a tyre at lateral position `y` (m, +left)?
    #[must_use]
    pub fn covers(&self, y: f64) -> bool {
        match *self {
            Lateral::Left => y > 0.0,
            Lateral::Right => y < 0.0,
            Lateral::Both => true,
            Lateral::Interval { y_min, y_max } => y_min <= y && y <= y_max,
        }
    }

    fn validate(&self, path: &str) -> Result<(), RoadError> {
        if let Lateral::Interval { y_min, y_max } = *self {
            finite(path, "y_min", y_min)?;
            finite(path, "y_max", y_max)?;
            if y_max < y_min {
                return Err(RoadError::invalid(
                    join(path, "y_max"),
                    format!("{y_max} m is below y_min = {y_min} m"),
                ));
            }
        }
        Ok(())
    }
}

/// One profile placed on a track: local u = x_road − `x`.
#[derive(Debug, Clone, PartialEq)]
pub struct Placed {
    /// Road position of the profile's u = 0 (m).
    pub x: f64,
    /// Which tyres run over it.
    pub lateral: Lateral,
    /// The profile.
    pub shape: Shape,
}

impl Placed {
    /// The profile's support in road coordinates [x + u₀, x + u₁] (m).
    #[must_use]
    pub fn road_support(&self) -> (f64, f64) {
        let (a, b) = self.shape.support();
        (self.x + a, self.x + b)
    }
}

/// Profiles placed along the road; overlapping profiles add.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// A name for reports.
    pub name: String,
    /// The placed profiles, in any order.
    pub obstacles: Vec<Placed>,
}

impl Track {
    /// The ŠKODA VÝZKUM test track of Polach et al. (2009): three ČSN 30 0560
    /// obstacle II (h 60 mm, R 551 mm, d 500 mm), crests at x = 10 m (right wheels),
    /// 30 m (both) and 50 m (left wheels). With the front axle at x = 0 at t = 0.
    #[must_use]
    pub fn skoda_vyzkum() -> Track {
        let o = |x, lateral| Placed {
            x,
            lateral,
            shape: Shape::obstacle_ii(),
        };
        Track {
            name: "ŠKODA VÝZKUM test track: three obstacle II, right / both / left".into(),
            obstacles: vec![
                o(10.0, Lateral::Right),
                o(30.0, Lateral::Both),
                o(50.0, Lateral::Left),
            ],
        }
    }

    /// Parse a track from TOML text. Relative CSV paths of tabulated profiles are
    /// resolved against the current directory.
    pub fn from_toml_str(s: &str) -> Result<Track, RoadError> {
        Self::from_toml_str_in(s, None)
    }

    /// Read and parse a track file; relative CSV paths are resolved against the
    /// file's directory.
    pub fn from_file(path: &Path) -> Result<Track, RoadError> {
        let text = std::fs::read_to_string(path).map_err(|source| RoadError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str_in(&text, path.parent())
    }

    fn from_toml_str_in(s: &str, base: Option<&Path>) -> Result<Track, RoadError> {
        let raw: RawTrack = toml::from_str(s)?;
        let mut obstacles = Vec::with_capacity(raw.obstacles.len());
        for (i, o) in raw.obstacles.iter().enumerate() {
            let path = format!("obstacles[{i}]");
            let x =
                o.x.ok_or_else(|| RoadError::invalid(join(&path, "x"), "missing (m)"))?;
            finite(&path, "x", x)?;
            let lateral = match &o.lateral {
                None => Lateral::Both,
                Some(l) => l.to_lateral(&join(&path, "lateral"))?,
            };
            let shape = o.shape.to_shape(&path, base)?;
            obstacles.push(Placed { x, lateral, shape });
        }
        let track = Track {
            name: raw.name.unwrap_or_default(),
            obstacles,
        };
        track.validate()?;
        Ok(track)
    }

    /// Write the track as TOML that [`Track::from_toml_str`] reads back to the same
    /// track (tabulated profiles are written inline, random roads by their parameters).
    pub fn to_toml_string(&self) -> Result<String, RoadError> {
        let raw = RawTrack {
            name: Some(self.name.clone()),
            obstacles: self
                .obstacles
                .iter()
                .map(|p| RawPlaced {
                    x: Some(p.x),
                    lateral: Some(RawLateral::from_lateral(p.lateral)),
                    shape: RawShape::from_shape(&p.shape),
                })
                .collect(),
        };
        toml::to_string(&raw).map_err(|e| RoadError::invalid("track", e.to_string()))
    }

    /// Check every obstacle (positions finite, lateral intervals ordered, shapes valid).
    pub fn validate(&self) -> Result<(), RoadError> {
        for (i, o) in self.obstacles.iter().enumerate() {
            let path = format!("obstacles[{i}]");
            finite(&path, "x", o.x)?;
            o.lateral.validate(&join(&path, "lateral"))?;
            o.shape.validate(&path)?;
            let (a, b) = o.road_support();
            if !a.is_finite() || (b.is_infinite() && !matches!(o.shape, Shape::Step { .. })) {
                return Err(RoadError::invalid(
                    join(&path, "x"),
                    format!("{} m puts the support outside the finite numbers", o.x),
                ));
            }
        }
        Ok(())
    }

    /// Road height and its x-derivatives at road position x (m) under a tyre at lateral
    /// position y (m, +left): the sum over every profile covering y. This is a linear
    /// scan, O(number of obstacles); [`crate::Passage`] keeps an index per tyre.
    #[must_use]
    pub fn height(&self, x: f64, y: f64) -> ProfileSample {
        let mut s = ProfileSample::FLAT;
        for o in &self.obstacles {
            if o.lateral.covers(y) {
                s += o.shape.sample(x - o.x);
            }
        }
        s
    }
}

// ---------------------------------------------------------------------------------
// Raw serde structs (TOML as written), validated into the types above.

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawTrack {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(default)]
    obstacles: Vec<RawPlaced>,
}

#[derive(Debug, Deserialize, Serialize)]
struct RawPlaced {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    x: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    lateral: Option<RawLateral>,
    #[serde(flatten)]
    shape: RawShape,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(untagged)]
enum RawLateral {
    Name(String),
    Interval { y_min: f64, y_max: f64 },
}

impl RawLateral {
    fn to_lateral(&self, path: &str) -> Result<Lateral, RoadError> {
        let l = match self {
            RawLateral::Name(s) => match s.as_str() {
                "left" => Lateral::Left,
                "right" => Lateral::Right,
                "both" => Lateral::Both,
                other => {
                    return Err(RoadError::invalid(
                        path,
                        format!(
                            "\"{other}\" is not \"left\", \"right\", \"both\" or {{ y_min, y_max }}"
                        ),
                    ));
                }
            },
            RawLateral::Interval { y_min, y_max } => Lateral::Interval {
                y_min: *y_min,
                y_max: *y_max,
            },
        };
        l.validate(path)?;
        Ok(l)
    }

    fn from_lateral(l: Lateral) -> RawLateral {
        match l {
            Lateral::Left => RawLateral::Name("left".into()),
            Lateral::Right => RawLateral::Name("right".into()),
            Lateral::Both => RawLateral::Name("both".into()),
            Lateral::Interval { y_min, y_max } => RawLateral::Interval { y_min, y_max },
        }
    }
}

/// Every field any shape may have; which ones are allowed depends on `type`.
#[derive(Debug, Default, Clone, Deserialize, Serialize)]
pub(crate) struct RawShape {
    #[serde(rename = "type", default, skip_serializing_if = "Option::is_none")]
    kind: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    height: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    radius: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    chord: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    ramp_up: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    plateau: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    ramp_down: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    chamfer: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    length: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    amplitude: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    wavelength: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    interpolation: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    points: Option<Vec<[f64; 2]>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    csv: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    class: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    gd_n0: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    waviness: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    n_min: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    n_max: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    components: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    seed: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fade: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    bump: Option<Box<RawShape>>,
    #[serde(flatten, default, skip_serializing)]
    unknown: BTreeMap<String, toml::Value>,
}

impl RawShape {
    fn present(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        macro_rules! p {
            ($($f:ident),*) => { $( if self.$f.is_some() { v.push(stringify!($f)); } )* };
        }
        p!(
            height,
            radius,
            chord,
            ramp_up,
            plateau,
            ramp_down,
            chamfer,
            length,
            amplitude,
            wavelength,
            interpolation,
            points,
            csv,
            class,
            gd_n0,
            waviness,
            n_min,
            n_max,
            components,
            seed,
            fade,
            bump
        );
        v
    }

    pub(crate) fn to_shape(&self, path: &str, base: Option<&Path>) -> Result<Shape, RoadError> {
        if let Some(k) = self.unknown.keys().next() {
            return Err(RoadError::invalid(join(path, k), "unknown field"));
        }
        let kind = self
            .kind
            .as_deref()
            .ok_or_else(|| RoadError::invalid(join(path, "type"), "missing shape type"))?;
        let allowed: &[&str] = match kind {
            "circular-segment" => &["height", "radius", "chord"],
            "trapezoid" => &["height", "ramp_up", "plateau", "ramp_down"],
            "step" => &["height", "chamfer"],
            "haversine" | "half-sine" => &["height", "length"],
            "pothole" => &["bump"],
            "waviness" => &["amplitude", "wavelength", "length"],
            "tabulated" => &["points", "csv", "interpolation"],
            "random-iso8608" => &[
                "class",
                "gd_n0",
                "waviness",
                "length",
                "n_min",
                "n_max",
                "components",
                "seed",
                "fade",
            ],
            other => {
                return Err(RoadError::invalid(
                    join(path, "type"),
                    format!(
                        "unknown shape \"{other}\" (expected circular-segment, trapezoid, step, \
                         haversine, half-sine, pothole, waviness, tabulated or random-iso8608)"
                    ),
                ));
            }
        };
        if let Some(f) = self.present().into_iter().find(|f| !allowed.contains(f)) {
            return Err(RoadError::invalid(
                join(path, f),
                format!("not a parameter of a \"{kind}\""),
            ));
        }
        let need = |v: Option<f64>, f: &str| {
            v.ok_or_else(|| RoadError::invalid(join(path, f), "missing (m)"))
        };
        let shape = match kind {
            "circular-segment" => circular_segment_at(path, self.height, self.radius, self.chord)?,
            "trapezoid" => Shape::Trapezoid {
                height: need(self.height, "height")?,
                ramp_up: need(self.ramp_up, "ramp_up")?,
                plateau: need(self.plateau, "plateau")?,
                ramp_down: need(self.ramp_down, "ramp_down")?,
            },
            "step" => Shape::Step {
                height: need(self.height, "height")?,
                chamfer: self.chamfer.unwrap_or(0.0),
            },
            "haversine" => Shape::Haversine {
                height: need(self.height, "height")?,
                length: need(self.length, "length")?,
            },
            "half-sine" => Shape::HalfSine {
                height: need(self.height, "height")?,
                length: need(self.length, "length")?,
            },
            "pothole" => {
                let inner = join(path, "bump");
                let bump = self
                    .bump
                    .as_ref()
                    .ok_or_else(|| RoadError::invalid(&inner, "missing (a bump shape table)"))?;
                Shape::Pothole {
                    bump: Box::new(bump.to_shape(&inner, base)?),
                }
            }
            "waviness" => Shape::Waviness {
                amplitude: need(self.amplitude, "amplitude")?,
                wavelength: need(self.wavelength, "wavelength")?,
                length: need(self.length, "length")?,
            },
            "tabulated" => self.to_tabulated(path, base)?,
            "random-iso8608" => self.to_random(path)?,
            _ => unreachable!("shape type checked above"),
        };
        shape.validate(path)?;
        Ok(shape)
    }

    fn to_tabulated(&self, path: &str, base: Option<&Path>) -> Result<Shape, RoadError> {
        let interpolation = match self.interpolation.as_deref() {
            None | Some("linear") => Interpolation::Linear,
            Some("pchip") => Interpolation::Pchip,
            Some(other) => {
                return Err(RoadError::invalid(
                    join(path, "interpolation"),
                    format!("\"{other}\" is not \"linear\" or \"pchip\""),
                ));
            }
        };
        let t = match (&self.points, &self.csv) {
            (Some(_), Some(_)) => {
                return Err(RoadError::invalid(
                    join(path, "csv"),
                    "give either points or csv, not both",
                ));
            }
            (Some(points), None) => {
                let u = points.iter().map(|p| p[0]).collect();
                let h = points.iter().map(|p| p[1]).collect();
                Tabulated::new(u, h, interpolation).map_err(|e| match e {
                    RoadError::InvalidParameter { path: p, reason } => {
                        RoadError::invalid(join(path, &p), reason)
                    }
                    other => other,
                })?
            }
            (None, Some(file)) => {
                let p = match base {
                    Some(b) => b.join(file),
                    None => Path::new(file).to_path_buf(),
                };
                let text = std::fs::read_to_string(&p).map_err(|source| RoadError::Io {
                    path: p.clone(),
                    source,
                })?;
                Tabulated::from_csv_str(&text, &p.display().to_string(), interpolation)?
            }
            (None, None) => {
                return Err(RoadError::invalid(
                    join(path, "points"),
                    "missing: give points = [[x, h], …] or csv = \"file.csv\"",
                ));
            }
        };
        Ok(Shape::Tabulated(t))
    }

    fn to_random(&self, path: &str) -> Result<Shape, RoadError> {
        let gd_n0 = match (&self.class, self.gd_n0) {
            (Some(_), Some(_)) => {
                return Err(RoadError::invalid(
                    join(path, "gd_n0"),
                    "give either class or gd_n0, not both",
                ));
            }
            (Some(c), None) => Iso8608Class::from_letter(c)
                .ok_or_else(|| {
                    RoadError::invalid(join(path, "class"), format!("\"{c}\" is not A … H"))
                })?
                .gd_n0(),
            (None, Some(g)) => g,
            (None, None) => {
                return Err(RoadError::invalid(
                    join(path, "class"),
                    "missing: give class = \"A\" … \"H\" or gd_n0 (m³)",
                ));
            }
        };
        let length = self
            .length
            .ok_or_else(|| RoadError::invalid(join(path, "length"), "missing (m)"))?;
        finite(path, "length", length)?;
        let seed = self
            .seed
            .ok_or_else(|| RoadError::invalid(join(path, "seed"), "missing (an integer)"))?;
        let mut p = RandomIso8608Params::class(Iso8608Class::A, length.max(0.0), seed);
        p.gd_n0 = gd_n0;
        p.length = length;
        if let Some(w) = self.waviness {
            p.waviness = w;
        }
        if let Some(n) = self.n_min {
            p.n_min = n;
        }
        if let Some(n) = self.n_max {
            p.n_max = n;
        }
        p.components = match self.components {
            Some(c) => usize::try_from(c).unwrap_or(usize::MAX),
            None => ((length * (p.n_max - p.n_min)).ceil().clamp(64.0, 1e6)) as usize,
        };
        if let Some(f) = self.fade {
            p.fade = f;
        }
        p.validate(path)?;
        Ok(Shape::RandomIso8608(RandomRoad::new(p)?))
    }

    pub(crate) fn from_shape(s: &Shape) -> RawShape {
        let mut r = RawShape {
            kind: Some(s.type_name().to_string()),
            ..RawShape::default()
        };
        match s {
            Shape::CircularSegment { height, radius } => {
                r.height = Some(*height);
                r.radius = Some(*radius);
            }
            Shape::Trapezoid {
                height,
                ramp_up,
                plateau,
                ramp_down,
            } => {
                r.height = Some(*height);
                r.ramp_up = Some(*ramp_up);
                r.plateau = Some(*plateau);
                r.ramp_down = Some(*ramp_down);
            }
            Shape::Step { height, chamfer } => {
                r.height = Some(*height);
                r.chamfer = Some(*chamfer);
            }
            Shape::Haversine { height, length } | Shape::HalfSine { height, length } => {
                r.height = Some(*height);
                r.length = Some(*length);
            }
            Shape::Pothole { bump } => r.bump = Some(Box::new(RawShape::from_shape(bump))),
            Shape::Waviness {
                amplitude,
                wavelength,
                length,
            } => {
                r.amplitude = Some(*amplitude);
                r.wavelength = Some(*wavelength);
                r.length = Some(*length);
            }
            Shape::Tabulated(t) => {
                r.interpolation = Some(t.interpolation().name().to_string());
                r.points = Some(t.u().iter().zip(t.h()).map(|(&a, &b)| [a, b]).collect());
            }
            Shape::RandomIso8608(road) => {
                let p = road.params();
                r.gd_n0 = Some(p.gd_n0);
                r.waviness = Some(p.waviness);
                r.length = Some(p.length);
                r.n_min = Some(p.n_min);
                r.n_max = Some(p.n_max);
                r.components = Some(p.components as u64);
                r.seed = Some(p.seed);
                r.fade = Some(p.fade);
            }
        }
        r
    }
}

impl<'de> Deserialize<'de> for Shape {
    /// A shape table as in the track TOML (`type = "…"` plus its fields); relative CSV
    /// paths resolve against the current directory.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let raw = RawShape::deserialize(d)?;
        raw.to_shape("", None).map_err(serde::de::Error::custom)
    }
}

impl Serialize for Shape {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        RawShape::from_shape(self).serialize(s)
    }
}
