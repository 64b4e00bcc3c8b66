//! Model description: plain serde structures shared by model files (TOML/JSON)
//! and the Rust builder ([`crate::ModelBuilder`]).
//!
//! Bodies, markers, joints and elements refer to each other by name. The
//! ground is the body named `ground`; its markers are `ground_markers`.
//! Frames: every body has its own frame (origin and axes fixed in the body);
//! a marker is a point (and, for joints and bushings, a frame) in its body's
//! frame, its orientation given by Bryant angles `rotation = [a, b, c]` (rad),
//! `R = Rx(a)·Ry(b)·Rz(c)`.

use serde::{Deserialize, Serialize};

use crate::table::Law;

/// Name of the fixed ground body.
pub const GROUND: &str = "ground";

/// The whole model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// Model name (free text).
    #[serde(default)]
    pub name: String,
    /// Gravity acceleration vector in the world frame (m/s²); default (0, 0, −9.81).
    #[serde(default = "default_gravity")]
    pub gravity: [f64; 3],
    /// Markers fixed on the ground (world frame).
    #[serde(default)]
    pub ground_markers: Vec<MarkerSpec>,
    /// Rigid bodies.
    #[serde(default)]
    pub bodies: Vec<BodySpec>,
    /// Joints: exactly one per body, forming a tree rooted at the ground.
    #[serde(default)]
    pub joints: Vec<JointSpec>,
    /// Force elements.
    #[serde(default)]
    pub elements: Vec<ElementSpec>,
    /// Constant preloads on bushings and tyres, by element name.
    #[serde(default)]
    pub preloads: Vec<PreloadSpec>,
}

fn yes() -> bool {
    true
}

fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}

impl Default for ModelSpec {
    fn default() -> Self {
        ModelSpec {
            name: String::new(),
            gravity: default_gravity(),
            ground_markers: Vec::new(),
            bodies: Vec::new(),
            joints: Vec::new(),
            elements: Vec::new(),
            preloads: Vec::new(),
        }
    }
}

/// A named point and frame on a body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkerSpec {
    /// Name, unique within its body.
    pub name: String,
    /// Position in the body frame (m).
    pub position: [f64; 3],
    /// Orientation relative to the body frame, Bryant angles x-y-z (rad).
    #[serde(default)]
    pub rotation: [f64; 3],
}

impl MarkerSpec {
    /// A marker at `position` with the body's orientation.
    #[must_use]
    pub fn new(name: &str, position: [f64; 3]) -> MarkerSpec {
        MarkerSpec::framed(name, position, [0.0; 3])
    }

    /// A marker at `position` turned by Bryant angles `rotation` (rad).
    #[must_use]
    pub fn framed(name: &str, position: [f64; 3], rotation: [f64; 3]) -> MarkerSpec {
        MarkerSpec {
            name: name.into(),
            position,
            rotation,
        }
    }
}

/// A rigid body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Unique name (not `ground`).
    pub name: String,
    /// Mass (kg), > 0.
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    #[serde(default)]
    pub com: [f64; 3],
    /// Inertia tensor about the centre of mass, body axes (kg·m²), rows
    /// `[[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]]` with the products
    /// as tensor entries (Ixy = −∫xy dm). Symmetric, positive definite, principal
    /// moments obeying the triangle inequality.
    pub inertia: [[f64; 3]; 3],
    /// Markers on the body.
    #[serde(default)]
    pub markers: Vec<MarkerSpec>,
}

impl BodySpec {
    /// A body with a diagonal inertia tensor (kg·m²) and no markers.
    #[must_use]
    pub fn new(name: &str, mass: f64, com: [f64; 3], principal: [f64; 3]) -> BodySpec {
        BodySpec {
            name: name.into(),
            mass,
            com,
            inertia: [
                [principal[0], 0.0, 0.0],
                [0.0, principal[1], 0.0],
                [0.0, 0.0, principal[2]],
            ],
            markers: Vec::new(),
        }
    }

    /// Replaces the inertia tensor (kg·m², about the centre of mass, body axes).
    #[must_use]
    pub fn inertia(mut self, inertia: [[f64; 3]; 3]) -> BodySpec {
        self.inertia = inertia;
        self
    }

    /// Adds a marker at `position` (body frame, m).
    #[must_use]
    pub fn marker(self, name: &str, position: [f64; 3]) -> BodySpec {
        self.marker_frame(name, position, [0.0; 3])
    }

    /// Adds a marker with an orientation (Bryant angles, rad).
    #[must_use]
    pub fn marker_frame(mut self, name: &str, position: [f64; 3], rotation: [f64; 3]) -> BodySpec {
        self.markers
            .push(MarkerSpec::framed(name, position, rotation));
        self
    }
}

/// Joint types. Axes are those of the joint frame on the parent ("axis 3" = z),
/// successive rotations about the moving axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum JointType {
    /// Free joint (6): translations x, y, z along the parent joint frame, then
    /// Bryant rotations about x, y', z''. Singular at ±90° of the second angle.
    #[serde(rename = "BUNC")]
    Bunc,
    /// Spherical joint (3): Bryant rotations x, y', z''. Singular at ±90° of the second angle.
    #[serde(rename = "BSPH")]
    Bsph,
    /// Universal joint: rotation about axis 1, then about the moved axis 2.
    #[serde(rename = "UNI12")]
    Uni12,
    /// Universal joint: rotation about axis 2, then about the moved axis 3.
    #[serde(rename = "UNI23")]
    Uni23,
    /// Prismatic along axis 1.
    #[serde(rename = "PRI1")]
    Pri1,
    /// Prismatic along axis 2.
    #[serde(rename = "PRI2")]
    Pri2,
    /// Prismatic along axis 3.
    #[serde(rename = "PRI3")]
    Pri3,
    /// Revolute about axis 1.
    #[serde(rename = "REV1")]
    Rev1,
    /// Revolute about axis 2.
    #[serde(rename = "REV2")]
    Rev2,
    /// Revolute about axis 3.
    #[serde(rename = "REV3")]
    Rev3,
    /// Rigid connection (0).
    #[serde(rename = "FIXED")]
    Fixed,
}

/// Kind of one elementary joint freedom.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Freedom {
    /// Translation along axis `0..3` of the current joint frame (m).
    Translation(usize),
    /// Rotation about axis `0..3` of the current joint frame (rad).
    Rotation(usize),
}

impl JointType {
    /// The elementary freedoms of the joint, in coordinate order.
    pub fn freedoms(self) -> &'static [Freedom] {
        use Freedom::{Rotation as R, Translation as T};
        match self {
            JointType::Bunc => &[T(0), T(1), T(2), R(0), R(1), R(2)],
            JointType::Bsph => &[R(0), R(1), R(2)],
            JointType::Uni12 => &[R(0), R(1)],
            JointType::Uni23 => &[R(1), R(2)],
            JointType::Pri1 => &[T(0)],
            JointType::Pri2 => &[T(1)],
            JointType::Pri3 => &[T(2)],
            JointType::Rev1 => &[R(0)],
            JointType::Rev2 => &[R(1)],
            JointType::Rev3 => &[R(2)],
            JointType::Fixed => &[],
        }
    }

    /// Number of degrees of freedom.
    pub fn dof(self) -> usize {
        self.freedoms().len()
    }

    /// Conventional coordinate suffixes (`x`, `y`, `z`, `rx`, `ry`, `rz`).
    pub fn coordinate_names(self) -> Vec<&'static str> {
        self.freedoms()
            .iter()
            .map(|f| match f {
                Freedom::Translation(0) => "x",
                Freedom::Translation(1) => "y",
                Freedom::Translation(_) => "z",
                Freedom::Rotation(0) => "rx",
                Freedom::Rotation(1) => "ry",
                Freedom::Rotation(_) => "rz",
            })
            .collect()
    }
}

/// A joint between a parent body (or the ground) and a child body.
///
/// The child's pose is `parent · F_parent · X_J(q) · F_child⁻¹`, where
/// `F_parent` and `F_child` are the frames of the named markers (the body
/// frame when omitted) and `X_J(q)` the joint's own motion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Unique name; coordinates are named `joint.x`, `joint.rz`, … .
    pub name: String,
    /// Joint type.
    #[serde(rename = "type")]
    pub kind: JointType,
    /// Parent body name, or `ground`.
    pub parent: String,
    /// Child body name.
    pub child: String,
    /// Joint frame on the parent: a marker of the parent (default: its body frame).
    #[serde(default)]
    pub parent_marker: Option<String>,
    /// Joint frame on the child: a marker of the child (default: its body frame).
    #[serde(default)]
    pub child_marker: Option<String>,
    /// Initial coordinates (m, rad); empty = zeros.
    #[serde(default)]
    pub q0: Vec<f64>,
    /// Initial coordinate rates (m/s, rad/s); empty = zeros.
    #[serde(default)]
    pub v0: Vec<f64>,
}

impl JointSpec {
    /// A joint with both frames at the body frames and zero initial state.
    #[must_use]
    pub fn new(name: &str, kind: JointType, parent: &str, child: &str) -> JointSpec {
        JointSpec {
            name: name.into(),
            kind,
            parent: parent.into(),
            child: child.into(),
            parent_marker: None,
            child_marker: None,
            q0: Vec::new(),
            v0: Vec::new(),
        }
    }

    /// Sets the joint frames from markers on the parent and child.
    #[must_use]
    pub fn frames(mut self, parent_marker: Option<&str>, child_marker: Option<&str>) -> JointSpec {
        self.parent_marker = parent_marker.map(Into::into);
        self.child_marker = child_marker.map(Into::into);
        self
    }

    /// Sets the initial coordinates and rates.
    #[must_use]
    pub fn initial(mut self, q0: Vec<f64>, v0: Vec<f64>) -> JointSpec {
        self.q0 = q0;
        self.v0 = v0;
        self
    }
}

/// A marker referred to by body and marker name; `marker = None` is the body
/// frame origin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkerRef {
    /// Body name (or `ground`).
    pub body: String,
    /// Marker name on that body (default: the body frame).
    #[serde(default)]
    pub marker: Option<String>,
}

impl MarkerRef {
    /// The marker `marker` of `body`.
    #[must_use]
    pub fn new(body: &str, marker: &str) -> MarkerRef {
        MarkerRef::at(body, Some(marker))
    }

    /// The frame of `body` itself.
    #[must_use]
    pub fn body(body: &str) -> MarkerRef {
        MarkerRef::at(body, None)
    }

    /// The marker `marker` of `body`, or its frame for `None`.
    #[must_use]
    pub fn at(body: &str, marker: Option<&str>) -> MarkerRef {
        MarkerRef {
            body: body.into(),
            marker: marker.map(Into::into),
        }
    }
}

/// One coordinate of a joint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoordinateRef {
    /// Joint name.
    pub joint: String,
    /// Index of the coordinate within the joint (0 for one-freedom joints).
    #[serde(default)]
    pub index: usize,
}

impl CoordinateRef {
    /// Coordinate `index` of joint `joint`.
    #[must_use]
    pub fn new(joint: &str, index: usize) -> CoordinateRef {
        CoordinateRef {
            joint: joint.into(),
            index,
        }
    }
}

/// What a one-sided stop measures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "on", rename_all = "kebab-case", deny_unknown_fields)]
pub enum StopTarget {
    /// The distance between two markers (m); the stop force acts along the line.
    Distance {
        /// First marker.
        a: MarkerRef,
        /// Second marker.
        b: MarkerRef,
    },
    /// A joint coordinate (m or rad); the stop force is a generalised force.
    Coordinate {
        /// The coordinate.
        coordinate: CoordinateRef,
    },
}

/// Force elements. Tagged in files by `type = "spring-damper"` etc.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ElementSpec {
    /// Point-to-point spring-damper between markers a and b.
    ///
    /// With L the distance and L_ref the reference length, the force (N,
    /// positive = tension, pulling the markers together) is
    /// `preload + spring(L − L_ref) + damper(dL/dt)`.
    /// `reference_length` omitted = the distance in the initial configuration
    /// (design position, joints at `q0`). A free-length spring has
    /// `reference_length = free length`, `preload = 0`.
    SpringDamper {
        /// Element name.
        name: String,
        /// First marker.
        a: MarkerRef,
        /// Second marker.
        b: MarkerRef,
        /// Reference length L_ref (m).
        #[serde(default)]
        reference_length: Option<f64>,
        /// Force at L = L_ref (N, tension positive).
        #[serde(default)]
        preload: f64,
        /// Spring law, force (N) of extension L − L_ref (m).
        #[serde(default)]
        spring: Law,
        /// Damper law, force (N) of extension rate (m/s).
        #[serde(default)]
        damper: Law,
    },
    /// One-sided stop on a distance or a coordinate x, with limits.
    ///
    /// Below `lower` the penetration is `p = lower − x`, above `upper` it is
    /// `p = x − upper`; the stop pushes back with `max(0, law(p) + damping·p·ṗ)`
    /// (Hunt–Crossley-like damping, continuous at first contact).
    Stop {
        /// Element name.
        name: String,
        /// The measured quantity.
        target: StopTarget,
        /// Lower limit (m or rad), none = no lower stop.
        #[serde(default)]
        lower: Option<f64>,
        /// Upper limit (m or rad), none = no upper stop.
        #[serde(default)]
        upper: Option<f64>,
        /// Stop law, force (N or N·m) of penetration (m or rad), e.g.
        /// `{ type = "polynomial", coefficients = [1.0e6, 5.0e7] }`.
        law: Law,
        /// Damping coefficient (N·s/m² or N·m·s/rad²).
        #[serde(default)]
        damping: f64,
    },
    /// Bushing between frame a (on body a) and frame b, linear per axis of frame a.
    ///
    /// Deflections: `d = R_aᵀ (p_b − p_a)` (m) and the rotation vector θ of
    /// `R_aᵀ R_b` (rad); rates: d's time derivative and `R_aᵀ(ω_b − ω_a)`.
    /// Force on b `−R_a (K_t d + C_t ḋ)` applied at p_b, moment on b
    /// `−R_a (K_r θ + C_r θ̇)`; opposite on a.
    Bushing {
        /// Element name.
        name: String,
        /// Frame a.
        a: MarkerRef,
        /// Frame b.
        b: MarkerRef,
        /// Translational stiffness per axis of frame a (N/m).
        stiffness: [f64; 3],
        /// Translational damping per axis (N·s/m).
        #[serde(default)]
        damping: [f64; 3],
        /// Rotational stiffness per axis (N·m/rad).
        #[serde(default)]
        rotational_stiffness: [f64; 3],
        /// Rotational damping per axis (N·m·s/rad).
        #[serde(default)]
        rotational_damping: [f64; 3],
    },
    /// Spring-damper on one joint coordinate q: generalised force
    /// `−(preload + spring(q − reference) + damper(q̇))`.
    JointSpringDamper {
        /// Element name.
        name: String,
        /// The coordinate.
        coordinate: CoordinateRef,
        /// Reference coordinate (m or rad).
        #[serde(default)]
        reference: f64,
        /// Force at q = reference (N or N·m), resisting positive q when positive.
        #[serde(default)]
        preload: f64,
        /// Spring law of q − reference.
        #[serde(default)]
        spring: Law,
        /// Damper law of q̇.
        #[serde(default)]
        damper: Law,
    },
    /// Coupling of two coordinates with a ratio (a steering gear):
    /// deflection `δ = q_a − ratio·q_b`, force `F = k δ + c δ̇`,
    /// generalised forces `−F` on a and `+ratio·F` on b.
    Coupling {
        /// Element name.
        name: String,
        /// Driven coordinate a.
        a: CoordinateRef,
        /// Coordinate b.
        b: CoordinateRef,
        /// Ratio (a per unit of b).
        ratio: f64,
        /// Stiffness (N/m or N·m/rad).
        stiffness: f64,
        /// Damping (N·s/m or N·m·s/rad).
        #[serde(default)]
        damping: f64,
    },
    /// Point-contact tyre on the road.
    ///
    /// The contact point is vertically below the wheel centre marker,
    /// `c − r·ẑ_world`; deflection `δ = h_road − (z_c − r)` (m, positive =
    /// compression), force `F = max(0, stiffness(δ) + damping·δ̇)` while in
    /// contact, 0 after lift-off (events at δ = 0 switch the mode). F acts
    /// vertically up on the wheel at the contact point; no longitudinal or
    /// lateral force (vertical dynamics only). The road height under the tyre
    /// comes from the road input by `road_tyre` name.
    Tyre {
        /// Element name.
        name: String,
        /// Wheel centre marker.
        wheel: MarkerRef,
        /// Loaded radius r (m), > 0.
        radius: f64,
        /// Radial stiffness law, force (N) of compression δ (m).
        stiffness: Law,
        /// Radial damping (N·s/m), ≥ 0.
        #[serde(default)]
        damping: f64,
        /// Name of the tyre in the road passage (its position on the road).
        road_tyre: String,
        /// `true` (default): the force is never negative and the wheel may
        /// leave the road. `false`: a bilateral linear-analysis tyre,
        /// `F = stiffness(δ) + damping·δ̇` of either sign, no events.
        #[serde(default = "yes")]
        lift_off: bool,
    },
    /// Maxwell damper between markers a and b: a linear spring in series
    /// with a linear damper, with one internal state u, the damper's
    /// elongation (m), at the end of the state vector `[q, q̇, z]`.
    ///
    /// With L the distance and s = L − L_ref, the force (N, positive =
    /// tension) is `f = stiffness·(s − u) = damping·u̇`, along the line a–b.
    /// At rest the damper relaxes (f = 0); it starts relaxed at the design
    /// position. `reference_length` omitted = the distance at the design
    /// position. In a file: `[[elements]]` with `type = "maxwell"`.
    Maxwell {
        /// Element name.
        name: String,
        /// First marker.
        a: MarkerRef,
        /// Second marker.
        b: MarkerRef,
        /// Reference length L_ref (m).
        #[serde(default)]
        reference_length: Option<f64>,
        /// Spring stiffness k (N/m), > 0.
        stiffness: f64,
        /// Damping coefficient c (N·s/m), > 0.
        damping: f64,
    },
}

impl ElementSpec {
    /// The element's name.
    pub fn name(&self) -> &str {
        match self {
            ElementSpec::SpringDamper { name, .. }
            | ElementSpec::Stop { name, .. }
            | ElementSpec::Bushing { name, .. }
            | ElementSpec::JointSpringDamper { name, .. }
            | ElementSpec::Coupling { name, .. }
            | ElementSpec::Tyre { name, .. }
            | ElementSpec::Maxwell { name, .. } => name,
        }
    }

    /// A linear point-to-point spring-damper with free length `free_length` (m).
    #[must_use]
    pub fn linear_spring_damper(
        name: &str,
        a: MarkerRef,
        b: MarkerRef,
        free_length: Option<f64>,
        k: f64,
        c: f64,
    ) -> ElementSpec {
        ElementSpec::SpringDamper {
            name: name.into(),
            a,
            b,
            reference_length: free_length,
            preload: 0.0,
            spring: Law::linear(k),
            damper: Law::linear(c),
        }
    }

    /// A Maxwell damper (spring k (N/m) in series with damper c (N·s/m))
    /// between markers a and b, reference length from the design position.
    #[must_use]
    pub fn maxwell(name: &str, a: MarkerRef, b: MarkerRef, k: f64, c: f64) -> ElementSpec {
        ElementSpec::Maxwell {
            name: name.into(),
            a,
            b,
            reference_length: None,
            stiffness: k,
            damping: c,
        }
    }

    /// A linear tyre with stiffness k (N/m) and damping c (N·s/m).
    #[must_use]
    pub fn linear_tyre(
        name: &str,
        wheel: MarkerRef,
        radius: f64,
        k: f64,
        c: f64,
        road_tyre: &str,
    ) -> ElementSpec {
        ElementSpec::Tyre {
            name: name.into(),
            wheel,
            radius,
            stiffness: Law::linear(k),
            damping: c,
            road_tyre: road_tyre.into(),
            lift_off: true,
        }
    }
}

/// A constant preload on a bushing or a tyre, named by its element.
///
/// In a model file: `[[preloads]]` tables, e.g.
/// `{ element = "mount", force = [0.0, 0.0, 1200.0] }` or
/// `{ element = "tyre.front", force = [500.0] }`. Several preloads on one
/// element add up.
///
/// * Bushing: `force` (N) and `moment` (N·m), three components each in the
///   axes of frame a, added to the per-axis force `k d + c ḋ` (and moment)
///   that acts on body a and reversed on body b
///   ([`ElementSpec::Bushing`]). A positive component pushes b towards
///   negative deflection: an otherwise free bushing settles at
///   `d = −P / k` per axis.
/// * Tyre: `force` with one component P (N), added to the radial force while
///   the tyre is in contact: `F = max(0, stiffness(δ) + P + damping·δ̇)`. A
///   positive P pushes the wheel up (the tyre carries P at δ = 0); no `moment`.
///
/// (The preloads are a list of their own rather than fields of
/// [`ElementSpec::Bushing`] and [`ElementSpec::Tyre`] so that code building
/// those variants by struct literal keeps compiling.)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PreloadSpec {
    /// Name of the bushing or tyre element.
    pub element: String,
    /// Force components (N): three for a bushing (frame a), one for a tyre.
    #[serde(default)]
    pub force: Vec<f64>,
    /// Moment components (N·m, frame a), bushings only.
    #[serde(default)]
    pub moment: Vec<f64>,
}

impl PreloadSpec {
    /// A preload force and moment on bushing `element` (axes of frame a).
    #[must_use]
    pub fn bushing(element: &str, force: [f64; 3], moment: [f64; 3]) -> PreloadSpec {
        PreloadSpec::on(element, &force, &moment)
    }

    /// A radial preload force (N, up on the wheel) on tyre `element`.
    #[must_use]
    pub fn tyre(element: &str, force: f64) -> PreloadSpec {
        PreloadSpec::on(element, &[force], &[])
    }

    fn on(element: &str, force: &[f64], moment: &[f64]) -> PreloadSpec {
        PreloadSpec {
            element: element.into(),
            force: force.to_vec(),
            moment: moment.to_vec(),
        }
    }
}
