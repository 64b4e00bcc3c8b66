//! One-sided stop on a distance or a coordinate ([`crate::ElementSpec::Stop`]).
//!
//! Below `lower` the penetration is `p = lower − x`, above `upper` it is
//! `p = x − upper`; the stop pushes back with `max(0, law(p) + damping·p·ṗ)`
//! (Hunt–Crossley-like damping, continuous at first contact). Channel:
//! deflection = penetration p, rate ṗ, force = the push (≥ 0). Jacobian row
//! (only while the stop pushes): the line direction or the coordinate, with
//! stiffness `law'(p) + damping·ṗ` and damping `damping·p`.

use super::{Attachments, Channel, Inputs, JacobianRows, Loads, Segment, range_error};
use crate::error::{Result, invalid};
use crate::model::Attach;
use crate::model::compile::{Resolver, law, nonneg};
use crate::spec::{ElementSpec, StopTarget};
use crate::table::Law;

// Built once per model and read in the force loop: boxing the two
// attachments would add an indirection per stop and evaluation.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub(crate) enum StopOn {
    Distance(Attach, Attach),
    Coordinate(usize),
}

#[derive(Debug, Clone)]
pub(crate) struct Stop {
    pub on: StopOn,
    pub lower: f64,
    pub upper: f64,
    pub law: Law,
    pub damping: f64,
}

impl Stop {
    pub(crate) fn compile(es: &ElementSpec, p: &str, r: &Resolver) -> Result<Stop> {
        let ElementSpec::Stop {
            target,
            lower,
            upper,
            law: l,
            damping,
            ..
        } = es
        else {
            unreachable!("dispatched by type")
        };
        let on = match target {
            StopTarget::Distance { a, b } => StopOn::Distance(
                r.attach(&format!("{p}.target.a"), a)?,
                r.attach(&format!("{p}.target.b"), b)?,
            ),
            StopTarget::Coordinate { coordinate: c } => {
                StopOn::Coordinate(r.coordinate(&format!("{p}.target.coordinate"), c)?)
            }
        };
        let lo = lower.unwrap_or(f64::NEG_INFINITY);
        let hi = upper.unwrap_or(f64::INFINITY);
        if lower.is_none() && upper.is_none() {
            return Err(invalid(p.to_string(), "a stop needs `lower` or `upper`"));
        }
        if lo.is_nan() || hi.is_nan() || lo >= hi {
            return Err(invalid(
                format!("{p}.upper"),
                "must be greater than `lower`",
            ));
        }
        Ok(Stop {
            on,
            lower: lo,
            upper: hi,
            law: law(format!("{p}.law"), l)?,
            damping: nonneg(format!("{p}.damping"), *damping)?,
        })
    }

    #[inline]
    pub(crate) fn force(
        &self,
        name: &str,
        ch: usize,
        inp: &Inputs,
        loads: &mut Loads,
    ) -> Result<()> {
        let ws = &mut *loads.ws;
        // For a distance stop, its points and direction are
        // reused when the force is applied.
        let mut seg = None;
        let (x, xd) = match &self.on {
            StopOn::Distance(a, b) => {
                let s = Segment::between(ws, a, b);
                seg = Some(s);
                (s.l, s.rate)
            }
            StopOn::Coordinate(k) => (inp.q[*k], inp.qd[*k]),
        };
        // Signed penetration: > 0 below lower (push up), < 0 above upper.
        let (pen, pend, sign) = if x < self.lower {
            (self.lower - x, -xd, 1.0)
        } else if x > self.upper {
            (x - self.upper, xd, -1.0)
        } else {
            (0.0, 0.0, 0.0)
        };
        let mut f = 0.0;
        if sign != 0.0 {
            f = (self
                .law
                .eval(pen)
                .map_err(|x| range_error(name, inp.t, x, "penetration"))?
                + self.damping * pen * pend)
                .max(0.0);
        }
        // Generalised push in the direction of increasing x (sign > 0) or
        // decreasing. A stop out of contact (push = 0) adds nothing.
        let push = sign * f;
        if push != 0.0 {
            match (&self.on, seg) {
                // The push separates a and b: a negative tension.
                (StopOn::Distance(a, b), Some(s)) => s.pull(ws, a, b, -push),
                (StopOn::Coordinate(k), _) => loads.tau[*k] += push,
                (StopOn::Distance(..), None) => {
                    unreachable!("a distance stop has its line")
                }
            }
        }
        loads.out[ch] = Channel {
            deflection: pen,
            rate: pend,
            force: f,
        };
        Ok(())
    }

    #[inline]
    pub(crate) fn jacobian(&self, at: &Attachments, out: Channel, acc: &mut JacobianRows) {
        if out.force <= 0.0 {
            return;
        }
        match &self.on {
            StopOn::Distance(a, b) => {
                if at.distance_row(acc.row, a, b).is_none() {
                    return;
                }
            }
            StopOn::Coordinate(k) => acc.row.add(*k, 1.0),
        }
        let pen = out.deflection;
        acc.row
            .outer(acc.kq, -(self.law.slope(pen) + self.damping * out.rate));
        acc.row.outer(acc.cv, -self.damping * pen);
    }
}
