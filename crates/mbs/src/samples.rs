//! Canonical models for tests, doctests and benchmarks.
//!
//! Each function builds a [`Model`] from plain numbers; none can fail for the
//! documented parameter ranges except through the builder's own checks,
//! whose errors are passed on.

use crate::error::Result;
use crate::model::{Model, ModelBuilder};
use crate::spec::{BodySpec, ElementSpec, JointSpec, JointType, MarkerRef};

/// A plane compound pendulum: a body of mass `m` (kg) whose centre of mass is
/// `length` (m) below a revolute axis along world y (REV2 at the world origin),
/// with inertia `i_c` (kg·m²) about its centre of mass for the y axis, released
/// from rest at angle `theta0` (rad, positive rotation about +y).
///
/// Period: `T = 4 √(I_p / (m g L)) K(sin(θ0/2))` with `I_p = i_c + m L²`.
pub fn pendulum(m: f64, length: f64, i_c: f64, theta0: f64) -> Result<Model> {
    ModelBuilder::new("pendulum")
        .body(BodySpec::new(
            "bob",
            m,
            [0.0, 0.0, -length],
            [i_c, i_c, i_c],
        ))
        .joint(
            JointSpec::new("pivot", JointType::Rev2, "ground", "bob")
                .initial(vec![theta0], vec![0.0]),
        )
        .build()
}

/// A torque-free asymmetric rigid body on a BUNC, without gravity, with
/// principal moments `inertia` (kg·m², body axes x, y, z) and initial angular
/// velocity `omega0` (rad/s, body axes = world axes at t = 0; at zero Bryant
/// angles the angle rates equal the angular velocity).
pub fn free_body(mass: f64, inertia: [f64; 3], omega0: [f64; 3]) -> Result<Model> {
    ModelBuilder::new("free body")
        .gravity([0.0, 0.0, 0.0])
        .body(BodySpec::new("body", mass, [0.0; 3], inertia))
        .joint(
            JointSpec::new("free", JointType::Bunc, "ground", "body").initial(
                vec![0.0; 6],
                vec![0.0, 0.0, 0.0, omega0[0], omega0[1], omega0[2]],
            ),
        )
        .build()
}

/// The spinning asymmetric top of the tests: principal moments 2, 3, 1 kg·m²
/// about body x, y, z, so the intermediate axis is x, the first Bryant axis
/// (its spin angle is the unbounded first angle, which keeps the flip clear of
/// the parametrisation's singularity at ±90° of the second angle). Initial
/// angular velocity (2, 0.01, 0.01) rad/s: a slightly perturbed spin about
/// the intermediate axis, which flips periodically.
pub fn spinning_top() -> Result<Model> {
    free_body(1.0, [2.0, 3.0, 1.0], [2.0, 0.01, 0.01])
}

/// Parameters of [`quarter_car`] (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuarterCar {
    /// Sprung mass (kg).
    pub m_s: f64,
    /// Unsprung mass (kg).
    pub m_u: f64,
    /// Suspension stiffness (N/m).
    pub k_s: f64,
    /// Suspension damping (N·s/m).
    pub c_s: f64,
    /// Tyre radial stiffness (N/m).
    pub k_t: f64,
    /// Tyre radial damping (N·s/m).
    pub c_t: f64,
    /// Wheel radius (m).
    pub radius: f64,
}

impl QuarterCar {
    /// A heavy-vehicle corner: 2 000 kg sprung, 300 kg unsprung, k_s 1.2e5 N/m,
    /// c_s 8e3 N·s/m, k_t 1.0e6 N/m, c_t 500 N·s/m, r 0.47 m.
    pub fn heavy() -> QuarterCar {
        QuarterCar {
            m_s: 2000.0,
            m_u: 300.0,
            k_s: 1.2e5,
            c_s: 8.0e3,
            k_t: 1.0e6,
            c_t: 500.0,
            radius: 0.47,
        }
    }
}

/// A quarter car: sprung mass on a vertical guide (PRI3 from the ground),
/// unsprung mass on a PRI3 from the sprung mass, a linear suspension
/// spring-damper whose reference length is the design length (so at q = 0 the
/// spring carries no load: gravity compresses it at equilibrium), and a linear
/// lift-off tyre on road tyre `"1"`. Coordinates: `body.z` (sprung, absolute,
/// m) and `wheel.z` (unsprung relative to sprung, m). Design position: wheel
/// centre at z = radius, sprung mass 0.5 m above it.
pub fn quarter_car(p: &QuarterCar) -> Result<Model> {
    let r = p.radius;
    ModelBuilder::new("quarter car")
        .body(
            BodySpec::new("sprung", p.m_s, [0.0, 0.0, r + 0.5], [10.0, 10.0, 10.0])
                .marker("top", [0.0, 0.0, r + 0.3]),
        )
        .body(
            BodySpec::new("unsprung", p.m_u, [0.0, 0.0, r], [1.0, 1.0, 1.0])
                .marker("centre", [0.0, 0.0, r]),
        )
        .joint(JointSpec::new("body", JointType::Pri3, "ground", "sprung"))
        .joint(JointSpec::new(
            "wheel",
            JointType::Pri3,
            "sprung",
            "unsprung",
        ))
        .element(ElementSpec::linear_spring_damper(
            "suspension",
            MarkerRef::new("sprung", "top"),
            MarkerRef::new("unsprung", "centre"),
            None,
            p.k_s,
            p.c_s,
        ))
        .element(ElementSpec::linear_tyre(
            "tyre",
            MarkerRef::new("unsprung", "centre"),
            r,
            p.k_t,
            p.c_t,
            "1",
        ))
        .build()
}

/// A chain of `n` identical links hanging from the ground: link k is a 1 kg
/// slender rod of length 0.5 m along its body z axis (centre of mass at −0.25 m,
/// inertia (0.021, 0.021, 0.001) kg·m²), jointed at its top to the bottom of
/// the previous link (to the ground for the first). `kinds[k % kinds.len()]`
/// gives the joint type of link k (must have rotational freedoms only for a
/// pendulum-like chain). Initial coordinates: 0.2 rad on every coordinate of
/// the first joint, zero elsewhere; initial rates `rate` on every coordinate.
pub fn chain(n: usize, kinds: &[JointType], rate: f64) -> Result<Model> {
    let mut b = ModelBuilder::new("chain");
    for k in 0..n {
        let name = format!("link{k}");
        b = b.body(
            BodySpec::new(&name, 1.0, [0.0, 0.0, -0.25], [0.021, 0.021, 0.001])
                .marker("bottom", [0.0, 0.0, -0.5]),
        );
        let kind = kinds
            .get(k % kinds.len().max(1))
            .copied()
            .unwrap_or(JointType::Rev2);
        let parent = if k == 0 {
            "ground".to_string()
        } else {
            format!("link{}", k - 1)
        };
        let nd = kind.dof();
        let q0 = if k == 0 { vec![0.2; nd] } else { vec![0.0; nd] };
        let mut j =
            JointSpec::new(&format!("j{k}"), kind, &parent, &name).initial(q0, vec![rate; nd]);
        if k > 0 {
            j = j.frames(Some("bottom"), None);
        }
        b = b.joint(j);
    }
    b.build()
}

impl Vehicle7 {
    /// A trolleybus-like data set (estimates in the spirit of the workspace's
    /// vehicle data; for tests and benchmarks, not the reference data set).
    pub fn example() -> Vehicle7 {
        let (xf, xr) = (3.6, -2.1);
        let pt = |x: f64, y: f64, k: f64| Point7 { x, y, k };
        let ty = |name: &str, x: f64, y: f64| Tyre7 {
            name: name.into(),
            x,
            y,
            k: 1.0e6,
            b: 500.0,
        };
        Vehicle7 {
            m: 9000.0,
            m1: 360.0,
            m2: 360.0,
            m3: 1500.0,
            ix: 1.2e4,
            iy: 1.0e5,
            i3x: 600.0,
            dxy: 300.0,
            front_x: xf,
            rear_x: xr,
            front_springs: vec![pt(xf, 0.78, 3.0e5), pt(xf, -0.78, 3.0e5)],
            rear_springs: vec![
                pt(xr + 0.35, 0.56, 2.5e5),
                pt(xr - 0.35, 0.56, 2.5e5),
                pt(xr + 0.35, -0.56, 2.5e5),
                pt(xr - 0.35, -0.56, 2.5e5),
            ],
            front_dampers: vec![pt(xf + 0.15, 0.7, 1.5e4), pt(xf + 0.15, -0.7, 1.5e4)],
            rear_dampers: vec![
                pt(xr + 0.12, 0.66, 1.2e4),
                pt(xr - 0.12, 0.66, 1.2e4),
                pt(xr + 0.12, -0.66, 1.2e4),
                pt(xr - 0.12, -0.66, 1.2e4),
            ],
            front_tyres: vec![ty("1", xf, 0.9765), ty("2", xf, -0.9765)],
            rear_tyres: vec![
                ty("31", xr, 1.06),
                ty("32", xr, 0.74),
                ty("41", xr, -0.74),
                ty("42", xr, -1.06),
            ],
        }
    }
}

/// A linear spring or damper of [`Vehicle7`] at (x, y) relative to the sprung
/// centre of mass (m), with coefficient `k` (N/m or N·s/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point7 {
    /// Longitudinal position (m, + forward) relative to the sprung CoG.
    pub x: f64,
    /// Lateral position (m, + left) relative to the sprung CoG.
    pub y: f64,
    /// Stiffness (N/m) or damping (N·s/m).
    pub k: f64,
}

/// A tyre of [`Vehicle7`].
#[derive(Debug, Clone, PartialEq)]
pub struct Tyre7 {
    /// Road tyre name (e.g. `"31"`).
    pub name: String,
    /// Contact point relative to the sprung CoG (m).
    pub x: f64,
    /// Lateral position relative to the sprung CoG (m, + left).
    pub y: f64,
    /// Radial stiffness (N/m).
    pub k: f64,
    /// Radial damping (N·s/m).
    pub b: f64,
}

/// Plain-number data of the paper's 7-DOF vehicle (the `linear7` model),
/// positions relative to the sprung centre of mass.
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle7 {
    /// Sprung mass (kg).
    pub m: f64,
    /// Left front half-axle mass (kg).
    pub m1: f64,
    /// Right front half-axle mass (kg).
    pub m2: f64,
    /// Rear axle mass (kg).
    pub m3: f64,
    /// Sprung roll inertia about the CoG (kg·m²).
    pub ix: f64,
    /// Sprung pitch inertia about the CoG (kg·m²).
    pub iy: f64,
    /// Rear axle roll inertia (kg·m²).
    pub i3x: f64,
    /// Product of inertia Dxy = ∫xy dm of the sprung mass (kg·m²).
    pub dxy: f64,
    /// x (m) of the front axle relative to the sprung CoG.
    pub front_x: f64,
    /// x (m) of the rear axle relative to the sprung CoG.
    pub rear_x: f64,
    /// Front springs (on the left half axle if y > 0, else the right).
    pub front_springs: Vec<Point7>,
    /// Rear springs (on the rear axle).
    pub rear_springs: Vec<Point7>,
    /// Front dampers.
    pub front_dampers: Vec<Point7>,
    /// Rear dampers.
    pub rear_dampers: Vec<Point7>,
    /// Front tyres (left y > 0, right y < 0).
    pub front_tyres: Vec<Tyre7>,
    /// Rear tyres.
    pub rear_tyres: Vec<Tyre7>,
}

/// Coordinate names of [`vehicle7`] in `linear7`'s order
/// q = [φ, θ, z, z1, z2, z3, φ3].
pub const VEHICLE7_COORDINATES: [&str; 7] = [
    "body.rx",
    "body.ry",
    "heave.z",
    "left.z",
    "right.z",
    "rear.z",
    "rear_roll.rx",
];

/// The 7-DOF vehicle rebuilt as a multibody model with prismatic and revolute
/// joints, linear point-to-point elements and bilateral linear tyres.
///
/// * Sprung mass: a heave carrier (half the mass) on a PRI3 from the ground,
///   the body (other half, full inertia with the product −Dxy) on a UNI12 at
///   the centre of mass: roll φ about x, then pitch θ about the moved y
///   (nose down positive), so a body point (x, y) moves by `z − xθ + yφ` to
///   first order, as in `linear7`.
/// * Front half axles: point-like bodies on PRI3 guides from the ground (the
///   linear model's axle coordinates are absolute).
/// * Rear axle: carrier (half mass) on a PRI3, axle (half mass, roll inertia
///   i3x) on a REV1 through y = 0.
/// * Springs and dampers: vertical, between body points at the CoG height
///   and axle points 0.5 m below (free length = design length); tyres at
///   wheel centres 0.5 m above the road, `lift_off = false`.
/// * Gravity is zero: with unloaded springs the design position is the
///   equilibrium, and no preload produces the geometric stiffness that
///   `linear7` does not have. Differences to `linear7` are then second order
///   in the amplitude only.
pub fn vehicle7(p: &Vehicle7) -> Result<Model> {
    let zc = 1.0;
    let za = 0.5;
    let spread = ((p.ix - p.iy).powi(2) + 4.0 * p.dxy * p.dxy).sqrt();
    let iz = 0.5 * (spread + p.ix + p.iy);
    let body_inertia = [[p.ix, -p.dxy, 0.0], [-p.dxy, p.iy, 0.0], [0.0, 0.0, iz]];
    let mut body =
        BodySpec::new("sprung", 0.5 * p.m, [0.0, 0.0, zc], [1.0; 3]).inertia(body_inertia);
    let mut heave = BodySpec::new("heave_carrier", 0.5 * p.m, [0.0, 0.0, zc], [1.0; 3]);
    heave = heave.marker("cog", [0.0, 0.0, zc]);
    body = body.marker("cog", [0.0, 0.0, zc]);
    let mut left = BodySpec::new("left_axle", p.m1, [p.front_x, 0.5, za], [1.0; 3]);
    let mut right = BodySpec::new("right_axle", p.m2, [p.front_x, -0.5, za], [1.0; 3]);
    let rear_carrier = BodySpec::new("rear_carrier", 0.5 * p.m3, [p.rear_x, 0.0, za], [1.0; 3])
        .marker("centre", [p.rear_x, 0.0, za]);
    let mut rear = BodySpec::new(
        "rear_axle",
        0.5 * p.m3,
        [p.rear_x, 0.0, za],
        [p.i3x, p.i3x, p.i3x],
    )
    .marker("centre", [p.rear_x, 0.0, za]);
    let mut elements = Vec::new();
    let mut add = |body: &mut BodySpec,
                   axle: &mut BodySpec,
                   axle_name: &str,
                   name: String,
                   pt: &Point7,
                   damper: bool| {
        *body = body
            .clone()
            .marker(&format!("{name}_top"), [pt.x, pt.y, zc]);
        *axle = axle
            .clone()
            .marker(&format!("{name}_bottom"), [pt.x, pt.y, za]);
        let (k, c) = if damper { (0.0, pt.k) } else { (pt.k, 0.0) };
        elements.push(ElementSpec::linear_spring_damper(
            &name,
            MarkerRef::new("sprung", &format!("{name}_top")),
            MarkerRef::new(axle_name, &format!("{name}_bottom")),
            None,
            k,
            c,
        ));
    };
    for (i, s) in p.front_springs.iter().enumerate() {
        if s.y > 0.0 {
            add(
                &mut body,
                &mut left,
                "left_axle",
                format!("front_spring{i}"),
                s,
                false,
            );
        } else {
            add(
                &mut body,
                &mut right,
                "right_axle",
                format!("front_spring{i}"),
                s,
                false,
            );
        }
    }
    for (i, s) in p.front_dampers.iter().enumerate() {
        if s.y > 0.0 {
            add(
                &mut body,
                &mut left,
                "left_axle",
                format!("front_damper{i}"),
                s,
                true,
            );
        } else {
            add(
                &mut body,
                &mut right,
                "right_axle",
                format!("front_damper{i}"),
                s,
                true,
            );
        }
    }
    for (i, s) in p.rear_springs.iter().enumerate() {
        add(
            &mut body,
            &mut rear,
            "rear_axle",
            format!("rear_spring{i}"),
            s,
            false,
        );
    }
    for (i, s) in p.rear_dampers.iter().enumerate() {
        add(
            &mut body,
            &mut rear,
            "rear_axle",
            format!("rear_damper{i}"),
            s,
            true,
        );
    }
    let mut tyres = Vec::new();
    for t in p.front_tyres.iter().chain(&p.rear_tyres) {
        let front = p.front_tyres.contains(t);
        let axle = if !front {
            "rear_axle"
        } else if t.y > 0.0 {
            "left_axle"
        } else {
            "right_axle"
        };
        let marker = format!("tyre_{}", t.name);
        match axle {
            "left_axle" => left = left.marker(&marker, [t.x, t.y, za]),
            "right_axle" => right = right.marker(&marker, [t.x, t.y, za]),
            _ => rear = rear.marker(&marker, [t.x, t.y, za]),
        }
        tyres.push(ElementSpec::Tyre {
            name: format!("tyre_{}", t.name),
            wheel: MarkerRef::new(axle, &marker),
            radius: za,
            stiffness: crate::table::Law::linear(t.k),
            damping: t.b,
            road_tyre: t.name.clone(),
            lift_off: false,
        });
    }
    let mut b = ModelBuilder::new("7-DOF vehicle")
        .gravity([0.0, 0.0, 0.0])
        .body(heave)
        .body(body)
        .body(left)
        .body(right)
        .body(rear_carrier)
        .body(rear)
        .joint(JointSpec::new(
            "heave",
            JointType::Pri3,
            "ground",
            "heave_carrier",
        ))
        .joint(
            JointSpec::new("body", JointType::Uni12, "heave_carrier", "sprung")
                .frames(Some("cog"), Some("cog")),
        )
        .joint(JointSpec::new(
            "left",
            JointType::Pri3,
            "ground",
            "left_axle",
        ))
        .joint(JointSpec::new(
            "right",
            JointType::Pri3,
            "ground",
            "right_axle",
        ))
        .joint(JointSpec::new(
            "rear",
            JointType::Pri3,
            "ground",
            "rear_carrier",
        ))
        .joint(
            JointSpec::new("rear_roll", JointType::Rev1, "rear_carrier", "rear_axle")
                .frames(Some("centre"), Some("centre")),
        );
    for e in elements.into_iter().chain(tyres) {
        b = b.element(e);
    }
    b.build()
}
