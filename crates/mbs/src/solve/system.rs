//! A model on a road, ready for time integration: the right-hand side
//! `y' = f(t, y)` with `y = [q, q̇, z]` (z: the element states, see
//! [`crate::elements`]; empty for most models), the generalised forces and
//! the element outputs.
//!
//! A [`System`] joins the immutable, shareable model (`Arc<Model>`), the
//! road, the per-thread evaluation data ([`Workspace`]: kinematics, forces,
//! factorisation, outputs) and the hybrid state (each tyre's contact flag).
//! Per evaluation: kinematics; every force element ([`crate::elements`])
//! adds spatial forces to its bodies (point forces `p × F`, moments) or
//! generalised forces to its coordinates; then q̈ by the articulated-body
//! algorithm ([`System::accelerations`]).
//!
//! Tyre contact is a mode per tyre. In contact the force is
//! `max(0, stiffness(δ) + c δ̇)` (continuous as the tyre unloads); airborne it is
//! zero. The event function of each tyre is its deflection δ, so the integrator
//! locates lift-off (δ falling through 0) and touchdown (δ rising through 0) and
//! [`System::on_tyre_event`] switches the mode there, keeping the right-hand
//! side smooth within each integration step ([`crate::solve::simulate`]).
//! How an evaluation treats contact and the road is an [`Evaluation`]: the
//! system's own settings for integration, [`Evaluation::STATIC`] (state-based
//! contact on a flat road) for the static analyses.

use std::sync::Arc;

use crate::dynamics::Workspace;
use crate::dynamics::spatial::V3;
use crate::elements::{ElementKind, Inputs, Loads, Row};
use crate::error::{MbsError, Result};
use crate::model::{Model, NONE};
use crate::road_input::{FlatRoad, RoadInput};

pub use crate::elements::{Channel, ContactMode};

/// How one evaluation treats tyre contact and the road: passed to the
/// `*_with` evaluations instead of switching the system's modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Evaluation {
    /// Event-switched or state-based tyre contact.
    pub contact: ContactMode,
    /// Take the road as flat (h = ḣ = 0).
    pub flat_road: bool,
}

impl Evaluation {
    /// Static analyses: contact from the state, flat road.
    pub const STATIC: Evaluation = Evaluation {
        contact: ContactMode::State,
        flat_road: true,
    };
}

/// Scratch of the element Jacobian ([`crate::jacobian`]).
#[derive(Debug, Clone)]
pub(crate) struct JacobianScratch {
    pub col: Vec<f64>,
    pub kq: nalgebra::DMatrix<f64>,
    pub cv: nalgebra::DMatrix<f64>,
    pub qz: nalgebra::DMatrix<f64>,
    pub zq: nalgebra::DMatrix<f64>,
    pub zz: nalgebra::DMatrix<f64>,
    pub row: Row,
}

/// The pose of a body's frame in the world frame ([`System::body_frames`]): a
/// point with body coordinates p is at `origin + rotation · p`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyFrame {
    /// The frame's origin (m, world frame).
    pub origin: [f64; 3],
    /// Rotation matrix R, body → world, row-major: `rotation[i][j]` = R_ij.
    pub rotation: [[f64; 3]; 3],
}

/// A model coupled to a road input, with its evaluation data and contact state.
#[derive(Debug)]
pub struct System {
    pub(crate) model: Arc<Model>,
    road: Box<dyn RoadInput>,
    road_index: Vec<usize>,
    pub(crate) ws: Workspace,
    /// Hybrid state: the contact flag of every tyre (slot order).
    pub(crate) contact: Vec<bool>,
    mode: ContactMode,
    tau: Vec<f64>,
    /// Rates ż of the element states at the last evaluation.
    zdot: Vec<f64>,
    pub(crate) out: Vec<Channel>,
    flat: bool,
    pub(crate) lifts: Vec<bool>,
    pub(crate) jacobian_kind: crate::jacobian::JacobianKind,
    pub(crate) jac: JacobianScratch,
}

impl System {
    /// Couples `model` with `road`; every tyre's `road_tyre` must be known to the road.
    pub fn new(model: Model, road: impl RoadInput + 'static) -> Result<System> {
        System::shared(Arc::new(model), Box::new(road))
    }

    /// As [`System::new`] with a boxed road.
    pub fn new_boxed(model: Model, road: Box<dyn RoadInput>) -> Result<System> {
        System::shared(Arc::new(model), road)
    }

    /// As [`System::new`] with a shared model: one compiled model, one system
    /// (data and contact state) per thread or run.
    pub fn shared(model: Arc<Model>, road: Box<dyn RoadInput>) -> Result<System> {
        let mut road_index = Vec::with_capacity(model.tyres.len());
        for &e in &model.tyres {
            if let ElementKind::Tyre(t) = &model.elements[e].kind {
                let i = road
                    .tyre_index(&t.road_tyre)
                    .ok_or_else(|| MbsError::UnknownName {
                        path: format!("elements[`{}`].road_tyre", model.elements[e].name),
                        kind: "road tyre".into(),
                        name: t.road_tyre.clone(),
                    })?;
                road_index.push(i);
            }
        }
        let lifts = model
            .tyres
            .iter()
            .map(|&e| matches!(&model.elements[e].kind, ElementKind::Tyre(t) if t.lift_off))
            .collect();
        let ws = Workspace::new(&model);
        let n = model.dof();
        let nt = model.tyres.len();
        let nc = model.channel_names.len();
        let m = model.n_states();
        Ok(System {
            model,
            road,
            road_index,
            ws,
            contact: vec![true; nt],
            mode: ContactMode::Events,
            tau: vec![0.0; n],
            zdot: vec![0.0; m],
            out: vec![Channel::default(); nc],
            flat: false,
            lifts,
            jacobian_kind: crate::jacobian::JacobianKind::default(),
            jac: JacobianScratch {
                col: vec![0.0; n],
                kq: nalgebra::DMatrix::zeros(n, n),
                cv: nalgebra::DMatrix::zeros(n, n),
                qz: nalgebra::DMatrix::zeros(n, m),
                zq: nalgebra::DMatrix::zeros(m, n),
                zz: nalgebra::DMatrix::zeros(m, m),
                row: Row::new(n),
            },
        })
    }

    /// The model on a flat road (height 0 under every tyre).
    pub fn flat(model: Model) -> System {
        // FlatRoad accepts every tyre name, so this cannot fail.
        match System::new(model, FlatRoad) {
            Ok(s) => s,
            Err(_) => unreachable!("FlatRoad knows every tyre"),
        }
    }

    /// [`System::flat`] with a shared model (no copy of it).
    pub fn flat_shared(model: Arc<Model>) -> System {
        // FlatRoad accepts every tyre name, so this cannot fail.
        match System::shared(model, Box::new(FlatRoad)) {
            Ok(s) => s,
            Err(_) => unreachable!("FlatRoad knows every tyre"),
        }
    }

    /// The shared model.
    pub fn shared_model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The road input.
    pub fn road(&self) -> &dyn RoadInput {
        self.road.as_ref()
    }

    /// Number of coordinates n.
    pub fn dof(&self) -> usize {
        self.model.dof()
    }

    /// State dimension `2n + m` of `y = [q, q̇, z]` (m element states,
    /// [`Model::n_states`]).
    pub fn dim(&self) -> usize {
        self.model.state_dim()
    }

    /// Rates ż of the element states at the last evaluation (empty for a
    /// model without element states).
    pub fn state_rates(&self) -> &[f64] {
        &self.zdot
    }

    /// The element states at which they do not change with the model at
    /// rest at q (a Maxwell damper relaxed: no force), the z of a static
    /// equilibrium.
    ///
    /// # Errors
    /// A wrong length of q.
    pub fn state_equilibrium(&mut self, q: &[f64]) -> Result<Vec<f64>> {
        let n = self.dof();
        self.check_len("q", q, n)?;
        let zero = vec![0.0; n];
        self.ws.kinematics(&self.model, q, &zero);
        let mut z = vec![0.0; self.model.n_states()];
        for el in &self.model.elements {
            let m = el.kind.n_states();
            el.kind
                .state_equilibrium(&self.ws, &mut z[el.state..el.state + m]);
        }
        Ok(z)
    }

    /// The workspace of the last evaluation (body poses, velocities, energies).
    pub fn workspace(&self) -> &Workspace {
        &self.ws
    }

    /// Current contact flags of the tyres (event order).
    pub fn contact(&self) -> &[bool] {
        &self.contact
    }

    /// Sets the contact flags.
    pub fn set_contact(&mut self, contact: &[bool]) {
        self.contact.copy_from_slice(contact);
    }

    /// Chooses event-switched or state-based tyre contact.
    pub fn set_contact_mode(&mut self, mode: ContactMode) {
        self.mode = mode;
    }

    /// Chooses how the state Jacobian is computed for implicit integration.
    pub fn set_jacobian_kind(&mut self, kind: crate::jacobian::JacobianKind) {
        self.jacobian_kind = kind;
    }

    /// The Jacobian kind in use.
    pub fn jacobian_kind(&self) -> crate::jacobian::JacobianKind {
        self.jacobian_kind
    }

    /// The contact treatment in use.
    pub fn contact_mode(&self) -> ContactMode {
        self.mode
    }

    /// When true the road is taken as flat (h = ḣ = 0), as in static analyses.
    pub fn set_flat_road(&mut self, flat: bool) {
        self.flat = flat;
    }

    /// Road breakpoints (s), sorted.
    pub fn breakpoints(&self) -> Vec<f64> {
        if self.flat {
            Vec::new()
        } else {
            self.road.breakpoints()
        }
    }

    pub(crate) fn road_height(&self, slot: usize, t: f64) -> (f64, f64) {
        if self.flat {
            (0.0, 0.0)
        } else {
            self.road.height(self.road_index[slot], t)
        }
    }

    pub(crate) fn check_len(&self, what: &str, v: &[f64], expected: usize) -> Result<()> {
        if v.len() == expected {
            Ok(())
        } else {
            Err(MbsError::Dimension {
                what: what.into(),
                expected,
                got: v.len(),
            })
        }
    }

    /// Checks the lengths of q, q̇, z and an output of length n (`name`).
    fn check_inputs(
        &self,
        q: &[f64],
        qd: &[f64],
        z: Option<&[f64]>,
        (name, out): (&str, &[f64]),
    ) -> Result<()> {
        let n = self.dof();
        self.check_len("q", q, n)?;
        self.check_len("qd", qd, n)?;
        self.check_len(name, out, n)?;
        if let Some(z) = z {
            self.check_len("z", z, self.model.n_states())?;
        }
        Ok(())
    }

    /// The evaluation settings of the system itself (its contact mode and road).
    pub fn evaluation(&self) -> Evaluation {
        Evaluation {
            contact: self.mode,
            flat_road: self.flat,
        }
    }

    /// Kinematics and force elements at (t, q, q̇, z): fills the workspace's
    /// external forces, the applied generalised forces, the element-state
    /// rates and the outputs; `z = None`: every element state at its
    /// equilibrium (the static analyses). With `articulated`, the
    /// kinematics also start the articulated-body recursion
    /// ([`Workspace::kinematics_articulated`]).
    pub(crate) fn forces(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        z: Option<&[f64]>,
        articulated: bool,
        ev: Evaluation,
    ) -> Result<()> {
        let model = &*self.model;
        if articulated {
            self.ws.kinematics_articulated(model, q, qd);
        } else {
            self.ws.kinematics(model, q, qd);
        }
        self.tau.fill(0.0);
        let inp = Inputs {
            t,
            q,
            qd,
            road: if ev.flat_road {
                None
            } else {
                Some((self.road.as_ref(), &self.road_index))
            },
            contact: &self.contact,
            mode: ev.contact,
            z,
        };
        let mut loads = Loads {
            ws: &mut self.ws,
            tau: &mut self.tau,
            out: &mut self.out,
            zdot: &mut self.zdot,
        };
        for el in &model.elements {
            el.force(&inp, &mut loads)?;
        }
        Ok(())
    }

    /// Accelerations q̈ at (t, q, q̇) with all force elements, the element
    /// states (if the model has any) at their equilibrium;
    /// [`System::accelerations_with_states`] takes them from the caller.
    ///
    /// By the articulated-body algorithm (O(n), no mass matrix). The
    /// element Jacobian takes the route through the factorised mass matrix
    /// instead, as [`System::mass_matrix`] would; both agree to round-off.
    pub fn accelerations(&mut self, t: f64, q: &[f64], qd: &[f64], qdd: &mut [f64]) -> Result<()> {
        self.accelerations_with_states(t, q, qd, None, qdd)
    }

    /// [`System::accelerations`] with the element states z (length
    /// [`Model::n_states`]; `None`: at their equilibrium); their rates are
    /// then [`System::state_rates`].
    pub fn accelerations_with_states(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        z: Option<&[f64]>,
        qdd: &mut [f64],
    ) -> Result<()> {
        self.check_inputs(q, qd, z, ("qdd", qdd))?;
        self.forces(t, q, qd, z, true, self.evaluation())?;
        if let Err(k) = self.ws.articulated(&self.model, &self.tau, qdd) {
            return Err(self.singular(k, t));
        }
        self.check_accelerations(t, qdd)
    }

    /// [`System::accelerations`] through the mass matrix: `H q̈ = τ − C` by
    /// RNEA, CRBA and the sparse factorisation, which stays in the workspace
    /// for further solves with H (the element Jacobian). Equal to the
    /// articulated-body route to round-off.
    pub(crate) fn accelerations_factored(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        z: Option<&[f64]>,
        qdd: &mut [f64],
        ev: Evaluation,
    ) -> Result<()> {
        let n = self.dof();
        self.check_len("q", q, n)?;
        self.check_len("qd", qd, n)?;
        self.check_len("qdd", qdd, n)?;
        self.forces(t, q, qd, z, false, ev)?;
        self.ws.rnea(&self.model, None, qdd);
        for k in 0..n {
            qdd[k] = self.tau[k] - qdd[k];
        }
        // No clearing needed: CRBA writes every ancestor pair, and the
        // factorisation and solves read nothing else.
        self.ws.crba(&self.model);
        if let Err(k) = self.ws.factor(&self.model) {
            return Err(self.singular(k, t));
        }
        self.ws.solve(&self.model, qdd);
        self.check_accelerations(t, qdd)
    }

    fn singular(&self, k: usize, t: f64) -> MbsError {
        MbsError::SingularMassMatrix {
            coordinate: self.model.coordinate_names[k].clone(),
            time: t,
        }
    }

    fn check_accelerations(&self, t: f64, qdd: &[f64]) -> Result<()> {
        if let Some(k) = qdd.iter().position(|v| !v.is_finite()) {
            return Err(MbsError::NonFinite {
                what: format!(
                    "acceleration of coordinate {}",
                    self.model.coordinate_names[k]
                ),
                time: t,
            });
        }
        Ok(())
    }

    /// The right-hand side `dy = [q̇, q̈, ż]` of `y = [q, q̇, z]`.
    pub fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<()> {
        let n = self.dof();
        let dim = self.dim();
        self.check_len("y", y, dim)?;
        self.check_len("dy", dy, dim)?;
        if let Some(k) = y.iter().position(|v| !v.is_finite()) {
            return Err(MbsError::NonFinite {
                what: format!("state component {k}"),
                time: t,
            });
        }
        let (q, rest) = y.split_at(n);
        let (qd, z) = rest.split_at(n);
        let (dq, drest) = dy.split_at_mut(n);
        let (dqd, dz) = drest.split_at_mut(n);
        dq.copy_from_slice(qd);
        self.forces(t, q, qd, Some(z), true, self.evaluation())?;
        if let Err(k) = self.ws.articulated(&self.model, &self.tau, dqd) {
            return Err(self.singular(k, t));
        }
        dz.copy_from_slice(&self.zdot);
        self.check_accelerations(t, dqd)
    }

    /// Generalised forces `Q(q, q̇) = τ_elements − C(q, q̇)` (everything but the
    /// inertial term H q̈), so that `H q̈ = Q`. Static equilibrium is `Q(q, 0) = 0`.
    pub fn generalized_forces(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        self.generalized_forces_with(t, q, qd, out, self.evaluation())
    }

    /// [`System::generalized_forces`] with the contact treatment and road of
    /// `ev` instead of the system's own (the static analyses pass
    /// [`Evaluation::STATIC`]).
    pub fn generalized_forces_with(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        out: &mut [f64],
        ev: Evaluation,
    ) -> Result<()> {
        self.generalized_forces_with_states(t, q, qd, None, out, ev)
    }

    /// [`System::generalized_forces_with`] at the element states z
    /// (`None`: at their equilibrium, as in the static analyses); their rates
    /// are then [`System::state_rates`].
    pub fn generalized_forces_with_states(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        z: Option<&[f64]>,
        out: &mut [f64],
        ev: Evaluation,
    ) -> Result<()> {
        self.check_inputs(q, qd, z, ("out", out))?;
        let n = self.dof();
        self.forces(t, q, qd, z, false, ev)?;
        self.ws.rnea(&self.model, None, out);
        for k in 0..n {
            out[k] = self.tau[k] - out[k];
        }
        Ok(())
    }

    /// Mass matrix H(q).
    pub fn mass_matrix(&mut self, q: &[f64]) -> nalgebra::DMatrix<f64> {
        self.ws.mass_matrix(&self.model, q)
    }

    /// Element outputs of the last evaluation, one per channel
    /// ([`Model::channel_names`]).
    pub fn outputs(&self) -> &[Channel] {
        &self.out
    }

    /// Evaluates kinematics and elements at (t, y) and returns the outputs.
    pub fn evaluate(&mut self, t: f64, y: &[f64]) -> Result<&[Channel]> {
        let n = self.dof();
        self.check_len("y", y, self.dim())?;
        let (q, rest) = y.split_at(n);
        let (qd, z) = rest.split_at(n);
        self.forces(t, q, qd, Some(z), false, self.evaluation())?;
        Ok(&self.out)
    }

    /// Kinetic and gravitational potential energy (J) at state y.
    pub fn energy(&mut self, y: &[f64]) -> (f64, f64) {
        let n = self.dof();
        self.ws.kinematics(&self.model, &y[..n], &y[n..2 * n]);
        (
            self.ws.kinetic_energy(),
            self.ws.potential_energy(&self.model),
        )
    }

    /// World position (m) of the centre of mass of every body at state y
    /// (body order of [`Model::body_names`]).
    pub fn body_positions(&mut self, y: &[f64]) -> Vec<[f64; 3]> {
        let n = self.dof();
        self.ws.kinematics(&self.model, &y[..n], &y[n..2 * n]);
        (0..self.model.n_bodies())
            .map(|b| self.ws.body_com(&self.model, b))
            .collect()
    }

    /// World pose of every body's frame at state y (body order of
    /// [`Model::body_names`]), one kinematics pass.
    ///
    /// # Errors
    /// A wrong state length.
    pub fn body_frames(&mut self, y: &[f64]) -> Result<Vec<BodyFrame>> {
        let n = self.dof();
        self.check_len("y", y, 2 * n)?;
        self.ws.kinematics(&self.model, &y[..n], &y[n..2 * n]);
        Ok((0..self.model.n_bodies())
            .map(|b| {
                let r = self.ws.body_rotation(b);
                BodyFrame {
                    origin: self.ws.body_origin(b),
                    rotation: std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)])),
                }
            })
            .collect())
    }

    /// World positions (m) of several markers at state y, with one kinematics pass
    /// (`marker_position` per marker would repeat it): `(body, marker)` pairs, `None`
    /// for the body frame's origin.
    ///
    /// # Errors
    /// A wrong state length, or an unknown body or marker name.
    pub fn marker_positions(
        &mut self,
        markers: &[(&str, Option<&str>)],
        y: &[f64],
    ) -> Result<Vec<[f64; 3]>> {
        let n = self.dof();
        self.check_len("y", y, self.dim())?;
        let attach = markers
            .iter()
            .map(|&(body, marker)| self.marker_attach(body, marker))
            .collect::<Result<Vec<_>>>()?;
        self.ws.kinematics(&self.model, &y[..n], &y[n..2 * n]);
        Ok(attach
            .iter()
            .map(|a| {
                let p = self.ws.point(a);
                [p.x, p.y, p.z]
            })
            .collect())
    }

    /// World position (m) of a marker at state y.
    ///
    /// # Errors
    /// A wrong state length, or an unknown body or marker name.
    pub fn marker_position(
        &mut self,
        body: &str,
        marker: Option<&str>,
        y: &[f64],
    ) -> Result<[f64; 3]> {
        let n = self.dof();
        self.check_len("y", y, self.dim())?;
        let a = self.marker_attach(body, marker)?;
        self.ws.kinematics(&self.model, &y[..n], &y[n..2 * n]);
        let p = self.ws.point(&a);
        Ok([p.x, p.y, p.z])
    }

    /// The attachment of a named marker (or a body origin).
    fn marker_attach(&self, body: &str, marker: Option<&str>) -> Result<crate::model::Attach> {
        let b = self
            .model
            .body_index(body)
            .ok_or_else(|| MbsError::UnknownName {
                path: "marker_position".into(),
                kind: "body".into(),
                name: body.into(),
            })?;
        let pos = match marker {
            None => V3::zeros(),
            Some(m) => self.model.bodies[b]
                .markers
                .iter()
                .find(|mk| mk.name == m)
                .map(|mk| mk.pos)
                .ok_or_else(|| MbsError::UnknownName {
                    path: format!("marker_position({body})"),
                    kind: "marker".into(),
                    name: m.into(),
                })?,
        };
        debug_assert!(b != NONE);
        Ok(crate::model::Attach {
            body: b,
            pos,
            rot: crate::spatial::M3::identity(),
            rot_identity: true,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The example model of the docs (every element kind, gravity, preloads)
    /// as is, and with its chassis freed to a BUNC: then the air spring, the
    /// damper-eye bushing, the steering column and the drop arm load a body that
    /// translates and rotates about all three axes, with a product of inertia
    /// (Ixz = −20 kg·m²) and three branches under it.
    fn example_models() -> Vec<crate::Model> {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../docs/mbs-example-model.toml"
        );
        let text = std::fs::read_to_string(path).unwrap();
        let spec: crate::ModelSpec = toml::from_str(&text).unwrap();
        let mut free = spec.clone();
        let heave = free.joints.iter_mut().find(|j| j.name == "heave").unwrap();
        heave.kind = crate::JointType::Bunc;
        vec![
            crate::Model::from_spec(spec).unwrap(),
            crate::Model::from_spec(free).unwrap(),
        ]
    }

    /// The right-hand side's articulated-body accelerations and the
    /// mass-matrix route (used by the element Jacobian) agree, with force
    /// elements (springs, dampers, stops, bushing, coupling, joint elements,
    /// tyre) loading the bodies, away from equilibrium.
    #[test]
    fn articulated_and_factored_accelerations_agree() {
        for model in example_models() {
            agree(model);
        }
    }

    fn agree(model: crate::Model) {
        let mut sys = System::flat(model);
        let n = sys.dof();
        let mut y = sys.model().initial_state();
        for (k, v) in y.iter_mut().enumerate() {
            *v += 1e-2 * (1.3 * k as f64).sin();
        }
        let (q, qd) = (&y[..n], &y[n..2 * n]);
        let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
        sys.accelerations(0.0, q, qd, &mut a).unwrap();
        let ev = sys.evaluation();
        sys.accelerations_factored(0.0, q, qd, None, &mut b, ev)
            .unwrap();
        let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let worst = a
            .iter()
            .zip(&b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        eprintln!("{n} dof: max difference {worst:e} of {scale:e}");
        // Tolerance: two backward-stable solves of one well-conditioned system.
        for k in 0..n {
            assert!(
                (a[k] - b[k]).abs() <= 1e-11 * scale,
                "coordinate {k}: {} vs {}",
                a[k],
                b[k]
            );
        }
    }
}
