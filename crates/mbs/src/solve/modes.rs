//! Modes of a linearisation: the eigenvalues λ and eigenvectors of the
//! state matrix `A = [[0, 1], [−M⁻¹K, −M⁻¹B]]` (M⁻¹ by faer's Cholesky
//! factorisation, eigenpairs by faer's real-Schur eigendecomposition); for
//! each conjugate pair (Im λ > 0) or real λ: undamped frequency |λ|/2π,
//! damped frequency Im λ/2π, damping ratio −Re λ/|λ|, and the mode shape
//! (the first n components of the eigenvector) scaled so that its
//! largest-modulus component is 1.
//!
//! Thresholds, with `s = max(1, max|A_ij|)`: an eigenvalue with
//! |Im λ| ≤ 1e-9·√s is real (its imaginary part set to 0; one with
//! Im λ < −1e-9·√s is the conjugate of a listed one and skipped), and one
//! with |λ| < 1e-9·s is a rigid-body mode, reported as exactly 0.
//!
//! For a repeated eigenvalue the shape is one vector of its eigenspace
//! (not unique). A free coordinate (no stiffness, no damping) makes λ = 0
//! a defective double eigenvalue: rounding splits it into a pair ±δ or
//! ±iδ with δ ≈ √ε·√s, so it gives one or two zero-frequency entries with
//! nearly parallel shapes, depending on rounding.

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, Side};
use nalgebra::{Complex, DMatrix};

use crate::error::{MbsError, Result};
use crate::solve::linearisation::Linearization;

/// One mode of the linearised system.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Eigenvalue λ of the state matrix (1/s).
    pub eigenvalue: Complex<f64>,
    /// Undamped natural frequency |λ|/2π (Hz).
    pub frequency: f64,
    /// Damped frequency Im λ/2π (Hz); 0 for a real (overdamped) mode.
    pub damped_frequency: f64,
    /// Damping ratio −Re λ/|λ| (1 for a real negative λ, 0 undamped).
    pub damping_ratio: f64,
    /// Mode shape over the coordinates, largest component scaled to 1.
    pub shape: Vec<Complex<f64>>,
}

/// Modes of a linearisation, sorted by undamped frequency; one entry per
/// complex-conjugate pair, one per real eigenvalue (see the module docs).
///
/// # Errors
/// [`MbsError::SingularMassMatrix`] when M is not positive definite;
/// [`MbsError::Invalid`] when the eigenvalue iteration does not converge
/// (non-finite matrices).
pub fn modal_analysis(lin: &Linearization) -> Result<Vec<Mode>> {
    let n = lin.m.nrows();
    let llt = mass_factor(&lin.m)?;
    let mk = llt.solve(&to_faer(&lin.k));
    let mb = llt.solve(&to_faer(&lin.b));
    let a = Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(j - n == i)),
        (false, true) => -mk[(i - n, j)],
        (false, false) => -mb[(i - n, j - n)],
    });
    modes_of_state_matrix(a.as_ref(), n)
}

/// A nalgebra matrix as a faer one (same entries).
pub(crate) fn to_faer(a: &DMatrix<f64>) -> Mat<f64> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)])
}

/// faer's Cholesky factorisation of a mass matrix (lower triangle read).
///
/// # Errors
/// [`MbsError::SingularMassMatrix`] naming the index of the failed pivot.
pub(crate) fn mass_factor(m: &DMatrix<f64>) -> Result<faer::linalg::solvers::Llt<f64>> {
    to_faer(m)
        .llt(Side::Lower)
        .map_err(|e| MbsError::SingularMassMatrix {
            coordinate: match e {
                faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index } => {
                    format!("#{index} (linearisation)")
                }
            },
            time: 0.0,
        })
}

/// The modes of a state matrix `a` whose first n state components are the
/// coordinates (the mode shapes); [`modal_analysis`] after building `a`.
///
/// # Errors
/// [`MbsError::Invalid`] for a non-finite `a` or an eigenvalue iteration
/// that does not converge.
pub(crate) fn modes_of_state_matrix(a: MatRef<'_, f64>, n: usize) -> Result<Vec<Mode>> {
    let not_converged = || {
        crate::error::invalid(
            "(linearisation)",
            "the eigenvalues of the state matrix did not converge (non-finite or badly scaled M, B, K)",
        )
    };
    let mut amax = 0.0f64;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            let v = a[(i, j)];
            if !v.is_finite() {
                return Err(not_converged());
            }
            amax = amax.max(v.abs());
        }
    }
    let eig = a.eigen().map_err(|_| not_converged())?;
    let vals = eig.S().column_vector();
    let vecs = eig.U();
    let scale = amax.max(1.0);
    let real_tol = 1e-9 * scale.sqrt();
    let mut modes = Vec::new();
    for k in 0..vals.nrows() {
        let lambda = vals[k];
        if lambda.im < -real_tol {
            continue;
        }
        let mut lam = if lambda.im.abs() <= real_tol {
            Complex::new(lambda.re, 0.0)
        } else {
            lambda
        };
        let mut shape: Vec<Complex<f64>> = (0..n).map(|i| vecs[(i, k)]).collect();
        if let Some(big) = shape
            .iter()
            .copied()
            .max_by(|p, q| p.norm().total_cmp(&q.norm()))
            && big.norm() > 0.0
        {
            for c in &mut shape {
                *c /= big;
            }
        }
        let mut mag = lam.norm();
        // Rigid-body (zero-frequency) modes: |λ| at rounding level of A.
        if mag < 1e-9 * scale {
            lam = Complex::new(0.0, 0.0);
            mag = 0.0;
        }
        modes.push(Mode {
            eigenvalue: lam,
            frequency: mag / (2.0 * std::f64::consts::PI),
            damped_frequency: lam.im / (2.0 * std::f64::consts::PI),
            damping_ratio: if mag > 0.0 { -lam.re / mag } else { 0.0 },
            shape,
        });
    }
    modes.sort_by(|p, q| p.frequency.total_cmp(&q.frequency));
    Ok(modes)
}
