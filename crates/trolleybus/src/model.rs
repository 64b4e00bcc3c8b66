//! The 29-body, 47-DOF trolleybus on `mbs`: assembly, static equilibrium and
//! variants (simulation over a road in [`crate::run`], modes in [`crate::modes`]).
//!
//! Assembly: every body frame sits at the vehicle-frame origin (see
//! [`crate::topology`]), so the data's vehicle-frame points are used unchanged
//! as body-frame marker positions and all joint coordinates are zero in the
//! design position. Elements:
//! - air springs: point-to-point spring (table of tension vs extension, the
//!   mirror image of the data's force vs compression), free of preload, with
//!   reference length = design length; bump and rebound stops as one-sided
//!   distance stops;
//! - dampers: joint damper on the damper rod's prismatic joint (extension rate
//!   = rod sliding up on its axle); the rod's top eye is a bushing to the car body;
//! - tyres: point contact below the wheel centre, radius = loaded radius +
//!   design deflection, force `k1 δ + k2 δ² + c δ̇ ≥ 0`, lift-off by events;
//! - bushings (rod ends, top eyes, ball ends), motor mounts and seat suspension
//!   (joint springs preloaded by the carried weight, so the design position is
//!   their equilibrium), hands on the steering column and the steering gear
//!   (coupling drop arm − column / ratio).
//!
//! Linear variants replace a law by its tangent at the *nonlinear* static
//! equilibrium of this model (air springs: preload −F_eq, stiffness k_eq about
//! the equilibrium length; tyres: stiffness k_eq with the radius shifted so that
//! the force at equilibrium is unchanged), the dampers by the sheet's rule;
//! stops are dropped with linear air springs, lift-off with bilateral tyres.

use std::collections::BTreeMap;

use mbs::{
    BodySpec, CoordinateRef, ElementSpec, EquilibriumOptions, Extrapolation, GROUND, JointSpec,
    Law, MarkerRef, MarkerSpec, Model, ModelSpec, StopTarget, System,
};
use nalgebra::Vector3;

use crate::channels::Layout;
use crate::data::{self as vd, VehicleData};
use crate::elements::{DamperLaw, Linearity, Variant};
use crate::error::TrolleybusError;
pub use crate::run::{Histories, RunSummary};
use crate::seven;
use crate::topology::{JointKind, Topology, topology};

/// Output columns always present, in this order: the 7-DOF coordinates.
pub const PAPER_OUTPUTS: [&str; 7] = ["phi", "theta", "z", "z1", "z2", "z3", "phi3"];
/// Units of [`PAPER_OUTPUTS`].
pub const PAPER_UNITS: [&str; 7] = ["rad", "rad", "m", "m", "m", "m", "rad"];

/// Largest displacement (m) of the body or an axle from static equilibrium that a
/// run may report ([`TrolleybusError::OutsideEnvelope`] beyond): 1 m, several times
/// any suspension travel or tyre deflection of a road vehicle; a run that gets
/// there has left the vehicle's range of motion (a bump higher than the wheels).
pub const ENVELOPE_DISPLACEMENT: f64 = 1.0;
/// Largest roll or pitch (rad) of the body or an axle, ≈ 29°: far past the tilt at
/// which a bus rolls over, and where the small-angle road contact loses meaning.
pub const ENVELOPE_ROTATION: f64 = 0.5;

/// Per-element values at the linearisation point of a linear variant.
#[derive(Debug, Clone, PartialEq, Default)]
struct EqValues {
    /// Air spring name → (compression m, force N, tangent N/m).
    springs: BTreeMap<String, (f64, f64, f64)>,
    /// Tyre name → (deflection m, force N, tangent N/m).
    tyres: BTreeMap<String, (f64, f64, f64)>,
}

/// Static equilibrium of the 47-DOF model.
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// Joint coordinates (m, rad), [`Trolleybus::coordinate_names`] order.
    pub q: Vec<f64>,
    /// Largest generalised-force residual (N, N·m).
    pub residual: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// Tyre name, deflection (m), force (N), in the workspace tyre order.
    pub tyres: Vec<(String, f64, f64)>,
    /// Air spring name, compression from design height (m), force (N, pushing apart).
    pub air_springs: Vec<(String, f64, f64)>,
    /// Front axle load (kg) = front tyre forces / g.
    pub front_axle_load: f64,
    /// Rear axle load (kg).
    pub rear_axle_load: f64,
}

impl Equilibrium {
    /// Sum of all tyre forces (N).
    #[must_use]
    pub fn tyre_force_sum(&self) -> f64 {
        self.tyres.iter().map(|t| t.2).sum()
    }
}

/// The assembled vehicle.
#[derive(Debug, Clone)]
pub struct Trolleybus {
    variant: Variant,
    /// Shared by every run's `System` (never copied per run).
    pub(crate) model: std::sync::Arc<Model>,
    pub(crate) topology: Topology,
    pub(crate) equilibrium: Equilibrium,
    /// Sprung CoG (vehicle frame) where z is measured.
    sprung_cog: [f64; 3],
    pub(crate) tyre_names: Vec<String>,
    pub(crate) spring_names: Vec<String>,
    pub(crate) damper_names: Vec<String>,
    /// Unrestrained coordinates, held in statics, left out of the modes.
    pub(crate) spin_coordinates: Vec<usize>,
    /// Where the output channels' points are and what the 7-DOF elements carry at rest.
    pub(crate) layout: Layout,
}

fn marker(name: &str, p: Vector3<f64>) -> MarkerSpec {
    MarkerSpec::new(name, [p.x, p.y, p.z])
}

fn mref(body: &str, m: &str) -> MarkerRef {
    MarkerRef::new(body, m)
}

fn table_law(t: &vd::TableData, mirror: bool) -> Law {
    let interp = t.interpolation;
    if mirror {
        // y(x) → −y(−x): force vs compression becomes tension vs extension.
        let x: Vec<f64> = t.x.iter().rev().map(|v| -v).collect();
        let y: Vec<f64> = t.f.iter().rev().map(|v| -v).collect();
        Law::table(x, y, interp, Extrapolation::Linear)
    } else {
        Law::table(t.x.clone(), t.f.clone(), interp, Extrapolation::Linear)
    }
}

/// Builds the `mbs` model description for a linearity and, for linear laws,
/// the equilibrium values to linearise about.
fn model_spec(
    data: &VehicleData,
    topo: &Topology,
    lin: Linearity,
    eq: &EqValues,
    sprung_cog: [f64; 3],
) -> Result<ModelSpec, TrolleybusError> {
    let g = data.gravity;
    // Markers per body.
    let mut markers: BTreeMap<String, Vec<MarkerSpec>> = BTreeMap::new();
    let mut add = |body: &str, m: MarkerSpec| markers.entry(body.to_string()).or_default().push(m);
    for j in &topo.joints {
        add(&j.child, marker("joint", j.point));
        if let Some(p) = &j.parent {
            add(p, marker(&format!("joint.{}", j.child), j.point));
        }
    }
    add("car_body", marker("sprung_cog", Vector3::from(sprung_cog)));
    for (list, items) in [("air_spring", &data.air_springs), ("damper", &data.dampers)] {
        for e in items {
            add(
                &e.upper_body,
                marker(&format!("{list}.{}.upper", e.name), Vector3::from(e.upper)),
            );
            add(
                &e.lower_body,
                marker(&format!("{list}.{}.lower", e.name), Vector3::from(e.lower)),
            );
        }
    }
    for b in &data.bushings {
        add(
            &b.body_a,
            marker(&format!("bushing.{}", b.name), Vector3::from(b.point)),
        );
        add(
            &b.body_b,
            marker(&format!("bushing.{}", b.name), Vector3::from(b.point)),
        );
    }
    for t in &data.tyres {
        let c = data.body("tyres", &t.wheel)?.centre_of_mass();
        add(&t.wheel, marker("centre", c));
    }
    // Rear axle roll gauge points at the outer wheel centres' height, ±1 m.
    let axle = data.body("topology", "rear_axle")?.centre_of_mass();
    add(
        "rear_axle",
        marker("roll.left", axle + Vector3::new(0.0, 1.0, 0.0)),
    );
    add(
        "rear_axle",
        marker("roll.right", axle - Vector3::new(0.0, 1.0, 0.0)),
    );
    add("rear_axle", marker("centre", axle));

    let mut spec = ModelSpec {
        name: data.name.clone(),
        gravity: [0.0, 0.0, -g],
        ..ModelSpec::default()
    };
    for j in &topo.joints {
        let b = data.body("topology", &j.child)?;
        let c = b.centre_of_mass();
        let it = b.inertia_tensor();
        let mut inertia = [[0.0; 3]; 3];
        for r in 0..3 {
            for k in 0..3 {
                inertia[r][k] = it[(r, k)];
            }
        }
        let mut body = BodySpec::new(&j.child, b.mass, [c.x, c.y, c.z], [1.0; 3]).inertia(inertia);
        body.markers = markers.remove(&j.child).unwrap_or_default();
        spec.bodies.push(body);
        let parent = j.parent.as_deref().unwrap_or(GROUND);
        let parent_marker = format!("joint.{}", j.child);
        if j.parent.is_none() {
            spec.ground_markers.push(marker(&parent_marker, j.point));
        }
        spec.joints.push(
            JointSpec::new(&j.child, j.kind.to_mbs(), parent, &j.child)
                .frames(Some(&parent_marker), Some("joint")),
        );
    }
    // Air springs and stops.
    let stops = &data.air_spring_stops;
    for e in &data.air_springs {
        let item = format!("air_springs[{}]", e.name);
        let t = data.table(&item, &e.table)?;
        let l0 = e.length();
        let a = mref(&e.upper_body, &format!("air_spring.{}.upper", e.name));
        let b = mref(&e.lower_body, &format!("air_spring.{}.lower", e.name));
        let (reference_length, preload, spring) = if lin.air_springs {
            let &(x_eq, f_eq, k_eq) = eq.springs.get(&e.name).ok_or_else(|| missing_eq(&item))?;
            (l0 - x_eq, -f_eq, Law::linear(k_eq))
        } else {
            (l0, 0.0, table_law(t, true))
        };
        spec.elements.push(ElementSpec::SpringDamper {
            name: format!("air_spring.{}", e.name),
            a: a.clone(),
            b: b.clone(),
            reference_length: Some(reference_length),
            preload,
            spring,
            damper: Law::Zero,
        });
        if !lin.air_springs {
            spec.elements.push(ElementSpec::Stop {
                name: format!("bump_stop.{}", e.name),
                target: StopTarget::Distance {
                    a: a.clone(),
                    b: b.clone(),
                },
                lower: Some(l0 - stops.bump_at),
                upper: None,
                law: Law::Polynomial {
                    coefficients: vec![stops.bump_k1, stops.bump_k2],
                },
                damping: 0.0,
            });
            spec.elements.push(ElementSpec::Stop {
                name: format!("rebound_stop.{}", e.name),
                target: StopTarget::Distance { a, b },
                lower: None,
                upper: Some(l0 + stops.rebound_at),
                law: Law::linear(stops.rebound_k),
                damping: 0.0,
            });
        }
    }
    // Dampers on the rods' prismatic joints.
    for e in &data.dampers {
        let item = format!("dampers[{}]", e.name);
        let t = data.table(&item, &e.table)?;
        let rod = e.rod.clone().ok_or_else(|| TrolleybusError::MissingItem {
            item: item.clone(),
            name: "rod".to_string(),
        })?;
        let damper = if lin.dampers {
            Law::linear(DamperLaw::new(t).linear_coefficient())
        } else {
            table_law(t, false)
        };
        spec.elements.push(ElementSpec::JointSpringDamper {
            name: format!("damper.{}", e.name),
            coordinate: CoordinateRef::new(&rod, 0),
            reference: 0.0,
            preload: 0.0,
            spring: Law::Zero,
            damper,
        });
    }
    // Bushings.
    for b in &data.bushings {
        let m = format!("bushing.{}", b.name);
        let mask = if b.axial_only {
            [0.0, 0.0, 1.0]
        } else {
            [1.0; 3]
        };
        spec.elements.push(ElementSpec::Bushing {
            name: m.clone(),
            a: mref(&b.body_b, &m),
            b: mref(&b.body_a, &m),
            stiffness: mask.map(|s| s * b.stiffness),
            damping: mask.map(|s| s * b.damping),
            rotational_stiffness: [0.0; 3],
            rotational_damping: [0.0; 3],
        });
    }
    // Mounts on prismatic joints, preloaded by the weight they carry.
    for (name, m) in &data.mounts {
        let body = data.body(&format!("mounts.{name}"), name)?;
        spec.elements.push(ElementSpec::JointSpringDamper {
            name: format!("mount.{name}"),
            coordinate: CoordinateRef::new(name, 0),
            reference: 0.0,
            preload: -body.mass * g,
            spring: Law::linear(m.stiffness),
            damper: Law::linear(m.damping),
        });
    }
    // Steering.
    let st = &data.steering;
    spec.elements.push(ElementSpec::JointSpringDamper {
        name: "steering.hands".to_string(),
        coordinate: CoordinateRef::new("steering_column", 0),
        reference: 0.0,
        preload: 0.0,
        spring: Law::linear(st.hands_stiffness),
        damper: Law::linear(st.hands_damping),
    });
    spec.elements.push(ElementSpec::Coupling {
        name: "steering.gear".to_string(),
        a: CoordinateRef::new("drop_arm", 0),
        b: CoordinateRef::new("steering_column", 0),
        ratio: 1.0 / st.gear_ratio,
        stiffness: st.gear_stiffness,
        damping: 0.0,
    });
    // Tyres.
    for t in &data.tyres {
        let m = data.tyre_model(t)?;
        let radius = m.loaded_radius + m.static_deflection;
        let (radius, stiffness) = if lin.tyre_stiffness {
            let &(d_eq, f_eq, k_eq) = eq
                .tyres
                .get(&t.name)
                .ok_or_else(|| missing_eq(&format!("tyres[{}]", t.name)))?;
            // k_eq·δ' with δ' = δ + (F_eq/k_eq − δ_eq): the same force at equilibrium.
            (radius + f_eq / k_eq - d_eq, Law::linear(k_eq))
        } else {
            (
                radius,
                Law::Polynomial {
                    coefficients: vec![m.k1, m.k2],
                },
            )
        };
        spec.elements.push(ElementSpec::Tyre {
            name: format!("tyre.{}", t.name),
            wheel: mref(&t.wheel, "centre"),
            radius,
            stiffness,
            damping: m.damping,
            road_tyre: t.name.clone(),
            lift_off: !lin.bilateral_tyres,
        });
    }
    Ok(spec)
}

/// The `mbs` description of the nonlinear vehicle (for export or inspection).
///
/// # Errors
/// Data or topology errors.
pub fn nonlinear_spec(data: &VehicleData) -> Result<ModelSpec, TrolleybusError> {
    let topo = topology(data)?;
    let cog = seven::derive(data)?.sprung_cog();
    model_spec(data, &topo, Linearity::default(), &EqValues::default(), cog)
}

fn missing_eq(item: &str) -> TrolleybusError {
    TrolleybusError::MissingItem {
        item: item.to_string(),
        name: "its value at the nonlinear static equilibrium".to_string(),
    }
}

/// Relative tolerance of the 47-DOF static equilibrium on the generalised
/// forces: 1e-11 × total weight (≈ 1e-6 N), two decades below the 1e-9 the
/// tyre-force balance is checked to; Newton on exact forces reaches it.
const STATICS_RTOL: f64 = 1e-11;

impl Trolleybus {
    /// Assembles the vehicle, finds its static equilibrium and, for a linear
    /// variant, linearises the chosen laws about the nonlinear equilibrium.
    ///
    /// # Errors
    /// Data, topology or `mbs` errors (model check, non-converging equilibrium).
    pub fn build(data: &VehicleData, variant: Variant) -> Result<Trolleybus, TrolleybusError> {
        data.validate()?;
        let topo = topology(data)?;
        let derivation = seven::derive(data)?;
        let sprung_cog = derivation.sprung_cog();
        let layout = Layout::from_derivation(data, &derivation)?;
        let nl = Self::assemble(
            data,
            &topo,
            Linearity::default(),
            &EqValues::default(),
            sprung_cog,
            Variant::Nonlinear,
            layout.clone(),
        )?;
        if variant == Variant::Nonlinear {
            return Ok(nl);
        }
        // Linearisation point: the nonlinear equilibrium.
        let mut eqv = EqValues::default();
        let springs = data.air_springs.iter().zip(&nl.equilibrium.air_springs);
        for (e, (_, x, f)) in springs {
            let t = data.table("air_springs", &e.table)?;
            let law = crate::elements::AirSpringLaw::new(t, &data.air_spring_stops);
            let (_, k) = law.force(*x);
            eqv.springs.insert(e.name.clone(), (*x, *f, k));
        }
        for (t, (_, d, f)) in data.tyres.iter().zip(&nl.equilibrium.tyres) {
            let law = crate::elements::TyreLaw::new(data.tyre_model(t)?);
            let (_, k) = law.elastic(*d);
            eqv.tyres.insert(t.name.clone(), (*d, *f, k));
        }
        Self::assemble(
            data,
            &topo,
            variant.linearity(),
            &eqv,
            sprung_cog,
            variant,
            layout,
        )
    }

    fn assemble(
        data: &VehicleData,
        topo: &Topology,
        lin: Linearity,
        eqv: &EqValues,
        sprung_cog: [f64; 3],
        variant: Variant,
        layout: Layout,
    ) -> Result<Trolleybus, TrolleybusError> {
        let spec = model_spec(data, topo, lin, eqv, sprung_cog)?;
        let model = Model::from_spec(spec)?;
        // Unrestrained coordinates have no stiffness and are held in statics and
        // left out of the modes: the car body's longitudinal, lateral and yaw
        // motion (the tyres carry vertical forces only, the passage prescribes the
        // forward motion), the wheels' spins and the two ball-jointed rods' spins
        // about their own axes.
        let mut spin = Vec::new();
        for j in &topo.joints {
            let ks: &[usize] = match (j.kind, j.child.as_str()) {
                (JointKind::Bunc, "car_body") => &[0, 1, 5],
                (JointKind::Rev2, c) if c.contains("wheel") => &[0],
                (JointKind::Bsph, "drag_link") => &[0],
                (JointKind::Bsph, "tie_rod") => &[1],
                _ => &[],
            };
            for &k in ks {
                if let Some(i) = model.coordinate_index(&j.child, k) {
                    spin.push(i);
                }
            }
        }
        let mut sys = System::flat(model.clone());
        let weight = model.total_mass() * data.gravity;
        let opts = EquilibriumOptions {
            tolerance: Some(STATICS_RTOL * weight),
            fixed: spin.clone(),
            max_iterations: 200,
            ..EquilibriumOptions::default()
        };
        let q0 = model.q0().to_vec();
        let eq = mbs::static_equilibrium(&mut sys, &q0, &opts)?;
        let y = eq.state();
        let out = sys.evaluate(0.0, &y)?.to_vec();
        let ch = |name: &str| -> Result<mbs::Channel, TrolleybusError> {
            model
                .channel_index(name)
                .and_then(|i| out.get(i).copied())
                .ok_or_else(|| TrolleybusError::MissingItem {
                    item: "model outputs".to_string(),
                    name: name.to_string(),
                })
        };
        let mut tyres = Vec::new();
        for t in &data.tyres {
            let c = ch(&format!("tyre.{}", t.name))?;
            // Deflection of the data's tyre law (radius = loaded + design deflection),
            // also for the linear tyre, whose radius is shifted.
            let m = data.tyre_model(t)?;
            let wheel_z = sys.marker_position(&t.wheel, Some("centre"), &y)?[2];
            let d = m.loaded_radius + m.static_deflection - wheel_z;
            let _ = c.deflection;
            tyres.push((t.name.clone(), d, c.force));
        }
        let mut air_springs = Vec::new();
        for e in &data.air_springs {
            let c = ch(&format!("air_spring.{}", e.name))?;
            let l0 = e.length();
            let pu = sys.marker_position(
                &e.upper_body,
                Some(&format!("air_spring.{}.upper", e.name)),
                &y,
            )?;
            let pl = sys.marker_position(
                &e.lower_body,
                Some(&format!("air_spring.{}.lower", e.name)),
                &y,
            )?;
            let l = (Vector3::from(pu) - Vector3::from(pl)).norm();
            air_springs.push((e.name.clone(), l0 - l, -c.force));
        }
        let front: f64 = tyres
            .iter()
            .zip(&data.tyres)
            .filter(|(_, t)| t.wheel.starts_with("front"))
            .map(|(v, _)| v.2)
            .sum();
        let total: f64 = tyres.iter().map(|t| t.2).sum();
        let g = data.gravity;
        let equilibrium = Equilibrium {
            q: eq.q.clone(),
            residual: eq.residual,
            iterations: eq.iterations,
            tyres,
            air_springs,
            front_axle_load: front / g,
            rear_axle_load: (total - front) / g,
        };
        Ok(Trolleybus {
            variant,
            model: std::sync::Arc::new(model),
            topology: topo.clone(),
            equilibrium,
            sprung_cog,
            tyre_names: data.tyres.iter().map(|t| t.name.clone()).collect(),
            spring_names: data.air_springs.iter().map(|e| e.name.clone()).collect(),
            damper_names: data.dampers.iter().map(|e| e.name.clone()).collect(),
            spin_coordinates: spin,
            layout,
        })
    }

    /// The point of the car body (vehicle frame, design position, m) where `z` is
    /// measured: the lumped sprung mass's centre of mass.
    #[must_use]
    pub fn sprung_cog(&self) -> [f64; 3] {
        self.sprung_cog
    }

    /// The variant.
    #[must_use]
    pub fn variant(&self) -> Variant {
        self.variant
    }

    /// The `mbs` model.
    #[must_use]
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The kinematic tree.
    #[must_use]
    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// The static equilibrium.
    #[must_use]
    pub fn equilibrium(&self) -> &Equilibrium {
        &self.equilibrium
    }

    /// Joint coordinate names (47).
    #[must_use]
    pub fn coordinate_names(&self) -> &[String] {
        self.model.coordinate_names()
    }

    /// Tyre names in the workspace order.
    #[must_use]
    pub fn tyre_names(&self) -> &[String] {
        &self.tyre_names
    }

    /// The road tyres of this vehicle for `road::Passage::new`: offset behind the
    /// front axle (m) and lateral position (m, + left), in the workspace order.
    #[must_use]
    pub fn road_tyres(&self) -> Vec<road::Tyre> {
        let mut sys = System::flat_shared(self.model.clone());
        let y = self.equilibrium_state();
        let pos: Vec<[f64; 3]> = self
            .tyre_names
            .iter()
            .map(|n| {
                let e = self
                    .model
                    .spec()
                    .elements
                    .iter()
                    .find(|e| e.name() == format!("tyre.{n}"));
                match e {
                    Some(ElementSpec::Tyre { wheel, .. }) => sys
                        .marker_position(&wheel.body, wheel.marker.as_deref(), &y)
                        .unwrap_or([0.0; 3]),
                    _ => [0.0; 3],
                }
            })
            .collect();
        let x_front = pos.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max);
        self.tyre_names
            .iter()
            .zip(&pos)
            .map(|(n, p)| road::Tyre {
                name: n.clone(),
                offset: x_front - p[0],
                y: p[1],
            })
            .collect()
    }

    /// State `[q, q̇ = 0]` at static equilibrium.
    #[must_use]
    pub fn equilibrium_state(&self) -> Vec<f64> {
        let mut y = self.equilibrium.q.clone();
        y.extend(std::iter::repeat_n(0.0, y.len()));
        y
    }
}
