//! Force elements, one module per element type.
//!
//! Each module holds everything about its element: the compiled form and its
//! validation ([`crate::model::compile`] calls it with the element's
//! [`crate::ElementSpec`]), the force law (point forces and moments on the
//! bodies or generalised forces on the coordinates), its output channels, and
//! its rows of the element Jacobian. `ElementKind` is the closed set of
//! element types and dispatches to the modules; adding an element type is one
//! new module, one variant of [`crate::ElementSpec`] and one of
//! `ElementKind`.
//!
//! Elements read the model and the kinematics in [`crate::dynamics::Workspace`]
//! and write forces; they never call the solvers (`crate::solve`), which the
//! workspace's layering check enforces.
//!
//! | module | element | channels |
//! |---|---|---|
//! | `spring_damper.rs` | point-to-point spring-damper with tables | 1 |
//! | `stop.rs` | one-sided stop on a distance or a coordinate | 1 |
//! | `bushing.rs` | linear six-axis bushing between two frames | 6 |
//! | `joint_spring_damper.rs` | spring-damper on one coordinate | 1 |
//! | `coupling.rs` | linear coupling of two coordinates | 1 |
//! | `tyre.rs` | vertical point-contact tyre that can lift off | 1 |
//! | `maxwell.rs` | spring in series with a damper (one internal state) | 1 |
//!
//! # Element states
//! An element may carry internal states of its own (a Maxwell damper's
//! damper elongation). They are the last block z of the state vector
//! `y = [q, q̇, z]`; each element owns the slice
//! `z[state..state + n_states()]`, given out in element order by the
//! compiler. Its force law reads them (`Inputs::z`, `None` in the static
//! analyses: every element state at its equilibrium for the current
//! kinematics) and writes their rates (`Loads::zdot`); its Jacobian rows
//! fill the blocks `∂Q/∂z`, `∂ż/∂q`, `∂ż/∂z` of `JacobianRows`.

pub(crate) mod bushing;
pub(crate) mod coupling;
pub(crate) mod joint_spring_damper;
pub(crate) mod maxwell;
pub(crate) mod spring_damper;
pub(crate) mod stop;
pub(crate) mod tyre;

use nalgebra::DMatrix;

use crate::dynamics::Workspace;
use crate::dynamics::spatial::V3;
use crate::error::{MbsError, Result};
use crate::model::compile::Resolver;
use crate::model::{Attach, Model, NONE};
use crate::road_input::RoadInput;
use crate::spec::ElementSpec;

pub use tyre::ContactMode;

/// Output of one element channel at the last evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Channel {
    /// Deflection (m or rad; element-specific sign, see [`crate::ElementSpec`]).
    pub deflection: f64,
    /// Deflection rate (m/s or rad/s).
    pub rate: f64,
    /// Force (N) or moment (N·m) of the element.
    pub force: f64,
}

/// A compiled force element of one of the types.
// Built once per model and read in the force loop: boxing the larger
// variants would add an indirection per element and evaluation.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub(crate) enum ElementKind {
    SpringDamper(spring_damper::SpringDamper),
    Stop(stop::Stop),
    Bushing(bushing::Bushing),
    JointSpringDamper(joint_spring_damper::JointSpringDamper),
    Coupling(coupling::Coupling),
    Tyre(tyre::Tyre),
    Maxwell(maxwell::Maxwell),
}

/// A named element with its first output channel.
#[derive(Debug, Clone)]
pub(crate) struct Element {
    pub name: String,
    pub kind: ElementKind,
    /// First output channel of the element.
    pub channel: usize,
    /// First of the element's internal states in z (see the module docs).
    pub state: usize,
}

/// What an evaluation of the force elements reads besides the kinematics:
/// time, coordinates, the road and the hybrid (contact) state.
pub(crate) struct Inputs<'a> {
    /// Time (s).
    pub t: f64,
    /// Coordinates q.
    pub q: &'a [f64],
    /// Rates q̇.
    pub qd: &'a [f64],
    /// The road under the tyres and each tyre's index in it; `None` = flat
    /// road (h = ḣ = 0).
    pub road: Option<(&'a dyn RoadInput, &'a [usize])>,
    /// Contact flag of every tyre (tyre-slot order).
    pub contact: &'a [bool],
    /// How tyre contact is decided.
    pub mode: ContactMode,
    /// Element states z (the end of the state vector `[q, q̇, z]`); `None`:
    /// every element state at its equilibrium for the current kinematics
    /// (the static analyses).
    pub z: Option<&'a [f64]>,
}

/// Where an evaluation of the force elements writes: external forces on the
/// bodies (in the workspace), applied generalised forces and channel outputs.
pub(crate) struct Loads<'a> {
    pub ws: &'a mut Workspace,
    pub tau: &'a mut [f64],
    pub out: &'a mut [Channel],
    /// Rates ż of the element states (same layout as `Inputs::z`).
    pub zdot: &'a mut [f64],
}

/// The element Jacobian's accumulators: `∂Q/∂q` and `∂Q/∂q̇` (n × n), the
/// element-state blocks `∂Q/∂z` (n × m), `∂ż/∂q` (m × n) and `∂ż/∂z`
/// (m × m), and a sparse row scratch. (No element's state rate depends on
/// q̇ yet; that block of the Jacobian is zero.)
pub(crate) struct JacobianRows<'a> {
    pub kq: &'a mut DMatrix<f64>,
    pub cv: &'a mut DMatrix<f64>,
    pub qz: &'a mut DMatrix<f64>,
    pub zq: &'a mut DMatrix<f64>,
    pub zz: &'a mut DMatrix<f64>,
    pub row: &'a mut Row,
}

/// The error of a table evaluated outside its range with
/// `extrapolation = "error"`.
pub(crate) fn range_error(element: &str, t: f64, x: f64, what: &str) -> MbsError {
    MbsError::Element {
        element: element.to_string(),
        time: t,
        message: format!("{what} {x} outside the table range (extrapolation = \"error\")"),
    }
}

/// A reference length from the description (`path`): finite and ≥ 0, or
/// NaN for "the distance at the design position" when omitted.
pub(crate) fn reference_length(path: &str, l: Option<f64>) -> Result<f64> {
    match l {
        Some(l) if !(l.is_finite() && l >= 0.0) => Err(crate::error::invalid(
            format!("{path}.reference_length"),
            "must be finite and ≥ 0",
        )),
        Some(l) => Ok(l),
        None => Ok(f64::NAN),
    }
}

/// The line between two attachments a and b at the kinematics of an
/// evaluation: both points, the unit vector from a to b (zero where they
/// coincide), the distance L and its rate L̇.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Segment {
    pub pa: V3,
    pub pb: V3,
    pub e: V3,
    pub l: f64,
    pub rate: f64,
}

impl Segment {
    #[inline]
    pub(crate) fn between(ws: &Workspace, a: &Attach, b: &Attach) -> Segment {
        let pa = ws.point(a);
        let pb = ws.point(b);
        let d = pb - pa;
        let l = d.norm();
        let e = if l > 1e-12 { d / l } else { V3::zeros() };
        let va = ws.body_velocity(a.body).velocity_at(&pa);
        let vb = ws.body_velocity(b.body).velocity_at(&pb);
        Segment {
            pa,
            pb,
            e,
            l,
            rate: e.dot(&(vb - va)),
        }
    }

    /// Applies a tension f (N; positive pulls a and b together) to the
    /// bodies of a and b.
    #[inline]
    pub(crate) fn pull(&self, ws: &mut Workspace, a: &Attach, b: &Attach, f: f64) {
        ws.apply_force(a.body, &self.pa, &(self.e * f));
        ws.apply_force(b.body, &self.pb, &(-self.e * f));
    }
}

impl ElementKind {
    /// Validates the description of element `e` (path `p`, e.g. `elements[3]`)
    /// and compiles it; `tyre_slot` is the slot a tyre gets.
    pub(crate) fn compile(
        es: &ElementSpec,
        p: &str,
        r: &Resolver,
        tyre_slot: usize,
    ) -> Result<ElementKind> {
        Ok(match es {
            ElementSpec::SpringDamper { .. } => {
                ElementKind::SpringDamper(spring_damper::SpringDamper::compile(es, p, r)?)
            }
            ElementSpec::Stop { .. } => ElementKind::Stop(stop::Stop::compile(es, p, r)?),
            ElementSpec::Bushing { .. } => {
                ElementKind::Bushing(bushing::Bushing::compile(es, p, r)?)
            }
            ElementSpec::JointSpringDamper { .. } => ElementKind::JointSpringDamper(
                joint_spring_damper::JointSpringDamper::compile(es, p, r)?,
            ),
            ElementSpec::Coupling { .. } => {
                ElementKind::Coupling(coupling::Coupling::compile(es, p, r)?)
            }
            ElementSpec::Tyre { .. } => {
                ElementKind::Tyre(tyre::Tyre::compile(es, p, r, tyre_slot)?)
            }
            ElementSpec::Maxwell { .. } => {
                ElementKind::Maxwell(maxwell::Maxwell::compile(es, p, r)?)
            }
        })
    }

    /// Names of the element's output channels.
    pub(crate) fn channel_names(&self, name: &str) -> Vec<String> {
        match self {
            ElementKind::Bushing(_) => bushing::CHANNELS
                .iter()
                .map(|s| format!("{name}.{s}"))
                .collect(),
            _ => vec![name.to_string()],
        }
    }

    /// Number of internal states of the element (see the module docs).
    pub(crate) fn n_states(&self) -> usize {
        match self {
            ElementKind::Maxwell(_) => maxwell::Maxwell::STATES,
            _ => 0,
        }
    }

    /// Names of the element's internal states (`name.suffix`).
    pub(crate) fn state_names(&self, name: &str) -> Vec<String> {
        match self {
            ElementKind::Maxwell(_) => vec![format!("{name}.{}", maxwell::STATE)],
            _ => Vec::new(),
        }
    }

    /// Completes what depends on the design position (the kinematics at q0 in
    /// `ws`): default reference lengths, and the element's initial states
    /// `z0` (its slice).
    pub(crate) fn at_design_position(&mut self, ws: &Workspace, z0: &mut [f64]) {
        match self {
            ElementKind::SpringDamper(s) => s.at_design_position(ws),
            ElementKind::Maxwell(m) => m.at_design_position(ws, z0),
            _ => {}
        }
    }

    /// Writes into `z` (the element's slice) the internal states at which
    /// they do not change, for the kinematics in `ws` at rest.
    pub(crate) fn state_equilibrium(&self, ws: &Workspace, z: &mut [f64]) {
        if let ElementKind::Maxwell(m) = self {
            m.equilibrium(ws, z);
        }
    }
}

impl Element {
    /// Adds the element's forces for `inp` to `loads` and writes its channels.
    #[inline]
    pub(crate) fn force(&self, inp: &Inputs, loads: &mut Loads) -> Result<()> {
        let (name, ch) = (self.name.as_str(), self.channel);
        match &self.kind {
            ElementKind::SpringDamper(e) => e.force(name, ch, inp, loads),
            ElementKind::Stop(e) => e.force(name, ch, inp, loads),
            ElementKind::Bushing(e) => {
                e.force(ch, loads);
                Ok(())
            }
            ElementKind::JointSpringDamper(e) => e.force(name, ch, inp, loads),
            ElementKind::Coupling(e) => {
                e.force(ch, inp, loads);
                Ok(())
            }
            ElementKind::Tyre(e) => e.force(name, ch, inp, loads),
            ElementKind::Maxwell(e) => {
                e.force(ch, self.state, inp, loads);
                Ok(())
            }
        }
    }

    /// Adds the element's rows of `∂Q/∂q` and `∂Q/∂q̇` (see
    /// [`crate::jacobian`]) at the state of the last force evaluation, whose
    /// outputs are `out`.
    #[inline]
    pub(crate) fn jacobian(
        &self,
        model: &Model,
        ws: &Workspace,
        inp: &Inputs,
        out: &[Channel],
        acc: &mut JacobianRows,
    ) {
        acc.row.clear();
        let ch = self.channel;
        let at = Attachments { model, ws };
        match &self.kind {
            ElementKind::SpringDamper(e) => e.jacobian(&at, out[ch], acc),
            ElementKind::Stop(e) => e.jacobian(&at, out[ch], acc),
            ElementKind::Bushing(e) => e.jacobian(&at, acc),
            ElementKind::JointSpringDamper(e) => e.jacobian(out[ch], acc),
            ElementKind::Coupling(e) => e.jacobian(acc),
            ElementKind::Tyre(e) => e.jacobian(&at, inp, out[ch], acc),
            ElementKind::Maxwell(e) => e.jacobian(&at, self.state, acc),
        }
    }
}

/// The model and the kinematics of one evaluation, for the Jacobian rows.
pub(crate) struct Attachments<'a> {
    pub model: &'a Model,
    pub ws: &'a Workspace,
}

impl Attachments<'_> {
    /// Writes into `row` the gradient g = ∂L/∂q of the distance L between
    /// the attachments a and b (the line direction at both points) and
    /// returns L; `None`, with `row` untouched, where they coincide and the
    /// line has no direction.
    #[inline]
    pub(crate) fn distance_row(&self, row: &mut Row, a: &Attach, b: &Attach) -> Option<f64> {
        let (pa, pb) = (self.ws.point(a), self.ws.point(b));
        let d = pb - pa;
        let l = d.norm();
        if l <= 1e-12 {
            return None;
        }
        let dir = d / l;
        let zero = V3::zeros();
        self.point_row(row, b.body, &pb, &dir, &zero, 1.0);
        self.point_row(row, a.body, &pa, &dir, &zero, -1.0);
        Some(l)
    }

    /// Adds `sign · (lin · v_P + ang · ω)` per coordinate for the body
    /// `body` and world point `p` to `row`: the velocity of a world point P
    /// moved by coordinate k is `S_k,lin + S_k,ang × P`.
    #[inline]
    pub(crate) fn point_row(
        &self,
        row: &mut Row,
        body: usize,
        p: &V3,
        lin: &V3,
        ang: &V3,
        sign: f64,
    ) {
        if body == NONE {
            return;
        }
        let mut k = self.model.body_last_dof[body];
        while k != NONE {
            let s = &self.ws.s[k];
            let vp = s.lin + s.ang.cross(p);
            row.add(k, sign * (lin.dot(&vp) + ang.dot(&s.ang)));
            k = self.model.dofs[k].parent;
        }
    }
}

/// A sparse row over the coordinates with a dense scratch.
#[derive(Debug, Clone)]
pub(crate) struct Row {
    val: Vec<f64>,
    idx: Vec<usize>,
    mark: Vec<bool>,
}

impl Row {
    pub(crate) fn new(n: usize) -> Row {
        Row {
            val: vec![0.0; n],
            idx: Vec::with_capacity(n),
            mark: vec![false; n],
        }
    }

    #[inline]
    pub(crate) fn clear(&mut self) {
        for &i in &self.idx {
            self.val[i] = 0.0;
            self.mark[i] = false;
        }
        self.idx.clear();
    }

    #[inline]
    pub(crate) fn add(&mut self, k: usize, v: f64) {
        if !self.mark[k] {
            self.mark[k] = true;
            self.idx.push(k);
        }
        self.val[k] += v;
    }

    /// Column `j` of `m` += coef · g.
    #[inline]
    pub(crate) fn add_to_column(&self, m: &mut DMatrix<f64>, j: usize, coef: f64) {
        for &i in &self.idx {
            m[(i, j)] += coef * self.val[i];
        }
    }

    /// Row `i` of `m` += coef · gᵀ.
    #[inline]
    pub(crate) fn add_to_row(&self, m: &mut DMatrix<f64>, i: usize, coef: f64) {
        for &j in &self.idx {
            m[(i, j)] += coef * self.val[j];
        }
    }

    /// m += coef · g gᵀ.
    #[inline]
    pub(crate) fn outer(&self, m: &mut DMatrix<f64>, coef: f64) {
        if coef == 0.0 {
            return;
        }
        for &j in &self.idx {
            let gj = coef * self.val[j];
            for &i in &self.idx {
                m[(i, j)] += self.val[i] * gj;
            }
        }
    }
}
