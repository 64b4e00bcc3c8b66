//! Named output channels of both models: accelerations of body points, tyre
//! forces and contact, suspension travel and element forces, with one naming
//! for the 7-DOF model (`linear7`) and the 29-body model (`mbs`).
//!
//! # Channels
//! `<point>_az` (m/s²): absolute vertical acceleration of a named point, for the
//! points of [`Layout::points`]:
//! - `seat_az`: the driver's seat. 29-body: the CoG of the seat + driver body on
//!   its seat suspension; 7-DOF (which has no seat): the car-body point under it
//!   (same x, y).
//! - `seat_base_az`: the car-body point under the seat (its suspension's base,
//!   at floor height), the same point in both models.
//! - `floor_front_az`, `floor_mid_az`, `floor_rear_az`: car-body points on the
//!   centre line (y = 0) over the front axle (mean x of the front tyres), at mid
//!   wheelbase and over the rear axle (mean x of the rear tyres), at the height
//!   of the air springs' upper seats on the car body (the data set has no floor
//!   height; a point's vertical acceleration depends on its height only through
//!   terms of second order in the angular velocity, < 1e-3 m/s² here).
//!   Reference data: x = 0, −2.85, −5.70 m, z = 0.95 m.
//! - `body_az`: the sprung CoG of the 7-DOF lumping, a car-body point, where `z`
//!   is measured.
//!
//! `body_roll_acc`, `body_pitch_acc` (rad/s²): φ̈ and θ̈ of the car body (left
//! side up +, nose down +), the second derivatives of the reported `phi`, `theta`.
//!
//! Per tyre `<n>` (1, 2, 31, 32, 41, 42): `tyre_<n>_force` (N), the total
//! vertical force of the road on the tyre, pushing the wheel up (static load +
//! dynamic part); never negative where the tyre can lift off (the nonlinear
//! 29-body tyres), of either sign for the bilateral linear tyres (7-DOF,
//! 29-body `Linear`, `NoLiftOff`). `tyre_<n>_contact` (1): 1 in contact, 0 in the
//! air; always 1 for a bilateral tyre.
//!
//! Per air spring `<n>`: `spring_<n>_travel` (m), compression from static
//! equilibrium, compression positive; `spring_<n>_force` (N), the spring's force
//! pushing its ends apart, static load included. Per damper `<n>`:
//! `damper_<n>_rate` (m/s), compression rate (ends approaching +);
//! `damper_<n>_force` (N), pushing the ends apart + (a damper resists its rate:
//! positive in compression). Per air spring with stops (nonlinear air springs
//! only): `bump_stop_<n>_force` (N, ≥ 0, pushes the ends apart) and
//! `rebound_stop_<n>_force` (N, ≤ 0, pulls them together). So every suspension
//! quantity is positive in compression, and spring + bump + rebound is the whole
//! elastic force between the ends.
//!
//! Per body `<b>` of the 29-body model (29-body only; not part of `all`, ask
//! for them by name): the pose of the body's frame in the world frame,
//! `body_<b>_x`, `body_<b>_y`, `body_<b>_z` (m, the frame origin) and
//! `body_<b>_rx`, `body_<b>_ry`, `body_<b>_rz` (rad, Bryant angles x-y'-z'':
//! body → world rotation R = Rx(rx)·Ry(ry)·Rz(rz), so rx, rz in (−π, π] and ry
//! in [−π/2, π/2]; a spinning wheel's angles wrap). From `mbs`'s forward
//! kinematics of the whole state (`mbs::System::body_frames`), so they show every
//! coordinate (steering, rod travel, seat bounce), not just the paper's seven.
//! [`pose_channels`] lists them.
//!
//! # Sources
//! - 7-DOF ([`seven()`]): `linear7`'s exact q, q̇, q̈; point accelerations
//!   `z̈ − x θ̈ + y φ̈`; element values from its own linear elements (deflection
//!   maps and coefficients in `linear7::Matrices::elements`), plus the static
//!   loads of the lumped vehicle's nonlinear equilibrium ([`Layout`]), so that
//!   forces are totals.
//! - 29-body ([`Trolleybus::simulate_channels`]): forces are those the
//!   integrator applied (`mbs::Run::outputs`, each tyre in its contact state),
//!   contact flags from `mbs::Run::contact`; accelerations from the model's q̈ at
//!   each output state (contact flags of that sample) and the exact rigid-body
//!   kinematics of the point: the body's spatial acceleration
//!   `a = Σ_k S_k q̈_k + Σ_k v_{k−1} × S_k q̇_k` over the freedoms k on its path to
//!   the ground (axes S_k from `mbs`'s kinematics), then `a_p = a_O + α × p + ω × v_p`.
//!
//! ```no_run
//! use trolleybus::{Trolleybus, Variant, VehicleData, channels};
//! let data = VehicleData::skoda_21tr()?;
//! let tb = Trolleybus::build(&data, Variant::Nonlinear)?;
//! for c in tb.channels() {
//!     println!("{} [{}] {}", c.name, c.unit, c.meaning);
//! }
//! let passage = road::Passage::new(road::Track::skoda_vyzkum(), road::Motion::constant(40.0 / 3.6)?, tb.road_tyres())?;
//! let times: Vec<f64> = (0..=900).map(|k| k as f64 * 0.01).collect();
//! let opts = Trolleybus::integrator_options();
//! let h = tb.simulate_channels(&passage, &times, &opts, &["seat_az", "tyre_1_force"])?;
//! // 7-DOF model of the same vehicle, same channels:
//! let l7 = linear7::Model::new(&trolleybus::derive_7dof(&data)?)?;
//! let p7 = road::Passage::new(road::Track::skoda_vyzkum(), road::Motion::constant(40.0 / 3.6)?, l7.tyres())?;
//! let h7 = channels::seven(&l7, tb.layout(), &p7, &times, &["seat_az", "tyre_1_force"])?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::data::VehicleData;
use crate::error::TrolleybusError;
use crate::model::{Histories, PAPER_OUTPUTS, PAPER_UNITS, Trolleybus};
use crate::seven::{self, Derivation};

/// Which models compute a channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Models {
    /// Both the 7-DOF and the 29-body model.
    Both,
    /// Only the linear 7-DOF model (`tbus linear`).
    Linear,
    /// Only the 29-body multibody model (`tbus mbs`, any variant that has the element).
    Nonlinear,
}

impl Models {
    /// `both`, `linear` or `nonlinear`.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Models::Both => "both",
            Models::Linear => "linear",
            Models::Nonlinear => "nonlinear",
        }
    }

    fn linear(self) -> bool {
        self != Models::Nonlinear
    }

    fn nonlinear(self) -> bool {
        self != Models::Linear
    }
}

/// One output channel: name, unit and meaning.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Column name, e.g. `seat_az`, `tyre_31_force`.
    pub name: String,
    /// SI unit (`m/s²`, `rad/s²`, `N`, `m`, `m/s`; `1` for a 0/1 flag).
    pub unit: &'static str,
    /// What it is, with its sign convention.
    pub meaning: String,
    /// Which models compute it.
    pub models: Models,
}

/// What a channel measures (index into the [`Layout`] lists).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Quantity {
    PointAz(usize),
    RollAcc,
    PitchAcc,
    TyreForce(usize),
    TyreContact(usize),
    SpringTravel(usize),
    SpringForce(usize),
    DamperRate(usize),
    DamperForce(usize),
    BumpStop(usize),
    ReboundStop(usize),
    /// Body (index into the model's bodies) and pose component
    /// ([`POSE_COMPONENTS`]).
    Pose(usize, usize),
}

impl Quantity {
    fn needs_accelerations(self) -> bool {
        matches!(
            self,
            Quantity::PointAz(_) | Quantity::RollAcc | Quantity::PitchAcc
        )
    }
}

/// A named body point whose vertical acceleration is a channel `<name>_az`.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyPoint {
    /// `seat`, `seat_base`, `floor_front`, `floor_mid`, `floor_rear`, `body`.
    pub name: String,
    /// The 29-body body it is fixed in (`driver_seat` or `car_body`); in the
    /// 7-DOF model every point is on the sprung body.
    pub body: String,
    /// Position in the design position, vehicle frame (m).
    pub position: [f64; 3],
    /// What it is.
    pub meaning: String,
}

/// An element with its 7-DOF counterpart and its static load.
#[derive(Debug, Clone, PartialEq)]
pub struct RestElement {
    /// Name in the vehicle data (tyres: 1, 2, 31, …; air springs and dampers:
    /// `front_left`, `rear_front_left`, …).
    pub name: String,
    /// Name of the element in `linear7` (`front_springs[0]`, `rear_tyres[2]`, …).
    pub linear7: String,
    /// Force at static equilibrium of the lumped nonlinear vehicle (N, tyres
    /// pushing the wheel up, air springs pushing the ends apart, dampers 0).
    pub static_force: f64,
}

/// Where the channels' points are and what the elements carry at rest: the
/// vehicle-side facts both models' channels are computed from.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Named points, in channel order.
    pub points: Vec<BodyPoint>,
    /// Tyres, workspace order.
    pub tyres: Vec<RestElement>,
    /// Air springs, data order.
    pub springs: Vec<RestElement>,
    /// Dampers, data order.
    pub dampers: Vec<RestElement>,
    /// Vehicle weight (N): total mass × g.
    pub weight: f64,
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

impl Layout {
    /// The name of the 29-body element (and so of its `mbs` output channel) that
    /// an element quantity reads: `tyre.<n>`, `air_spring.<n>`, `damper.<n>`,
    /// `bump_stop.<n>`, `rebound_stop.<n>`; `None` for points, body rotations and
    /// poses, which come from the kinematics.
    pub(crate) fn mbs_element(&self, q: Quantity) -> Option<String> {
        Some(match q {
            Quantity::TyreForce(i) | Quantity::TyreContact(i) => {
                format!("tyre.{}", self.tyres[i].name)
            }
            Quantity::SpringTravel(i) | Quantity::SpringForce(i) => {
                format!("air_spring.{}", self.springs[i].name)
            }
            Quantity::DamperRate(i) | Quantity::DamperForce(i) => {
                format!("damper.{}", self.dampers[i].name)
            }
            Quantity::BumpStop(i) => format!("bump_stop.{}", self.springs[i].name),
            Quantity::ReboundStop(i) => format!("rebound_stop.{}", self.springs[i].name),
            Quantity::PointAz(_) | Quantity::RollAcc | Quantity::PitchAcc | Quantity::Pose(..) => {
                return None;
            }
        })
    }

    /// The layout of a vehicle (runs the 7-DOF derivation for the lumped statics).
    ///
    /// # Errors
    /// As [`seven::derive`]; a missing `driver_seat` body.
    pub fn new(data: &VehicleData) -> Result<Layout, TrolleybusError> {
        Layout::from_derivation(data, &seven::derive(data)?)
    }

    /// The layout from an existing derivation of the same data.
    ///
    /// # Errors
    /// A missing `driver_seat` body, no front or no rear tyre.
    pub fn from_derivation(data: &VehicleData, d: &Derivation) -> Result<Layout, TrolleybusError> {
        let cog = d.sprung_cog();
        let seat = data
            .body("output channels", "driver_seat")?
            .centre_of_mass();
        let axle_x = |front: bool, what: &str| {
            let tyres = if front {
                &d.params.front_tyres
            } else {
                &d.params.rear_tyres
            };
            let xs: Vec<f64> = tyres.iter().map(|t| t.x + cog[0]).collect();
            mean(&xs).ok_or_else(|| TrolleybusError::MissingItem {
                item: "output channels".to_string(),
                name: format!("a {what} tyre"),
            })
        };
        let xf = axle_x(true, "front")?;
        let xr = axle_x(false, "rear")?;
        let seats: Vec<f64> = data
            .air_springs
            .iter()
            .filter(|e| e.upper_body == "car_body")
            .map(|e| e.upper[2])
            .collect();
        let zf = mean(&seats).unwrap_or(cog[2]);
        let point = |name: &str, body: &str, position: [f64; 3], meaning: String| BodyPoint {
            name: name.to_string(),
            body: body.to_string(),
            position,
            meaning,
        };
        let at = |p: [f64; 3]| format!("({:.3}, {:.3}, {:.3}) m", p[0], p[1], p[2]);
        let seat = [seat.x, seat.y, seat.z];
        let ff = [xf, 0.0, zf];
        let fm = [0.5 * (xf + xr), 0.0, zf];
        let fr = [xr, 0.0, zf];
        let base = [seat[0], seat[1], zf];
        let points = vec![
            point(
                "seat",
                "driver_seat",
                seat,
                format!(
                    "driver's seat at {}: 29-body, the seat + driver CoG on its suspension; 7-DOF, the car-body point under it",
                    at(seat)
                ),
            ),
            point(
                "seat_base",
                "car_body",
                base,
                format!(
                    "car-body point under the driver's seat (the seat suspension's base), {}",
                    at(base)
                ),
            ),
            point(
                "floor_front",
                "car_body",
                ff,
                format!(
                    "car-body floor point over the front axle, centre line, {}",
                    at(ff)
                ),
            ),
            point(
                "floor_mid",
                "car_body",
                fm,
                format!(
                    "car-body floor point at mid wheelbase, centre line, {}",
                    at(fm)
                ),
            ),
            point(
                "floor_rear",
                "car_body",
                fr,
                format!(
                    "car-body floor point over the rear axle, centre line, {}",
                    at(fr)
                ),
            ),
            point(
                "body",
                "car_body",
                cog,
                format!("sprung CoG at {} (where z is measured)", at(cog)),
            ),
        ];
        // linear7's element names: the derivation's placements, data order.
        let rest = |list: &[seven::Placement], statics: &[(String, f64, f64, f64)]| {
            list.iter()
                .map(|e| RestElement {
                    static_force: statics.iter().find(|s| s.0 == e.name).map_or(0.0, |s| s.2),
                    name: e.name.clone(),
                    linear7: e.field.clone(),
                })
                .collect::<Vec<_>>()
        };
        Ok(Layout {
            points,
            tyres: rest(&d.tyres, &d.statics.tyres),
            springs: rest(&d.springs, &d.statics.springs),
            dampers: rest(&d.dampers, &[]),
            weight: data.total_mass() * data.gravity,
        })
    }

    /// Every channel of this vehicle, in catalogue order.
    #[must_use]
    pub fn catalogue(&self) -> Vec<Channel> {
        self.entries().into_iter().map(|(c, _)| c).collect()
    }

    /// The channels the 7-DOF model computes ([`seven()`]).
    #[must_use]
    pub fn seven_channels(&self) -> Vec<Channel> {
        self.entries()
            .into_iter()
            .filter(|(c, _)| c.models.linear())
            .map(|(c, _)| c)
            .collect()
    }

    fn entries(&self) -> Vec<(Channel, Quantity)> {
        let mut v = Vec::new();
        let mut add = |name: String, unit, meaning: String, models, q| {
            v.push((
                Channel {
                    name,
                    unit,
                    meaning,
                    models,
                },
                q,
            ));
        };
        for (i, p) in self.points.iter().enumerate() {
            add(
                format!("{}_az", p.name),
                "m/s²",
                format!("vertical acceleration (up +) of the {}", p.meaning),
                Models::Both,
                Quantity::PointAz(i),
            );
        }
        add(
            "body_roll_acc".to_string(),
            "rad/s²",
            "car-body roll acceleration φ̈ (left side up +)".to_string(),
            Models::Both,
            Quantity::RollAcc,
        );
        add(
            "body_pitch_acc".to_string(),
            "rad/s²",
            "car-body pitch acceleration θ̈ (nose down +)".to_string(),
            Models::Both,
            Quantity::PitchAcc,
        );
        for (i, t) in self.tyres.iter().enumerate() {
            add(
                format!("tyre_{}_force", t.name),
                "N",
                format!(
                    "total vertical force on tyre {} (pushing the wheel up +, static {:.0} N included; ≥ 0 where the tyre can lift off, either sign for a bilateral linear tyre)",
                    t.name, t.static_force
                ),
                Models::Both,
                Quantity::TyreForce(i),
            );
            add(
                format!("tyre_{}_contact", t.name),
                "1",
                format!(
                    "contact of tyre {}: 1 on the road, 0 in the air (always 1 for a bilateral tyre)",
                    t.name
                ),
                Models::Both,
                Quantity::TyreContact(i),
            );
        }
        for (i, s) in self.springs.iter().enumerate() {
            add(
                format!("spring_{}_travel", s.name),
                "m",
                format!(
                    "air spring {} travel from static equilibrium (compression +)",
                    s.name
                ),
                Models::Both,
                Quantity::SpringTravel(i),
            );
            add(
                format!("spring_{}_force", s.name),
                "N",
                format!(
                    "air spring {} force (pushing the ends apart +, static {:.0} N included)",
                    s.name, s.static_force
                ),
                Models::Both,
                Quantity::SpringForce(i),
            );
        }
        for (i, s) in self.dampers.iter().enumerate() {
            add(
                format!("damper_{}_rate", s.name),
                "m/s",
                format!("damper {} rate (compression +: ends approaching)", s.name),
                Models::Both,
                Quantity::DamperRate(i),
            );
            add(
                format!("damper_{}_force", s.name),
                "N",
                format!(
                    "damper {} force (pushing the ends apart +: positive in compression)",
                    s.name
                ),
                Models::Both,
                Quantity::DamperForce(i),
            );
        }
        for (i, s) in self.springs.iter().enumerate() {
            add(
                format!("bump_stop_{}_force", s.name),
                "N",
                format!(
                    "bump stop of air spring {} (≥ 0, pushes the ends apart; nonlinear air springs only)",
                    s.name
                ),
                Models::Nonlinear,
                Quantity::BumpStop(i),
            );
            add(
                format!("rebound_stop_{}_force", s.name),
                "N",
                format!(
                    "rebound stop of air spring {} (≤ 0, pulls the ends together; nonlinear air springs only)",
                    s.name
                ),
                Models::Nonlinear,
                Quantity::ReboundStop(i),
            );
        }
        v
    }
}

/// The pose components of a body pose channel, in column order: `x`, `y`, `z`
/// (m), `rx`, `ry`, `rz` (rad).
pub const POSE_COMPONENTS: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

/// Bryant angles [rx, ry, rz] (rad) of a rotation matrix R = Rx(rx)·Ry(ry)·Rz(rz)
/// (row-major): ry = asin(R₀₂), rx = atan2(−R₁₂, R₂₂), rz = atan2(−R₀₁, R₀₀).
#[must_use]
pub fn bryant_angles(r: &[[f64; 3]; 3]) -> [f64; 3] {
    [
        (-r[1][2]).atan2(r[2][2]),
        r[0][2].clamp(-1.0, 1.0).asin(),
        (-r[0][1]).atan2(r[0][0]),
    ]
}

/// The names of the body pose channels of a 29-body model, body order of
/// `mbs::Model::body_names`, six per body ([`POSE_COMPONENTS`]).
#[must_use]
pub fn pose_channels(tb: &Trolleybus) -> Vec<String> {
    tb.model()
        .body_names()
        .iter()
        .flat_map(|b| POSE_COMPONENTS.iter().map(move |c| format!("body_{b}_{c}")))
        .collect()
}

/// Every channel of a vehicle (both models), in catalogue order.
///
/// # Errors
/// As [`Layout::new`].
pub fn catalogue(data: &VehicleData) -> Result<Vec<Channel>, TrolleybusError> {
    Ok(Layout::new(data)?.catalogue())
}

/// The requested entries; `all` selects every entry; duplicates are kept once.
pub(crate) fn select(
    entries: Vec<(Channel, Quantity)>,
    names: &[&str],
    model: &'static str,
) -> Result<Vec<(Channel, Quantity)>, TrolleybusError> {
    if names.contains(&"all") {
        // The 174 pose columns are asked for by name (the 3D view's data).
        return Ok(entries
            .into_iter()
            .filter(|(_, q)| !matches!(q, Quantity::Pose(..)))
            .collect());
    }
    let mut out: Vec<(Channel, Quantity)> = Vec::with_capacity(names.len());
    for name in names {
        if out.iter().any(|(c, _)| c.name == *name) {
            continue;
        }
        match entries.iter().find(|(c, _)| c.name == *name) {
            Some(e) => out.push(e.clone()),
            None => {
                let valid: Vec<&str> = entries.iter().map(|(c, _)| c.name.as_str()).collect();
                return Err(TrolleybusError::UnknownChannel {
                    name: (*name).to_string(),
                    model,
                    valid: valid.join(", "),
                });
            }
        }
    }
    Ok(out)
}

fn histories(
    t: Vec<f64>,
    mut columns: Vec<Vec<f64>>,
    sel: &[(Channel, Quantity)],
    extra: Vec<Vec<f64>>,
    stats: mbs::ode::Stats,
    events: Vec<(f64, String, i8)>,
) -> Histories {
    let mut names: Vec<String> = PAPER_OUTPUTS.iter().map(|s| s.to_string()).collect();
    let mut units: Vec<String> = PAPER_UNITS.iter().map(|s| s.to_string()).collect();
    names.extend(sel.iter().map(|(c, _)| c.name.clone()));
    units.extend(sel.iter().map(|(c, _)| c.unit.to_string()));
    columns.extend(extra);
    Histories {
        t,
        names,
        units,
        columns,
        stats,
        events,
    }
}

mod multibody;
mod seven_dof;

pub(crate) use multibody::PointKinematics;
pub use seven_dof::{seven, seven_columns, seven_rows};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Variant;
    use mbs::Workspace;
    use mbs::spatial::V3;

    fn bus() -> Trolleybus {
        let data = VehicleData::skoda_21tr().expect("data");
        Trolleybus::build(&data, Variant::Nonlinear).expect("build")
    }

    #[test]
    fn point_accelerations_match_the_second_difference_along_a_taylor_path() {
        // Independent reference: the point's height at q(t ± h) ≈ q ± h q̇ + h² q̈/2,
        // second central difference. An arbitrary moving state (not a solution),
        // with arbitrary q̈: the identity a_p = J q̈ + (∂(J q̇)/∂q) q̇ is purely
        // kinematic.
        let tb = bus();
        let model = tb.model.clone();
        let n = model.dof();
        let mut q = tb.equilibrium.q.clone();
        let mut qd = vec![0.0; n];
        let mut qdd = vec![0.0; n];
        for k in 0..n {
            let s = (k as f64 * 0.7).sin();
            q[k] += 0.02 * s;
            qd[k] = 0.3 * (k as f64 * 1.3).cos();
            qdd[k] = 2.0 * s;
        }
        let points: Vec<(&str, [f64; 3])> = tb
            .layout
            .points
            .iter()
            .map(|p| (p.body.as_str(), p.position))
            .collect();
        let mut kin = PointKinematics::new(&tb, &points).expect("kinematics");
        let mut az = vec![0.0; points.len()];
        kin.vertical(&model, &q, &qd, &qdd, &mut az);
        let mut ws = Workspace::new(&model);
        let zero = vec![0.0; n];
        let height = |ws: &mut Workspace, qs: &[f64], b: &str, p: [f64; 3]| {
            ws.kinematics(&model, qs, &zero);
            let b = model.body_index(b).expect("body");
            let x = V3::from(ws.body_origin(b)) + ws.body_rotation(b) * V3::from(p);
            x.z
        };
        // h = 1e-3 s: truncation O(h²·|d⁴z/dt⁴|) ≈ 1e-6·O(10) m/s², rounding
        // ε·10 m / h² ≈ 2e-9 m/s²; 1e-4 m/s² bounds both with margin.
        let h = 1e-3;
        for ((b, p), a) in points.iter().zip(&az) {
            let shift = |sign: f64| -> Vec<f64> {
                (0..n)
                    .map(|k| q[k] + sign * h * qd[k] + 0.5 * h * h * qdd[k])
                    .collect()
            };
            let zp = height(&mut ws, &shift(1.0), b, *p);
            let z0 = height(&mut ws, &q, b, *p);
            let zm = height(&mut ws, &shift(-1.0), b, *p);
            let fd = (zp - 2.0 * z0 + zm) / (h * h);
            assert!((a - fd).abs() < 1e-4, "{b} {p:?}: {a} vs {fd}");
        }
    }

    #[test]
    fn unknown_channels_are_refused_with_the_valid_names() {
        let tb = bus();
        let passage = road::Passage::new(
            road::Track::skoda_vyzkum(),
            road::Motion::constant(10.0).expect("speed"),
            tb.road_tyres(),
        )
        .expect("passage");
        let err = tb
            .simulate_channels(
                &passage,
                &[0.0, 0.1],
                &Trolleybus::integrator_options(),
                &["seat_az", "seat_ax"],
            )
            .expect_err("unknown");
        let msg = err.to_string();
        assert!(msg.contains("`seat_ax`"), "{msg}");
        assert!(
            msg.contains("floor_mid_az") && msg.contains("tyre_42_contact"),
            "{msg}"
        );
        assert!(!msg.contains('\n'), "{msg}");
    }

    #[test]
    fn catalogue_names_are_unique_and_stops_are_multibody_only() {
        let tb = bus();
        let all = tb.layout().catalogue();
        let mut names: Vec<&str> = all.iter().map(|c| c.name.as_str()).collect();
        names.sort_unstable();
        let len = names.len();
        names.dedup();
        assert_eq!(names.len(), len);
        // 6 points + 2 angles + 6×2 tyres + 6×2 springs + 6×2 dampers + 6×2 stops.
        assert_eq!(len, 6 + 2 + 12 + 12 + 12 + 12);
        assert_eq!(tb.layout().seven_channels().len(), len - 12);
        assert_eq!(tb.channels().len(), len);
        let lin = Trolleybus::build(&VehicleData::skoda_21tr().expect("data"), Variant::Linear)
            .expect("build");
        // Linear air springs have no stops.
        assert_eq!(lin.channels().len(), len - 12);
    }
}

#[cfg(test)]
mod pose_tests {
    use super::*;
    use crate::Variant;

    #[test]
    fn body_poses_follow_the_joint_coordinates_and_the_sprung_cog() {
        // Over a short passage of the paper's track: the car body hangs from the
        // ground by a free joint whose rotations are Bryant angles, so its pose
        // angles rx, ry recovered from the rotation matrix must equal the paper's
        // φ, θ (the joint coordinates) plus their static values; and the sprung
        // CoG marker at origin + R·c (c its body coordinates at rest) must rise by
        // the paper's z. Rounding only (atan2 of matrix entries built from the same
        // angles; lengths of a few metres): 1e-12.
        let data = VehicleData::skoda_21tr().expect("data");
        let tb = Trolleybus::build(&data, Variant::Nonlinear).expect("build");
        let names = pose_channels(&tb);
        assert_eq!(names.len(), 6 * tb.model().n_bodies());
        let passage = road::Passage::new(
            road::Track::skoda_vyzkum(),
            road::Motion::constant(40.0 / 3.6).unwrap(),
            tb.road_tyres(),
        )
        .unwrap();
        let times: Vec<f64> = (0..=60).map(|k| 2.0 + k as f64 * 0.01).collect();
        let want = [
            "body_car_body_x",
            "body_car_body_y",
            "body_car_body_z",
            "body_car_body_rx",
            "body_car_body_ry",
            "body_car_body_rz",
        ];
        let h = tb
            .simulate_channels(&passage, &times, &Trolleybus::integrator_options(), &want)
            .unwrap();
        let col = |n: &str| &h.columns[h.names.iter().position(|m| m == n).unwrap()];
        let mut sys = mbs::System::flat(tb.model().clone());
        let y0 = tb.equilibrium_state();
        let f0 = sys.body_frames(&y0).unwrap();
        let cb = tb.model().body_index("car_body").unwrap();
        let (o0, r0) = (f0[cb].origin, f0[cb].rotation);
        let a0 = bryant_angles(&r0);
        let cog0 = sys
            .marker_position("car_body", Some("sprung_cog"), &y0)
            .unwrap();
        // c = R0ᵀ (cog0 − o0).
        let c: [f64; 3] =
            std::array::from_fn(|j| (0..3).map(|i| r0[i][j] * (cog0[i] - o0[i])).sum());
        let mut moved = 0.0_f64;
        for k in 0..times.len() {
            let (phi, theta, z) = (col("phi")[k], col("theta")[k], col("z")[k]);
            let (rx, ry) = (col("body_car_body_rx")[k], col("body_car_body_ry")[k]);
            assert!((rx - a0[0] - phi).abs() < 1e-12, "rx {rx} vs φ {phi}");
            assert!((ry - a0[1] - theta).abs() < 1e-12, "ry {ry} vs θ {theta}");
            let r = mbs::spatial::bryant(&[rx, ry, col("body_car_body_rz")[k]]);
            let cog_z = col("body_car_body_z")[k] + (0..3).map(|j| r[(2, j)] * c[j]).sum::<f64>();
            assert!((cog_z - cog0[2] - z).abs() < 1e-12, "{cog_z} vs z {z}");
            moved = moved.max(z.abs());
        }
        assert!(moved > 1e-3, "the body moved {moved} m");
        // Not part of `all`.
        let all = tb.channel_columns(&["all"]).unwrap().0;
        assert!(!all.iter().any(|n| n.starts_with("body_car_body_x")));
    }
}
