//! One-dimensional interpolation of tabulated data y(x): the one implementation
//! used by road profiles ([`crate::Tabulated`]), `mbs` force-law tables and the
//! trolleybus characteristics.
//!
//! The nodes x₀ < … < xₙ₋₁ (strictly increasing, finite, n ≥ 2; the callers
//! validate them and report their own field paths) and values y are held by the
//! caller; [`node_derivatives`] computes the per-node numbers an [`Interpolation`]
//! needs once, and [`eval`] evaluates the interpolant on one segment.
//!
//! **Linear**: the broken line through the points; y' is the slope of the segment,
//! y'' = 0.
//!
//! **PCHIP** (Fritsch–Carlson, as in SciPy's `PchipInterpolator` and MATLAB's
//! `pchip`): a piecewise cubic Hermite interpolant whose interior node slopes are
//! the weighted harmonic mean of the neighbouring secant slopes (zero where the
//! data has a local extremum), with the one-sided, shape-preserving three-point
//! formula at both ends; C¹, never overshoots monotone data, y'' jumps at the nodes.
//!
//! **Spline** (natural cubic spline, y'' = 0 at both ends): C², so only y''' jumps
//! at the nodes. It may overshoot between nodes (not shape-preserving); away from
//! the ends its error on smooth data is ≤ 5/384·Δx⁴·max|y''''|.
//!
//! What happens outside [x₀, xₙ₋₁] is the caller's rule (road profiles are flat,
//! force laws continue with [`end_slopes`] or stop); [`eval`] on the first or last
//! segment continues that segment's polynomial.

use serde::{Deserialize, Serialize};

/// How a table is interpolated between its nodes (TOML / JSON spelling
/// `"linear"`, `"pchip"`, `"spline"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Interpolation {
    /// Broken line.
    #[default]
    Linear,
    /// Monotone piecewise cubic Hermite (Fritsch–Carlson), C¹.
    Pchip,
    /// Natural cubic spline (C²; interior nodes are not breakpoints).
    Spline,
}

impl Interpolation {
    /// The TOML spelling: `"linear"`, `"pchip"` or `"spline"`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Interpolation::Linear => "linear",
            Interpolation::Pchip => "pchip",
            Interpolation::Spline => "spline",
        }
    }
}

/// Value and first two derivatives of an interpolant at one point (units those
/// of y, y per unit x, y per unit x²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// y.
    pub y: f64,
    /// dy/dx.
    pub dy: f64,
    /// d²y/dx².
    pub ddy: f64,
}

/// The per-node numbers of `kind` for nodes `x` and values `y` (validated by
/// the caller: same length ≥ 2, x strictly increasing): PCHIP node slopes,
/// spline node second derivatives, nothing (empty) for linear.
#[must_use]
pub fn node_derivatives(kind: Interpolation, x: &[f64], y: &[f64]) -> Vec<f64> {
    match kind {
        Interpolation::Linear => Vec::new(),
        Interpolation::Pchip => pchip_slopes(x, y),
        Interpolation::Spline => spline_curvatures(x, y),
    }
}

/// Segment k with `x[k] ≤ t < x[k+1]`, clamped to the first and last segment
/// (so t = xₙ₋₁, t outside the range or a NaN give an end segment).
#[inline]
#[must_use]
pub fn segment(x: &[f64], t: f64) -> usize {
    x.partition_point(|&xi| xi <= t).clamp(1, x.len() - 1) - 1
}

/// The interpolant of `kind` on segment `k` (see [`segment`]) at `t`; `m` are
/// the [`node_derivatives`] of the same data.
#[inline]
#[must_use]
pub fn eval(kind: Interpolation, x: &[f64], y: &[f64], m: &[f64], k: usize, t: f64) -> Sample {
    let (x0, x1) = (x[k], x[k + 1]);
    let (y0, y1) = (y[k], y[k + 1]);
    let dx = x1 - x0;
    match kind {
        Interpolation::Linear => {
            let s = (y1 - y0) / dx;
            Sample {
                y: y0 + s * (t - x0),
                dy: s,
                ddy: 0.0,
            }
        }
        Interpolation::Pchip => {
            let (d0, d1) = (m[k], m[k + 1]);
            let u = (t - x0) / dx;
            // Cubic Hermite basis on u ∈ [0, 1].
            let u2 = u * u;
            let u3 = u2 * u;
            let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
            let h10 = u3 - 2.0 * u2 + u;
            let h01 = -2.0 * u3 + 3.0 * u2;
            let h11 = u3 - u2;
            let dh00 = 6.0 * u2 - 6.0 * u;
            let dh10 = 3.0 * u2 - 4.0 * u + 1.0;
            let dh01 = -6.0 * u2 + 6.0 * u;
            let dh11 = 3.0 * u2 - 2.0 * u;
            let ddh00 = 12.0 * u - 6.0;
            let ddh10 = 6.0 * u - 4.0;
            let ddh01 = -12.0 * u + 6.0;
            let ddh11 = 6.0 * u - 2.0;
            Sample {
                y: h00 * y0 + h10 * dx * d0 + h01 * y1 + h11 * dx * d1,
                dy: (dh00 * y0 + dh01 * y1) / dx + dh10 * d0 + dh11 * d1,
                ddy: (ddh00 * y0 + ddh01 * y1) / (dx * dx) + (ddh10 * d0 + ddh11 * d1) / dx,
            }
        }
        Interpolation::Spline => {
            let (m0, m1) = (m[k], m[k + 1]);
            let s = t - x0;
            let c3 = (m1 - m0) / (6.0 * dx);
            let b = (y1 - y0) / dx - dx * (2.0 * m0 + m1) / 6.0;
            Sample {
                y: y0 + s * (b + s * (0.5 * m0 + s * c3)),
                dy: b + s * (m0 + s * 3.0 * c3),
                ddy: m0 + s * 6.0 * c3,
            }
        }
    }
}

/// The interpolant's slopes dy/dx at x₀ and at xₙ₋₁ (for a continuation by
/// straight lines outside the range).
#[must_use]
pub fn end_slopes(kind: Interpolation, x: &[f64], y: &[f64], m: &[f64]) -> (f64, f64) {
    let n = x.len();
    match kind {
        Interpolation::Linear => (
            (y[1] - y[0]) / (x[1] - x[0]),
            (y[n - 1] - y[n - 2]) / (x[n - 1] - x[n - 2]),
        ),
        Interpolation::Pchip => (m[0], m[n - 1]),
        Interpolation::Spline => (
            eval(kind, x, y, m, 0, x[0]).dy,
            eval(kind, x, y, m, n - 2, x[n - 1]).dy,
        ),
    }
}

/// Fritsch–Carlson node slopes with the one-sided, shape-preserving end formula
/// (SciPy `PchipInterpolator._edge_case`, Moler's `pchip`).
fn pchip_slopes(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let dx: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let del: Vec<f64> = (0..n - 1).map(|k| (y[k + 1] - y[k]) / dx[k]).collect();
    if n == 2 {
        return vec![del[0], del[0]];
    }
    let mut d = vec![0.0; n];
    for k in 1..n - 1 {
        if del[k - 1] * del[k] > 0.0 {
            let w1 = 2.0 * dx[k] + dx[k - 1];
            let w2 = dx[k] + 2.0 * dx[k - 1];
            d[k] = (w1 + w2) / (w1 / del[k - 1] + w2 / del[k]);
        }
    }
    d[0] = end_slope(dx[0], dx[1], del[0], del[1]);
    d[n - 1] = end_slope(dx[n - 2], dx[n - 3], del[n - 2], del[n - 3]);
    d
}

/// The three-point end slope, set to 0 where its sign differs from the end
/// secant's and limited to 3× the end secant where the secants change sign.
fn end_slope(h0: f64, h1: f64, del0: f64, del1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * del0 - h0 * del1) / (h0 + h1);
    if d * del0 <= 0.0 {
        0.0
    } else if del0 * del1 <= 0.0 && d.abs() > (3.0 * del0).abs() {
        3.0 * del0
    } else {
        d
    }
}

/// Second derivatives M_i of the natural cubic spline (M_0 = M_n = 0): the
/// tridiagonal system Δ_{i−1}M_{i−1} + 2(Δ_{i−1} + Δ_i)M_i + Δ_i M_{i+1} =
/// 6(δ_i − δ_{i−1}) solved by the Thomas algorithm (diagonally dominant: stable
/// without pivoting).
fn spline_curvatures(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut m = vec![0.0; n];
    if n < 3 {
        return m;
    }
    let dx: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let del: Vec<f64> = (0..n - 1).map(|k| (y[k + 1] - y[k]) / dx[k]).collect();
    // Forward sweep over the interior unknowns 1 ..= n − 2.
    let mut c = vec![0.0; n];
    let mut d = vec![0.0; n];
    for i in 1..n - 1 {
        let a = dx[i - 1];
        let b = 2.0 * (dx[i - 1] + dx[i]);
        let cc = dx[i];
        let r = 6.0 * (del[i] - del[i - 1]);
        let den = b - a * c[i - 1];
        c[i] = cc / den;
        d[i] = (r - a * d[i - 1]) / den;
    }
    for i in (1..n - 1).rev() {
        m[i] = d[i] - c[i] * m[i + 1];
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The PCHIP end rule as SciPy writes it (`np.sign` comparisons), kept here
    /// as an independent reference for [`end_slope`]'s product form, which the
    /// three former copies (road, mbs, trolleybus) wrote differently.
    fn scipy_edge(h0: f64, h1: f64, m0: f64, m1: f64) -> f64 {
        let sign = |v: f64| {
            if v > 0.0 {
                1.0
            } else if v < 0.0 {
                -1.0
            } else {
                0.0
            }
        };
        let d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
        if sign(d) != sign(m0) {
            0.0
        } else if sign(m0) != sign(m1) && d.abs() > 3.0 * m0.abs() {
            3.0 * m0
        } else {
            d
        }
    }

    /// The end rule of the former `road::tabulated` copy (`f64::signum`, which is
    /// ±1 for ±0), the one copy that did not use the product form.
    fn road_copy_edge(h0: f64, h1: f64, m0: f64, m1: f64) -> f64 {
        let d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
        if d.signum() != m0.signum() || m0 == 0.0 {
            0.0
        } else if m0.signum() != m1.signum() && d.abs() > 3.0 * m0.abs() {
            3.0 * m0
        } else {
            d
        }
    }

    #[test]
    fn end_slope_equals_scipy_edge_case_bit_for_bit() {
        // Secants of every sign combination, including exact zeros, and uneven
        // steps: the two formulations must give the same bits (they differ only
        // in how they test signs; the value computed is the same expression).
        let secants = [-2.5, -1.0, -0.0, 0.0, 0.3, 1.0, 7.0];
        let steps = [0.1, 1.0, 3.0];
        for &h0 in &steps {
            for &h1 in &steps {
                for &m0 in &secants {
                    for &m1 in &secants {
                        let a = end_slope(h0, h1, m0, m1);
                        let b = scipy_edge(h0, h1, m0, m1);
                        let c = road_copy_edge(h0, h1, m0, m1);
                        for r in [b, c] {
                            assert!(
                                a.to_bits() == r.to_bits() || (a == 0.0 && r == 0.0),
                                "{h0} {h1} {m0} {m1}: {a} vs {r}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn pchip_of_a_straight_line_is_the_line_and_slopes_are_its_slope() {
        let x = [0.0, 0.5, 1.5, 2.0, 4.0];
        let y: Vec<f64> = x.iter().map(|v| 3.0 * v - 1.0).collect();
        let m = node_derivatives(Interpolation::Pchip, &x, &y);
        for &s in &m {
            // Harmonic mean of equal secants: exact up to one rounding of 3.0.
            assert!((s - 3.0).abs() < 1e-14, "{s}");
        }
        for i in 0..=40 {
            let t = f64::from(i) * 0.1;
            let s = eval(Interpolation::Pchip, &x, &y, &m, segment(&x, t), t);
            // Values O(10): a few roundings of the Hermite basis.
            assert!((s.y - (3.0 * t - 1.0)).abs() < 1e-13, "{t}: {s:?}");
            assert!((s.dy - 3.0).abs() < 1e-12);
            assert!(s.ddy.abs() < 1e-10);
        }
    }

    #[test]
    fn derivatives_match_central_differences_of_the_value() {
        let x = [-0.08, -0.04, 0.0, 0.02, 0.07];
        let y = [11.0, 13.0, 15.9, 17.6, 24.0];
        for kind in [Interpolation::Pchip, Interpolation::Spline] {
            let m = node_derivatives(kind, &x, &y);
            let f = |t: f64| eval(kind, &x, &y, &m, segment(&x, t), t);
            for k in 0..70 {
                let t = -0.0795 + f64::from(k) * 0.0021;
                let e = 1e-7;
                let fd = (f(t + e).y - f(t - e).y) / (2.0 * e);
                let fdd = (f(t + e).dy - f(t - e).dy) / (2.0 * e);
                // Central differences inside one segment (no node within e of t):
                // truncation e²·y''' ≈ 1e-14·1e6, round-off 1e-16·24/1e-7 ≈ 2e-8
                // on dy and 2e-8·1e4/1e-7 on ddy; 1e-5 relative covers both.
                assert!((f(t).dy - fd).abs() < 1e-5 * fd.abs().max(1.0), "{t}");
                assert!((f(t).ddy - fdd).abs() < 1e-4 * fdd.abs().max(1e3), "{t}");
            }
        }
    }

    #[test]
    fn spline_reproduces_a_cubic_with_zero_end_curvature_only_where_natural() {
        // y = x (a line) has y'' = 0 everywhere: the natural spline is exact.
        let x = [0.0, 0.7, 1.0, 2.2, 3.0];
        let y = x;
        let m = node_derivatives(Interpolation::Spline, &x, &y);
        assert!(m.iter().all(|v| v.abs() < 1e-13), "{m:?}");
        let (a, b) = end_slopes(Interpolation::Spline, &x, &y, &m);
        // Exact slope 1, a few roundings.
        assert!((a - 1.0).abs() < 1e-13 && (b - 1.0).abs() < 1e-13);
    }

    #[test]
    fn segment_clamps_to_the_end_segments() {
        let x = [0.0, 1.0, 2.0];
        assert_eq!(segment(&x, -1.0), 0);
        assert_eq!(segment(&x, 0.0), 0);
        assert_eq!(segment(&x, 1.0), 1);
        assert_eq!(segment(&x, 2.0), 1);
        assert_eq!(segment(&x, 5.0), 1);
        assert_eq!(segment(&x, f64::NAN), 0);
    }
}
