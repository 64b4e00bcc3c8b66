//! Maxwell damper ([`crate::ElementSpec::Maxwell`]): a linear spring k in
//! series with a linear damper c between two markers, with one internal
//! state.
//!
//! With L the distance between the markers a and b, L_ref the reference
//! length and s = L − L_ref the element's elongation, the internal state u
//! (m) is the damper's elongation; the spring's is s − u. Both carry the
//! same tension (N, positive pulls the markers together)
//!
//! `f = k (s − u) = c u̇`, so `u̇ = (k/c)(s − u)`,
//!
//! acting along the line a–b. The state u is one component of the element
//! states z at the end of the state vector `[q, q̇, z]`; when an evaluation
//! has no element states (the static analyses, `Inputs::z` =
//! `None`) the damper has relaxed: u = s, f = 0. Initial value
//! ([`crate::Model::initial_state`]): relaxed at the design position.
//! Channel: deflection s, rate L̇, force f.
//! Jacobian rows (g = ∂L/∂q): `∂Q/∂q = −k g gᵀ`, `∂Q/∂u = k g`,
//! `∂u̇/∂q = (k/c) gᵀ`, `∂u̇/∂u = −k/c`; its linearisation about a fixed
//! base adds the real root −k/c.

use super::{Attachments, Channel, Inputs, JacobianRows, Loads, Segment};
use crate::dynamics::Workspace;
use crate::error::{Result, invalid};
use crate::model::Attach;
use crate::model::compile::Resolver;
use crate::spec::ElementSpec;

#[derive(Debug, Clone)]
pub(crate) struct Maxwell {
    pub a: Attach,
    pub b: Attach,
    /// Reference length (m); NaN until [`Maxwell::at_design_position`]
    /// when the description leaves it to the design position.
    pub l_ref: f64,
    /// Spring stiffness (N/m), > 0.
    pub k: f64,
    /// Damping coefficient (N·s/m), > 0.
    pub c: f64,
}

/// Suffix of the internal state's name (`name.damper`).
pub(crate) const STATE: &str = "damper";

/// A finite, positive number.
fn positive(path: String, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(path, format!("must be finite and > 0, got {v}")))
    }
}

impl Maxwell {
    /// Number of internal states.
    pub(crate) const STATES: usize = 1;

    pub(crate) fn compile(es: &ElementSpec, p: &str, r: &Resolver) -> Result<Maxwell> {
        let ElementSpec::Maxwell {
            a,
            b,
            reference_length,
            stiffness,
            damping,
            ..
        } = es
        else {
            unreachable!("dispatched by type")
        };
        Ok(Maxwell {
            a: r.attach(&format!("{p}.a"), a)?,
            b: r.attach(&format!("{p}.b"), b)?,
            l_ref: super::reference_length(p, *reference_length)?,
            k: positive(format!("{p}.stiffness"), *stiffness)?,
            c: positive(format!("{p}.damping"), *damping)?,
        })
    }

    /// Elongation s = L − L_ref at the kinematics in `ws`.
    fn elongation(&self, ws: &Workspace) -> f64 {
        (ws.point(&self.b) - ws.point(&self.a)).norm() - self.l_ref
    }

    /// The reference length defaults to the distance at the design position;
    /// the damper starts relaxed there (u = s, no force).
    pub(crate) fn at_design_position(&mut self, ws: &Workspace, z0: &mut [f64]) {
        if self.l_ref.is_nan() {
            self.l_ref = (ws.point(&self.b) - ws.point(&self.a)).norm();
        }
        z0[0] = self.elongation(ws);
    }

    /// The internal state at which it does not change (damper force zero)
    /// for the kinematics in `ws`.
    pub(crate) fn equilibrium(&self, ws: &Workspace, z: &mut [f64]) {
        z[0] = self.elongation(ws);
    }

    #[inline]
    pub(crate) fn force(&self, ch: usize, state: usize, inp: &Inputs, loads: &mut Loads) {
        let seg = Segment::between(loads.ws, &self.a, &self.b);
        let s = seg.l - self.l_ref;
        let u = inp.z.map_or(s, |z| z[state]);
        let f = self.k * (s - u);
        seg.pull(loads.ws, &self.a, &self.b, f);
        loads.zdot[state] = f / self.c;
        loads.out[ch] = Channel {
            deflection: s,
            rate: seg.rate,
            force: f,
        };
    }

    #[inline]
    pub(crate) fn jacobian(&self, at: &Attachments, state: usize, acc: &mut JacobianRows) {
        let rate = self.k / self.c;
        acc.zz[(state, state)] -= rate;
        if at.distance_row(acc.row, &self.a, &self.b).is_none() {
            return;
        }
        acc.row.outer(acc.kq, -self.k);
        acc.row.add_to_column(acc.qz, state, self.k);
        acc.row.add_to_row(acc.zq, state, rate);
    }
}
