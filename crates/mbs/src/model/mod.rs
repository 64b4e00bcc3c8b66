//! Validated models: the tree of bodies and joints with resolved names, and the
//! builder / file loaders that produce it.
//!
//! Bodies are stored in topological order (every parent before its children)
//! and coordinates in the same order, joint by joint; each coordinate knows its
//! parent coordinate in the tree (the last coordinate of the nearest ancestor
//! joint that has freedoms), which is what the sparse factorisation of the mass
//! matrix uses.

pub mod compile;
pub mod spec;
mod topology;

use std::path::Path;

use crate::dynamics::spatial::{M3, V3};
use crate::elements::{Element, ElementKind};
use crate::error::{MbsError, Result};
use crate::spec::{BodySpec, ElementSpec, Freedom, JointSpec, JointType, MarkerSpec, ModelSpec};

pub(crate) use topology::Tree;

/// Marker for "no parent".
pub(crate) const NONE: usize = usize::MAX;

#[derive(Debug, Clone)]
pub(crate) struct Marker {
    pub name: String,
    pub pos: V3,
    pub rot: M3,
}

#[derive(Debug, Clone)]
pub(crate) struct Body {
    pub name: String,
    pub mass: f64,
    pub com: V3,
    pub inertia: M3,
    pub markers: Vec<Marker>,
}

#[derive(Debug, Clone)]
pub(crate) struct Joint {
    pub name: String,
    pub kind: JointType,
    /// Parent body index, NONE = ground.
    pub parent: usize,
    pub rot_p: M3,
    pub pos_p: V3,
    pub rot_c: M3,
    pub pos_c: V3,
    pub dof_start: usize,
    pub ndof: usize,
}

#[derive(Debug, Clone, Copy)]
pub(crate) struct Dof {
    pub body: usize,
    pub freedom: Freedom,
    /// Parent coordinate in the tree, NONE if none.
    pub parent: usize,
}

/// A point/frame fixed on a body (`body == NONE`: ground).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Attach {
    pub body: usize,
    pub pos: V3,
    pub rot: M3,
    /// `rot` is the identity (the marker keeps its body's axes).
    pub rot_identity: bool,
}

/// A validated multibody model: a tree of rigid bodies and joints plus force
/// elements. Build it with [`ModelBuilder`], [`Model::from_spec`] or a model file.
#[derive(Debug, Clone)]
pub struct Model {
    pub(crate) name: String,
    pub(crate) gravity: V3,
    pub(crate) bodies: Vec<Body>,
    pub(crate) joints: Vec<Joint>,
    pub(crate) dofs: Vec<Dof>,
    pub(crate) elements: Vec<Element>,
    pub(crate) q0: Vec<f64>,
    pub(crate) v0: Vec<f64>,
    /// Initial element states z0 (see [`Model::n_states`]).
    pub(crate) z0: Vec<f64>,
    pub(crate) coordinate_names: Vec<String>,
    pub(crate) channel_names: Vec<String>,
    /// Element index of each tyre, in tyre-slot order.
    pub(crate) tyres: Vec<usize>,
    /// Last coordinate on the path from the ground to each body (NONE: welded to ground).
    pub(crate) body_last_dof: Vec<usize>,
    /// Per-model constants of the recursions (ancestor lists, skip flags).
    pub(crate) tree: Tree,
    pub(crate) spec: ModelSpec,
}

/// Builds a [`Model`] in code; the same checks as for model files apply, and
/// errors name the offending entry (`bodies[3].inertia: …`).
#[derive(Debug, Clone, Default)]
#[must_use]
pub struct ModelBuilder {
    spec: ModelSpec,
}

impl ModelBuilder {
    /// An empty model with gravity (0, 0, −9.81) m/s².
    pub fn new(name: &str) -> ModelBuilder {
        ModelBuilder {
            spec: ModelSpec {
                name: name.into(),
                ..ModelSpec::default()
            },
        }
    }

    /// Sets the gravity vector (m/s², world frame).
    pub fn gravity(mut self, g: [f64; 3]) -> ModelBuilder {
        self.spec.gravity = g;
        self
    }

    /// Adds a marker on the ground (world frame).
    pub fn ground_marker(mut self, name: &str, position: [f64; 3]) -> ModelBuilder {
        self.spec
            .ground_markers
            .push(MarkerSpec::new(name, position));
        self
    }

    /// Adds a body.
    pub fn body(mut self, body: BodySpec) -> ModelBuilder {
        self.spec.bodies.push(body);
        self
    }

    /// Adds a joint.
    pub fn joint(mut self, joint: JointSpec) -> ModelBuilder {
        self.spec.joints.push(joint);
        self
    }

    /// Adds a force element.
    pub fn element(mut self, element: ElementSpec) -> ModelBuilder {
        self.spec.elements.push(element);
        self
    }

    /// Adds a preload on a bushing or tyre ([`crate::spec::PreloadSpec`]).
    pub fn preload(mut self, preload: crate::spec::PreloadSpec) -> ModelBuilder {
        self.spec.preloads.push(preload);
        self
    }

    /// The description collected so far.
    pub fn spec(&self) -> &ModelSpec {
        &self.spec
    }

    /// Validates and builds the model.
    pub fn build(self) -> Result<Model> {
        Model::from_spec(self.spec)
    }
}

impl Model {
    /// Loads a model file, TOML (`.toml`) or JSON (`.json`) by extension.
    pub fn from_file(path: &Path) -> Result<Model> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| MbsError::Io {
            file: file.clone(),
            source,
        })?;
        let spec = match path.extension().and_then(|e| e.to_str()) {
            Some("json") => spec_from_json(&text, &file)?,
            _ => spec_from_toml(&text, &file)?,
        };
        Model::from_spec(spec)
    }

    /// Parses a TOML model.
    pub fn from_toml_str(text: &str) -> Result<Model> {
        Model::from_spec(spec_from_toml(text, "<string>")?)
    }

    /// Parses a JSON model.
    pub fn from_json_str(text: &str) -> Result<Model> {
        Model::from_spec(spec_from_json(text, "<string>")?)
    }

    /// Validates a description and builds the model ([`compile`]).
    pub fn from_spec(spec: ModelSpec) -> Result<Model> {
        compile::compile(spec)
    }

    /// The model's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The description it was built from.
    pub fn spec(&self) -> &ModelSpec {
        &self.spec
    }

    /// Number of degrees of freedom n.
    pub fn dof(&self) -> usize {
        self.dofs.len()
    }

    /// Number m of element states z (a Maxwell damper has one). The state
    /// vector is `y = [q, q̇, z]`, of dimension `2n + m`: the coordinates,
    /// their rates, then every element's internal states in element order.
    pub fn n_states(&self) -> usize {
        self.z0.len()
    }

    /// State dimension `2n + m`.
    pub fn state_dim(&self) -> usize {
        2 * self.dof() + self.n_states()
    }

    /// Names of the element states z, `element.state` (a Maxwell damper's
    /// is `name.damper`, its damper elongation in m).
    pub fn state_names(&self) -> Vec<String> {
        self.elements
            .iter()
            .flat_map(|e| e.kind.state_names(&e.name))
            .collect()
    }

    /// Number of bodies (ground excluded).
    pub fn n_bodies(&self) -> usize {
        self.bodies.len()
    }

    /// Joint names and types, in body order.
    pub fn joints(&self) -> Vec<(&str, JointType)> {
        self.joints
            .iter()
            .map(|j| (j.name.as_str(), j.kind))
            .collect()
    }

    /// Body names in internal (topological) order.
    pub fn body_names(&self) -> Vec<&str> {
        self.bodies.iter().map(|b| b.name.as_str()).collect()
    }

    /// Internal index of a body.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// Mass of body `i` (kg).
    pub fn body_mass(&self, i: usize) -> f64 {
        self.bodies[i].mass
    }

    /// Total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// Coordinate names `joint.x`, `joint.rz`, … in state order.
    pub fn coordinate_names(&self) -> &[String] {
        &self.coordinate_names
    }

    /// Coordinates at which the joint parametrisation is singular: the second
    /// Bryant angle of every `BUNC` and `BSPH` joint (singular at ±π/2).
    pub fn bryant_second_angles(&self) -> Vec<usize> {
        self.joints
            .iter()
            .filter_map(|j| match j.kind {
                JointType::Bunc => Some(j.dof_start + 4),
                JointType::Bsph => Some(j.dof_start + 1),
                _ => None,
            })
            .collect()
    }

    /// Index of coordinate `index` of joint `joint` in q.
    pub fn coordinate_index(&self, joint: &str, index: usize) -> Option<usize> {
        self.joints
            .iter()
            .find(|j| j.name == joint)
            .filter(|j| index < j.ndof)
            .map(|j| j.dof_start + index)
    }

    /// Index of a coordinate by its full name (`joint.z`).
    pub fn coordinate_by_name(&self, name: &str) -> Option<usize> {
        self.coordinate_names.iter().position(|n| n == name)
    }

    /// Initial coordinates q0 (from the joints).
    pub fn q0(&self) -> &[f64] {
        &self.q0
    }

    /// Initial rates q̇0.
    pub fn v0(&self) -> &[f64] {
        &self.v0
    }

    /// Initial element states z0: each element's own default (a Maxwell
    /// damper relaxed at the design position).
    pub fn z0(&self) -> &[f64] {
        &self.z0
    }

    /// Initial state `[q0, q̇0, z0]`.
    pub fn initial_state(&self) -> Vec<f64> {
        let mut y = self.q0.clone();
        y.extend_from_slice(&self.v0);
        y.extend_from_slice(&self.z0);
        y
    }

    /// Element names in order.
    pub fn element_names(&self) -> Vec<&str> {
        self.elements.iter().map(|e| e.name.as_str()).collect()
    }

    /// Output channel names: one per element, six for a bushing (`name.x` … `name.rz`).
    pub fn channel_names(&self) -> &[String] {
        &self.channel_names
    }

    /// First output channel of element `name`.
    pub fn channel_index(&self, name: &str) -> Option<usize> {
        self.elements
            .iter()
            .find(|e| e.name == name)
            .map(|e| e.channel)
    }

    /// Tyre element names in event order.
    pub fn tyre_names(&self) -> Vec<&str> {
        self.tyres
            .iter()
            .map(|&e| self.elements[e].name.as_str())
            .collect()
    }

    /// Road tyre names the tyres refer to, in event order.
    pub fn road_tyre_names(&self) -> Vec<&str> {
        self.tyres
            .iter()
            .map(|&e| match &self.elements[e].kind {
                ElementKind::Tyre(t) => t.road_tyre.as_str(),
                _ => "",
            })
            .collect()
    }

    /// Gravity (m/s², world).
    pub fn gravity(&self) -> [f64; 3] {
        [self.gravity.x, self.gravity.y, self.gravity.z]
    }
}

fn spec_from_toml(text: &str, file: &str) -> Result<ModelSpec> {
    toml::from_str(text).map_err(|e| MbsError::Parse {
        file: file.into(),
        message: e.to_string(),
    })
}

fn spec_from_json(text: &str, file: &str) -> Result<ModelSpec> {
    let de = &mut serde_json::Deserializer::from_str(text);
    // serde_json reports line/column; the message names the field.
    ModelSpec::deserialize(de).map_err(|e| MbsError::Parse {
        file: file.into(),
        message: e.to_string(),
    })
}

use serde::Deserialize;
