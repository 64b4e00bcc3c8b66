//! Tabulated profiles: (u, h) points with linear or monotone cubic interpolation.
//!
//! **Linear**: h is the broken line through the points; h' is the slope of the
//! current interval, h'' = 0; h' jumps at every interior point.
//!
//! **PCHIP** (Fritsch–Carlson, as in SciPy's `PchipInterpolator`): a piecewise cubic
//! Hermite interpolant whose node slopes are the weighted harmonic mean of the
//! neighbouring secant slopes (zero where the data has a local extremum), so the
//! interpolant is C¹, never overshoots monotone data, and h'' jumps at the nodes.
//!
//! **Spline** (natural cubic spline, h'' = 0 at both ends): C², so only h''' jumps at
//! the nodes and the nodes are **not** breakpoints (only the ends are) — the choice
//! for long, finely sampled measured profiles, where a breakpoint at every node would
//! stop an integrator at every node. It may overshoot between nodes (it is not
//! shape-preserving); away from the ends its error on smooth data is
//! ≤ 5/384·Δu⁴·max|h''''|.
//!
//! Outside [u₀, u_n] the profile is flat: a table whose end heights are not zero
//! makes h jump there (those ends are breakpoints).
//!
//! The interpolation itself is [`crate::interp`], shared with the force-law tables
//! of `mbs` and the trolleybus characteristics.

use crate::error::{RoadError, join};
use crate::profile::ProfileSample;

use crate::interp;
pub use crate::interp::Interpolation;

/// A tabulated profile. Build with [`Tabulated::new`] or [`Tabulated::from_csv_str`].
#[derive(Debug, Clone, PartialEq)]
pub struct Tabulated {
    /// Boxed so that a [`crate::Shape`] stays small (cache lines in the passage lookup).
    d: Box<TabulatedData>,
}

#[derive(Debug, Clone, PartialEq)]
struct TabulatedData {
    u: Vec<f64>,
    h: Vec<f64>,
    /// Node slopes (PCHIP) or node second derivatives (spline); empty for linear.
    slope: Vec<f64>,
    interpolation: Interpolation,
}

impl Tabulated {
    /// From local coordinates `u` (m, strictly increasing, finite, at least 2) and
    /// heights `h` (m, finite, same length).
    pub fn new(u: Vec<f64>, h: Vec<f64>, interpolation: Interpolation) -> Result<Self, RoadError> {
        check_table("", &u, &h)?;
        let slope = interp::node_derivatives(interpolation, &u, &h);
        Ok(Tabulated {
            d: Box::new(TabulatedData {
                u,
                h,
                slope,
                interpolation,
            }),
        })
    }

    /// From CSV text with two columns `u, h` (m), read as a
    /// [`crate::measured::LongitudinalProfile`] with one elevation column: separator
    /// `,`, `;` or tab, `#` comment lines and one header line allowed, u strictly
    /// increasing. `origin` names the source in errors (e.g. the file name).
    pub fn from_csv_str(
        text: &str,
        origin: &str,
        interpolation: Interpolation,
    ) -> Result<Self, RoadError> {
        let p = crate::measured::LongitudinalProfile::from_csv_str(text, origin)?;
        if p.columns.len() != 1 {
            return Err(RoadError::Csv {
                origin: origin.to_string(),
                line: 1,
                reason: format!(
                    "expected two columns \"x, h\" (m), found {}",
                    p.columns.len() + 1
                ),
            });
        }
        let h = p.columns.into_iter().next().unwrap_or_default();
        Tabulated::new(p.distance, h, interpolation)
    }

    /// The local coordinates of the points (m).
    #[must_use]
    pub fn u(&self) -> &[f64] {
        &self.d.u
    }

    /// The heights at the points (m).
    #[must_use]
    pub fn h(&self) -> &[f64] {
        &self.d.h
    }

    /// The interpolation.
    #[must_use]
    pub fn interpolation(&self) -> Interpolation {
        self.d.interpolation
    }

    pub(crate) fn validate(&self, path: &str) -> Result<(), RoadError> {
        check_table(path, &self.d.u, &self.d.h)
    }

    /// h, h', h'' at `u` (right-continuous; flat outside [u₀, u_n)).
    #[must_use]
    pub fn sample(&self, u: f64) -> ProfileSample {
        let n = self.d.u.len();
        if !(u >= self.d.u[0] && u < self.d.u[n - 1]) {
            return ProfileSample::FLAT;
        }
        // Interval k with u_k ≤ u < u_{k+1}.
        let k = interp::segment(&self.d.u, u);
        let s = interp::eval(
            self.d.interpolation,
            &self.d.u,
            &self.d.h,
            &self.d.slope,
            k,
            u,
        );
        ProfileSample {
            h: s.y,
            dh: s.dy,
            ddh: s.ddy,
        }
    }

    /// [u₀, u_n].
    #[must_use]
    pub fn support(&self) -> (f64, f64) {
        (self.d.u[0], self.d.u[self.d.u.len() - 1])
    }

    /// Every node for linear (h' jumps) and PCHIP (h'' jumps); only the two ends for
    /// the spline (C² inside). h may jump at the ends.
    #[must_use]
    pub fn breakpoints(&self) -> Vec<f64> {
        match self.d.interpolation {
            Interpolation::Spline => vec![self.d.u[0], self.d.u[self.d.u.len() - 1]],
            _ => self.d.u.clone(),
        }
    }
}

fn check_table(path: &str, u: &[f64], h: &[f64]) -> Result<(), RoadError> {
    if u.len() != h.len() {
        return Err(RoadError::invalid(
            join(path, "points"),
            format!("{} x values but {} h values", u.len(), h.len()),
        ));
    }
    if u.len() < 2 {
        return Err(RoadError::invalid(
            join(path, "points"),
            format!("need at least 2 points, found {}", u.len()),
        ));
    }
    for (i, (&x, &y)) in u.iter().zip(h).enumerate() {
        if !x.is_finite() || !y.is_finite() {
            return Err(RoadError::invalid(
                format!("{}[{i}]", join(path, "points")),
                format!("({x}, {y}) is not finite"),
            ));
        }
        if i > 0 && x <= u[i - 1] {
            return Err(RoadError::invalid(
                format!("{}[{i}]", join(path, "points")),
                format!("x = {x} m does not increase (previous {} m)", u[i - 1]),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_reproduces_a_line_and_pchip_a_monotone_step_without_overshoot() {
        let u = vec![0.0, 0.3, 1.0, 1.5];
        let h: Vec<f64> = u.iter().map(|x| 0.1 + 0.02 * x).collect();
        let lin = Tabulated::new(u.clone(), h.clone(), Interpolation::Linear).unwrap();
        let p = Tabulated::new(u, h, Interpolation::Pchip).unwrap();
        for i in 0..150 {
            let x = i as f64 * 0.01;
            // A straight line is reproduced exactly by both; 1e-14 allows rounding.
            for s in [lin.sample(x), p.sample(x)] {
                assert!((s.h - (0.1 + 0.02 * x)).abs() < 1e-14);
                assert!((s.dh - 0.02).abs() < 1e-12);
                assert!(s.ddh.abs() < 1e-10);
            }
        }
        let m = Tabulated::new(
            vec![0.0, 1.0, 2.0, 3.0, 4.0],
            vec![0.0, 0.0, 0.05, 0.05, 0.05],
            Interpolation::Pchip,
        )
        .unwrap();
        for i in 0..400 {
            let s = m.sample(i as f64 * 0.01);
            // Monotone data: the interpolant stays within [0, 0.05] and never decreases.
            assert!(s.h >= -1e-15 && s.h <= 0.05 + 1e-15, "{s:?}");
            assert!(s.dh >= -1e-15);
        }
    }

    #[test]
    fn bad_csv_is_a_typed_error() {
        let e = Tabulated::from_csv_str("x,h\n0,0\n1,0.1\n1,0.2\n", "t.csv", Interpolation::Linear);
        assert!(matches!(e, Err(RoadError::Csv { line: 4, .. })), "{e:?}");
        let e = Tabulated::from_csv_str("0,0\n1,NaN\n", "t.csv", Interpolation::Linear);
        assert!(matches!(e, Err(RoadError::Csv { line: 2, .. })), "{e:?}");
        let e = Tabulated::from_csv_str("0,0\n1,inf\n", "t.csv", Interpolation::Linear);
        assert!(matches!(e, Err(RoadError::Csv { line: 2, .. })), "{e:?}");
        let e = Tabulated::from_csv_str("0,0\n", "t.csv", Interpolation::Linear);
        assert!(matches!(e, Err(RoadError::Csv { .. })), "{e:?}");
        let ok = Tabulated::from_csv_str(
            "# c\nx, h\n0, 0\n0.5, 0.01\n1, 0\n",
            "t",
            Interpolation::Pchip,
        );
        assert_eq!(ok.unwrap().u().len(), 3);
    }
}
