//! Real and complex polynomial helpers; coefficients in ascending powers.

use num_complex::Complex64 as C;

/// p(x) by Horner's rule.
#[must_use]
pub fn eval(p: &[f64], x: C) -> C {
    let mut acc = C::new(0.0, 0.0);
    for &c in p.iter().rev() {
        acc = acc * x + c;
    }
    acc
}

/// p(x) and p'(x) by Horner's rule.
#[must_use]
pub fn eval_deriv(p: &[f64], x: C) -> (C, C) {
    let mut v = C::new(0.0, 0.0);
    let mut d = C::new(0.0, 0.0);
    for &c in p.iter().rev() {
        d = d * x + v;
        v = v * x + c;
    }
    (v, d)
}

/// Product of two real polynomials.
#[must_use]
pub fn mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    if a.is_empty() || b.is_empty() {
        return Vec::new();
    }
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

/// Coefficients in s from coefficients in σ = s/ρ of `P̃(σ) = P(ρσ)/ρ^e`:
/// `P_m = P̃_m ρ^(e−m)`.
#[must_use]
pub fn unscale(p: &[f64], rho: f64, e: i32) -> Vec<f64> {
    p.iter()
        .enumerate()
        .map(|(m, v)| v * rho.powi(e - m as i32))
        .collect()
}

/// Quotient and remainder of a monic-or-not polynomial `a` (degree n) divided by
/// `x² + p x + r`, by the recursion of eq. (11) run from the top:
/// t_{n−2} = a_n, t_{k} = a_{k+2} − p t_{k+1} − r t_{k+2}. Returns (t, [rem0, rem1]).
#[must_use]
pub fn div_quadratic(a: &[f64], p: f64, r: f64) -> (Vec<f64>, [f64; 2]) {
    let n = a.len() - 1;
    let mut t = vec![0.0; n - 1];
    for k in (0..n - 1).rev() {
        let t1 = if k + 1 < n - 1 { t[k + 1] } else { 0.0 };
        let t2 = if k + 2 < n - 1 { t[k + 2] } else { 0.0 };
        t[k] = a[k + 2] - p * t1 - r * t2;
    }
    let t0 = t[0];
    let t1 = if n - 1 > 1 { t[1] } else { 0.0 };
    let rem1 = a[1] - p * t0 - r * t1;
    let rem0 = a[0] - r * t0;
    (t, [rem0, rem1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn division_by_a_quadratic_inverts_multiplication() {
        // (x² + 3x + 2)(x² − x + 5) + (0.5 − 2x): quotient and remainder recovered to ε·size.
        let q = [5.0, -1.0, 1.0];
        let mut a = mul(&[2.0, 3.0, 1.0], &q);
        a[0] += 0.5;
        a[1] -= 2.0;
        let (t, rem) = div_quadratic(&a, 3.0, 2.0);
        for (x, y) in t.iter().zip(q) {
            assert!((x - y).abs() < 1e-13);
        }
        assert!((rem[0] - 0.5).abs() < 1e-13 && (rem[1] + 2.0).abs() < 1e-13);
    }

    #[test]
    fn horner_derivative_matches_analytic() {
        // p = 1 + 2x + 3x², p' = 2 + 6x at x = 1 + i: exact in floating point up to ε.
        let x = C::new(1.0, 1.0);
        let (v, d) = eval_deriv(&[1.0, 2.0, 3.0], x);
        assert!((v - (1.0 + 2.0 * x + 3.0 * x * x)).norm() < 1e-14);
        assert!((d - (2.0 + 6.0 * x)).norm() < 1e-14);
    }
}
