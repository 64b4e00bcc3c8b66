//! Exact convolution of a quintic Hermite interpolant with the modal kernels: the
//! piece rule of the stepping route of [`crate::convolution`].
//!
//! On a piece [a, b] of length ℓ, with z = λℓ and x = (s − a)/ℓ, the quintic p that
//! matches h, ḣ, ḧ at both ends is `p = Σ_i H_i(x) d_i`, data
//! d = (h_a, ℓḣ_a, ℓ²ḧ_a, h_b, ℓḣ_b, ℓ²ḧ_b) and the Hermite basis
//!
//! ```text
//! H0 = 1 − 10x³ + 15x⁴ − 6x⁵    H3 = 10x³ − 15x⁴ + 6x⁵
//! H1 = x − 6x³ + 8x⁴ − 3x⁵      H4 = −4x³ + 7x⁴ − 3x⁵
//! H2 = (x² − 3x³ + 3x⁴ − x⁵)/2  H5 = (x³ − 2x⁴ + x⁵)/2
//! ```
//!
//! so `∫_a^b e^{λ(b−s)} p(s) ds = ℓ Σ_i d_i Σ_m C_im μ_m(z)` with the moments
//! `μ_m(z) = ∫_0^1 e^{z(1−x)} x^m dx = m! φ_{m+1}(z)`, φ_j(z) = Σ_k z^k/(k+j)! (the
//! "φ-functions" of exponential integrators). They are computed for |z| ≤ 4 from the
//! Taylor series of φ₆ and the downward recurrence φ_j = 1/j! + z φ_{j+1} (absolute
//! error ≤ |z|⁵ ε/720 ≤ 1.4 ε), for |z| > 4 from e^z and the upward recurrence
//! φ_{j+1} = (φ_j − 1/j!)/z (errors divided by |z| at each step).
//!
//! # Error
//! The interpolation error is `h − p = h⁽⁶⁾(ξ)/6! · (s−a)³(s−b)³`, and |e^{λ(b−s)}| ≤ 1
//! (Re λ < 0), so one piece's integral is off by at most
//! `‖h⁽⁶⁾‖ ℓ⁷ / (720 · 140) = ‖h⁽⁶⁾‖ ℓ⁷ / 100 800` per unit input weight, zero for
//! an excitation that is a polynomial of degree ≤ 5 in t on the piece (a PCHIP or
//! linear table at constant speed: cubic in t). At the midpoint the interpolation
//! error is `−h⁽⁶⁾ ℓ⁶ / (720 · 64)`, hence the estimate the route uses:
//! `∫ error ≈ (64/140) ℓ (h(m) − p(m))`.

use num_complex::Complex64 as C;

/// Monomial coefficients `C[i][m]` of the quintic Hermite basis H_i(x) on [0, 1].
const BASIS: [[f64; 6]; 6] = [
    [1.0, 0.0, 0.0, -10.0, 15.0, -6.0],
    [0.0, 1.0, 0.0, -6.0, 8.0, -3.0],
    [0.0, 0.0, 0.5, -1.5, 1.5, -0.5],
    [0.0, 0.0, 0.0, 10.0, -15.0, 6.0],
    [0.0, 0.0, 0.0, -4.0, 7.0, -3.0],
    [0.0, 0.0, 0.0, 0.5, -1.0, 0.5],
];

/// 1/j! for j = 0..=6.
const INV_FACT: [f64; 7] = [
    1.0,
    1.0,
    0.5,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
];

/// φ_1(z) … φ_6(z) (index 0 = φ_1).
#[must_use]
pub fn phi(z: C) -> [C; 6] {
    if z.norm() <= 4.0 {
        phi_series(z)
    } else {
        phi_upward(z)
    }
}

/// φ₆ from its Taylor series, then φ_j = 1/j! + z φ_{j+1} downwards.
fn phi_series(z: C) -> [C; 6] {
    let mut out = [C::new(0.0, 0.0); 6];
    // φ₆ = Σ_k z^k/(k+6)!: terms fall by |z|/(k+6) at step k.
    let mut term = C::new(INV_FACT[6], 0.0);
    let mut sum = term;
    let mut k = 0.0;
    loop {
        k += 1.0;
        term *= z / (k + 6.0);
        sum += term;
        if term.norm() <= 1e-18 * sum.norm() || k > 60.0 {
            break;
        }
    }
    out[5] = sum;
    for j in (1..6).rev() {
        out[j - 1] = INV_FACT[j] + z * out[j];
    }
    out
}

/// φ₀ = e^z, then φ_{j+1} = (φ_j − 1/j!)/z upwards (for |z| > 4).
fn phi_upward(z: C) -> [C; 6] {
    let mut out = [C::new(0.0, 0.0); 6];
    let mut p = z.exp();
    for j in 0..6 {
        p = (p - INV_FACT[j]) / z;
        out[j] = p;
    }
    out
}

/// Weights of the six data (h_a, ḣ_a, ḧ_a, h_b, ḣ_b, ḧ_b) (not scaled by ℓ: the powers
/// of ℓ are folded in) for ∫_a^b e^{λ(b−s)} p(s) ds over a piece of length `len` (s).
#[must_use]
pub fn weights(lambda: C, len: f64) -> [C; 6] {
    let f = phi(lambda * len);
    // μ_m = m! φ_{m+1}.
    let mu: [C; 6] = std::array::from_fn(|m| f[m] / INV_FACT[m]);
    let scale = [len, len * len, len * len * len];
    std::array::from_fn(|i| {
        let s: C = (0..6).map(|m| mu[m] * BASIS[i][m]).sum();
        s * scale[i % 3]
    })
}

/// p((a + b)/2) of the quintic Hermite interpolant from the six data (unscaled), ℓ = b − a.
#[must_use]
pub fn midpoint(d: &[f64; 6], len: f64) -> f64 {
    0.5 * (d[0] + d[3]) + 0.156_25 * len * (d[1] - d[4]) + 0.015_625 * len * len * (d[2] + d[5])
}

/// (64/140) ℓ: the factor from the midpoint interpolation error to the error of the
/// piece's integral (module docs).
pub const MIDPOINT_TO_INTEGRAL: f64 = 64.0 / 140.0;

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫_0^ℓ e^{λ(ℓ−s)} f(s) ds by composite Simpson with many panels (independent).
    fn simpson(lambda: C, len: f64, f: impl Fn(f64) -> f64) -> C {
        let n = 20_000;
        let h = len / n as f64;
        let mut acc = C::new(0.0, 0.0);
        for k in 0..=n {
            let s = k as f64 * h;
            let w = if k == 0 || k == n {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            acc += w * (lambda * (len - s)).exp() * f(s);
        }
        acc * h / 3.0
    }

    #[test]
    fn weights_integrate_quintics_exactly() {
        // A quintic is reproduced by its Hermite data; Simpson with 20 000 panels is
        // exact to ~1e-15 relative for this smooth integrand (error ∝ h⁴ f⁗ ≈ 1e-17).
        let poly =
            |s: f64| 0.3 - 2.0 * s + 5.0 * s * s - 7.0 * s.powi(3) + 4.0 * s.powi(4) - s.powi(5);
        let d1 = |s: f64| -2.0 + 10.0 * s - 21.0 * s * s + 16.0 * s.powi(3) - 5.0 * s.powi(4);
        let d2 = |s: f64| 10.0 - 42.0 * s + 48.0 * s * s - 20.0 * s.powi(3);
        for (lambda, len) in [
            (C::new(-0.5, 8.0), 0.7),
            (C::new(-3.0, 50.0), 0.001),
            (C::new(-40.0, 0.0), 0.3), // |z| = 12: upward recurrence
            (C::new(-2.0, 9.0), 0.4),  // |z| ≈ 3.7: series
            (C::new(-1e-3, 1e-3), 1e-4),
        ] {
            let w = weights(lambda, len);
            let data = [poly(0.0), d1(0.0), d2(0.0), poly(len), d1(len), d2(len)];
            let got: C = w.iter().zip(&data).map(|(w, d)| w * d).sum();
            let want = simpson(lambda, len, poly);
            let scale = simpson(lambda, len, |s| poly(s).abs())
                .norm()
                .max(want.norm());
            assert!(
                (got - want).norm() <= 1e-13 * scale,
                "λ = {lambda}, ℓ = {len}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn phi_series_and_recurrence_agree_at_the_switch() {
        // At |z| = 4 both formulas apply; they agree to the recurrences' round-off
        // (each amplifies by at most 4⁵/720 ≈ 1.4 in absolute terms).
        for z in [
            C::new(-4.0, 0.0),
            C::new(0.0, 4.0),
            C::new(-2.4, 3.2),
            C::new(-0.8, -3.9192),
        ] {
            let (a, b) = (phi_series(z), phi_upward(z));
            for j in 0..6 {
                assert!(
                    (a[j] - b[j]).norm() <= 1e-13 * a[j].norm(),
                    "{z} φ{}",
                    j + 1
                );
            }
        }
    }
}
