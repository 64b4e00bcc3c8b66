//! Lumping the 29 bodies into the four rigid bodies of the 7-DOF model.
//!
//! Rules (`shared/design/model-29-bodies.md`), applied by code to the tree:
//! - the groups are rooted at the car body (sprung mass) and the three axles
//!   ([`crate::topology::LUMP_ROOTS`]);
//! - a body's *anchors* are the points where its translation is tied to another
//!   body: its tree joint when that joint admits no relative translation
//!   (revolute, universal, spherical), and each bushing that is one of its ends
//!   (`body_a` of the bushing; `body_b` is the body it bears on);
//! - a body anchored to two different groups is a rod pinned at both ends: its
//!   mass is split half and half, as point masses at the two anchor points;
//! - any other body with anchors goes wholly to its anchors' group (a damper
//!   rod, held by its top eye to the car body and sliding on the axle, is
//!   sprung); a body without anchors goes to its tree parent's group (motor and
//!   seat on their elastic mounts are carried by the car body).
//!
//! Each group's mass, centre of mass and inertia tensor follow by the
//! parallel-axis theorem: `J = Σ [J_i + m_i (|r_i|² E − r_i r_iᵀ)]`, r_i from the
//! group CoG; the product of inertia is `Dxy = ∫ x y dm = −J_xy`.

use nalgebra::{Matrix3, Vector3};

use crate::data::VehicleData;
use crate::error::TrolleybusError;
use crate::topology::{LUMP_ROOTS, Topology};

/// One rigid body of the lumped model.
#[derive(Debug, Clone, PartialEq)]
pub struct LumpedBody {
    /// The group's root body.
    pub root: String,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass, vehicle frame (m).
    pub cog: Vector3<f64>,
    /// Inertia tensor about `cog`, vehicle axes (kg·m²).
    pub inertia: Matrix3<f64>,
    /// Members and the fraction of each one's mass taken (1 or 1/2).
    pub members: Vec<(String, f64)>,
}

impl LumpedBody {
    /// Roll inertia about the x axis through the CoG (kg·m²).
    #[must_use]
    pub fn ix(&self) -> f64 {
        self.inertia[(0, 0)]
    }
    /// Pitch inertia about the y axis through the CoG (kg·m²).
    #[must_use]
    pub fn iy(&self) -> f64 {
        self.inertia[(1, 1)]
    }
    /// Product of inertia ∫ x y dm about the CoG (kg·m²).
    #[must_use]
    pub fn dxy(&self) -> f64 {
        -self.inertia[(0, 1)]
    }
}

/// The four lumped bodies in the order of [`LUMP_ROOTS`]: sprung, left front
/// half axle, right front half axle, rear axle.
#[derive(Debug, Clone, PartialEq)]
pub struct Lumping {
    /// The bodies.
    pub groups: Vec<LumpedBody>,
}

impl Lumping {
    /// Index of the group a body went to wholly, `None` if split or unknown.
    #[must_use]
    pub fn group_of(&self, body: &str) -> Option<usize> {
        self.groups.iter().position(|g| {
            g.members
                .iter()
                .any(|(n, f)| n == body && (*f - 1.0).abs() < 1e-12)
        })
    }
}

struct Contribution {
    group: usize,
    mass: f64,
    pos: Vector3<f64>,
    inertia: Matrix3<f64>,
    body: String,
    fraction: f64,
}

/// Lumps the tree's bodies by the rules above.
///
/// # Errors
/// [`TrolleybusError::MissingBody`] if a root is absent,
/// [`TrolleybusError::OutOfRange`] if a body cannot be assigned (a cycle of
/// bodies anchored only to each other).
pub fn lump(data: &VehicleData, topo: &Topology) -> Result<Lumping, TrolleybusError> {
    let names: Vec<&str> = topo.joints.iter().map(|j| j.child.as_str()).collect();
    let idx = |n: &str| names.iter().position(|m| *m == n);
    let mut group: Vec<Option<usize>> = vec![None; names.len()];
    for (g, root) in LUMP_ROOTS.iter().enumerate() {
        let i = idx(root).ok_or_else(|| TrolleybusError::MissingBody {
            item: "lumping".to_string(),
            body: (*root).to_string(),
        })?;
        group[i] = Some(g);
    }
    // Anchors: (other body index, point).
    let mut anchors: Vec<Vec<(usize, Vector3<f64>)>> = vec![Vec::new(); names.len()];
    for (i, j) in topo.joints.iter().enumerate() {
        if let Some(p) = j.parent.as_deref().and_then(idx)
            && j.kind.fixes_point()
        {
            anchors[i].push((p, j.point));
        }
    }
    for b in &data.bushings {
        let (Some(a), Some(c)) = (idx(&b.body_a), idx(&b.body_b)) else {
            continue;
        };
        // Directed: the bushing is an end of body_a bearing on body_b.
        anchors[a].push((c, Vector3::from(b.point)));
    }
    let parent: Vec<Option<usize>> = topo
        .joints
        .iter()
        .map(|j| j.parent.as_deref().and_then(idx))
        .collect();
    // Split rods: bodies anchored to two groups; decided after the pass below.
    let mut split = vec![false; names.len()];
    // Resolve by repeated passes (a body may depend on one later in the list).
    for _pass in 0..names.len() {
        let mut changed = false;
        for i in 0..names.len() {
            if group[i].is_some() || split[i] {
                continue;
            }
            // Anchors to roots count directly; a rod end on another body counts once that body is known.
            let ends: Vec<Option<usize>> = anchors[i]
                .iter()
                .filter(|(o, _)| !split[*o])
                .map(|(o, _)| group[*o])
                .collect();
            if anchors[i].is_empty() {
                if let Some(g) = parent[i].and_then(|p| group[p]) {
                    group[i] = Some(g);
                    changed = true;
                }
            } else if ends.iter().all(Option::is_some) && !ends.is_empty() {
                let first = ends[0];
                if ends.iter().all(|g| *g == first) {
                    group[i] = first;
                } else {
                    split[i] = true;
                }
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    let mut contributions = Vec::new();
    for (i, name) in names.iter().enumerate() {
        let body = data.body("lumping", name)?;
        if let Some(g) = group[i] {
            contributions.push(Contribution {
                group: g,
                mass: body.mass,
                pos: body.centre_of_mass(),
                inertia: body.inertia_tensor(),
                body: (*name).to_string(),
                fraction: 1.0,
            });
        } else if split[i] {
            let n = anchors[i].len() as f64;
            for (o, p) in &anchors[i] {
                let g = group[*o].ok_or_else(|| unassigned(name))?;
                contributions.push(Contribution {
                    group: g,
                    mass: body.mass / n,
                    pos: *p,
                    inertia: Matrix3::zeros(),
                    body: (*name).to_string(),
                    fraction: 1.0 / n,
                });
            }
        } else {
            return Err(unassigned(name));
        }
    }
    let mut groups = Vec::new();
    for (g, root) in LUMP_ROOTS.iter().enumerate() {
        let parts: Vec<&Contribution> = contributions.iter().filter(|c| c.group == g).collect();
        let mass: f64 = parts.iter().map(|c| c.mass).sum();
        let cog = parts.iter().map(|c| c.pos * c.mass).sum::<Vector3<f64>>() / mass;
        let mut inertia = Matrix3::zeros();
        for c in &parts {
            let r = c.pos - cog;
            inertia +=
                c.inertia + (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * c.mass;
        }
        groups.push(LumpedBody {
            root: (*root).to_string(),
            mass,
            cog,
            inertia,
            members: parts.iter().map(|c| (c.body.clone(), c.fraction)).collect(),
        });
    }
    Ok(Lumping { groups })
}

fn unassigned(name: &str) -> TrolleybusError {
    TrolleybusError::OutOfRange {
        field: format!("bodies.{name}"),
        value: f64::NAN,
        reason: "cannot be assigned to the sprung mass or an axle by the lumping rules".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topology::topology;

    fn lumping() -> Lumping {
        let data = VehicleData::skoda_21tr().expect("reference data");
        let t = topology(&data).expect("topology");
        lump(&data, &t).expect("lumping")
    }

    #[test]
    fn lumping_conserves_mass_and_first_moment() {
        let data = VehicleData::skoda_21tr().expect("reference data");
        let l = lumping();
        let m: f64 = l.groups.iter().map(|g| g.mass).sum();
        // Mass is only redistributed; 1e-9 kg is summation round-off in 1e4 kg.
        assert!((m - data.total_mass()).abs() < 1e-9);
        // Split rods move half their mass to each end, whose mean is the rod's
        // mid-point, so the first moment is conserved for rods whose CoG is that
        // mid-point. The drag link's given CoG (0.35, 0.75) is 2.5 cm off its
        // mid-point, so the x-moment differs by 12 kg·0.025 m = 0.3 kg·m.
        let first: Vector3<f64> = data
            .bodies
            .values()
            .map(|b| b.centre_of_mass() * b.mass)
            .sum();
        let lumped: Vector3<f64> = l.groups.iter().map(|g| g.cog * g.mass).sum();
        assert!((first - lumped).norm() < 0.5, "{first} vs {lumped}");
    }

    #[test]
    fn rule_assignments_are_the_mechanical_ones() {
        let l = lumping();
        assert_eq!(l.group_of("traction_motor"), Some(0));
        assert_eq!(l.group_of("front_damper_rod_left"), Some(0));
        assert_eq!(l.group_of("front_wheel_left"), Some(1));
        assert_eq!(l.group_of("front_knuckle_right"), Some(2));
        assert_eq!(l.group_of("rear_wheel_42"), Some(3));
        // Rods split half and half.
        for rod in [
            "panhard_rod",
            "radius_rod_upper_left",
            "tie_rod",
            "drag_link",
        ] {
            assert_eq!(l.group_of(rod), None, "{rod}");
            let halves: f64 = l
                .groups
                .iter()
                .flat_map(|g| g.members.iter())
                .filter(|(n, _)| n == rod)
                .map(|(_, f)| f)
                .sum();
            assert!((halves - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn lumped_masses_follow_from_the_member_lists() {
        // Independent hand count from the sheet's body table.
        let l = lumping();
        let sprung = 8252.0 + 600.0 + 110.0 + 10.0 + 8.0 + 6.0 * 3.0 + 4.0 * 10.0 + 12.5 + 6.0;
        let left = 250.0 + 50.0 + 60.0 + 6.0 + 7.5;
        let right = 250.0 + 50.0 + 60.0 + 7.5;
        let rear = 700.0 + 4.0 * 100.0 + 4.0 * 10.0 + 12.5;
        for (g, m) in l.groups.iter().zip([sprung, left, right, rear]) {
            // Exact sums of halves of integers: round-off only.
            assert!((g.mass - m).abs() < 1e-9, "{}: {} vs {m}", g.root, g.mass);
        }
    }
}
