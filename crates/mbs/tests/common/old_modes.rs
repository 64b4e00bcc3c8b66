//! The modal analysis as `mbs` computed it before it moved to faer: the
//! eigenvalues of the state matrix by nalgebra's `complex_eigenvalues`
//! (real Schur form), each shape by three steps of inverse iteration with
//! a complex LU shifted 1e-9·s(1 + i) off λ. Kept as the second method the
//! faer route is checked against (tests) and timed against (benches).

use mbs::{Linearization, Mode};
use nalgebra::{Complex, DMatrix, DVector};

/// The old `mbs::modal_analysis`, same conventions (see `mbs::solve::modes`).
pub fn modal_analysis_nalgebra(lin: &Linearization) -> Vec<Mode> {
    let n = lin.m.nrows();
    let minv = lin.m.clone().cholesky().expect("positive definite M");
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

/// Relative residual of the quadratic eigen-equation for (λ, x):
/// `‖(λ²M + λB + K) x‖∞ / ((|λ|²‖M‖∞ + |λ|‖B‖∞ + ‖K‖∞) ‖x‖∞)`, the
/// backward error of the pair (≈ ε·‖A‖/|λ|-level for a stable solver).
#[allow(dead_code)]
pub fn residual(lin: &Linearization, lambda: Complex<f64>, x: &[Complex<f64>]) -> f64 {
    let n = lin.m.nrows();
    let norm = |a: &DMatrix<f64>| {
        (0..n)
            .map(|i| (0..n).map(|j| a[(i, j)].abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let mut worst = 0.0f64;
    for i in 0..n {
        let mut r = Complex::new(0.0, 0.0);
        for j in 0..n {
            r += (lambda * lambda * lin.m[(i, j)] + lambda * lin.b[(i, j)] + lin.k[(i, j)]) * x[j];
        }
        worst = worst.max(r.norm());
    }
    let l = lambda.norm();
    let xmax = x.iter().map(|c| c.norm()).fold(0.0, f64::max);
    worst / ((l * l * norm(&lin.m) + l * norm(&lin.b) + norm(&lin.k)) * xmax)
}
