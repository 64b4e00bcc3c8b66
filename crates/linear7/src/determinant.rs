//! S(s) of eq. (2), its determinant D(s) of eq. (4) and every cofactor polynomial of
//! eq. (6), by evaluation on a circle and interpolation.
//!
//! # S(s)
//! Dividing row i of `M s² + B s + K` by `m_ii` gives `S(s) = δ s² + β s + κ` with
//! `κ_ij = k_ij/m_ii`, `β_ij = b_ij/m_ii`, `δ_ii = 1`, `δ12 = −Dxy/Ix`, `δ21 = −Dxy/Iy`
//! and `δ_ij = 0` otherwise, exactly the paper's element pattern.
//!
//! # Scaling
//! All polynomials are formed in `σ = s/ρ` with `ρ = (det K / det M)^(1/14)`, the
//! geometric mean of the root magnitudes, for `S̃(σ) = S(ρσ)/ρ²`. Then
//! `D̃(σ) = det S̃(σ) = D(ρσ)/ρ¹⁴` and `Ñ(σ) = adj S̃(σ) = adj S(ρσ)/ρ¹²`; in σ the
//! coefficients are of comparable size and the roots cluster around |σ| = 1.
//!
//! # Algorithm
//! D̃ has degree 14 and every entry of adj S̃ degree ≤ 13, so both are fixed by their
//! values at 16 points σ_n = exp(2πi(n+½)/16) on the unit circle (rotated half a step
//! off the real axis, where real roots live). At each point one complex LU gives
//! det S̃ and adj S̃ = det·S̃⁻¹ (explicit 6×6 minors are used when the LU is nearly
//! singular there); an inverse DFT returns the coefficients. The size of the
//! coefficients of degree 15 (zero in exact arithmetic) and of the imaginary parts is
//! reported as [`Determinants::interpolation_residual`].
//!
//! Sign convention: the paper's minor `D_ji` (of element a_ij) relates to the
//! adjugate by `adj(S)_ji = (−1)^(i+j) D_ji`, so `(S⁻¹)_ji = (−1)^(i+j) D_ji / D`.

use crate::assemble::{Mat7, Matrices, N};
use crate::linalg::Lu;
use crate::poly;
use num_complex::Complex64 as C;

/// Number of interpolation points on the circle.
pub const POINTS: usize = 16;

/// S(s) of eq. (2): `a_ij = δ_ij s² + β_ij s + κ_ij`.
#[derive(Debug, Clone, PartialEq)]
pub struct SMatrix {
    /// δ (–): identity plus δ12 = −Dxy/Ix, δ21 = −Dxy/Iy.
    pub delta: Mat7,
    /// β = b_ij/m_ii (1/s).
    pub beta: Mat7,
    /// κ = k_ij/m_ii (1/s²).
    pub kappa: Mat7,
}

impl SMatrix {
    /// Rows of M, B, K divided by the diagonal of M.
    #[must_use]
    pub fn new(mats: &Matrices) -> SMatrix {
        let f = |a: &Mat7| -> Mat7 {
            std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] / mats.m[i][i]))
        };
        SMatrix {
            delta: f(&mats.m),
            beta: f(&mats.b),
            kappa: f(&mats.k),
        }
    }

    /// S(s) at a complex s, row-major.
    #[must_use]
    pub fn eval(&self, s: C) -> Vec<C> {
        self.eval_scaled(s, 1.0)
    }

    /// S̃(σ) = S(ρσ)/ρ², row-major.
    #[must_use]
    pub fn eval_scaled(&self, sigma: C, rho: f64) -> Vec<C> {
        let (b, k) = (1.0 / rho, 1.0 / (rho * rho));
        let s2 = sigma * sigma;
        let mut out = Vec::with_capacity(N * N);
        for i in 0..N {
            for j in 0..N {
                out.push(
                    self.delta[i][j] * s2 + self.beta[i][j] * b * sigma + self.kappa[i][j] * k,
                );
            }
        }
        out
    }

    /// dS̃/dσ = 2δσ + β/ρ, row-major.
    #[must_use]
    pub fn deriv_scaled(&self, sigma: C, rho: f64) -> Vec<C> {
        let mut out = Vec::with_capacity(N * N);
        for i in 0..N {
            for j in 0..N {
                out.push(2.0 * self.delta[i][j] * sigma + self.beta[i][j] / rho);
            }
        }
        out
    }
}

/// D̃(σ) and the adjugate polynomials Ñ_ji(σ), coefficients in ascending powers of σ.
#[derive(Debug, Clone, PartialEq)]
pub struct Determinants {
    /// Scale ρ (rad/s): σ = s/ρ.
    pub rho: f64,
    /// D̃(σ), 15 coefficients (degree 14); leading one = 1 − Dxy²/(Ix·Iy).
    pub d: Vec<f64>,
    /// Ñ_ji(σ) = adj(S̃)_ji at index `j*7 + i`, 14 coefficients each (degree ≤ 13).
    pub adj: Vec<Vec<f64>>,
    /// Largest coefficient that is zero in exact arithmetic (degree 15 of D̃, degrees 14,
    /// 15 of Ñ, imaginary parts), relative to the largest coefficient of its polynomial.
    pub interpolation_residual: f64,
}

fn minor(a: &[C], row: usize, col: usize) -> C {
    let mut m = Vec::with_capacity((N - 1) * (N - 1));
    for i in 0..N {
        if i == row {
            continue;
        }
        for j in 0..N {
            if j == col {
                continue;
            }
            m.push(a[i * N + j]);
        }
    }
    Lu::new(m, N - 1).det()
}

/// adj A (`adj[j*7+i]`) from explicit 6×6 minors: accurate also where A is singular.
#[must_use]
pub fn adjugate_minors(a: &[C]) -> Vec<C> {
    let mut adj = vec![C::new(0.0, 0.0); N * N];
    for j in 0..N {
        for i in 0..N {
            let sign = if (i + j).is_multiple_of(2) { 1.0 } else { -1.0 };
            adj[j * N + i] = sign * minor(a, i, j);
        }
    }
    adj
}

/// det S̃(σ) and adj S̃(σ) (row-major, `adj[j*7+i]`) at one point.
#[must_use]
pub fn det_adj(a: Vec<C>) -> (C, Vec<C>) {
    let lu = Lu::new(a.clone(), N);
    let d = lu.det();
    // Below this pivot ratio det·A⁻¹ loses digits to the near-singular direction; the
    // explicit minors cost 49 small LUs but do not.
    if lu.pivot_ratio > 1e-6 {
        let inv = lu.inverse();
        (d, inv.into_iter().map(|v| v * d).collect())
    } else {
        (d, adjugate_minors(&a))
    }
}

impl Determinants {
    /// Interpolates D̃ and all Ñ_ji for scale ρ.
    #[must_use]
    pub fn new(s: &SMatrix, rho: f64) -> Determinants {
        let pts: Vec<C> = (0..POINTS)
            .map(|n| {
                C::from_polar(
                    1.0,
                    std::f64::consts::TAU * (n as f64 + 0.5) / POINTS as f64,
                )
            })
            .collect();
        let mut dv = Vec::with_capacity(POINTS);
        let mut av: Vec<Vec<C>> = (0..N * N).map(|_| Vec::with_capacity(POINTS)).collect();
        for &p in &pts {
            let (d, adj) = det_adj(s.eval_scaled(p, rho));
            dv.push(d);
            for (k, v) in adj.into_iter().enumerate() {
                av[k].push(v);
            }
        }
        let mut resid = 0.0f64;
        let mut interp = |vals: &[C], keep: usize| -> Vec<f64> {
            let c = inverse_dft(&pts, vals);
            let scale = c
                .iter()
                .map(|v| v.norm())
                .fold(0.0, f64::max)
                .max(f64::MIN_POSITIVE);
            for (m, v) in c.iter().enumerate() {
                let zero_part = if m < keep { v.im.abs() } else { v.norm() };
                resid = resid.max(zero_part / scale);
            }
            c[..keep].iter().map(|v| v.re).collect()
        };
        let d = interp(&dv, 15);
        let adj = av.iter().map(|v| interp(v, 14)).collect();
        Determinants {
            rho,
            d,
            adj,
            interpolation_residual: resid,
        }
    }

    /// D(s) coefficients A_0..A_14 in ascending powers of the unscaled s.
    #[must_use]
    pub fn d_unscaled(&self) -> Vec<f64> {
        poly::unscale(&self.d, self.rho, 14)
    }

    /// adj(S)_ji(s) coefficients in ascending powers of the unscaled s.
    #[must_use]
    pub fn adj_unscaled(&self, j: usize, i: usize) -> Vec<f64> {
        poly::unscale(&self.adj[j * N + i], self.rho, 12)
    }

    /// The paper's minor polynomial D_ji(s) of eq. (6) (unscaled s, ascending):
    /// `(−1)^(i+j) adj(S)_ji`.
    #[must_use]
    pub fn minor_unscaled(&self, j: usize, i: usize) -> Vec<f64> {
        let sign = if (i + j).is_multiple_of(2) { 1.0 } else { -1.0 };
        self.adj_unscaled(j, i)
            .into_iter()
            .map(|v| sign * v)
            .collect()
    }
}

/// Coefficients c_m (m = 0..n−1) of the polynomial through `vals` at the points
/// `pts` = exp(2πi(n+½)/n): c_m = (1/n) Σ_k v_k σ_k^(−m).
fn inverse_dft(pts: &[C], vals: &[C]) -> Vec<C> {
    let n = pts.len();
    (0..n)
        .map(|m| {
            let mut acc = C::new(0.0, 0.0);
            for (p, v) in pts.iter().zip(vals) {
                acc += v * p.powi(-(m as i32));
            }
            acc / n as f64
        })
        .collect()
}

/// ρ = (det K / det M)^(1/14) = (∏|s_k|)^(1/14) (rad/s). `None` if det K ≤ 0.
#[must_use]
pub fn geometric_mean_scale(mats: &Matrices) -> Option<f64> {
    let flat = |a: &Mat7| a.iter().flatten().copied().collect::<Vec<f64>>();
    let dk = Lu::new(flat(&mats.k), N).det();
    let dm = Lu::new(flat(&mats.m), N).det();
    if dk > 0.0 && dm > 0.0 {
        // log form avoids overflow for stiff sets.
        Some(((dk.ln() - dm.ln()) / 14.0).exp())
    } else {
        None
    }
}
