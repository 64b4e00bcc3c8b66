//! Modes of a linearisation: the eigenvalues λ of the state matrix
//! `A = [[0, 1], [−M⁻¹K, −M⁻¹B]]` (real Schur form, nalgebra); for each
//! conjugate pair (Im λ > 0) or real λ: undamped frequency |λ|/2π, damped
//! frequency Im λ/2π, damping ratio −Re λ/|λ|, and the mode shape (first n
//! components of the eigenvector, by two steps of inverse iteration) scaled
//! so that its largest component is 1. Eigenvalues with |λ| below
//! 1e-9·max|A| are rigid-body modes and reported as exactly 0.

use nalgebra::{Complex, DMatrix, DVector};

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
/// complex-conjugate pair, one per real eigenvalue.
pub fn modal_analysis(lin: &Linearization) -> Result<Vec<Mode>> {
    let n = lin.m.nrows();
    let minv = lin
        .m
        .clone()
        .cholesky()
        .ok_or_else(|| MbsError::SingularMassMatrix {
            coordinate: "(linearisation)".into(),
            time: 0.0,
        })?;
    let mk = minv.solve(&lin.k);
    let mb = minv.solve(&lin.b);
    let mut a = DMatrix::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
        for j in 0..n {
            a[(n + i, j)] = -mk[(i, j)];
            a[(n + i, n + j)] = -mb[(i, j)];
        }
    }
    Ok(modes_of_state_matrix(&a, n))
}

/// The modes of a state matrix `a` whose first n state components are the
/// coordinates (the mode shapes); [`modal_analysis`] after building `a`.
pub(crate) fn modes_of_state_matrix(a: &DMatrix<f64>, n: usize) -> Vec<Mode> {
    let dim = a.nrows();
    let eig = a.complex_eigenvalues();
    let ac: DMatrix<Complex<f64>> = a.map(|x| Complex::new(x, 0.0));
    let scale = a.amax().max(1.0);
    let mut modes = Vec::new();
    for lambda in eig.iter() {
        if lambda.im < -1e-9 * scale.sqrt() {
            continue;
        }
        let lam = if lambda.im.abs() <= 1e-9 * scale.sqrt() {
            Complex::new(lambda.re, 0.0)
        } else {
            *lambda
        };
        // Inverse iteration with a shift slightly off λ.
        let shift = lam + Complex::new(1e-9 * scale, 1e-9 * scale);
        let mut sh = ac.clone();
        for i in 0..dim {
            sh[(i, i)] -= shift;
        }
        let lu = sh.lu();
        let mut x = DVector::<Complex<f64>>::from_element(dim, Complex::new(1.0, 0.3));
        for _ in 0..3 {
            if let Some(y) = lu.solve(&x) {
                let nrm = y.iter().map(|c| c.norm()).fold(0.0, f64::max);
                if nrm > 0.0 && nrm.is_finite() {
                    x = y / Complex::new(nrm, 0.0);
                }
            }
        }
        let mut shape: Vec<Complex<f64>> = (0..n).map(|i| x[i]).collect();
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
        let mut lam = lam;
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
    modes
}
