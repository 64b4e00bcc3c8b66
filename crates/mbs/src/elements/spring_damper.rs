//! Point-to-point spring-damper ([`crate::ElementSpec::SpringDamper`]).
//!
//! With L the distance between the markers a and b and L_ref the reference
//! length, the tension (N, positive pulls the markers together) is
//! `preload + spring(L − L_ref) + damper(L̇)`, acting along the line a–b.
//! Channel: deflection `L − L_ref`, rate `L̇`, force = tension.
//! Jacobian row: the line direction at both points, slopes of the two laws.

use super::{Attachments, Channel, Inputs, JacobianRows, Loads, Segment, range_error};
use crate::dynamics::Workspace;
use crate::error::Result;
use crate::model::Attach;
use crate::model::compile::{Resolver, check_finite, law};
use crate::spec::ElementSpec;
use crate::table::Law;

#[derive(Debug, Clone)]
pub(crate) struct SpringDamper {
    pub a: Attach,
    pub b: Attach,
    /// Reference length (m); NaN until [`SpringDamper::at_design_position`]
    /// when the description leaves it to the design position.
    pub l_ref: f64,
    pub preload: f64,
    pub spring: Law,
    pub damper: Law,
}

impl SpringDamper {
    pub(crate) fn compile(es: &ElementSpec, p: &str, r: &Resolver) -> Result<SpringDamper> {
        let ElementSpec::SpringDamper {
            a,
            b,
            reference_length,
            preload,
            spring,
            damper,
            ..
        } = es
        else {
            unreachable!("dispatched by type")
        };
        let l_ref = super::reference_length(p, *reference_length)?;
        check_finite(&format!("{p}.preload"), &[*preload])?;
        Ok(SpringDamper {
            a: r.attach(&format!("{p}.a"), a)?,
            b: r.attach(&format!("{p}.b"), b)?,
            l_ref,
            preload: *preload,
            spring: law(format!("{p}.spring"), spring)?,
            damper: law(format!("{p}.damper"), damper)?,
        })
    }

    /// The reference length defaults to the distance at the design position.
    pub(crate) fn at_design_position(&mut self, ws: &Workspace) {
        if self.l_ref.is_nan() {
            self.l_ref = (ws.point(&self.b) - ws.point(&self.a)).norm();
        }
    }

    #[inline]
    pub(crate) fn force(
        &self,
        name: &str,
        ch: usize,
        inp: &Inputs,
        loads: &mut Loads,
    ) -> Result<()> {
        let seg = Segment::between(loads.ws, &self.a, &self.b);
        let (s, ld) = (seg.l - self.l_ref, seg.rate);
        let f = self.preload
            + self
                .spring
                .eval(s)
                .map_err(|x| range_error(name, inp.t, x, "deflection"))?
            + self
                .damper
                .eval(ld)
                .map_err(|x| range_error(name, inp.t, x, "rate"))?;
        // Tension f pulls b towards a and a towards b.
        seg.pull(loads.ws, &self.a, &self.b, f);
        loads.out[ch] = Channel {
            deflection: s,
            rate: ld,
            force: f,
        };
        Ok(())
    }

    #[inline]
    pub(crate) fn jacobian(&self, at: &Attachments, out: Channel, acc: &mut JacobianRows) {
        let Some(l) = at.distance_row(acc.row, &self.a, &self.b) else {
            return;
        };
        acc.row.outer(acc.kq, -self.spring.slope(l - self.l_ref));
        acc.row.outer(acc.cv, -self.damper.slope(out.rate));
    }
}
