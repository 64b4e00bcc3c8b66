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

use mbs::spatial::{Spatial, V3};
use mbs::{System, Workspace};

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

/// The 7-DOF model's response over a passage with the paper's columns
/// ([`PAPER_OUTPUTS`]) followed by the channels `names` (any of
/// [`Layout::seven_channels`], or `all`), from rest at static equilibrium at
/// t = 0. `layout` gives the points and static loads (e.g.
/// [`Trolleybus::layout`] or [`Layout::new`] of the data the model was derived
/// from); `stats` and `events` of the result are empty.
///
/// # Errors
/// [`TrolleybusError::UnknownChannel`] for a name the 7-DOF model does not
/// compute (the message lists the valid ones); [`TrolleybusError::MissingItem`]
/// if the model lacks an element of the layout; `linear7` errors (passage
/// tyres that are not the model's, bad times).
pub fn seven(
    model: &linear7::Model,
    layout: &Layout,
    passage: &road::Passage,
    times: &[f64],
    names: &[&str],
) -> Result<Histories, TrolleybusError> {
    let (cols, units) = seven_columns(layout, names)?;
    crate::run::collect_rows(cols, units, times.len(), |sink| {
        seven_rows(model, layout, passage, times, names, sink)?;
        Ok(crate::RunSummary::default())
    })
}

/// The 7-DOF model's channels `names` of a layout (those a 29-body model
/// computes only are refused).
fn seven_selection(
    layout: &Layout,
    names: &[&str],
) -> Result<Vec<(Channel, Quantity)>, TrolleybusError> {
    let entries: Vec<_> = layout
        .entries()
        .into_iter()
        .filter(|(c, _)| c.models.linear())
        .collect();
    select(entries, names, "7-DOF model")
}

/// Names and units of the columns of [`seven()`] and [`seven_rows`] for the
/// channels `names`.
///
/// # Errors
/// [`TrolleybusError::UnknownChannel`] as [`seven()`].
pub fn seven_columns(
    layout: &Layout,
    names: &[&str],
) -> Result<(Vec<String>, Vec<String>), TrolleybusError> {
    let sel = seven_selection(layout, names)?;
    let mut cols: Vec<String> = PAPER_OUTPUTS.iter().map(|s| s.to_string()).collect();
    let mut units: Vec<String> = PAPER_UNITS.iter().map(|s| s.to_string()).collect();
    cols.extend(sel.iter().map(|(c, _)| c.name.clone()));
    units.extend(sel.iter().map(|(c, _)| c.unit.to_string()));
    Ok((cols, units))
}

/// As [`seven()`], each sample handed to `sink` as it is computed (time, row of
/// the columns [`seven_columns`]) instead of collected: memory is bounded by
/// the 7-DOF response's block, not by `times`. The first error of `sink` ends
/// the run and is returned.
///
/// # Errors
/// As [`seven()`], and `sink`'s.
pub fn seven_rows<'t, E: From<TrolleybusError>>(
    model: &linear7::Model,
    layout: &Layout,
    passage: &road::Passage,
    times: impl Into<road::Times<'t>>,
    names: &[&str],
    mut sink: impl FnMut(f64, &[f64]) -> Result<(), E>,
) -> Result<(), E> {
    let sel = seven_selection(layout, names).map_err(E::from)?;
    let element = |name: &str| -> Result<&linear7::assemble::Element, TrolleybusError> {
        model
            .element_index(name)
            .and_then(|i| model.matrices.elements.get(i))
            .ok_or_else(|| TrolleybusError::MissingItem {
                item: "7-DOF model".to_string(),
                name: format!("element `{name}`"),
            })
    };
    // Resolve every element before the (costly) response.
    let mut elements = Vec::with_capacity(sel.len());
    for (_, q) in &sel {
        elements.push(match *q {
            Quantity::TyreForce(i) => Some(element(&layout.tyres[i].linear7).map_err(E::from)?),
            Quantity::SpringTravel(i) | Quantity::SpringForce(i) => {
                Some(element(&layout.springs[i].linear7).map_err(E::from)?)
            }
            Quantity::DamperRate(i) | Quantity::DamperForce(i) => {
                Some(element(&layout.dampers[i].linear7).map_err(E::from)?)
            }
            _ => None,
        });
    }
    let need_rates = sel.iter().any(|(_, q)| {
        !matches!(
            q,
            Quantity::SpringTravel(_) | Quantity::SpringForce(_) | Quantity::TyreContact(_)
        )
    });
    let dot = |c: &[f64; 7], q: &[f64; 7]| c.iter().zip(q).map(|(a, b)| a * b).sum::<f64>();
    let (cx, cy) = (model.params.cog_x, model.params.cog_y);
    let mut row = Vec::with_capacity(7 + sel.len());
    let mut failed: Option<E> = None;
    let blocks = model.response_blocks(passage, times, need_rates, 4096, &mut |first, resp| {
        for l in 0..resp.t.len() {
            let k = first + l;
            let (qk, qdk, qddk) = (
                &resp.q[l],
                resp.qd.get(l).copied().unwrap_or([0.0; 7]),
                resp.qdd.get(l).copied().unwrap_or([0.0; 7]),
            );
            row.clear();
            row.extend_from_slice(qk);
            for ((_, q), el) in sel.iter().zip(&elements) {
                row.push(match (*q, el) {
                    (Quantity::PointAz(i), _) => {
                        let p = layout.points[i].position;
                        // w = z − x θ + y φ about the sprung CoG.
                        qddk[2] - (p[0] - cx) * qddk[1] + (p[1] - cy) * qddk[0]
                    }
                    (Quantity::RollAcc, _) => qddk[0],
                    (Quantity::PitchAcc, _) => qddk[1],
                    (Quantity::TyreContact(_), _) => 1.0,
                    (Quantity::TyreForce(i), Some(e)) => {
                        let (h, hd) = e.tyre.map_or((0.0, 0.0), |w| resp.road(w, k));
                        // Δ = a·q − h (extension); the road pushes up by −(kΔ + bΔ̇).
                        let d = dot(&e.c, qk) - h;
                        let dd = dot(&e.c, &qdk) - hd;
                        layout.tyres[i].static_force - e.k * d - e.b * dd
                    }
                    (Quantity::SpringTravel(_), Some(e)) => -dot(&e.c, qk),
                    (Quantity::SpringForce(i), Some(e)) => {
                        layout.springs[i].static_force - e.k * dot(&e.c, qk)
                    }
                    (Quantity::DamperRate(_), Some(e)) => -dot(&e.c, &qdk),
                    (Quantity::DamperForce(_), Some(e)) => -e.b * dot(&e.c, &qdk),
                    // Stops are 29-body only (filtered above); an element-less
                    // element quantity cannot be selected.
                    _ => f64::NAN,
                });
            }
            if let Err(e) = sink(resp.t[l], &row) {
                failed = Some(e);
                return std::ops::ControlFlow::Break(());
            }
        }
        std::ops::ControlFlow::Continue(())
    });
    if let Some(e) = failed {
        return Err(e);
    }
    blocks.map_err(|e| E::from(TrolleybusError::from(e)))
}

/// Exact vertical accelerations of body points of the 29-body tree from
/// (q, q̇, q̈): the spatial acceleration of each body from the axes of the
/// freedoms on its path to the ground (read from `mbs`'s kinematics with a
/// unit rate on one freedom at a time), without any differencing.
pub(crate) struct PointKinematics {
    ws: Workspace,
    /// Freedoms on the paths of all targets, ascending (parents first).
    coords: Vec<usize>,
    /// Per freedom of `coords`: a target body downstream of it.
    carrier: Vec<usize>,
    /// Per target: body, its freedoms (positions in `coords`, ascending),
    /// position in the body frame (m).
    targets: Vec<(usize, Vec<usize>, V3)>,
    axes: Vec<Spatial>,
    unit: Vec<f64>,
}

impl PointKinematics {
    /// Targets: (body name, position in the design position, vehicle frame =
    /// body frame of this model).
    pub(crate) fn new(
        tb: &Trolleybus,
        points: &[(&str, [f64; 3])],
    ) -> Result<PointKinematics, TrolleybusError> {
        let model = &tb.model;
        let mut paths = Vec::new();
        for (body, p) in points {
            let b = model
                .body_index(body)
                .ok_or_else(|| TrolleybusError::MissingBody {
                    item: "output channels".to_string(),
                    body: (*body).to_string(),
                })?;
            let mut path = Vec::new();
            let mut name = Some(body.to_string());
            while let Some(n) = name {
                let j = tb
                    .topology
                    .joint_of(&n)
                    .ok_or_else(|| TrolleybusError::MissingBody {
                        item: "output channels".to_string(),
                        body: n.clone(),
                    })?;
                path.extend((0..j.kind.dof()).filter_map(|i| model.coordinate_index(&j.child, i)));
                name = j.parent.clone();
            }
            path.sort_unstable();
            paths.push((b, path, V3::from(*p)));
        }
        let mut coords: Vec<usize> = paths.iter().flat_map(|p| p.1.iter().copied()).collect();
        coords.sort_unstable();
        coords.dedup();
        let carrier = coords
            .iter()
            .map(|k| paths.iter().find(|p| p.1.contains(k)).map_or(0, |p| p.0))
            .collect();
        let targets = paths
            .into_iter()
            .map(|(b, path, p)| {
                let pos = path
                    .iter()
                    .filter_map(|k| coords.iter().position(|c| c == k))
                    .collect();
                (b, pos, p)
            })
            .collect();
        Ok(PointKinematics {
            ws: Workspace::new(model),
            axes: vec![Spatial::ZERO; coords.len()],
            unit: vec![0.0; model.dof()],
            coords,
            carrier,
            targets,
        })
    }

    /// Absolute vertical acceleration (m/s², up +) of every target into `out`.
    pub(crate) fn vertical(
        &mut self,
        model: &mbs::Model,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        out: &mut [f64],
    ) {
        // S_k: the spatial velocity of a body downstream of freedom k when only
        // k moves at unit rate (world frame, about O).
        for (i, &k) in self.coords.iter().enumerate() {
            self.unit[k] = 1.0;
            self.ws.kinematics(model, q, &self.unit);
            self.unit[k] = 0.0;
            self.axes[i] = self.ws.body_spatial_velocity(self.carrier[i]);
        }
        for ((b, path, local), o) in self.targets.iter().zip(out.iter_mut()) {
            // a = Σ S_k q̈_k + v_{k−1} × S_k q̇_k along the path (parents first).
            let mut v = Spatial::ZERO;
            let mut a = Spatial::ZERO;
            for &i in path {
                let k = self.coords[i];
                let vk = self.axes[i].scale(qd[k]);
                a += self.axes[i].scale(qdd[k]) + v.cross_motion(&vk);
                v += vk;
            }
            let r = self.ws.body_rotation(*b);
            let p = V3::from(self.ws.body_origin(*b)) + r * local;
            let vp = v.velocity_at(&p);
            // Body point: a_p = a_O + α × p + ω × v_p.
            let ap = a.lin + a.ang.cross(&p) + v.ang.cross(&vp);
            *o = ap.z;
        }
    }
}

impl Trolleybus {
    /// Where this vehicle's channel points are and its 7-DOF static loads (for [`seven()`]).
    #[must_use]
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    pub(crate) fn channel_entries(&self) -> Vec<(Channel, Quantity)> {
        let has = |name: String| self.model.channel_index(&name).is_some();
        let mut v: Vec<(Channel, Quantity)> = self
            .layout
            .entries()
            .into_iter()
            .filter(|(c, q)| {
                c.models.nonlinear()
                    && match *q {
                        Quantity::BumpStop(i) => {
                            has(format!("bump_stop.{}", self.layout.springs[i].name))
                        }
                        Quantity::ReboundStop(i) => {
                            has(format!("rebound_stop.{}", self.layout.springs[i].name))
                        }
                        _ => true,
                    }
            })
            .collect();
        for (b, body) in self.model.body_names().iter().enumerate() {
            for (k, c) in POSE_COMPONENTS.iter().enumerate() {
                let (unit, meaning) = if k < 3 {
                    ("m", format!("world {c} of the {body} body frame's origin"))
                } else {
                    (
                        "rad",
                        format!(
                            "Bryant angle {c} of the {body} body frame (R = Rx(rx)·Ry(ry)·Rz(rz), body → world)"
                        ),
                    )
                };
                v.push((
                    Channel {
                        name: format!("body_{body}_{c}"),
                        unit,
                        meaning,
                        models: Models::Nonlinear,
                    },
                    Quantity::Pose(b, k),
                ));
            }
        }
        v
    }

    /// The channels this vehicle and variant compute (the stops only with
    /// nonlinear air springs), without the body poses ([`pose_channels`],
    /// which [`Self::simulate_channels`] also computes).
    #[must_use]
    pub fn channels(&self) -> Vec<Channel> {
        self.channel_entries()
            .into_iter()
            .filter(|(_, q)| !matches!(q, Quantity::Pose(..)))
            .map(|(c, _)| c)
            .collect()
    }

    /// Simulates a passage from static equilibrium at t = 0 with the integrator
    /// `opts` and reports at `times` the paper's columns ([`PAPER_OUTPUTS`])
    /// followed by the channels `names` (any of [`Self::channels`], or `all`),
    /// collected from [`Self::simulate_channel_rows`].
    ///
    /// # Errors
    /// [`TrolleybusError::UnknownChannel`] for a name this model does not
    /// compute (the message lists the valid ones), before any integration; the
    /// errors of [`Self::simulate_with`].
    pub fn simulate_channels(
        &self,
        passage: &road::Passage,
        times: &[f64],
        opts: &mbs::ode::Options,
        names: &[&str],
    ) -> Result<Histories, TrolleybusError> {
        let (cols, units) = self.channel_columns(names)?;
        crate::run::collect_rows(cols, units, times.len(), |sink| {
            self.simulate_channel_rows(passage, times, opts, names, sink)
        })
    }

    /// Names and units of the columns of [`Self::simulate_channels`] and
    /// [`Self::simulate_channel_rows`] for the channels `names`.
    ///
    /// # Errors
    /// [`TrolleybusError::UnknownChannel`] as [`Self::simulate_channels`].
    pub fn channel_columns(
        &self,
        names: &[&str],
    ) -> Result<(Vec<String>, Vec<String>), TrolleybusError> {
        let sel = select(self.channel_entries(), names, "29-body model")?;
        let h = histories(
            Vec::new(),
            Vec::new(),
            &sel,
            Vec::new(),
            Default::default(),
            Vec::new(),
        );
        Ok((h.names, h.units))
    }

    /// [`Self::simulate_channels`] without storing the run: each output time's
    /// row (the values of [`Self::channel_columns`], in that order) goes to
    /// `sink` as soon as the integrator has passed it, so memory does not grow
    /// with the number of output times.
    ///
    /// # Errors
    /// The sink's error; the errors of [`Self::simulate_channels`].
    pub fn simulate_channel_rows<'t, E: From<TrolleybusError>>(
        &self,
        passage: &road::Passage,
        times: impl Into<road::Times<'t>>,
        opts: &mbs::ode::Options,
        names: &[&str],
        sink: impl FnMut(f64, &[f64]) -> Result<(), E>,
    ) -> Result<crate::RunSummary, E> {
        self.simulate_channel_rows_posed(passage, times, opts, names, 1, sink)
    }

    /// [`Self::simulate_channel_rows`] with the pose channels
    /// ([`pose_channels`]) computed only at rows 0, `pose_every`, 2·`pose_every`,
    /// … (the frames of an animation) and NaN in the rows between: the forward
    /// kinematics of every body is then paid per frame, not per row.
    ///
    /// # Errors
    /// As [`Self::simulate_channel_rows`].
    pub fn simulate_channel_rows_posed<'t, E: From<TrolleybusError>>(
        &self,
        passage: &road::Passage,
        times: impl Into<road::Times<'t>>,
        opts: &mbs::ode::Options,
        names: &[&str],
        pose_every: usize,
        sink: impl FnMut(f64, &[f64]) -> Result<(), E>,
    ) -> Result<crate::RunSummary, E> {
        let pose_every = pose_every.max(1);
        let mut row_index = 0usize;
        let sel = select(self.channel_entries(), names, "29-body model")?;
        let model = &self.model;
        let missing = |name: String| TrolleybusError::MissingItem {
            item: "model outputs".to_string(),
            name,
        };
        let ch = |name: String| model.channel_index(&name).ok_or_else(|| missing(name));
        let tyre_slots = model.tyre_names();
        // Per selected channel, the mbs output channel (and tyre slot) it reads.
        let mut sources = Vec::with_capacity(sel.len());
        for (_, q) in &sel {
            let l = &self.layout;
            sources.push(match *q {
                Quantity::TyreForce(i) => ch(format!("tyre.{}", l.tyres[i].name))?,
                Quantity::TyreContact(i) => {
                    let name = format!("tyre.{}", l.tyres[i].name);
                    tyre_slots
                        .iter()
                        .position(|n| *n == name)
                        .ok_or_else(|| missing(name))?
                }
                Quantity::SpringTravel(i) | Quantity::SpringForce(i) => {
                    ch(format!("air_spring.{}", l.springs[i].name))?
                }
                Quantity::DamperRate(i) | Quantity::DamperForce(i) => {
                    ch(format!("damper.{}", l.dampers[i].name))?
                }
                Quantity::BumpStop(i) => ch(format!("bump_stop.{}", l.springs[i].name))?,
                Quantity::ReboundStop(i) => ch(format!("rebound_stop.{}", l.springs[i].name))?,
                _ => 0,
            });
        }
        let point_sel: Vec<usize> = sel
            .iter()
            .filter_map(|(_, q)| match q {
                Quantity::PointAz(i) => Some(*i),
                _ => None,
            })
            .collect();
        let targets: Vec<(&str, [f64; 3])> = point_sel
            .iter()
            .map(|&i| {
                let p = &self.layout.points[i];
                (p.body.as_str(), p.position)
            })
            .collect();
        let mut kin = PointKinematics::new(self, &targets)?;
        let need_qdd = sel.iter().any(|(_, q)| q.needs_accelerations());
        let need_poses = sel.iter().any(|(_, q)| matches!(q, Quantity::Pose(..)));
        let mut poses: Vec<[f64; 6]> = Vec::new();
        let rx = model.coordinate_index("car_body", 3).unwrap_or(0);
        let ry = model.coordinate_index("car_body", 4).unwrap_or(0);

        let mut sys = System::shared(model.clone(), Box::new(passage.clone()))
            .map_err(TrolleybusError::from)?;
        let y0 = self.equilibrium_state();
        let paper0 = self.paper_outputs(&mut sys, &y0)?;
        // Air-spring deflections at static equilibrium, for the travel.
        let eq_out = System::flat_shared(model.clone())
            .evaluate(0.0, &y0)
            .map_err(TrolleybusError::from)?
            .to_vec();
        let n = model.dof();
        let mut qdd = vec![0.0; n];
        let mut az = vec![0.0; point_sel.len()];
        let row = |sys: &mut System, s: &mbs::Sample<'_>, row: &mut Vec<f64>| {
            row.extend(self.paper_row(sys, s.t, s.y, &paper0)?);
            let (q, qd) = s.y.split_at(n);
            if need_qdd {
                // The accelerations the integrator saw: the system's tyres are
                // in their contact state at t.
                sys.accelerations(s.t, q, qd, &mut qdd)?;
            }
            if !point_sel.is_empty() {
                kin.vertical(model, q, qd, &qdd, &mut az);
            }
            if need_poses {
                if row_index.is_multiple_of(pose_every) {
                    poses.clear();
                    for f in sys.body_frames(s.y)? {
                        let (o, a) = (f.origin, bryant_angles(&f.rotation));
                        poses.push([o[0], o[1], o[2], a[0], a[1], a[2]]);
                    }
                } else {
                    poses.iter_mut().for_each(|p| *p = [f64::NAN; 6]);
                }
            }
            row_index += 1;
            let out = s.outputs;
            let mut next_point = 0;
            for ((_, quantity), &src) in sel.iter().zip(&sources) {
                let o = out.get(src).copied().unwrap_or_default();
                row.push(match *quantity {
                    Quantity::PointAz(_) => {
                        next_point += 1;
                        az[next_point - 1]
                    }
                    Quantity::RollAcc => qdd[rx],
                    Quantity::PitchAcc => qdd[ry],
                    // mbs: force up on the wheel.
                    Quantity::TyreForce(_) => o.force,
                    Quantity::TyreContact(_) => {
                        if s.contact.get(src).copied().unwrap_or(true) {
                            1.0
                        } else {
                            0.0
                        }
                    }
                    // mbs spring: deflection = extension L − L_ref, force = tension.
                    Quantity::SpringTravel(_) => {
                        eq_out.get(src).map_or(f64::NAN, |e| e.deflection) - o.deflection
                    }
                    Quantity::SpringForce(_) => -o.force,
                    // mbs joint damper on the rod's slide: rate = extension rate,
                    // force resists extension.
                    Quantity::DamperRate(_) => -o.rate,
                    Quantity::DamperForce(_) => -o.force,
                    // mbs stops: force ≥ 0 pushing back into the range.
                    Quantity::BumpStop(_) => o.force,
                    Quantity::ReboundStop(_) => -o.force,
                    Quantity::Pose(b, k) => poses[b][k],
                });
            }
            Ok(())
        };
        crate::run::stream_rows(self, &mut sys, &y0, times.into(), opts, row, sink)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Variant;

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
