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
