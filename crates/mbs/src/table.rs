//! Characteristic laws of force elements: linear, polynomial and tabulated.
//!
//! A [`Table`] is a function y(x) given at strictly increasing nodes x₀ < … < xₙ₋₁,
//! interpolated either piecewise linearly or by the monotone cubic of
//! Fritsch–Carlson (PCHIP: node slopes are the weighted harmonic mean of the
//! adjacent secant slopes, zero at local extrema, so the interpolant never
//! overshoots the data), or by a natural cubic spline — the implementation is
//! [`road::interp`], shared with road profiles. Outside [x₀, xₙ₋₁] the declared [`Extrapolation`] applies:
//! continuation with the end slope (`linear`), the end value (`constant`), or an
//! error naming the element and the time (`error`).

use serde::{Deserialize, Serialize};

use road::interp;
/// Interpolation between table nodes: the one implementation in [`road::interp`]
/// (`"linear"`, `"pchip"` or `"spline"` in a model file).
pub use road::interp::Interpolation;

/// Behaviour outside the tabulated range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Extrapolation {
    /// Straight continuation with the slope at the end node.
    #[default]
    Linear,
    /// The end value.
    Constant,
    /// Evaluation outside the range is an error.
    Error,
}

/// A tabulated function y(x) (units those of the element using it).
///
/// (Unknown fields are not rejected here: inside a tagged [`Law`] the `type`
/// key reaches this struct, which serde's `deny_unknown_fields` cannot allow for.)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table {
    /// Nodes, strictly increasing; at least 2.
    pub x: Vec<f64>,
    /// Values at the nodes, same length as `x`.
    pub y: Vec<f64>,
    /// Interpolation between nodes.
    #[serde(default)]
    pub interpolation: Interpolation,
    /// Behaviour outside [x₀, xₙ₋₁].
    #[serde(default)]
    pub extrapolation: Extrapolation,
    /// Node derivatives of the interpolation (computed by [`Table::prepare`]; not
    /// part of the file format).
    #[serde(skip)]
    slopes: Vec<f64>,
    /// Slopes at x₀ and xₙ₋₁, for linear extrapolation (computed by [`Table::prepare`]).
    #[serde(skip)]
    ends: (f64, f64),
}

impl Table {
    /// A table; call [`Table::validate`] (done by the model builder) before use.
    #[must_use]
    pub fn new(
        x: Vec<f64>,
        y: Vec<f64>,
        interpolation: Interpolation,
        extrapolation: Extrapolation,
    ) -> Table {
        let mut t = Table {
            x,
            y,
            interpolation,
            extrapolation,
            slopes: Vec::new(),
            ends: (0.0, 0.0),
        };
        t.prepare();
        t
    }

    /// Checks the nodes (strictly increasing, finite, ≥ 2, same length as y);
    /// `Err` holds a message that the caller prefixes with the field path.
    pub fn validate(&self) -> Result<(), String> {
        if self.x.len() != self.y.len() {
            return Err(format!(
                "x has {} nodes but y has {}",
                self.x.len(),
                self.y.len()
            ));
        }
        if self.x.len() < 2 {
            return Err("a table needs at least 2 nodes".into());
        }
        if let Some(i) = self.x.iter().chain(&self.y).position(|v| !v.is_finite()) {
            return Err(format!("non-finite entry at position {i}"));
        }
        for i in 1..self.x.len() {
            if self.x[i] <= self.x[i - 1] {
                return Err(format!(
                    "x must be strictly increasing: x[{}] = {} ≤ x[{}] = {}",
                    i,
                    self.x[i],
                    i - 1,
                    self.x[i - 1]
                ));
            }
        }
        Ok(())
    }

    /// Computes the node slopes used by interpolation and extrapolation.
    pub fn prepare(&mut self) {
        let n = self.x.len();
        if n < 2 || self.y.len() != n {
            self.slopes = vec![0.0; n];
            self.ends = (0.0, 0.0);
            return;
        }
        self.slopes = interp::node_derivatives(self.interpolation, &self.x, &self.y);
        self.ends = interp::end_slopes(self.interpolation, &self.x, &self.y, &self.slopes);
    }

    /// Value and slope (y, dy/dx) at `x`; `Err(x)` if x is outside the range and
    /// the extrapolation is `error`.
    pub fn eval(&self, x: f64) -> Result<(f64, f64), f64> {
        let n = self.x.len();
        if x < self.x[0] || x > self.x[n - 1] {
            let (xe, ye, se) = if x < self.x[0] {
                (self.x[0], self.y[0], self.ends.0)
            } else {
                (self.x[n - 1], self.y[n - 1], self.ends.1)
            };
            return match self.extrapolation {
                Extrapolation::Linear => Ok((ye + se * (x - xe), se)),
                Extrapolation::Constant => Ok((ye, 0.0)),
                Extrapolation::Error => Err(x),
            };
        }
        // Segment i with x[i] ≤ x ≤ x[i+1].
        let i = interp::segment(&self.x, x);
        let s = interp::eval(self.interpolation, &self.x, &self.y, &self.slopes, i, x);
        Ok((s.y, s.dy))
    }
}

/// A scalar characteristic y = law(x): force (N) of a deflection (m) or a rate
/// (m/s), or moment (N·m) of an angle (rad) or an angular rate (rad/s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Law {
    /// y = 0.
    #[default]
    Zero,
    /// y = k·x.
    Linear {
        /// Slope (N/m, N·s/m, N·m/rad, …).
        k: f64,
    },
    /// y = c₁x + c₂x² + … (no constant term).
    Polynomial {
        /// Coefficients c₁, c₂, … of x¹, x², ….
        coefficients: Vec<f64>,
    },
    /// Tabulated.
    Table(Table),
}

impl Law {
    /// Linear law y = k x.
    #[must_use]
    pub fn linear(k: f64) -> Law {
        Law::Linear { k }
    }

    /// Tabulated law with the given interpolation and extrapolation.
    #[must_use]
    pub fn table(
        x: Vec<f64>,
        y: Vec<f64>,
        interpolation: Interpolation,
        extrapolation: Extrapolation,
    ) -> Law {
        Law::Table(Table::new(x, y, interpolation, extrapolation))
    }

    /// Checks and prepares the law; `Err` is a message for the caller to prefix with a path.
    pub fn prepare(&mut self) -> Result<(), String> {
        match self {
            Law::Zero => Ok(()),
            Law::Linear { k } => {
                if k.is_finite() {
                    Ok(())
                } else {
                    Err("k must be finite".into())
                }
            }
            Law::Polynomial { coefficients } => {
                if coefficients.iter().all(|c| c.is_finite()) {
                    Ok(())
                } else {
                    Err("coefficients must be finite".into())
                }
            }
            Law::Table(t) => {
                t.validate()?;
                t.prepare();
                Ok(())
            }
        }
    }

    /// Value of the law at `x`; `Err(x)` when a table with `extrapolation = "error"`
    /// is evaluated outside its range.
    #[inline]
    pub fn eval(&self, x: f64) -> Result<f64, f64> {
        match self {
            Law::Zero => Ok(0.0),
            Law::Linear { k } => Ok(k * x),
            Law::Polynomial { coefficients } => {
                // Horner on c1 x + c2 x² + … = x (c1 + x (c2 + …)).
                let mut acc = 0.0;
                for c in coefficients.iter().rev() {
                    acc = acc * x + c;
                }
                Ok(acc * x)
            }
            Law::Table(t) => t.eval(x).map(|v| v.0),
        }
    }

    /// Slope dy/dx at `x` (0 where a table cannot be evaluated).
    #[inline]
    pub fn slope(&self, x: f64) -> f64 {
        match self {
            Law::Zero => 0.0,
            Law::Linear { k } => *k,
            Law::Polynomial { coefficients } => {
                let mut acc = 0.0;
                for (i, c) in coefficients.iter().enumerate().rev() {
                    acc = acc * x + c * (i + 1) as f64;
                }
                acc
            }
            Law::Table(t) => t.eval(x).map(|v| v.1).unwrap_or(0.0),
        }
    }

    /// True for the zero law.
    pub fn is_zero(&self) -> bool {
        matches!(self, Law::Zero)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_table_interpolates_and_extrapolates() {
        let t = Table::new(
            vec![0.0, 1.0, 3.0],
            vec![0.0, 2.0, 3.0],
            Interpolation::Linear,
            Extrapolation::Linear,
        );
        // Tolerances: exact arithmetic on small binary fractions up to one rounding.
        assert!((t.eval(0.5).unwrap().0 - 1.0).abs() < 1e-15);
        assert!((t.eval(2.0).unwrap().0 - 2.5).abs() < 1e-15);
        assert!((t.eval(5.0).unwrap().0 - 4.0).abs() < 1e-15);
        assert!((t.eval(-1.0).unwrap().0 + 2.0).abs() < 1e-15);
        let c = Table::new(
            vec![0.0, 1.0],
            vec![1.0, 2.0],
            Interpolation::Linear,
            Extrapolation::Constant,
        );
        assert!((c.eval(7.0).unwrap().0 - 2.0).abs() < 1e-15);
        let e = Table::new(
            vec![0.0, 1.0],
            vec![1.0, 2.0],
            Interpolation::Linear,
            Extrapolation::Error,
        );
        assert!(e.eval(1.5).is_err());
    }

    #[test]
    fn pchip_reproduces_a_cubic_free_monotone_set_without_overshoot() {
        // Monotone data with a flat part: PCHIP must stay within [y_i, y_{i+1}] on each
        // segment (the defining property of Fritsch–Carlson) and interpolate the nodes.
        let x = vec![0.0, 1.0, 2.0, 3.0, 4.0, 6.0];
        let y = vec![0.0, 0.1, 0.1, 2.0, 5.0, 5.5];
        let t = Table::new(
            x.clone(),
            y.clone(),
            Interpolation::Pchip,
            Extrapolation::Constant,
        );
        for i in 0..x.len() - 1 {
            for k in 0..=50 {
                let xx = x[i] + (x[i + 1] - x[i]) * f64::from(k) / 50.0;
                let v = t.eval(xx).unwrap().0;
                // Tolerance 1e-12: rounding of the Hermite basis, values O(5).
                assert!(
                    v >= y[i] - 1e-12 && v <= y[i + 1] + 1e-12,
                    "overshoot at {xx}: {v}"
                );
            }
            assert!((t.eval(x[i]).unwrap().0 - y[i]).abs() < 1e-12);
        }
        // Slope against a central difference (tolerance: O(h²) truncation, h = 1e-5).
        let (_, d) = t.eval(2.5).unwrap();
        let fd = (t.eval(2.5 + 1e-5).unwrap().0 - t.eval(2.5 - 1e-5).unwrap().0) / 2e-5;
        assert!((d - fd).abs() < 1e-6);
    }

    /// The evaluation the former `mbs` copy used (the basis applied to m·h and the
    /// slope divided by h once), an independent arithmetic for the shared one.
    fn former_mbs_eval(t: &Table, x: f64) -> (f64, f64) {
        let n = t.x.len();
        let i = t.x.partition_point(|&xi| xi <= x).clamp(1, n - 1) - 1;
        let h = t.x[i + 1] - t.x[i];
        let u = (x - t.x[i]) / h;
        let (y0, y1) = (t.y[i], t.y[i + 1]);
        match t.interpolation {
            Interpolation::Pchip => {
                let (m0, m1) = (t.slopes[i] * h, t.slopes[i + 1] * h);
                let (u2, u3) = (u * u, u * u * u);
                let y = (2.0 * u3 - 3.0 * u2 + 1.0) * y0
                    + (u3 - 2.0 * u2 + u) * m0
                    + (-2.0 * u3 + 3.0 * u2) * y1
                    + (u3 - u2) * m1;
                let dy = ((6.0 * u2 - 6.0 * u) * y0
                    + (3.0 * u2 - 4.0 * u + 1.0) * m0
                    + (-6.0 * u2 + 6.0 * u) * y1
                    + (3.0 * u2 - 2.0 * u) * m1)
                    / h;
                (y, dy)
            }
            _ => (y0 + (y1 - y0) * u, (y1 - y0) / h),
        }
    }

    #[test]
    fn shared_interpolation_equals_the_former_mbs_arithmetic_to_1e_15() {
        // A damper-like table (N of m/s) with uneven steps and a sign change.
        let x = vec![-1.2, -0.3, -0.05, 0.0, 0.04, 0.26, 1.1];
        let y = vec![-9.0e3, -3.1e3, -6.0e2, 0.0, 9.5e2, 2.2e3, 4.0e3];
        for kind in [Interpolation::Linear, Interpolation::Pchip] {
            let t = Table::new(x.clone(), y.clone(), kind, Extrapolation::Linear);
            for k in 0..=2300 {
                let v = -1.2 + 1e-3 * f64::from(k);
                let (a, da) = t.eval(v).unwrap();
                let (b, db) = former_mbs_eval(&t, v);
                // The two differ only in the order of a few roundings: 1e-15 of the
                // largest value in the table (9e3 N) bounds them (a handful of ulps).
                assert!((a - b).abs() <= 1e-15 * 9.0e3, "{kind:?} {v}: {a} vs {b}");
                // Slopes reach 1.2e4 N·s/m near 0; same reasoning on that scale.
                assert!(
                    (da - db).abs() <= 1e-15 * 2.0e4,
                    "{kind:?} {v}: {da} vs {db}"
                );
            }
        }
    }

    #[test]
    fn validation_rejects_non_increasing_nodes() {
        let t = Table::new(
            vec![0.0, 1.0, 1.0],
            vec![0.0, 1.0, 2.0],
            Interpolation::Linear,
            Extrapolation::Linear,
        );
        assert!(t.validate().unwrap_err().contains("strictly increasing"));
    }

    #[test]
    fn polynomial_law_is_horner_of_the_series() {
        let l = Law::Polynomial {
            coefficients: vec![1.0e6, 5.0e7],
        };
        let u = 0.01;
        // Tolerance: one rounding on a 1.5e4 N value.
        assert!((l.eval(u).unwrap() - (1.0e6 * u + 5.0e7 * u * u)).abs() < 1e-9);
    }
}
