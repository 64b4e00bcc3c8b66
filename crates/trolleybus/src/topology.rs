//! The kinematic tree of the 29-body model: which body hangs on which, by which
//! joint, where.
//!
//! The tree follows `shared/design/model-29-bodies.md`: 29 bodies, 29 joints to
//! their parents (the car body to the ground), 47 joint freedoms. Loops of the
//! real vehicle (rods pinned at both ends, damper top eyes) are closed by stiff
//! bushings from the data's `[[bushings]]`, never by joints.
//!
//! Every body frame is placed at the vehicle-frame origin with vehicle axes in
//! the design position, so centres of mass, joint points and attachment points
//! are written in vehicle coordinates and all joint coordinates are zero in the
//! design position. Joint axes: 1 = x, 2 = y, 3 = z of the vehicle frame.

use nalgebra::Vector3;

use crate::data::VehicleData;
use crate::error::TrolleybusError;

/// The joint types of the paper's multibody model (alaska names).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum JointKind {
    /// Unconstrained (6).
    Bunc,
    /// Spherical (3).
    Bsph,
    /// Universal about axes 2 then 3 (2).
    Uni23,
    /// Prismatic along axis 3 (1).
    Pri3,
    /// Revolute about axis 1 (1).
    Rev1,
    /// Revolute about axis 2 (1).
    Rev2,
    /// Revolute about axis 3 (1).
    Rev3,
}

impl JointKind {
    /// Degrees of freedom.
    #[must_use]
    pub fn dof(self) -> usize {
        match self {
            JointKind::Bunc => 6,
            JointKind::Bsph => 3,
            JointKind::Uni23 => 2,
            JointKind::Pri3 | JointKind::Rev1 | JointKind::Rev2 | JointKind::Rev3 => 1,
        }
    }

    /// Does the joint hold the child's joint point fixed to the parent (no
    /// relative translation)? True for the spherical, universal and revolute joints.
    #[must_use]
    pub fn fixes_point(self) -> bool {
        !matches!(self, JointKind::Bunc | JointKind::Pri3)
    }

    /// The paper's name (`BUNC`, `PRI3`, …).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Bunc => "BUNC",
            JointKind::Bsph => "BSPH",
            JointKind::Uni23 => "UNI23",
            JointKind::Pri3 => "PRI3",
            JointKind::Rev1 => "REV1",
            JointKind::Rev2 => "REV2",
            JointKind::Rev3 => "REV3",
        }
    }

    /// The matching `mbs` joint type.
    #[must_use]
    pub fn to_mbs(self) -> mbs::JointType {
        match self {
            JointKind::Bunc => mbs::JointType::Bunc,
            JointKind::Bsph => mbs::JointType::Bsph,
            JointKind::Uni23 => mbs::JointType::Uni23,
            JointKind::Pri3 => mbs::JointType::Pri3,
            JointKind::Rev1 => mbs::JointType::Rev1,
            JointKind::Rev2 => mbs::JointType::Rev2,
            JointKind::Rev3 => mbs::JointType::Rev3,
        }
    }
}

/// One joint of the tree; it belongs to its child body.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeJoint {
    /// Child body (data name).
    pub child: String,
    /// Parent body, `None` for the ground.
    pub parent: Option<String>,
    /// Joint type.
    pub kind: JointKind,
    /// Joint point, design position, vehicle frame (m).
    pub point: Vector3<f64>,
    /// Why this joint (shown in the documentation).
    pub note: &'static str,
}

/// The whole tree, parents before children.
#[derive(Debug, Clone, PartialEq)]
pub struct Topology {
    /// One joint per body.
    pub joints: Vec<TreeJoint>,
}

impl Topology {
    /// Total joint freedoms.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.joints.iter().map(|j| j.kind.dof()).sum()
    }

    /// Number of joints of each type.
    #[must_use]
    pub fn kind_counts(&self) -> std::collections::BTreeMap<JointKind, usize> {
        let mut m = std::collections::BTreeMap::new();
        for j in &self.joints {
            *m.entry(j.kind).or_insert(0) += 1;
        }
        m
    }

    /// The joint of body `name`.
    #[must_use]
    pub fn joint_of(&self, name: &str) -> Option<&TreeJoint> {
        self.joints.iter().find(|j| j.child == name)
    }
}

/// The bodies the 7-DOF lumping starts from: the sprung body and the three axles,
/// in the order of the 7-DOF model (sprung, left half axle, right half axle, rear axle).
pub const LUMP_ROOTS: [&str; 4] = [
    "car_body",
    "front_half_axle_left",
    "front_half_axle_right",
    "rear_axle",
];

/// Builds the 29-joint tree of `model-29-bodies.md` on the data's bodies.
///
/// # Errors
/// [`TrolleybusError::MissingBody`] (item `topology`) if the data lack a body the
/// tree needs, [`TrolleybusError::MissingItem`] if a damper for a damper rod is absent.
pub fn topology(data: &VehicleData) -> Result<Topology, TrolleybusError> {
    let cog = |name: &str| -> Result<Vector3<f64>, TrolleybusError> {
        Ok(data.body("topology", name)?.centre_of_mass())
    };
    let end0 = |name: &str| -> Result<Vector3<f64>, TrolleybusError> {
        let b = data.body("topology", name)?;
        b.ends
            .map(|[a, _]| Vector3::from(a))
            .ok_or_else(|| TrolleybusError::MissingItem {
                item: format!("bodies.{name}"),
                name: "ends (the rod's joint end first)".to_string(),
            })
    };
    let damper_lower = |rod: &str| -> Result<Vector3<f64>, TrolleybusError> {
        data.dampers
            .iter()
            .find(|d| d.rod.as_deref() == Some(rod))
            .map(|d| Vector3::from(d.lower))
            .ok_or_else(|| TrolleybusError::MissingItem {
                item: format!("bodies.{rod}"),
                name: "a damper with this rod".to_string(),
            })
    };
    let j = |child: &str,
             parent: Option<&str>,
             kind: JointKind,
             point: Vector3<f64>,
             note: &'static str| TreeJoint {
        child: child.to_string(),
        parent: parent.map(str::to_string),
        kind,
        point,
        note,
    };
    use JointKind::*;
    let cb = Some("car_body");
    let mut joints = vec![j("car_body", None, Bunc, cog("car_body")?, "sprung mass")];
    for side in ["left", "right"] {
        let axle = format!("front_half_axle_{side}");
        let knuckle = format!("front_knuckle_{side}");
        let wheel = format!("front_wheel_{side}");
        joints.push(j(
            &axle,
            cb,
            Pri3,
            cog(&axle)?,
            "vertical guide; air spring and damper act across it",
        ));
        // The kingpin passes through the wheel centre (zero scrub radius, our
        // choice; the sheet gives no kingpin). Through the knuckle's CoG at
        // y = ±0.90 the left steering arm (0.15, −0.05) would lie on the drag
        // link's line (−0.45, 0.15): a dead point, steering without stiffness.
        joints.push(j(
            &knuckle,
            Some(&axle),
            Rev3,
            cog(&wheel)?,
            "kingpin through the wheel centre (steering)",
        ));
        joints.push(j(
            &wheel,
            Some(&knuckle),
            Rev2,
            cog(&wheel)?,
            "spin; tyre contact below its centre",
        ));
    }
    for side in ["left", "right"] {
        let rod = format!("front_damper_rod_{side}");
        let axle = format!("front_half_axle_{side}");
        joints.push(j(
            &rod,
            Some(&axle),
            Pri3,
            damper_lower(&rod)?,
            "damper force on this joint; top eye: bushing to the car body",
        ));
    }
    joints.push(j(
        "steering_column",
        cb,
        Rev3,
        cog("steering_column")?,
        "held by the driver's hands (torsion element)",
    ));
    joints.push(j(
        "drop_arm",
        cb,
        Rev2,
        Vector3::from(data.steering.drop_arm_pivot),
        "steering gear element couples it to the column",
    ));
    joints.push(j(
        "drag_link",
        Some("drop_arm"),
        Bsph,
        end0("drag_link")?,
        "far end: ball-joint bushing to the left knuckle arm",
    ));
    joints.push(j(
        "tie_rod",
        Some("front_knuckle_left"),
        Bsph,
        end0("tie_rod")?,
        "far end: ball-joint bushing to the right knuckle arm",
    ));
    joints.push(j(
        "rear_axle",
        cb,
        Bunc,
        cog("rear_axle")?,
        "located only by the rods' bushings and the springs",
    ));
    for w in ["31", "32", "41", "42"] {
        let wheel = format!("rear_wheel_{w}");
        joints.push(j(
            &wheel,
            Some("rear_axle"),
            Rev2,
            cog(&wheel)?,
            "twin tyres, each its own contact point",
        ));
    }
    for rod in [
        "radius_rod_lower_left",
        "radius_rod_lower_right",
        "radius_rod_upper_left",
        "radius_rod_upper_right",
    ] {
        joints.push(j(rod, cb, Uni23, end0(rod)?, "axle end: bushing"));
    }
    joints.push(j(
        "panhard_rod",
        cb,
        Rev1,
        end0("panhard_rod")?,
        "axle end: bushing",
    ));
    for pos in ["front_left", "rear_left", "front_right", "rear_right"] {
        let rod = format!("rear_damper_rod_{pos}");
        joints.push(j(
            &rod,
            Some("rear_axle"),
            Pri3,
            damper_lower(&rod)?,
            "damper force on this joint; top eye: bushing to the car body",
        ));
    }
    joints.push(j(
        "traction_motor",
        cb,
        Pri3,
        cog("traction_motor")?,
        "rubber mounts",
    ));
    joints.push(j(
        "driver_seat",
        cb,
        Pri3,
        cog("driver_seat")?,
        "seat suspension; its acceleration is a comfort output",
    ));
    // Every data body must be in the tree exactly once.
    for name in data.bodies.keys() {
        if !joints.iter().any(|jt| &jt.child == name) {
            return Err(TrolleybusError::OutOfRange {
                field: format!("bodies.{name}"),
                value: f64::NAN,
                reason: "this body has no place in the 29-body tree".to_string(),
            });
        }
    }
    Ok(Topology { joints })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tree_has_29_bodies_29_joints_47_dof_and_the_documented_joint_mix() {
        let data = VehicleData::skoda_21tr().expect("reference data");
        let t = topology(&data).expect("topology");
        assert_eq!(t.joints.len(), 29);
        let mut children: Vec<&str> = t.joints.iter().map(|j| j.child.as_str()).collect();
        children.sort_unstable();
        children.dedup();
        assert_eq!(children.len(), 29, "each body has exactly one joint");
        assert_eq!(t.dof(), 47);
        let c = t.kind_counts();
        let n = |k| c.get(&k).copied().unwrap_or(0);
        assert_eq!(
            [
                n(JointKind::Bunc),
                n(JointKind::Bsph),
                n(JointKind::Uni23),
                n(JointKind::Pri3),
                n(JointKind::Rev1),
                n(JointKind::Rev2),
                n(JointKind::Rev3)
            ],
            [2, 2, 4, 10, 1, 7, 3]
        );
        // Parents come before children, so the list is a tree rooted at the ground.
        for (i, j) in t.joints.iter().enumerate() {
            if let Some(p) = &j.parent {
                let pi = t
                    .joints
                    .iter()
                    .position(|k| &k.child == p)
                    .expect("parent exists");
                assert!(pi < i, "{} before its parent {}", j.child, p);
            } else {
                assert_eq!(i, 0);
            }
        }
    }

    #[test]
    fn counting_identities_of_the_design_note_hold() {
        let data = VehicleData::skoda_21tr().expect("reference data");
        let t = topology(&data).expect("topology");
        let count = |d| t.joints.iter().filter(|j| j.kind.dof() == d).count();
        let (n1, n2, n3, n6) = (count(1), count(2), count(3), count(6));
        assert_eq!(n1 + n2 + n3 + n6, 29);
        assert_eq!(n2 + 2 * n3 + 5 * n6, 18);
    }
}
