//! Interpolation of characteristic tables: value and slope.
//!
//! `Linear`: straight segments, slope of the segment (at a node, the right one).
//! `Pchip`: the monotone cubic Hermite interpolant of Fritsch and Carlson
//! (node slopes by the weighted harmonic mean of the neighbouring secants, zero
//! at a local extremum, the shape-preserving three-point rule at the ends), which
//! is C¹ and reproduces the table at its nodes. Outside the table both continue
//! as straight lines with the end slope, so the force and its slope are continuous.
//! `Spline` (natural cubic) is accepted too. The interpolation is [`road::interp`].

use crate::data::TableData;
use road::interp;

/// A table ready for evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct Characteristic {
    x: Vec<f64>,
    f: Vec<f64>,
    /// Node derivatives of the interpolation ([`interp::node_derivatives`]).
    m: Vec<f64>,
    /// Slopes at the two ends (the continuation outside the table).
    ends: (f64, f64),
    kind: interp::Interpolation,
}

impl Characteristic {
    /// Prepares a validated table (see [`crate::VehicleData::validate`]).
    #[must_use]
    pub fn new(t: &TableData) -> Characteristic {
        let m = interp::node_derivatives(t.interpolation, &t.x, &t.f);
        let ends = interp::end_slopes(t.interpolation, &t.x, &t.f, &m);
        Characteristic {
            x: t.x.clone(),
            f: t.f.clone(),
            m,
            ends,
            kind: t.interpolation,
        }
    }

    /// f(x) and f'(x).
    #[must_use]
    pub fn eval(&self, x: f64) -> (f64, f64) {
        let n = self.x.len();
        let (d0, dn) = self.ends;
        if x <= self.x[0] {
            return (self.f[0] + d0 * (x - self.x[0]), d0);
        }
        if x >= self.x[n - 1] {
            return (self.f[n - 1] + dn * (x - self.x[n - 1]), dn);
        }
        if x.is_nan() {
            // No segment holds a NaN: pass it on (the callers' finiteness checks
            // report it) instead of evaluating an end segment.
            return (f64::NAN, f64::NAN);
        }
        // Segment k with x[k] ≤ x < x[k+1].
        let k = interp::segment(&self.x, x);
        let s = interp::eval(self.kind, &self.x, &self.f, &self.m, k, x);
        (s.y, s.dy)
    }

    /// The abscissae.
    #[must_use]
    pub fn nodes(&self) -> &[f64] {
        &self.x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::{Interpolation, Source};

    fn table(kind: Interpolation, x: &[f64], f: &[f64]) -> Characteristic {
        Characteristic::new(&TableData {
            source: Source::Estimate,
            note: None,
            interpolation: kind,
            x: x.to_vec(),
            f: f.to_vec(),
            scale: 1.0,
        })
    }

    #[test]
    fn pchip_reproduces_nodes_and_a_cubic_free_line() {
        let x = [0.0, 0.5, 1.5, 2.0];
        let f: Vec<f64> = x.iter().map(|v| 3.0 * v - 1.0).collect();
        let c = table(Interpolation::Pchip, &x, &f);
        for t in [0.0, 0.2, 0.7, 1.6, 2.0, 2.5, -1.0] {
            let (v, d) = c.eval(t);
            // A straight line is reproduced exactly by PCHIP; 1e-12 is round-off.
            assert!((v - (3.0 * t - 1.0)).abs() < 1e-12, "{t}: {v}");
            assert!((d - 3.0).abs() < 1e-12);
        }
    }

    #[test]
    fn pchip_slope_matches_central_difference_of_its_value() {
        let x = [-0.08, -0.04, 0.0, 0.02, 0.07];
        let f = [11.0, 13.0, 15.9, 17.6, 24.0];
        let c = table(Interpolation::Pchip, &x, &f);
        for k in 0..70 {
            let t = -0.079 + k as f64 * 0.0021;
            let e = 1e-7;
            let fd = (c.eval(t + e).0 - c.eval(t - e).0) / (2.0 * e);
            // Central difference error ~ e²·f''' ≈ 1e-14·1e6 plus round-off 1e-16/1e-7·24.
            assert!((c.eval(t).1 - fd).abs() < 1e-5 * fd.abs().max(1.0), "{t}");
        }
    }

    #[test]
    fn linear_is_piecewise_linear_and_continued_by_end_slopes() {
        let c = table(Interpolation::Linear, &[-1.0, 0.0, 1.0], &[-2.0, 0.0, 5.0]);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(c.eval(0.5).0, 2.5));
        assert!(close(c.eval(-0.5).0, -1.0));
        assert!(close(c.eval(2.0).0, 10.0));
        assert!(close(c.eval(-2.0).0, -4.0));
        assert!(close(c.eval(0.5).1, 5.0));
    }
}
