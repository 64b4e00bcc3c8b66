//! Any 7-DOF parameter set rebuilt as a multibody model ([`mbs_model`]): the
//! `linear7` model's second route, for cross-checks.

use super::N7;
use crate::error::TrolleybusError;

/// Coordinate names of [`mbs_model`] in `linear7`'s order
/// q = [φ, θ, z, z1, z2, z3, φ3].
pub const MBS_COORDINATES: [&str; N7] = [
    "body.rx",
    "body.ry",
    "heave.z",
    "left.z",
    "right.z",
    "rear.z",
    "rear_roll.rx",
];

/// Mean of `xs`, or 0 for none.
fn mean_or_zero(xs: impl Iterator<Item = f64>) -> f64 {
    let (n, s) = xs.fold((0usize, 0.0), |(n, s), x| (n + 1, s + x));
    if n == 0 { 0.0 } else { s / n as f64 }
}

/// A 7-DOF parameter set rebuilt as a multibody model with prismatic and
/// revolute joints, linear point-to-point elements and bilateral linear tyres
/// (the `linear7` model's second route, for cross-checks). Positions are
/// relative to the sprung centre of mass at (0, 0, 1) m; the road tyres are
/// named as in [`linear7::Params::tyres`].
///
/// * Sprung mass: a heave carrier (half the mass) on a PRI3 from the ground,
///   the body (other half, full inertia with the product −Dxy) on a UNI12 at
///   the centre of mass: roll φ about x, then pitch θ about the moved y
///   (nose down positive), so a body point (x, y) moves by `z − xθ + yφ` to
///   first order, as in `linear7`.
/// * Front half axles: point-like bodies on PRI3 guides from the ground (the
///   linear model's axle coordinates are absolute), at the mean x of the
///   front tyres.
/// * Rear axle: carrier (half mass) on a PRI3, axle (half mass, roll inertia
///   i3x) on a REV1 through y = 0, at the mean x of the rear tyres.
/// * Springs and dampers: vertical, between body points at the CoG height
///   and axle points 0.5 m below (free length = design length); tyres at
///   wheel centres 0.5 m above the road, `lift_off = false`.
/// * Gravity is zero: with unloaded springs the design position is the
///   equilibrium, and no preload produces the geometric stiffness that
///   `linear7` does not have. Differences to `linear7` are then second order
///   in the amplitude only.
///
/// # Errors
/// [`TrolleybusError::Linear7`] for parameters `linear7` rejects,
/// [`TrolleybusError::Mbs`] from the model builder (e.g. two tyres of one name).
pub fn mbs_model(p: &linear7::Params) -> Result<mbs::Model, TrolleybusError> {
    use mbs::{BodySpec, ElementSpec, JointSpec, JointType, MarkerRef, ModelBuilder};
    p.validate()?;
    let zc = 1.0;
    let za = 0.5;
    let front_x = mean_or_zero(p.front_tyres.iter().map(|t| t.x));
    let rear_x = mean_or_zero(p.rear_tyres.iter().map(|t| t.x));
    // Iz: any value that keeps the tensor positive definite (yaw is locked).
    let spread = ((p.ix - p.iy).powi(2) + 4.0 * p.dxy * p.dxy).sqrt();
    let iz = 0.5 * (spread + p.ix + p.iy);
    let body_inertia = [[p.ix, -p.dxy, 0.0], [-p.dxy, p.iy, 0.0], [0.0, 0.0, iz]];
    let mut body = BodySpec::new("sprung", 0.5 * p.m, [0.0, 0.0, zc], [1.0; 3])
        .inertia(body_inertia)
        .marker("cog", [0.0, 0.0, zc]);
    let heave = BodySpec::new("heave_carrier", 0.5 * p.m, [0.0, 0.0, zc], [1.0; 3])
        .marker("cog", [0.0, 0.0, zc]);
    let mut left = BodySpec::new("left_axle", p.m1, [front_x, 0.5, za], [1.0; 3]);
    let mut right = BodySpec::new("right_axle", p.m2, [front_x, -0.5, za], [1.0; 3]);
    let rear_carrier = BodySpec::new("rear_carrier", 0.5 * p.m3, [rear_x, 0.0, za], [1.0; 3])
        .marker("centre", [rear_x, 0.0, za]);
    let mut rear = BodySpec::new(
        "rear_axle",
        0.5 * p.m3,
        [rear_x, 0.0, za],
        [p.i3x, p.i3x, p.i3x],
    )
    .marker("centre", [rear_x, 0.0, za]);
    // One vertical spring-damper from the body point (x, y) to the axle below.
    let mut elements = Vec::new();
    let mut add = |body: &mut BodySpec,
                   axle: &mut BodySpec,
                   axle_name: &str,
                   name: String,
                   (x, y): (f64, f64),
                   (k, c): (f64, f64)| {
        *body = body.clone().marker(&format!("{name}_top"), [x, y, zc]);
        *axle = axle.clone().marker(&format!("{name}_bottom"), [x, y, za]);
        elements.push(ElementSpec::linear_spring_damper(
            &name,
            MarkerRef::new("sprung", &format!("{name}_top")),
            MarkerRef::new(axle_name, &format!("{name}_bottom")),
            None,
            k,
            c,
        ));
    };
    let front_elements = p
        .front_springs
        .iter()
        .enumerate()
        .map(|(i, s)| (format!("front_spring{i}"), (s.x, s.y), (s.k, 0.0)))
        .chain(
            p.front_dampers
                .iter()
                .enumerate()
                .map(|(i, d)| (format!("front_damper{i}"), (d.x, d.y), (0.0, d.b))),
        );
    for (name, at, kc) in front_elements {
        if at.1 > 0.0 {
            add(&mut body, &mut left, "left_axle", name, at, kc);
        } else {
            add(&mut body, &mut right, "right_axle", name, at, kc);
        }
    }
    let rear_elements = p
        .rear_springs
        .iter()
        .enumerate()
        .map(|(i, s)| (format!("rear_spring{i}"), (s.x, s.y), (s.k, 0.0)))
        .chain(
            p.rear_dampers
                .iter()
                .enumerate()
                .map(|(i, d)| (format!("rear_damper{i}"), (d.x, d.y), (0.0, d.b))),
        );
    for (name, at, kc) in rear_elements {
        add(&mut body, &mut rear, "rear_axle", name, at, kc);
    }
    let n_front = p.front_tyres.len();
    for ((w, t), road) in p.all_tyres().enumerate().zip(p.tyres()) {
        let (axle, axle_name) = if w >= n_front {
            (&mut rear, "rear_axle")
        } else if t.y > 0.0 {
            (&mut left, "left_axle")
        } else {
            (&mut right, "right_axle")
        };
        let marker = format!("tyre_{}", road.name);
        *axle = axle.clone().marker(&marker, [t.x, t.y, za]);
        elements.push(ElementSpec::Tyre {
            name: marker.clone(),
            wheel: MarkerRef::new(axle_name, &marker),
            radius: za,
            stiffness: mbs::Law::linear(t.k),
            damping: t.b,
            road_tyre: road.name,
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
    for e in elements {
        b = b.element(e);
    }
    Ok(b.build()?)
}
